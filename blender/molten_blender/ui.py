"""Panels: Properties > Physics > molten (what an object is to molten) and Properties > Scene >
molten (material preset, bake with progress and cancel, playback and shading)."""
import bpy


class MOLTEN_PT_object(bpy.types.Panel):
    bl_label = "molten"
    bl_space_type, bl_region_type, bl_context = "PROPERTIES", "WINDOW", "physics"

    @classmethod
    def poll(cls, context):
        return context.object is not None

    def draw(self, context):
        s = context.object.molten
        layout = self.layout
        layout.prop(s, "role")
        if s.role == "VENT":
            for name in ("vent_radius", "vent_speed", "vent_rate"):
                layout.prop(s, name)
        elif s.role == "COLLIDER":
            layout.prop(s, "collider_shape")
            if s.collider_shape == "TERRAIN":
                layout.prop(s, "terrain_cell_size")
            layout.prop(s, "friction")
            row = layout.row()
            row.prop(s, "collider_cools")
            row.prop(s, "collider_temperature")
        if context.object.particle_systems:
            layout.prop(s, "field_enabled")


class MOLTEN_PT_scene(bpy.types.Panel):
    bl_label = "molten"
    bl_space_type, bl_region_type, bl_context = "PROPERTIES", "WINDOW", "scene"

    def draw(self, context):
        s = context.scene.molten
        layout = self.layout
        layout.prop(s, "model_type")
        if s.model_type == "CLAVET":
            layout.prop(s, "clavet_preset")
        elif s.model_type == "SPH" and not s.thermal:
            layout.prop(s, "sph_viscosity")
        box = layout.box()
        box.prop(s, "thermal")
        if s.thermal:
            box.prop(s, "thermal_preset")
            box.prop(s, "thermal_time_scale")
            box.prop(s, "ambient_temperature")
        layout.prop(s, "frames")
        layout.prop(s, "cache_dir")
        layout.prop(s, "cache_format")
        layout.prop(s, "threads")
        row = layout.row()
        row.prop(s, "mesh_after_bake")
        if s.mesh_after_bake:
            row.prop(s, "mesh_radius")
            row.prop(s, "mesh_voxel")
        row = layout.row()
        if s.baking:
            row.prop(s, "progress", text="Baking", slider=True)
            row.operator("molten.cancel_bake", text="", icon="CANCEL")
        else:
            row.operator("molten.bake", icon="PHYSICS")
        if s.status:
            layout.label(text=s.status)
        box = layout.box()
        box.prop(s, "playback")
        box.prop(s, "display")
        box.operator("molten.load_cache", icon="POINTCLOUD_DATA")
        from . import playback
        if s.playback and playback.last_error:
            box.label(text=playback.last_error, icon="ERROR")
        box.prop(s, "point_radius")
        box.prop(s, "vent_temperature")
        box.prop(s, "crust_temperature")
        box.prop(s, "cooling_time")
        box.operator("molten.lava_material", icon="MATERIAL")


CLASSES = (MOLTEN_PT_object, MOLTEN_PT_scene)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
