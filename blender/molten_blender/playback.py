"""Cache playback: a frame_change_post handler loads CACHE/frame_NNNN.ply (molten.read_frame) into
the vertices of a mesh object, with point attributes `age` (s), `temp_k` (K) and `velocity` (m/s),
and a Geometry Nodes modifier (Mesh to Points) turns it into a Cycles point cloud.
`temp_k`, not `temperature`: Cycles silently ignores an attribute named `temperature` on point
clouds. When the cache has no temperature (thermal model absent), temp_k is a display proxy:
T = 300 K + (T_vent - 300 K) exp(-age / cooling_time) (Newtonian cooling with age)."""
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent

from .engine import molten

POINTS_NAME = "molten_points"
AMBIENT_K = 300.0


def frame_path(cache_dir, frame):
    return os.path.join(cache_dir, f"frame_{frame:04d}.ply")


def new_socket(group, in_out, socket_type, name):
    """Node-group sockets: Blender 3.x ng.inputs/outputs.new, 4.x ng.interface.new_socket."""
    if hasattr(group, "interface"):
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    return (group.inputs if in_out == "INPUT" else group.outputs).new(socket_type, name)


def points_node_group(radius, crust_age):
    group = bpy.data.node_groups.get("molten_points") or bpy.data.node_groups.new("molten_points", "GeometryNodeTree")
    group.nodes.clear()
    if not hasattr(group, "interface"):
        group.inputs.clear()
        group.outputs.clear()
    new_socket(group, "INPUT", "NodeSocketGeometry", "Geometry")
    new_socket(group, "OUTPUT", "NodeSocketGeometry", "Geometry")
    n_in, n_out = group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")
    to_points = group.nodes.new("GeometryNodeMeshToPoints")
    to_points.inputs["Radius"].default_value = radius
    set_mat = group.nodes.new("GeometryNodeSetMaterial")
    from . import shading
    set_mat.inputs["Material"].default_value = shading.lava_material(crust_age=crust_age)
    group.links.new(n_in.outputs[0], to_points.inputs["Mesh"])
    group.links.new(to_points.outputs["Points"], set_mat.inputs["Geometry"])
    group.links.new(set_mat.outputs["Geometry"], n_out.inputs[0])
    return group


def ensure_points_object(scene):
    obj = bpy.data.objects.get(POINTS_NAME)
    if obj is None:
        obj = bpy.data.objects.new(POINTS_NAME, bpy.data.meshes.new(POINTS_NAME))
    if obj.name not in scene.collection.all_objects:
        scene.collection.objects.link(obj)
    mod = obj.modifiers.get("molten points") or obj.modifiers.new("molten points", "NODES")
    mod.node_group = points_node_group(scene.molten.point_radius, scene.molten.crust_age)
    return obj


def display_temperature(frame, ages, settings):
    if "temperature" in frame:
        return frame["temperature"].astype(np.float32)
    t0 = settings.vent_temperature
    return (AMBIENT_K + (t0 - AMBIENT_K) * np.exp(-ages / settings.cooling_time)).astype(np.float32)


def set_point_attribute(mesh, name, kind, values):
    attr = mesh.attributes.get(name) or mesh.attributes.new(name, kind, "POINT")
    attr.data.foreach_set("vector" if kind == "FLOAT_VECTOR" else "value", np.ascontiguousarray(values).ravel())


def load_frame(mesh, path, settings):
    """Replaces the mesh's vertices with the frame's particles. Returns the particle count."""
    frame = molten.read_frame(path) if os.path.isfile(path) else {}
    n = len(frame.get("x", ()))
    mesh.clear_geometry()
    if n == 0:
        mesh.update()
        return 0
    mesh.vertices.add(n)
    xyz = np.stack([frame["x"], frame["y"], frame["z"]], axis=1).astype(np.float32)
    mesh.vertices.foreach_set("co", np.ascontiguousarray(xyz).ravel())  # foreach_set needs C-contiguous
    ages = frame["age"].astype(np.float32)
    set_point_attribute(mesh, "age", "FLOAT", ages)
    set_point_attribute(mesh, "temp_k", "FLOAT", display_temperature(frame, ages, settings))
    set_point_attribute(mesh, "velocity", "FLOAT_VECTOR", np.stack([frame["vx"], frame["vy"], frame["vz"]], axis=1))
    for name in ("viscosity", "state"):
        if name in frame:
            set_point_attribute(mesh, name, "FLOAT", frame[name])
    mesh.update()
    return n


def update(scene):
    settings = scene.molten
    obj = bpy.data.objects.get(POINTS_NAME)
    if not settings.playback or obj is None or obj.type != "MESH":
        return
    load_frame(obj.data, frame_path(bpy.path.abspath(settings.cache_dir), scene.frame_current), settings)


@persistent
def on_frame_change(scene, depsgraph=None):
    update(scene)


class MOLTEN_OT_load_cache(bpy.types.Operator):
    bl_idname = "molten.load_cache"
    bl_label = "Load Cache"
    bl_description = "Play back the cache directory as a point cloud with the lava shader"

    def execute(self, context):
        context.scene.molten.playback = True
        ensure_points_object(context.scene)
        update(context.scene)
        return {"FINISHED"}


def register():
    bpy.utils.register_class(MOLTEN_OT_load_cache)
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)


def unregister():
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    bpy.utils.unregister_class(MOLTEN_OT_load_cache)
