"""Cache playback: a frame_change_post handler shows the cache's frame at Blender's current frame,
as particles (object `molten_points`: vertices with point attributes and a Geometry Nodes *Mesh
to Points* modifier, which Cycles renders as spheres) and/or as the surface mesh of `molten mesh`
(object `molten_surface`: triangles with the sampled particle attributes on its vertices).
Frames come from the manifest (cache.Manifest): frames past its frames_written show nothing, even
if an older, longer bake left files there. Particle frames are PLY or VDB points
(molten.read_cache_frame reads both; Blender itself reads no VDB point grids).

Attributes: every cache column becomes a point attribute of the same name, except x y z (the
positions), vx vy vz (one vector `velocity`), id (integer `id`) and `temperature`, which is stored
as `temp_k`: Cycles silently ignores an attribute named `temperature` on meshes and point clouds.
When the cache has no temperature (no thermal model), temp_k is a display proxy:
T = 300 K + (T_vent - 300 K) exp(-age / cooling_time) (Newtonian cooling with age)."""
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent

from . import cache
from .engine import molten

POINTS_NAME = "molten_points"
SURFACE_NAME = "molten_surface"
AMBIENT_K = 300.0

suspended = False  # set while the exporter steps through frames to sample collider animation
last_error = ""    # the last playback problem (shown in the panel; a handler cannot report)


def new_socket(group, in_out, socket_type, name):
    """Node-group sockets: Blender 3.x ng.inputs/outputs.new, 4.x ng.interface.new_socket."""
    if hasattr(group, "interface"):
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    return (group.inputs if in_out == "INPUT" else group.outputs).new(socket_type, name)


def points_node_group(radius, material):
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
    set_mat.inputs["Material"].default_value = material
    group.links.new(n_in.outputs[0], to_points.inputs["Mesh"])
    group.links.new(to_points.outputs["Points"], set_mat.inputs["Geometry"])
    group.links.new(set_mat.outputs["Geometry"], n_out.inputs[0])
    return group


def _object(scene, name):
    obj = bpy.data.objects.get(name)
    if obj is None:
        obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
    if obj.name not in scene.collection.all_objects:
        scene.collection.objects.link(obj)
    return obj


def displayed(settings):
    """Names of the playback objects the Display setting shows."""
    return {"POINTS": (POINTS_NAME,), "SURFACE": (SURFACE_NAME,), "BOTH": (POINTS_NAME, SURFACE_NAME)}[settings.display]


def ensure_objects(scene):
    """Creates (or refreshes) the playback objects the scene's Display setting asks for; hides the
    other one. Returns {name: object} of those shown."""
    from . import shading
    settings = scene.molten
    material = shading.lava_material_for(settings)
    shown = {}
    for name in (POINTS_NAME, SURFACE_NAME):
        obj = bpy.data.objects.get(name)
        if name not in displayed(settings):
            if obj is not None:
                obj.hide_render = obj.hide_viewport = True
            continue
        obj = _object(scene, name)
        obj.hide_render = obj.hide_viewport = False
        if name == POINTS_NAME:
            mod = obj.modifiers.get("molten points") or obj.modifiers.new("molten points", "NODES")
            mod.node_group = points_node_group(settings.point_radius, material)
        elif material.name not in obj.data.materials:
            obj.data.materials.clear()
            obj.data.materials.append(material)
        shown[name] = obj
    return shown


def display_temperature(columns, settings):
    if "temperature" in columns:
        return columns["temperature"]
    t0 = settings.vent_temperature
    return AMBIENT_K + (t0 - AMBIENT_K) * np.exp(-columns["age"] / settings.cooling_time)


def blender_attributes(columns, settings):
    """(name, type, values) of the point attributes for a frame's or a mesh's columns."""
    out = []
    if all(k in columns for k in ("vx", "vy", "vz")):
        out.append(("velocity", "FLOAT_VECTOR", np.stack([columns[k] for k in ("vx", "vy", "vz")], axis=1)))
    if "id" in columns:
        out.append(("id", "INT", columns["id"].astype(np.int32)))
    if "temperature" in columns or "age" in columns:
        out.append(("temp_k", "FLOAT", display_temperature(columns, settings)))
    for name, values in columns.items():
        if name not in ("x", "y", "z", "vx", "vy", "vz", "id", "temperature"):
            out.append((name, "FLOAT", values))
    return out


def set_point_attribute(mesh, name, kind, values):
    attr = mesh.attributes.get(name)
    if attr is not None and attr.data_type != kind:
        mesh.attributes.remove(attr)
        attr = None
    attr = attr or mesh.attributes.new(name, kind, "POINT")
    dtype = np.int32 if kind == "INT" else np.float32
    attr.data.foreach_set("vector" if kind == "FLOAT_VECTOR" else "value",
                          np.ascontiguousarray(values, dtype).ravel())  # foreach_set needs C-contiguous


