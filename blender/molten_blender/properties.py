"""Blender-side settings: what each object is to molten (vent, collider, terrain, domain, viscous
field) and the scene's model, thermal, bake and playback settings. Units are Blender's metres and
seconds; Z is up, as in molten. Every property here is documented in docs/blender.md (checked by
tests/blender/test_docs.py)."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import scene_export

ROLES = [
    ("NONE", "None", "Not part of the molten scene"),
    ("VENT", "Vent", "Nozzle emitting along the object's local -Z axis from its origin"),
    ("COLLIDER", "Collider", "Collider fitted to the object (plane, box, sphere, mesh or terrain)"),
    ("DOMAIN", "Domain", "Particles leaving the object's world bounding box are removed"),
]
SHAPES = [
    ("AUTO", "Auto", "Plane if the mesh is flat, else its world bounding box"),
    ("PLANE", "Plane", "Infinite plane through the origin, normal = local +Z"),
    ("BOX", "Box", "World-axis-aligned bounding box (object rotation is not followed)"),
    ("SPHERE", "Sphere", "Sphere at the origin, radius = half the largest dimension"),
    ("MESH", "Mesh (SDF)", "The evaluated mesh as an OBJ for molten's mesh collider (closed meshes)"),
    ("TERRAIN", "Terrain", "The mesh seen from above, sampled to an ESRI grid: molten's heightfield collider "
                           "(solid below the surface)"),
]
FORMATS = [
    ("PLY", "PLY", "One binary PLY per frame (frame_NNNN.ply)"),
    ("VDB", "VDB points", "One OpenVDB PointDataGrid per frame (frame_NNNN.vdb), for Houdini; played back here "
                          "through the molten module"),
]
DISPLAYS = [
    ("POINTS", "Points", "Particles as a point cloud (object molten_points)"),
    ("SURFACE", "Surface", "Surface meshes of CACHE/mesh (object molten_surface; Mesh After Bake or `molten mesh`)"),
    ("BOTH", "Both", "Points and surface"),
]


def _thermal_default():
    names = [i[0] for i in scene_export.thermal_preset_items()]
    return "basalt_mauna_ulu_1974" if "basalt_mauna_ulu_1974" in names else names[0]


def _apply_thermal_preset(settings, context):
    """The shader's temperatures follow the preset: crust at its solidus, glow up to its eruption."""
    preset = scene_export.thermal_presets().get(settings.thermal_preset)
    if preset:
        settings.crust_temperature = preset["solidus_temperature"]
        settings.vent_temperature = preset["eruption_temperature"]


def _refresh_playback(settings, context):
    from . import playback
    playback.refresh(settings, context)


class MoltenObjectSettings(bpy.types.PropertyGroup):
    role: EnumProperty(name="Role", items=ROLES, default="NONE")
    vent_radius: FloatProperty(name="Radius", default=0.15, min=0.001, unit="LENGTH", description="Nozzle radius")
    vent_speed: FloatProperty(name="Speed", default=1.0, min=0.001, unit="VELOCITY", description="Exit speed, m/s")
    vent_rate: FloatProperty(name="Rate", default=560.0, min=1.0, description="Particles per second")
    collider_shape: EnumProperty(name="Shape", items=SHAPES, default="AUTO")
    terrain_cell_size: FloatProperty(name="Cell Size", default=0.1, min=0.001, unit="LENGTH",
                                     description="Grid spacing of the terrain's heightfield, m")
    friction: FloatProperty(name="Friction", default=0.2, min=0.0, max=1.0, description="0 slip, 1 no-slip")
    collider_cools: BoolProperty(name="Heat Sink", default=False,
                                 description="Thermal bakes: the collider takes heat from lava touching it")
    collider_temperature: FloatProperty(name="Temperature", default=300.0, min=1.0,
                                        description="K, the heat sink's temperature")
    field_enabled: BoolProperty(name="Viscous Field", default=False,
                                description="Apply the seed field to this object's particle system every frame")


class MoltenSceneSettings(bpy.types.PropertyGroup):
    model_type: EnumProperty(name="Model", items=scene_export.MODEL_TYPES, default="SEED_FIELD")
    clavet_preset: EnumProperty(name="Clavet Preset", items=scene_export.CLAVET_PRESETS, default="CLAVET_LAVA")
    sph_viscosity: FloatProperty(name="Viscosity", default=1000.0, min=1e-3, max=1e9,
                                 description="Pa s, SPH without Thermal (with Thermal: mu(T) of the preset)")
    thermal: BoolProperty(name="Thermal", default=False,
                          description="Temperature per particle, cooling and solidification (docs/thermal.md)")
    thermal_preset: EnumProperty(name="Lava", items=scene_export.thermal_preset_items(), default=_thermal_default(),
                                 update=_apply_thermal_preset, description="Material preset of materials/")
    thermal_time_scale: FloatProperty(name="Cooling Speed-up", default=1.0, min=1e-6,
                                      description="thermal.time_scale: cooling runs this many times faster than the flow")
    ambient_temperature: FloatProperty(name="Ambient", default=300.0, min=1.0, description="K, air temperature")
    frames: IntProperty(name="Frames", default=48, min=1, max=100000)
    cache_dir: StringProperty(name="Cache", default="//molten_cache", subtype="DIR_PATH")
    cache_format: EnumProperty(name="Format", items=FORMATS, default="PLY")
    threads: IntProperty(name="Threads", default=0, min=0, description="Worker threads (0: all cores)")
    mesh_after_bake: BoolProperty(name="Mesh After Bake", default=False,
                                  description="Run `molten mesh` on the cache after the bake (OpenVDB surfaces)")
    mesh_radius: FloatProperty(name="Mesh Radius", default=0.0, min=0.0, unit="LENGTH",
                               description="m, sphere per particle; 0: 1.5 x the particle spacing")
    mesh_voxel: FloatProperty(name="Mesh Voxel", default=0.0, min=0.0, unit="LENGTH",
                              description="m, level-set voxel; 0: 2/3 x the particle spacing")
    display: EnumProperty(name="Display", items=DISPLAYS, default="POINTS", update=_refresh_playback)
    point_radius: FloatProperty(name="Point Radius", default=0.03, min=0.001, unit="LENGTH", update=_refresh_playback)
    vent_temperature: FloatProperty(name="Vent Temperature", default=1400.0, min=300.0,
                                    description="K: full glow; the display temperature of new lava when the cache "
                                                "has none")
    cooling_time: FloatProperty(name="Cooling Time", default=2.5, min=0.01,
                                description="s, e-folding time of the display temperature with age")
    crust_temperature: FloatProperty(name="Crust Temperature", default=1253.0, min=1.0,
                                     description="K: dark rock below it (the solidus); glow rises above it")
    playback: BoolProperty(name="Play Back Cache", default=False)
    progress: FloatProperty(name="Progress", default=0.0, min=0.0, max=1.0, subtype="FACTOR")
    status: StringProperty(name="Status", default="")
    baking: BoolProperty(name="Baking", default=False)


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
