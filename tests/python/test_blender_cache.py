"""The Blender add-on's surface-mesh reader (blender/molten_blender/cache.py, no bpy) on damaged
files: each is a CacheError naming the file, which playback shows as its last error; none reaches
Blender's mesh with an index past its vertices."""
import importlib.util
import os
import struct

import pytest

from conftest import SOURCE_DIR

_spec = importlib.util.spec_from_file_location("molten_blender_cache",
                                               os.path.join(SOURCE_DIR, "blender", "molten_blender", "cache.py"))
cache = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cache)


def surface(path, vertices, faces, header_vertices=None):
    head = ("ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(vertices) if header_vertices is None else header_vertices}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {len(faces)}\nproperty list uchar uint vertex_indices\nend_header\n").encode()
    body = b"".join(struct.pack("<3f", *v) for v in vertices)
    body += b"".join(struct.pack("<B3I", 3, *f) for f in faces)
    with open(path, "wb") as f:
        f.write(head + body)
    return str(path)


def test_a_good_surface_reads(tmp_path):
    xyz, tri, attributes = cache.read_surface_mesh(surface(tmp_path / "s.ply", [(0, 0, 0), (1, 0, 0), (0, 1, 0)],
                                                           [(0, 1, 2)]))
    assert xyz.shape == (3, 3) and tri.tolist() == [[0, 1, 2]] and attributes == {}


def test_a_face_past_the_vertices_is_an_error(tmp_path):
    path = surface(tmp_path / "s.ply", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 7)])
    with pytest.raises(cache.CacheError, match=r"s.ply: a face names vertex 7 of 3"):
        cache.read_surface_mesh(path)


def test_a_malformed_element_line_is_an_error(tmp_path):
    path = surface(tmp_path / "s.ply", [(0, 0, 0)], [], header_vertices="many")
    with pytest.raises(cache.CacheError, match=r"s.ply: malformed PLY header line 'element vertex many'"):
        cache.read_surface_mesh(path)


def test_a_count_beyond_the_file_is_an_error(tmp_path):
    path = surface(tmp_path / "s.ply", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], header_vertices=10 ** 12)
    with pytest.raises(cache.CacheError, match=r"s.ply: truncated"):
        cache.read_surface_mesh(path)
