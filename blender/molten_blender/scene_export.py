"""Blender objects -> a molten scene (JSON, the same strict format as scenes/*.json).
Vents become nozzles; colliders become analytic plane/box/sphere colliders fitted to the object,
a world-space OBJ for the engine's mesh collider, or a terrain: the mesh sampled from above onto
an ESRI ASCII grid for the heightfield collider. An animated collider gets `keys` (its rigid
motion sampled at every frame; docs/colliders.md). A domain object becomes the kill box. The
model comes from the scene's model type (seed field, Clavet, SPH) and, with Thermal on, a
`thermal` section naming a material preset of materials/ (docs/thermal.md)."""
import json
import math
import os

from mathutils import Matrix, Vector

# Model parameters: the shipped scenes' (scenes/seed_lava.json, lava_blob_incline.json,
# goo_dam_break.json, lava_dam_break_sph.json).
PRESETS = {
    "SEED_LAVA": dict(
        label="Lava (seed field)", spacing=0.05, density=2600.0, substeps=4,
        model={"type": "seed_field", "mode": "corrected", "radius": 0.05, "viscosity": 2.5, "beta": 0.5,
               "impulse_scale": 1.0, "age_threshold": 50, "cohesion_radius_ratio": 2.5, "cohesion": 0.5,
               "cooling": 2.0, "thickening": 4.0, "gravity_scale": 0.1}),
    "CLAVET_LAVA": dict(
        label="Viscoelastic lava (Clavet)", spacing=0.04, density=2600.0, substeps=10,
        model={"type": "clavet", "radius": 0.1, "stiffness": 30, "near_stiffness": 90, "linear_viscosity": 8.0,
               "quadratic_viscosity": 1.0, "springs": True, "spring_stiffness": 300, "yield_ratio": 0.15,
               "plasticity": 0.6}),
    "CLAVET_GOO": dict(
        label="Goo (Clavet)", spacing=0.05, density=1200.0, substeps=10,
        model={"type": "clavet", "radius": 0.1, "stiffness": 40, "near_stiffness": 100, "linear_viscosity": 2.0,
               "quadratic_viscosity": 1.0}),
    "SPH": dict(
        label="SPH (SI units)", spacing=0.04, density=2700.0, substeps=1,
        model={"type": "sph", "max_time_step": 0.005}),
}
MODEL_TYPES = [
    ("SEED_FIELD", "Seed field", "The seed report's field, corrected reading (scenes/seed_lava.json)"),
    ("CLAVET", "Clavet", "Clavet 2005 viscoelastic particles; parameters from the Clavet preset"),
    ("SPH", "SPH", "Incompressible SPH (DFSPH) with implicit viscosity in Pa s (docs/sph.md)"),
]
CLAVET_PRESETS = [(k, PRESETS[k]["label"], PRESETS[k]["label"]) for k in ("CLAVET_LAVA", "CLAVET_GOO")]


def model_preset(settings):
    """The PRESETS entry for the scene's model type."""
    return PRESETS[{"SEED_FIELD": "SEED_LAVA", "SPH": "SPH"}.get(settings.model_type, settings.clavet_preset)]


def materials_dir():
    """Where the thermal presets are: $MOLTEN_MATERIALS_DIR, else the add-on's bundled materials/
    (the zip carries a copy), else a source checkout's materials/. None if none exists."""
    here = os.path.dirname(os.path.abspath(__file__))
    for d in (os.environ.get("MOLTEN_MATERIALS_DIR"), os.path.join(here, "materials"),
              os.path.join(here, "..", "..", "materials")):
        if d and os.path.isdir(d):
            return os.path.normpath(d)
    return None


def thermal_presets():
    """{preset name: its JSON dict} of materials_dir(), sorted by name."""
    d = materials_dir()
    if d is None:
        return {}
    out = {}
    for name in sorted(os.listdir(d)):
        if name.endswith(".json"):
            with open(os.path.join(d, name)) as f:
                out[name[:-5]] = json.load(f)
    return out


