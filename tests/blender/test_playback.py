"""Headless Blender test of shot playback (run by ctest):
  blender -b --factory-startup --python-exit-code 1 --python test_playback.py -- ADDON.zip WORKDIR
A vent over a mesh marked as Terrain (exported as a heightfield .asc) and a keyframed box collider
(exported with keys); SPH + thermal (basalt preset), meshed after the bake. Checks the exported
grid and keys against the Blender objects, the particles against the terrain, the surface-mesh
playback against the mesh files, that playback stops at the manifest's frames_written when an
older longer cache left frames behind, VDB-points playback against the PLY bake, the shader's
emission against temperature (Cycles renders of flat patches at known temperatures, and of the
baked surface) and that a missing cache directory is an operator error naming the path."""
import json
import math
import os
import shutil
import sys

import bpy
import numpy as np

FRAMES = 72
FPS = 24


def terrain_height(x, y):
    """The terrain's surface: downhill along +x, a shallow trough along y (world z, m)."""
    return 0.6 - 0.5 * x + 0.08 * y * y - 0.05  # - 0.05: the object sits 5 cm below the origin


def install(zip_path):
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="molten_blender")


def look_at(obj, target):
    from mathutils import Vector
    obj.rotation_euler = (Vector(target) - obj.location).to_track_quat("-Z", "Y").to_euler()


def build_terrain(scene):
    xs, ys = np.round(np.arange(-1.0, 2.0001, 0.1), 6), np.round(np.arange(-1.0, 1.0001, 0.1), 6)
    verts = [(x, y, terrain_height(x, y) + 0.05) for y in ys for x in xs]
    nx = len(xs)
    faces = [(j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i)
             for j in range(len(ys) - 1) for i in range(nx - 1)]
    mesh = bpy.data.meshes.new("terrain")
    mesh.from_pydata(verts, [], faces)
    obj = bpy.data.objects.new("terrain", mesh)
    obj.location = (0.0, 0.0, -0.05)
    scene.collection.objects.link(obj)
    rock = bpy.data.materials.new("rock")
    rock.use_nodes = True
    rock.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.05, 0.05, 0.05, 1)
    mesh.materials.append(rock)
    s = obj.molten
    s.role, s.collider_shape, s.terrain_cell_size, s.friction = "COLLIDER", "TERRAIN", 0.1, 0.5
    s.collider_cools, s.collider_temperature = True, 300.0
    return obj


def build_scene(workdir):
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    build_terrain(scene)
    bpy.ops.mesh.primitive_cube_add(size=0.25, location=(-0.45, -0.6, 0.95))
    paddle = bpy.context.active_object
    paddle.name = "paddle"
    paddle.molten.role, paddle.molten.collider_shape = "COLLIDER", "BOX"
    paddle.keyframe_insert("location", frame=0)
    paddle.keyframe_insert("rotation_euler", frame=0)
    paddle.location, paddle.rotation_euler = (-0.45, 0.6, 0.98), (0.0, 0.0, math.radians(40.0))
    paddle.keyframe_insert("location", frame=FRAMES)
    paddle.keyframe_insert("rotation_euler", frame=FRAMES)
    scene.frame_set(7)  # the export samples every frame whatever the current one is
    vent = bpy.data.objects.new("vent", None)
    vent.location = (-0.6, 0.0, 1.2)
    scene.collection.objects.link(vent)
    vent.molten.role = "VENT"
    vent.molten.vent_radius, vent.molten.vent_speed, vent.molten.vent_rate = 0.08, 1.2, 400.0
    s = scene.molten
    s.model_type, s.thermal, s.thermal_preset = "SPH", True, "basalt_mauna_ulu_1974"
    s.thermal_time_scale = 150.0  # a stated acceleration: the 1.25 s shot shows a crust
    s.frames, s.cache_dir, s.threads = FRAMES, os.path.join(workdir, "cache"), 2
    s.mesh_after_bake, s.display = True, "SURFACE"
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location = (0.3, -2.4, 2.2)
    scene.collection.objects.link(cam)
    look_at(cam, (-0.3, 0.0, 0.6))
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 0.5
    scene.collection.objects.link(sun)
    return scene


