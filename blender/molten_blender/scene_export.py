"""Blender objects → a molten scene (JSON, the same strict format as scenes/*.json).
Vents become nozzles, colliders become analytic plane/box/sphere colliders fitted to the object
(molten has no mesh SDF collider yet: docs/blender.md), a domain object becomes the kill box."""
import json
import os

from mathutils import Vector

# Material presets: the seed's lava (seed field, corrected) and two Clavet 2005 fluids, with the
# parameters of the shipped scenes (scenes/seed_lava.json, lava_blob_incline.json, goo_dam_break.json).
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
}


def preset_items():
    return [(key, p["label"], p["label"]) for key, p in PRESETS.items()]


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


def write_obj(obj, path):
    """The object's evaluated mesh in world coordinates as a Wavefront OBJ (v and f lines only)."""
    import bpy
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        with open(path, "w") as f:
            f.write(f"# {obj.name}, exported by the molten Blender add-on\n")
            for v in mesh.vertices:
                x = obj.matrix_world @ v.co
                f.write(f"v {x[0]:.7g} {x[1]:.7g} {x[2]:.7g}\n")
            for p in mesh.polygons:
                f.write("f " + " ".join(str(i + 1) for i in p.vertices) + "\n")
    finally:
        evaluated.to_mesh_clear()


def collider(obj, output_dir):
    s = obj.molten
    lo, hi = _world_bounds(obj)
    size = [h - l for l, h in zip(lo, hi)]
    shape = s.collider_shape
    if shape == "AUTO":
        flat = min(obj.dimensions) < 1e-6 if obj.type == "MESH" else False
        shape = "PLANE" if flat else "BOX"
    base = {"name": obj.name, "friction": s.friction}
    if shape == "MESH" and obj.type == "MESH":
        os.makedirs(os.path.join(output_dir, "colliders"), exist_ok=True)
        relative = os.path.join("colliders", bpy_safe_name(obj.name) + ".obj")
        write_obj(obj, os.path.join(output_dir, relative))
        return dict(base, type="mesh", file=relative)  # relative to CACHE/scene.json
    if shape == "PLANE":
        return dict(base, type="plane", point=list(obj.matrix_world.translation), normal=_axis(obj, (0, 0, 1)))
    if shape == "SPHERE":
        return dict(base, type="sphere", center=list(obj.matrix_world.translation), radius=0.5 * max(obj.dimensions))
    return dict(base, type="box", center=[0.5 * (l + h) for l, h in zip(lo, hi)], size=[max(d, 1e-3) for d in size])


def bpy_safe_name(name):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def build_scene(scene, output_dir):
    """The molten scene dict for a Blender scene's marked objects. Raises ValueError if it has no vent."""
    settings = scene.molten
    preset = PRESETS[settings.preset]
    objects = [o for o in scene.objects if o.molten.role != "NONE"]
    emitters = [vent_emitter(o) for o in objects if o.molten.role == "VENT"]
    if not emitters:
        raise ValueError("molten: mark at least one object as a Vent (Properties > Physics > molten)")
    data = {
        "name": scene.name, "dimension": 3,
        "time": {"fps": scene.render.fps / scene.render.fps_base, "frames": settings.frames,
                 "substeps": preset["substeps"]},
        "gravity": list(scene.gravity) if scene.use_gravity else [0.0, 0.0, 0.0],
        "particle_spacing": preset["spacing"], "density": preset["density"],
        "model": dict(preset["model"]), "emitters": emitters,
        "colliders": [collider(o, output_dir) for o in objects if o.molten.role == "COLLIDER"],
        "output": {"directory": output_dir},
    }
    domains = [o for o in objects if o.molten.role == "DOMAIN"]
    if domains:
        lo, hi = _world_bounds(domains[0])
        data["domain"] = {"min": lo, "max": hi}
    if not data["colliders"]:
        del data["colliders"]
    return data


def scene_json(scene, output_dir):
    return json.dumps(build_scene(scene, output_dir), indent=2)
