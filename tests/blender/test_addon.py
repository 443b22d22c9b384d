"""Headless Blender test of the molten add-on (run by ctest):
  blender -b --factory-startup --python-exit-code 1 --python test_addon.py -- ADDON.zip WORKDIR [options]
Installs the zip, builds a vent over a plane collider from Python, bakes 20 frames, checks the point
cloud per frame against the cache manifest, renders one frame with Cycles (CPU) to PNG and checks the
image is not empty; then checks the viscous field mode on Blender's own particle system.
Options (for the README image): --frames N --resolution WxH --samples S --render-frame F --skip-field"""
import argparse
import json
import math
import os
import sys

import bpy
import numpy as np


def parse_args():
    p = argparse.ArgumentParser()
    p.add_argument("zip")
    p.add_argument("workdir")
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--resolution", default="160x120")
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--render-frame", type=int, default=0, help="default: the last frame")
    p.add_argument("--skip-field", action="store_true")
    return p.parse_args(sys.argv[sys.argv.index("--") + 1:])


def install(zip_path):
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="molten_blender")
    assert hasattr(bpy.types.Scene, "molten"), "add-on did not register its scene settings"


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


def look_at(obj, target):
    from mathutils import Vector
    obj.rotation_euler = (Vector(target) - obj.location).to_track_quat("-Z", "Y").to_euler()


def build_scene(workdir, frames):
    """A vent 0.6 m above a 4 m plane collider, the seed lava preset, a camera and a dim sun."""
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0, 0, 0))
    ground = bpy.context.active_object
    ground.molten.role, ground.molten.friction = "COLLIDER", 0.2
    rock = bpy.data.materials.new("ground")
    rock.diffuse_color = (0.05, 0.05, 0.05, 1.0)
    ground.data.materials.append(rock)
    vent = bpy.data.objects.new("vent", None)  # an empty: emits along its local -Z (down)
    vent.location = (0.0, 0.0, 0.6)
    scene.collection.objects.link(vent)
    vent.molten.role = "VENT"
    vent.molten.vent_radius, vent.molten.vent_speed, vent.molten.vent_rate = 0.1, 1.0, 400.0
    s = scene.molten
    s.model_type, s.frames, s.cache_dir, s.threads = "SEED_FIELD", frames, os.path.join(workdir, "cache"), 2
    s.point_radius = 0.03
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location = (1.3, -1.5, 1.1)
    scene.collection.objects.link(cam)
    look_at(cam, (0.0, 0.0, 0.1))
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 1.0
    sun.rotation_euler = (0.6, 0.2, 0.0)
    scene.collection.objects.link(sun)
    return scene


def check_presets_validate(scene, workdir):
    """Every model type (and Clavet preset), with Thermal off and on (every thermal preset), exports
    to a scene the engine accepts (strict parser, all keys known) with the chosen model."""
    from molten_blender import scene_export
    from molten_blender.engine import molten
    s = scene.molten
    chosen = (s.model_type, s.clavet_preset, s.thermal, s.thermal_preset, s.vent_temperature, s.crust_temperature)
    thermal_presets = sorted(scene_export.thermal_presets())
    assert len(thermal_presets) >= 7, thermal_presets  # materials/ ships 7 presets
    checked = 0
    for model, wanted in (("SEED_FIELD", "seed_field"), ("CLAVET", "clavet"), ("SPH", "sph")):
        for clavet in ([k for k, _, _ in scene_export.CLAVET_PRESETS] if model == "CLAVET" else ["CLAVET_LAVA"]):
            for thermal in [None] + thermal_presets:
                s.model_type, s.clavet_preset, s.thermal = model, clavet, thermal is not None
                if thermal:
                    s.thermal_preset = thermal
                text = scene_export.scene_json(scene, workdir)
                parsed = molten.parse_scene(text, f"{model}/{clavet}/{thermal}")
                assert parsed.model == wanted, (model, parsed.model)
                assert ('"thermal"' in text) == (thermal is not None), (model, thermal)
                checked += 1
    s.model_type, s.clavet_preset, s.thermal, s.thermal_preset, s.vent_temperature, s.crust_temperature = chosen
    print(f"molten test: {checked} model/preset/thermal combinations validate")


