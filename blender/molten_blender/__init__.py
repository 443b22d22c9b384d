"""molten for Blender: bake viscous/lava particle fluids with the molten engine, play the cache back
as a point cloud with its attributes, shade it as lava, or drive Blender's own particles with the
seed field ("viscous field" mode). See docs/blender.md."""

bl_info = {
    "name": "molten",
    "author": "molten developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Scene > molten; Properties > Physics > molten",
    "description": "Viscous and lava particle fluids (Clavet 2005, Camarda & Johnson 2015 seed field)",
    "category": "Physics",
}

if "bpy" in locals():  # add-on reload: re-import the submodules
    import importlib
    for _m in (cache, scene_export, properties, bake, playback, shading, viscous_field, ui):  # noqa: F821
        importlib.reload(_m)
else:
    from . import cache, scene_export, properties, bake, playback, shading, viscous_field, ui

import os  # noqa: E402

import bpy  # noqa: E402

_MODULES = (properties, bake, playback, shading, viscous_field, ui)


def register():
    # The engine finds thermal presets by name in $MOLTEN_MATERIALS_DIR (else in the source tree it
    # was built from); point it at the presets the add-on lists, which the zip carries.
    presets = scene_export.materials_dir()
    if presets and not os.environ.get("MOLTEN_MATERIALS_DIR"):
        os.environ["MOLTEN_MATERIALS_DIR"] = presets
    for m in _MODULES:
        m.register()


def unregister():
    for m in reversed(_MODULES):
        m.unregister()
