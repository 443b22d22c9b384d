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
            layout.prop(s, "friction")
        if context.object.particle_systems:
            layout.prop(s, "field_enabled")


class MOLTEN_PT_scene(bpy.types.Panel):
    bl_label = "molten"
    bl_space_type, bl_region_type, bl_context = "PROPERTIES", "WINDOW", "scene"

    def draw(self, context):
        s = context.scene.molten
        layout = self.layout
        layout.prop(s, "preset")
        layout.prop(s, "frames")
        layout.prop(s, "cache_dir")
        layout.prop(s, "threads")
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
        box.operator("molten.load_cache", icon="POINTCLOUD_DATA")
        box.prop(s, "point_radius")
        box.prop(s, "vent_temperature")
        box.prop(s, "cooling_time")
        box.prop(s, "crust_age")
        box.operator("molten.lava_material", icon="MATERIAL")


CLASSES = (MOLTEN_PT_object, MOLTEN_PT_scene)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