def check_frames(scene, frames):
    cache = bpy.path.abspath(scene.molten.cache_dir)
    manifest = json.load(open(os.path.join(cache, "manifest.json")))
    assert manifest["status"] == "complete" and manifest["frames_written"] == frames, manifest["status"]
    from molten_blender.engine import molten
    fps = scene.render.fps
    counts = []
    for entry in manifest["frames"]:
        f = entry["frame"]
        scene.frame_set(f)  # the frame_change_post handler loads the cache frame
        mesh = bpy.data.objects["molten_points"].data
        n = len(mesh.vertices)
        assert n == entry["particles"], (f, n, entry["particles"])
        counts.append(n)
        if n == 0:
            continue
        co = np.empty(3 * n, np.float32)
        mesh.vertices.foreach_get("co", co)
        cached = molten.read_frame(os.path.join(cache, entry["file"]))
        assert np.array_equal(co.reshape(-1, 3)[:, 2], cached["z"]), f"frame {f}: positions differ from the cache"
        values = {}
        for name, width in (("age", 1), ("temp_k", 1), ("velocity", 3)):
            attr = mesh.attributes.get(name)
            assert attr is not None and attr.domain == "POINT", f"frame {f}: no point attribute {name}"
            a = np.empty(width * n, np.float32)
            attr.data.foreach_get("vector" if width == 3 else "value", a)
            assert np.all(np.isfinite(a)), f"frame {f}: non-finite {name}"
            values[name] = a
        assert values["age"].min() >= 0.0 and values["age"].max() <= f / fps + 1e-5, f"frame {f}: ages"
        assert np.array_equal(values["age"], cached["age"])
        assert 300.0 < values["temp_k"].min() and values["temp_k"].max() <= 1400.0, f"frame {f}: temp_k"
        assert np.array_equal(values["velocity"].reshape(-1, 3)[:, 0], cached["vx"])
    assert counts[-1] > 100 and counts == sorted(counts), counts  # a vent only adds (no domain here)
    z = np.empty(3 * counts[-1], np.float32)
    bpy.data.objects["molten_points"].data.vertices.foreach_get("co", z)
    assert z.reshape(-1, 3)[:, 2].min() > -0.01, "particles went through the plane collider"
    print(f"molten test: frames 1..{frames}: particles {counts[0]} .. {counts[-1]}, attributes age/temp_k/velocity")
    return counts


def render(scene, path, resolution, samples):
    w, h = (int(v) for v in resolution.split("x"))
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = w, h, 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = path
    world = scene.world or bpy.data.worlds.new("world")
    scene.world = world
    world.color = (0.005, 0.005, 0.008)
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    px = np.array(image.pixels[:], np.float32).reshape(h, w, 4)
    luminance = px[..., :3].mean(axis=2)
    hot = (px[..., 0] > 0.3) & (px[..., 0] > 1.5 * px[..., 2])  # glowing (blackbody-red) pixels
    print(f"molten test: render {path}: {w}x{h}, luminance mean {luminance.mean():.4f} std {luminance.std():.4f}, "
          f"hot pixels {hot.mean():.2%}")
    assert luminance.std() > 0.02, "the render is flat (empty image?)"
    assert hot.mean() > 0.005, "no glowing lava in the render"


