"""pytest set-up for the molten Python module. ctest puts the built module on PYTHONPATH and passes
the CLI and the C++ field reference in MOLTEN_BINARY / MOLTEN_FIELD_REFERENCE. The module is
imported unconditionally: a build that should have it fails here instead of skipping."""
import os

import molten  # noqa: F401  (an ImportError is a test failure, on purpose)
import pytest

SOURCE_DIR = os.environ.get("MOLTEN_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture
def scenes_dir():
    return os.path.join(SOURCE_DIR, "scenes")


@pytest.fixture
def molten_binary():
    path = os.environ.get("MOLTEN_BINARY", "")
    assert os.path.isfile(path), "MOLTEN_BINARY must name the built molten CLI"
    return path


@pytest.fixture
def field_reference():
    path = os.environ.get("MOLTEN_FIELD_REFERENCE", "")
    assert os.path.isfile(path), "MOLTEN_FIELD_REFERENCE must name the built field_reference helper"
    return path