def thermal_preset_items():
    items = [(k, k, f"{v.get('eruption_temperature', 0):.0f} K erupted, {v.get('solidus_temperature', 0):.0f} K "
                     f"solidus ({v.get('viscosity_law', '?')})")
             for k, v in thermal_presets().items()]
    return items or [("NONE", "(no presets found)", "materials/ was not found: set MOLTEN_MATERIALS_DIR")]


def _world_bounds(obj):
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = [min(c[k] for c in corners) for k in range(3)]
    hi = [max(c[k] for c in corners) for k in range(3)]
    return lo, hi


def _axis(obj, local):
    return list((obj.matrix_world.to_3x3() @ Vector(local)).normalized())


def vent_emitter(obj):
    s = obj.molten
    return {"name": obj.name, "type": "nozzle", "center": list(obj.matrix_world.translation),
            "radius": s.vent_radius, "direction": _axis(obj, (0, 0, -1)), "speed": s.vent_speed,
            "particle_rate": s.vent_rate}


def _evaluated_world_mesh(obj):
    """(vertices in world coordinates, polygons as index tuples) of the evaluated mesh."""
    import bpy
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        verts = [obj.matrix_world @ v.co for v in mesh.vertices]
        polys = [tuple(p.vertices) for p in mesh.polygons]
    finally:
        evaluated.to_mesh_clear()
    return verts, polys


def write_obj(obj, path):
    """The object's evaluated mesh in world coordinates as a Wavefront OBJ (v and f lines only)."""
    verts, polys = _evaluated_world_mesh(obj)
    with open(path, "w") as f:
        f.write(f"# {obj.name}, exported by the molten Blender add-on\n")
        for x in verts:
            f.write(f"v {x[0]:.7g} {x[1]:.7g} {x[2]:.7g}\n")
        for p in polys:
            f.write("f " + " ".join(str(i + 1) for i in p) + "\n")


def terrain_heights(obj, cell):
    """The evaluated mesh seen from above on a grid of `cell` m over its world XY bounds: (x0, y0,
    heights[row][col]) with row 0 at y0 (south). Each node takes the highest surface point below
    it (a ray cast downwards). ValueError if some nodes see no surface (holes, or a mesh that
    does not cover its bounding rectangle)."""
    from mathutils.bvhtree import BVHTree
    verts, polys = _evaluated_world_mesh(obj)
    if not polys:
        raise ValueError(f"molten: terrain '{obj.name}' has no faces")
    lo = [min(v[k] for v in verts) for k in range(3)]
    hi = [max(v[k] for v in verts) for k in range(3)]
    # nodes up to the far edge, which float32 vertices may miss by a rounding (then clamped inside)
    cols, rows = (int(math.floor((hi[k] - lo[k]) / cell + 1e-3)) + 1 for k in range(2))
    if cols < 2 or rows < 2:
        raise ValueError(f"molten: terrain '{obj.name}': cell size {cell:g} m leaves fewer than 2x2 nodes over its "
                         f"{hi[0] - lo[0]:.3g} x {hi[1] - lo[1]:.3g} m")
    tree = BVHTree.FromPolygons(verts, polys)
    inset, top, missing = 1e-6 * cell, hi[2] + 1.0, 0
    heights = []
    for r in range(rows):
        y = min(max(lo[1] + r * cell, lo[1] + inset), hi[1] - inset)  # border nodes: just inside
        row = []
        for c in range(cols):
            x = min(max(lo[0] + c * cell, lo[0] + inset), hi[0] - inset)
            hit = tree.ray_cast(Vector((x, y, top)), Vector((0, 0, -1)))[0]
            missing += hit is None
            row.append(hit[2] if hit is not None else float("nan"))
        heights.append(row)
    if missing:
        raise ValueError(f"molten: terrain '{obj.name}': no surface under {missing} of {rows * cols} grid nodes "
                         f"(cell size {cell:g} m); a terrain must cover its bounding rectangle without holes")
    return lo[0], lo[1], heights


