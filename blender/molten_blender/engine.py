"""The molten Python module shipped inside the add-on zip (molten.cpython-311-*.so), imported once.
Kept in one place so that every other file says `from .engine import molten`."""
try:
    from . import molten  # noqa: F401  (the packaged extension module)
except ImportError:  # running from a source checkout with the module on sys.path
    import molten  # noqa: F401