def check_viscous_field():
    """Field mode with Blender gravity off: the only net force on the particles' mean is the field's
    gravity share (viscosity impulses are equal and opposite between equal masses), so each kick at
    frame f (v += g' dt) moves the mean down by g' dt^2 (K - f) by frame K: g' = 0.1 * 9.81 m/s^2,
    dt = Blender's particle time step per frame (settings.timestep = 0.04 s by default, not 1/fps). The cooling drag (rate 2 a / s, age fraction a <= 11/120) removes a few percent of
    that (under 4 % by frame 12; measured 1.2 %): 5 % tolerance."""
    from molten_blender import viscous_field
    scene = bpy.context.scene
    clear_scene()
    scene.molten.playback = False
    scene.use_gravity = False
    bpy.ops.mesh.primitive_plane_add(size=0.5, location=(0, 0, 1))
    emitter = bpy.context.active_object
    bpy.ops.object.particle_system_add()
    settings = emitter.particle_systems[0].settings
    settings.count, settings.frame_start, settings.frame_end, settings.lifetime = 200, 1, 1, 500
    settings.normal_factor = 0.0
    emitter.molten.field_enabled = True
    scene.frame_start, K = 1, 12
    viscous_field.kicks.clear()
    for f in range(1, K + 1):
        scene.frame_set(f)
    parts = emitter.evaluated_get(bpy.context.evaluated_depsgraph_get()).particle_systems[0].particles
    x = np.empty(3 * len(parts), np.float32)
    parts.foreach_get("location", x)
    drop = 1.0 - x.reshape(-1, 3)[:, 2].mean()
    dt = settings.timestep * settings.time_tweak
    kicked = [(f, n) for _, f, n in viscous_field.kicks if n > 0]
    assert [f for f, _ in kicked] == list(range(2, K + 1)) and all(n == 200 for _, n in kicked), kicked
    expected = 0.1 * 9.81 * dt * dt * sum(K - f for f, _ in kicked)
    print(f"molten test: viscous field: kicks at frames {[f for f, _ in kicked]}, mean drop {drop:.4f} m "
          f"after {K} frames, expected {expected:.4f} m without drag")
    assert abs(drop - expected) < 0.05 * expected, (drop, expected)


def check_threaded_bake_cancels(scene, workdir):
    """The interactive bake's worker thread (what the modal operator polls) stops after the frame in
    which cancel is set, keeping the frames already written; the main thread keeps running meanwhile."""
    import time
    from molten_blender import bake
    scene.molten.cache_dir, scene.molten.frames = os.path.join(workdir, "cache_cancel"), 500
    job = bake.prepare(bpy.context)
    job.start()
    polls, deadline = 0, time.time() + 60
    while job.frame < 3 and not job.done() and time.time() < deadline:
        polls += 1
        time.sleep(0.01)
    job.cancel.set()
    job.thread.join(60)
    s = job.summary
    assert job.error is None and s is not None, job.error
    assert s["status"] == "interrupted" and 3 <= s["frames_written"] < 500, s
    assert polls > 0
    print(f"molten test: threaded bake cancelled after {s['frames_written']} of 500 frames ({polls} polls meanwhile)")


def check_mesh_collider_export(workdir):
    """A cube marked as a Mesh collider is written as a world-space OBJ referenced by the scene."""
    from molten_blender import scene_export
    clear_scene()
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.5, 0.0, 2.0))
    cube = bpy.context.active_object
    cube.molten.role, cube.molten.collider_shape = "COLLIDER", "MESH"
    vent = bpy.data.objects.new("vent", None)
    bpy.context.scene.collection.objects.link(vent)
    vent.molten.role = "VENT"
    data = scene_export.build_scene(bpy.context.scene, workdir)
    assert data["colliders"][0]["type"] == "mesh", data["colliders"]
    lines = open(os.path.join(workdir, data["colliders"][0]["file"])).read().split("\n")
    v = np.array([[float(t) for t in l.split()[1:]] for l in lines if l.startswith("v ")])
    faces = [l for l in lines if l.startswith("f ")]
    assert v.shape == (8, 3) and len(faces) == 6, (v.shape, len(faces))
    np.testing.assert_allclose(v.min(axis=0), [0.0, -0.5, 1.5], atol=1e-6)
    np.testing.assert_allclose(v.max(axis=0), [1.0, 0.5, 2.5], atol=1e-6)
    print("molten test: mesh collider export: 8 vertices, 6 faces, world coordinates")


def main():
    args = parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    install(os.path.abspath(args.zip))
    clear_scene()
    scene = build_scene(args.workdir, args.frames)
    check_presets_validate(scene, args.workdir)
    result = bpy.ops.molten.bake()
    assert result == {"FINISHED"}, (result, scene.molten.status)
    print("molten test: bake:", scene.molten.status)
    check_frames(scene, args.frames)
    scene.frame_set(args.render_frame or args.frames)
    render(scene, os.path.join(args.workdir, "render.png"), args.resolution, args.samples)
    check_threaded_bake_cancels(scene, args.workdir)
    if not args.skip_field:
        check_viscous_field()
        check_mesh_collider_export(args.workdir)
    print("molten test: OK")


main()