def write_asc(path, x0, y0, cell, heights):
    """ESRI ASCII grid, node registration (xllcenter/yllcenter), the northern row first."""
    with open(path, "w") as f:
        f.write(f"ncols {len(heights[0])}\nnrows {len(heights)}\nxllcenter {x0:.9g}\nyllcenter {y0:.9g}\n"
                f"cellsize {cell:.7g}\n")  # the property is a float32
        for row in reversed(heights):
            f.write(" ".join(f"{h:.7g}" for h in row) + "\n")


def _collider_file(obj, output_dir, ext):
    os.makedirs(os.path.join(output_dir, "colliders"), exist_ok=True)
    return os.path.join("colliders", bpy_safe_name(obj.name) + ext)  # relative to CACHE/scene.json


def collider(obj, output_dir, thermal=False):
    s = obj.molten
    lo, hi = _world_bounds(obj)
    size = [h - l for l, h in zip(lo, hi)]
    shape = s.collider_shape
    if shape == "AUTO":
        flat = min(obj.dimensions) < 1e-6 if obj.type == "MESH" else False
        shape = "PLANE" if flat else "BOX"
    base = {"name": obj.name, "friction": s.friction}
    if thermal and s.collider_cools:  # the key is an error in scenes without a thermal section
        base["temperature"] = s.collider_temperature
    if shape in ("MESH", "TERRAIN") and obj.type != "MESH":
        raise ValueError(f"molten: collider '{obj.name}': the {shape.title()} shape needs a mesh object")
    if shape == "MESH":
        relative = _collider_file(obj, output_dir, ".obj")
        write_obj(obj, os.path.join(output_dir, relative))
        return dict(base, type="mesh", file=relative)
    if shape == "TERRAIN":
        relative = _collider_file(obj, output_dir, ".asc")
        x0, y0, heights = terrain_heights(obj, s.terrain_cell_size)
        write_asc(os.path.join(output_dir, relative), x0, y0, s.terrain_cell_size, heights)
        return dict(base, type="heightfield", file=relative)
    if shape == "PLANE":
        return dict(base, type="plane", point=list(obj.matrix_world.translation), normal=_axis(obj, (0, 0, 1)))
    if shape == "SPHERE":
        return dict(base, type="sphere", center=list(obj.matrix_world.translation), radius=0.5 * max(obj.dimensions))
    return dict(base, type="box", center=[0.5 * (l + h) for l, h in zip(lo, hi)], size=[max(d, 1e-3) for d in size])


def bpy_safe_name(name):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def may_move(obj):
    """Objects whose world matrix can change over the frames: animated, parented or constrained."""
    o = obj
    while o is not None:
        if (o.animation_data and (o.animation_data.action or o.animation_data.drivers)) or o.constraints:
            return True
        o = o.parent
    return False


def motion_key(rest, pose, time, previous_euler):
    """The colliders.md key for a world matrix `pose` relative to `rest`, with the pivot at the rest
    origin: x = R (x_rest - p) + p + t gives t = pose origin - rest origin and R = pose R_rest^-1.
    Euler angles (R = Rz Ry Rx, Blender's 'XYZ') stay continuous with the previous key's."""
    r_rest, r_pose = rest.to_3x3(), pose.to_3x3()
    rotation = r_pose @ r_rest.inverted()
    if max(abs(a - b) for u, v in zip(rotation @ rotation.transposed(), Matrix.Identity(3)) for a, b in zip(u, v)) > 1e-4:
        return None  # scale or shear changed: not a rigid motion
    euler = rotation.to_euler("XYZ", previous_euler) if previous_euler else rotation.to_euler("XYZ")
    translate = pose.translation - rest.translation
    return {"time": time, "translate": [round(v, 9) for v in translate],
            "rotate": [round(math.degrees(a), 7) for a in euler]}, euler