def check_export(scene, workdir):
    """The terrain's grid equals the mesh's heights at its nodes; the paddle's keys are its motion."""
    from molten_blender import scene_export
    from molten_blender.engine import molten
    data = scene_export.build_scene(scene, workdir)
    molten.parse_scene(json.dumps(data), os.path.join(workdir, "scene.json"))
    assert scene.frame_current == 7, scene.frame_current
    terrain, paddle = (next(c for c in data["colliders"] if c["name"] == n) for n in ("terrain", "paddle"))
    assert terrain["type"] == "heightfield" and terrain["temperature"] == 300.0 and "keys" not in terrain, terrain
    lines = open(os.path.join(workdir, terrain["file"])).read().split("\n")
    header = dict(l.split() for l in lines[:5])
    cols, rows, x0, y0 = int(header["ncols"]), int(header["nrows"]), float(header["xllcenter"]), float(header["yllcenter"])
    grid = np.array([[float(v) for v in l.split()] for l in lines[5:5 + rows]])[::-1]  # the file: north first
    xs, ys = x0 + 0.1 * np.arange(cols), y0 + 0.1 * np.arange(rows)
    error = np.abs(grid - terrain_height(xs[None, :], ys[:, None])).max()
    print(f"molten test: terrain grid {cols}x{rows} from ({x0:.3f}, {y0:.3f}), max |h - h_mesh| {error:.2e} m")
    assert (cols, rows) == (31, 21) and abs(x0 + 1.0) < 1e-6 and abs(y0 + 1.0) < 1e-6, (cols, rows, x0, y0)
    assert error < 1e-5, error
    keys = paddle["keys"]
    assert len(keys) == FRAMES + 1, len(keys)
    np.testing.assert_allclose(paddle["pivot"], [-0.45, -0.6, 0.95], atol=1e-6)
    assert abs(keys[-1]["time"] - FRAMES / FPS) < 1e-9
    np.testing.assert_allclose(keys[-1]["translate"], [0.0, 1.2, 0.03], atol=1e-6)
    np.testing.assert_allclose(keys[-1]["rotate"], [0.0, 0.0, 40.0], atol=1e-4)
    np.testing.assert_allclose(keys[0]["translate"] + keys[0]["rotate"], [0.0] * 6, atol=1e-9)
    # the box is the rest pose's (frame 0) world box, not the current frame's
    np.testing.assert_allclose(paddle["center"], [-0.45, -0.6, 0.95], atol=1e-6)
    mid = keys[FRAMES // 2]
    print(f"molten test: paddle keys {len(keys)}, t={mid['time']:.3f}: translate {mid['translate']}, rotate {mid['rotate']}")
    return data


def read_manifest(cache):
    return json.load(open(os.path.join(cache, "manifest.json")))


def check_particles_on_terrain(cache):
    from molten_blender.engine import molten
    manifest = read_manifest(cache)
    assert manifest["status"] == "complete" and manifest["frames_written"] == FRAMES, manifest["status"]
    last = molten.read_frame(os.path.join(cache, manifest["frames"][-1]["file"]))
    depth = terrain_height(last["x"], last["y"]) - last["z"]
    t = last["temperature"]
    print(f"molten test: frame {FRAMES}: {len(t)} particles, deepest {depth.max() * 1000:.1f} mm below the terrain, "
          f"temperature {t.min():.0f} .. {t.max():.0f} K")
    assert len(t) > 150 and depth.max() < 0.02, (len(t), depth.max())  # collision margin: half a spacing
    return manifest


def check_paddle_follows_blender(scene, manifest, cache):
    """The engine moved the box as Blender moves the object: at every frame, in the object's local
    frame at that Blender frame, no molten particle is more than one spacing (4 cm) inside the box
    (half-size 0.125 m), and molten particles touch it (within 2 spacings of its faces), so the check
    is not vacuous. A wrong pose (rotation sign, pivot, Euler order) would put faces 5-50 cm off;
    the box sweeps 3-5 cm over the ground, and lava squeezed through that gap ends up to about half
    a spacing inside its bottom face (colliders.md: a gap narrower than the margins cannot satisfy
    both bodies). Solid particles (state 1) are left out: the thermal stage holds them in place
    (docs/thermal.md, step 1), so a moving body passes through frozen lava."""
    from molten_blender.engine import molten
    paddle = bpy.data.objects["paddle"]
    depth, touching, solid_inside = 0.0, 0, 0
    for entry in manifest["frames"]:
        scene.frame_set(entry["frame"])
        p = molten.read_frame(os.path.join(cache, entry["file"]))
        world = np.stack([p["x"], p["y"], p["z"], np.ones_like(p["x"])], axis=1)
        extent = np.abs((world @ np.array(paddle.matrix_world.inverted()).T)[:, :3]).max(axis=1)
        molten_ = p["state"] == 0
        if molten_.any():
            depth = max(depth, float((0.125 - extent[molten_]).max()))
        touching += int((extent[molten_] < 0.125 + 0.08).sum())
        solid_inside += int((extent[~molten_] < 0.125).sum())
    print(f"molten test: paddle: molten particles at most {depth * 1000:.1f} mm inside the keyed box, "
          f"{touching} particle-frames within 8 cm of it; {solid_inside} solid particle-frames inside")
    assert depth < 0.04 and touching > 20, (depth, touching)


def surface_counts(path):
    from molten_blender import cache
    xyz, tri, attributes = cache.read_surface_mesh(path)
    return len(xyz), len(tri), attributes


def check_surface_playback(scene, manifest, cache):
    """Every frame: molten_surface holds the frame's surface_NNNN.ply, with its attributes."""
    obj = bpy.data.objects["molten_surface"]
    assert bpy.data.objects["molten_points"].hide_render if "molten_points" in bpy.data.objects else True
    for entry in manifest["frames"]:
        f = entry["frame"]
        scene.frame_set(f)
        nv, nf, attributes = surface_counts(os.path.join(cache, "mesh", f"surface_{f:04d}.ply"))
        mesh = obj.data
        from molten_blender import playback
        assert not playback.last_error, (f, playback.last_error)
        assert (len(mesh.vertices), len(mesh.polygons)) == (nv, nf), (f, len(mesh.vertices), nv, len(mesh.polygons), nf)
        temp = np.empty(nv, np.float32)
        mesh.attributes["temp_k"].data.foreach_get("value", temp)
        assert np.array_equal(temp, attributes["temperature"]), f"frame {f}: temp_k differs from the mesh file"
        for name in ("velocity", "age", "viscosity", "state"):
            assert name in mesh.attributes and mesh.attributes[name].domain == "POINT", (f, name)
    print(f"molten test: surface playback frames 1..{FRAMES}: last {nv} vertices, {nf} triangles, "
          f"temp_k {temp.min():.0f} .. {temp.max():.0f} K")


def shown(scene, frame):
    from molten_blender import playback
    scene.frame_set(frame)
    return {name: len(bpy.data.objects[name].data.vertices) for name in (playback.POINTS_NAME, playback.SURFACE_NAME)
            if name in bpy.data.objects and not bpy.data.objects[name].hide_viewport}


def check_stale_frames(scene, workdir, long_cache):
    """A 5-frame bake into a directory that holds a 20-frame cache's files: playback shows frames
    1..5 of the new bake and nothing at frame 20, though frame_0020.ply and surface_0020.ply exist."""
    s = scene.molten
    short = os.path.join(workdir, "rebake")
    s.cache_dir, s.frames, s.display = short, 5, "BOTH"
    assert bpy.ops.molten.bake() == {"FINISHED"}, s.status
    for f in range(6, 21):  # what an older, longer bake left behind
        shutil.copy(os.path.join(long_cache, f"frame_{f:04d}.ply"), short)
        shutil.copy(os.path.join(long_cache, "mesh", f"surface_{f:04d}.ply"), os.path.join(short, "mesh"))
    manifest = read_manifest(short)
    assert manifest["frames_written"] == 5
    at5, at20 = shown(scene, 5), shown(scene, 20)
    print(f"molten test: re-bake of 5 frames over 20: frame 5 shows {at5}, frame 20 shows {at20}")
    assert at5["molten_points"] == manifest["frames"][-1]["particles"] > 0 and at5["molten_surface"] > 0, at5
    assert at20 == {"molten_points": 0, "molten_surface": 0}, at20
    # a surface older than its particle frame (meshed from an earlier bake) is not shown either
    os.utime(os.path.join(short, "mesh", "surface_0005.ply"), (1, 1))
    assert shown(scene, 5)["molten_surface"] == 0
    s.frames = FRAMES


def check_vdb_playback(scene, workdir, ply_cache):
    """The same 6 frames baked as VDB points play back as the PLY bake's particles (same ids, same
    positions: the VDB cache is uncompressed)."""
    from molten_blender.engine import molten
    s = scene.molten
    s.cache_dir, s.frames, s.cache_format, s.mesh_after_bake, s.display = os.path.join(workdir, "vdb"), 6, "VDB", False, "POINTS"
    assert bpy.ops.molten.bake() == {"FINISHED"}, s.status
    manifest = read_manifest(bpy.path.abspath(s.cache_dir))
    assert manifest["format"] == "vdb" and manifest["frames"][-1]["file"] == "frame_0006.vdb", manifest["frames"][-1]
    scene.frame_set(6)
    mesh = bpy.data.objects["molten_points"].data
    n = len(mesh.vertices)
    co, ids = np.empty(3 * n, np.float32), np.empty(n, np.int32)
    mesh.vertices.foreach_get("co", co)
    mesh.attributes["id"].data.foreach_get("value", ids)
    ref = molten.read_frame(os.path.join(ply_cache, "frame_0006.ply"))
    order = np.argsort(ref["id"])
    ref_xyz = np.stack([ref["x"], ref["y"], ref["z"]], axis=1)[order]
    by_id = co.reshape(-1, 3)[np.argsort(ids)]
    assert n == len(ref["x"]) > 0 and np.array_equal(np.sort(ids), ref["id"][order].astype(np.int32)), n
    diff = np.abs(by_id - ref_xyz).max()
    print(f"molten test: VDB playback frame 6: {n} particles, max |x_vdb - x_ply| {diff:.1e} m")
    assert diff < 1e-6, diff
    s.cache_format = "PLY"


def setup_render(scene, w, h, samples):
    scene.render.engine = "CYCLES"
    scene.cycles.device, scene.cycles.samples, scene.cycles.use_denoising = "CPU", samples, False
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = w, h, 100
    scene.render.image_settings.file_format = "OPEN_EXR"  # linear radiance, not clipped at 1
    scene.view_settings.view_transform = "Standard"
    scene.world = scene.world or bpy.data.worlds.new("world")
    scene.world.color = (0.0, 0.0, 0.0)


def render(scene, path):
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(path)
    w, h = img.size
    return np.array(img.pixels[:], np.float32).reshape(h, w, 4)[::-1, :, :3]  # row 0 at the top


def check_shader_by_temperature(workdir):
    """Three patches of the lava material at 1200 K (below the 1253 K solidus), 1330 K and 1423 K,
    seen from above in an otherwise black scene lit by nothing but themselves."""
    from molten_blender import shading
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    material = shading.lava_material(crust_k=1253.15, hot_k=1423.15)
    temperatures = (1200.0, 1330.0, 1423.0)
    for k, t in enumerate(temperatures):
        bpy.ops.mesh.primitive_plane_add(size=0.9, location=(k - 1.0, 0.0, 0.0))
        mesh = bpy.context.active_object.data
        mesh.attributes.new("temp_k", "FLOAT", "POINT").data.foreach_set("value", np.full(len(mesh.vertices), t, np.float32))
        mesh.materials.append(material)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.type, cam.data.ortho_scale, cam.location = "ORTHO", 3.0, (0.0, 0.0, 2.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    setup_render(scene, 60, 20, 4)
    px = render(scene, os.path.join(workdir, "shader_patches.exr"))
    means = [px[5:15, 20 * k + 5:20 * k + 15].mean(axis=(0, 1)) for k in range(3)]
    lum = [float(m.mean()) for m in means]
    print("molten test: shader at " + ", ".join(f"{t:.0f} K: rgb ({m[0]:.3f}, {m[1]:.3f}, {m[2]:.3f})"
                                               for t, m in zip(temperatures, means)))
    assert lum[0] < 0.02 and lum[1] > 100.0 * lum[0], lum  # crust: dark rock lit only by its neighbours
    # strength is linear from the solidus: (1423 - 1253) / (1330 - 1253) = 2.2 times, in a colour
    # of about the same luminance (Blender's blackbody colour is normalised)
    assert 1.5 < lum[2] / lum[1] < 3.0, lum
    for m in means[1:]:
        assert m[0] > m[1] > m[2], m  # blackbody below 2000 K: red > green > blue


def check_render_follows_temperature(scene, workdir, cache):
    """The baked surface at the last frame: pixels onto which only hot vertices (> solidus + band)
    project are brighter than pixels onto which only crust vertices (< solidus) project."""
    from bpy_extras.object_utils import world_to_camera_view
    scene.molten.display = "SURFACE"
    from molten_blender import playback, shading
    playback.ensure_objects(scene)
    scene.frame_set(FRAMES)
    setup_render(scene, 160, 120, 16)
    px = render(scene, os.path.join(workdir, "render.exr"))
    mesh = bpy.data.objects["molten_surface"].data
    n = len(mesh.vertices)
    co, temp = np.empty(3 * n, np.float32), np.empty(n, np.float32)
    mesh.vertices.foreach_get("co", co)
    mesh.attributes["temp_k"].data.foreach_get("value", temp)
    from mathutils import Vector
    # only vertices the camera sees: a ray from the camera hits the scene at the vertex itself
    depsgraph, eye = bpy.context.evaluated_depsgraph_get(), scene.camera.matrix_world.translation
    visible = []
    for p in co.reshape(-1, 3):
        d = Vector(p) - eye
        hit, where = scene.ray_cast(depsgraph, eye, d.normalized(), distance=d.length + 1e-3)[:2]
        visible.append(hit and (where - Vector(p)).length < 2e-3)
    visible = np.array(visible)
    co, temp = co.reshape(-1, 3)[visible], temp[visible]
    uv = np.array([world_to_camera_view(scene, scene.camera, Vector(p))[:2] for p in co])
    h, w = px.shape[:2]
    col = np.clip((uv[:, 0] * w).astype(int), 0, w - 1)
    row = np.clip(((1.0 - uv[:, 1]) * h).astype(int), 0, h - 1)
    solidus = scene.molten.crust_temperature
    band = shading.crust_band(solidus, scene.molten.vent_temperature)
    hot_t, cold_t = solidus + 2.0 * band, solidus + 0.5 * band  # rock share 0 / more than half
    pixel = row * w + col
    hot_px = set(pixel[temp > hot_t]) - set(pixel[temp <= hot_t])
    cold_px = set(pixel[temp < cold_t]) - set(pixel[temp >= cold_t])
    lum = px.mean(axis=2).ravel()
    hot, cold = lum[list(hot_px)].mean(), lum[list(cold_px)].mean()
    print(f"molten test: {int(visible.sum())} of {n} surface vertices visible")
    print(f"molten test: render {w}x{h}: {len(hot_px)} pixels over hot surface (> {hot_t:.0f} K) mean {hot:.3f}, "
          f"{len(cold_px)} over crust (< {cold_t:.0f} K) mean {cold:.3f}")
    assert len(hot_px) >= 10 and len(cold_px) >= 10, (len(hot_px), len(cold_px))
    assert hot > 4.0 * cold, (hot, cold)


def check_export_errors(scene, workdir):
    """A terrain with a hole and a collider with animated scale stop the bake with an operator error
    naming the object; nothing is baked."""
    s = scene.molten
    s.cache_dir, s.frames = os.path.join(workdir, "refused"), 4
    terrain = bpy.data.objects["terrain"]
    bm_faces = terrain.data.polygons
    hole = terrain.data.copy()
    import bmesh
    b = bmesh.new()
    b.from_mesh(hole)
    b.faces.ensure_lookup_table()
    bmesh.ops.delete(b, geom=[b.faces[len(b.faces) // 2]], context="FACES_ONLY")
    b.to_mesh(hole)
    b.free()
    whole, terrain.data = terrain.data, hole
    messages = []
    for what in ("hole", "scale"):
        try:
            bpy.ops.molten.bake()
            messages.append(None)
        except RuntimeError as e:
            messages.append(str(e).strip())
        terrain.data = whole
        if what == "hole":
            paddle = bpy.data.objects["paddle"]
            paddle.keyframe_insert("scale", frame=0)
            paddle.scale = (1.0, 2.0, 1.0)
            paddle.keyframe_insert("scale", frame=4)
    print(f"molten test: refused exports: {messages}")
    assert messages[0] and "terrain 'terrain'" in messages[0] and "no surface under" in messages[0], messages
    assert messages[1] and "collider 'paddle'" in messages[1] and "scale" in messages[1], messages
    assert not os.path.exists(os.path.join(s.cache_dir, "manifest.json"))
    assert len(bm_faces) == 600


def check_missing_cache(scene, workdir):
    missing = os.path.join(workdir, "no_such_cache")
    scene.molten.cache_dir = missing
    try:
        bpy.ops.molten.load_cache()
    except RuntimeError as e:  # an operator's ERROR report raises in background mode
        assert missing in str(e), str(e)
        print(f"molten test: missing cache: {str(e).strip()}")
        return
    raise AssertionError("Load Cache on a missing directory did not report an error")


def main():
    zip_path, workdir = sys.argv[sys.argv.index("--") + 1:][:2]
    shutil.rmtree(workdir, ignore_errors=True)
    os.makedirs(workdir)
    install(os.path.abspath(zip_path))
    scene = build_scene(workdir)
    check_export(scene, workdir)
    result = bpy.ops.molten.bake()
    assert result == {"FINISHED"}, (result, scene.molten.status)
    print("molten test: bake:", scene.molten.status)
    cache = bpy.path.abspath(scene.molten.cache_dir)
    manifest = check_particles_on_terrain(cache)
    check_paddle_follows_blender(scene, manifest, cache)
    check_surface_playback(scene, manifest, cache)
    check_render_follows_temperature(scene, workdir, cache)
    check_stale_frames(scene, workdir, cache)
    check_vdb_playback(scene, workdir, cache)
    check_missing_cache(scene, workdir)
    check_export_errors(scene, workdir)
    check_shader_by_temperature(workdir)
    print("molten test: OK")


main()