def _clear(mesh):
    mesh.clear_geometry()  # drops the custom attributes too: each frame sets its own


def load_points(mesh, path, settings):
    """Replaces the mesh's vertices with the particles of a cache frame (None: nothing).
    Returns the particle count."""
    columns = molten.read_cache_frame(path) if path else {}
    if columns and not all(axis in columns for axis in ("x", "y", "z")):
        raise cache.CacheError(f"molten: {path}: the frame has no x, y and z columns")
    n = len(columns.get("x", ()))
    _clear(mesh)
    if n:
        mesh.vertices.add(n)
        xyz = np.stack([columns["x"], columns["y"], columns["z"]], axis=1)
        mesh.vertices.foreach_set("co", np.ascontiguousarray(xyz, np.float32).ravel())
    for name, kind, values in blender_attributes(columns, settings) if columns else ():
        set_point_attribute(mesh, name, kind, values)  # also on an empty frame: shaders find them
    mesh.update()
    return n


def load_surface(mesh, path, settings):
    """Replaces the mesh with a `molten mesh` surface (None: nothing). Returns the triangle count."""
    if path:
        xyz, triangles, columns = cache.read_surface_mesh(path)
    else:
        xyz, triangles, columns = np.empty((0, 3), np.float32), np.empty((0, 3), np.uint32), {}
    _clear(mesh)
    nv, nf = len(xyz), len(triangles)
    if nv:
        mesh.vertices.add(nv)
        mesh.vertices.foreach_set("co", np.ascontiguousarray(xyz).ravel())
        mesh.loops.add(3 * nf)
        mesh.loops.foreach_set("vertex_index", np.ascontiguousarray(triangles, np.int32).ravel())
        mesh.polygons.add(nf)
        mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * nf, 3, dtype=np.int32))
        mesh.polygons.foreach_set("loop_total", np.full(nf, 3, np.int32))
        mesh.polygons.foreach_set("use_smooth", np.ones(nf, bool))
    for name, kind, values in blender_attributes(columns, settings) if columns else ():
        set_point_attribute(mesh, name, kind, values)  # a surface of too few particles has no vertices
    mesh.update(calc_edges=True)
    return nf


def update(scene):
    """Shows the cache frame at the scene's current frame. Returns {object name: count shown}, or
    None (playback off). Problems (no manifest, a bad file) empty the objects and set last_error."""
    global last_error
    settings = scene.molten
    if not settings.playback or suspended:
        return None
    frame = scene.frame_current
    try:
        manifest = cache.read_manifest(bpy.path.abspath(settings.cache_dir))
        sources = {POINTS_NAME: (load_points, manifest.particle_file(frame)),
                   SURFACE_NAME: (load_surface, manifest.surface_file(frame))}
        last_error = ""
    except cache.CacheError as e:
        sources, last_error = {POINTS_NAME: (load_points, None), SURFACE_NAME: (load_surface, None)}, str(e)
    shown, wanted = {}, displayed(settings)
    for name, (load, path) in sources.items():
        obj = bpy.data.objects.get(name)
        if name not in wanted or obj is None or obj.type != "MESH":
            continue
        try:
            shown[name] = load(obj.data, path, settings)
        except (ValueError, OSError) as e:  # molten.Error and cache.CacheError are ValueErrors
            last_error = str(e)
            shown[name] = load(obj.data, None, settings)
    return shown


@persistent
def on_frame_change(scene, depsgraph=None):
    update(scene)


def refresh(settings, context):
    """Property update: Display or Point Radius changed while playing back."""
    scene = settings.id_data  # the scene that owns these settings
    if settings.playback and isinstance(scene, bpy.types.Scene):
        ensure_objects(scene)
        update(scene)


def start(context):
    """Turns playback on for the scene's cache. Returns an error message (the cache is missing or has
    no manifest) or ""."""
    settings = context.scene.molten
    try:
        cache.read_manifest(bpy.path.abspath(settings.cache_dir))
    except cache.CacheError as e:
        return str(e)
    settings.playback = True
    ensure_objects(context.scene)
    update(context.scene)
    return last_error


class MOLTEN_OT_load_cache(bpy.types.Operator):
    bl_idname = "molten.load_cache"
    bl_label = "Load Cache"
    bl_description = "Play back the cache directory (particles and/or surface meshes) with the lava shader"

    def execute(self, context):
        error = start(context)
        if error:
            context.scene.molten.status = error
            self.report({"ERROR"}, error)
            return {"CANCELLED"}
        return {"FINISHED"}


def register():
    bpy.utils.register_class(MOLTEN_OT_load_cache)
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)


def unregister():
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    bpy.utils.unregister_class(MOLTEN_OT_load_cache)