def sample_motion(scene, objects, frames, fps):
    """World matrices of `objects` at Blender frames 0..frames (molten's t = f / fps; playback shows
    cache frame f at Blender frame f). Restores the current frame; playback is suspended meanwhile."""
    from . import playback
    current, matrices = scene.frame_current, {o.name: [] for o in objects}
    playback.suspended = True
    try:
        for f in range(frames + 1):
            scene.frame_set(f)
            for o in objects:
                matrices[o.name].append(o.matrix_world.copy())
    finally:
        scene.frame_set(current)
        playback.suspended = False
    return matrices


def collider_keys(obj, matrices, fps):
    """`keys` and `pivot` of a collider from its sampled matrices; {} if it does not move."""
    rest = matrices[0]
    if all(m == rest for m in matrices):
        return {}
    keys, euler = [], None
    for f, pose in enumerate(matrices):
        key = motion_key(rest, pose, f / fps, euler)
        if key is None:
            raise ValueError(f"molten: collider '{obj.name}' changes scale or shear at frame {f}: "
                             "only rigid motion (location, rotation) can be exported as keys")
        keys.append(key[0])
        euler = key[1]
    return {"keys": keys, "pivot": list(rest.translation)}


def thermal_section(settings):
    presets = thermal_presets()
    if settings.thermal_preset not in presets:
        raise ValueError(f"molten: thermal preset '{settings.thermal_preset}' not found in "
                         f"{materials_dir() or 'materials/ (not found; set MOLTEN_MATERIALS_DIR)'}")
    return {"material": {"preset": settings.thermal_preset}, "time_scale": settings.thermal_time_scale,
            "ambient_temperature": settings.ambient_temperature}


def model_section(settings):
    model = dict(model_preset(settings)["model"])
    if model["type"] == "sph" and not settings.thermal:
        model["viscosity"] = settings.sph_viscosity  # with thermal, mu(T) per particle instead
    return model


def build_scene(scene, output_dir):
    """The molten scene dict for a Blender scene's marked objects. Raises ValueError if it has no vent
    or an object cannot be exported."""
    settings = scene.molten
    preset = model_preset(settings)
    objects = [o for o in scene.objects if o.molten.role != "NONE"]
    if not any(o.molten.role == "VENT" for o in objects):
        raise ValueError("molten: mark at least one object as a Vent (Properties > Physics > molten)")
    fps = scene.render.fps / scene.render.fps_base
    moving = [o for o in objects if o.molten.role == "COLLIDER" and may_move(o)]
    matrices = sample_motion(scene, moving, settings.frames, fps) if moving else {}
    if moving:  # the rest pose of every exported object is molten's t = 0: Blender frame 0
        current = scene.frame_current
        from . import playback
        playback.suspended = True
        scene.frame_set(0)
    try:
        colliders = []
        for o in objects:
            if o.molten.role == "COLLIDER":
                c = collider(o, output_dir, settings.thermal)
                if o.name in matrices:
                    c.update(collider_keys(o, matrices[o.name], fps))
                colliders.append(c)
        emitters = [vent_emitter(o) for o in objects if o.molten.role == "VENT"]
        domains = [o for o in objects if o.molten.role == "DOMAIN"]
        domain = _world_bounds(domains[0]) if domains else None
    finally:
        if moving:
            scene.frame_set(current)
            playback.suspended = False
    data = {
        "name": scene.name, "dimension": 3,
        "time": {"fps": fps, "frames": settings.frames, "substeps": preset["substeps"]},
        "gravity": list(scene.gravity) if scene.use_gravity else [0.0, 0.0, 0.0],
        "particle_spacing": preset["spacing"],
        "model": model_section(settings), "emitters": emitters,
        "output": {"directory": output_dir, "format": settings.cache_format.lower()},
    }
    if settings.thermal:
        data["thermal"] = thermal_section(settings)  # the preset's density sets the particle mass
    else:
        data["density"] = preset["density"]
    if colliders:
        data["colliders"] = colliders
    if domain:
        data["domain"] = {"min": domain[0], "max": domain[1]}
    return data


def scene_json(scene, output_dir):
    return json.dumps(build_scene(scene, output_dir), indent=2)
