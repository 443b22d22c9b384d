"""Blender-side settings: what each object is to molten (vent, collider, domain, viscous field) and
the scene's bake settings. Units are Blender's metres and seconds; Z is up, as in molten."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import scene_export

ROLES = [
    ("NONE", "None", "Not part of the molten scene"),
    ("VENT", "Vent", "Nozzle emitting along the object's local -Z axis from its origin"),
    ("COLLIDER", "Collider", "Analytic collider fitted to the object (plane, box or sphere)"),
    ("DOMAIN", "Domain", "Particles leaving the object's world bounding box are removed"),
]
SHAPES = [
    ("AUTO", "Auto", "Plane if the mesh is flat, else its world bounding box"),
    ("PLANE", "Plane", "Infinite plane through the origin, normal = local +Z"),
    ("BOX", "Box", "World-axis-aligned bounding box (object rotation is not followed)"),
    ("SPHERE", "Sphere", "Sphere at the origin, radius = half the largest dimension"),
    ("MESH", "Mesh (SDF)", "The evaluated mesh as an OBJ for molten's mesh collider (closed meshes; needs an "
                           "engine with \"type\": \"mesh\" colliders)"),
]


class MoltenObjectSettings(bpy.types.PropertyGroup):
    role: EnumProperty(name="Role", items=ROLES, default="NONE")
    vent_radius: FloatProperty(name="Radius", default=0.15, min=0.001, unit="LENGTH", description="Nozzle radius")
    vent_speed: FloatProperty(name="Speed", default=1.0, min=0.001, unit="VELOCITY", description="Exit speed, m/s")
    vent_rate: FloatProperty(name="Rate", default=560.0, min=1.0, description="Particles per second")
    collider_shape: EnumProperty(name="Shape", items=SHAPES, default="AUTO")
    friction: FloatProperty(name="Friction", default=0.2, min=0.0, max=1.0, description="0 slip, 1 no-slip")
    field_enabled: BoolProperty(name="Viscous Field", default=False,
                                description="Apply the seed field to this object's particle system every frame")


class MoltenSceneSettings(bpy.types.PropertyGroup):
    preset: EnumProperty(name="Material", items=scene_export.preset_items(), default="SEED_LAVA")
    frames: IntProperty(name="Frames", default=48, min=1, max=100000)
    cache_dir: StringProperty(name="Cache", default="//molten_cache", subtype="DIR_PATH")
    threads: IntProperty(name="Threads", default=0, min=0, description="Worker threads (0: all cores)")
    point_radius: FloatProperty(name="Point Radius", default=0.03, min=0.001, unit="LENGTH")
    vent_temperature: FloatProperty(name="Vent Temperature", default=1400.0, min=300.0,
                                    description="K, for the display temperature when the cache has none")
    cooling_time: FloatProperty(name="Cooling Time", default=2.5, min=0.01,
                                description="s, e-folding time of the display temperature with age")
    crust_age: FloatProperty(name="Crust Age", default=3.0, min=0.01, description="s, age of a fully dark crust")
    playback: BoolProperty(name="Play Back Cache", default=False)
    progress: FloatProperty(name="Progress", default=0.0, min=0.0, max=1.0, subtype="FACTOR")
    status: StringProperty(name="Status", default="")
    baking: BoolProperty(default=False)


CLASSES = (MoltenObjectSettings, MoltenSceneSettings)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Object.molten = PointerProperty(type=MoltenObjectSettings)
    bpy.types.Scene.molten = PointerProperty(type=MoltenSceneSettings)


def unregister():
    del bpy.types.Scene.molten
    del bpy.types.Object.molten
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
