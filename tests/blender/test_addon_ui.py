"""Interactive bake in a real Blender window (under Xvfb; run by ctest):
  xvfb-run -a blender --factory-startup --python-exit-code 1 --python test_addon_ui.py -- ADDON.zip WORKDIR
Invokes the Bake operator as the panel button does (a modal operator over a worker thread), watches
the panel's progress from a timer while Blender's event loop keeps running, presses Cancel, and
checks that the bake stopped early with the frames written so far intact."""
import json
import os
import sys

import bpy

zip_path, workdir = sys.argv[sys.argv.index("--") + 1:]
FRAMES = 2000  # far more than the test waits for: only Cancel ends this bake
state = {"polls": 0, "progress": [], "cancelled_at": None, "failure": None}


def fail(message):
    state["failure"] = message
    print("molten ui test: FAILED:", message)
    sys.exit(1)  # with --python-exit-code 1 a SystemExit from a timer still quits with an error


def setup():
    bpy.ops.preferences.addon_install(filepath=os.path.abspath(zip_path), overwrite=True)
    bpy.ops.preferences.addon_enable(module="molten_blender")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    bpy.ops.mesh.primitive_plane_add(size=4.0)
    bpy.context.active_object.molten.role = "COLLIDER"
    vent = bpy.data.objects.new("vent", None)
    vent.location = (0.0, 0.0, 0.6)
    bpy.context.scene.collection.objects.link(vent)
    vent.molten.role, vent.molten.vent_rate = "VENT", 2000.0
    s = bpy.context.scene.molten
    s.frames, s.cache_dir, s.threads = FRAMES, os.path.join(workdir, "cache"), 1


def start():
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, screen=window.screen, area=window.screen.areas[0]):
        result = bpy.ops.molten.bake("INVOKE_DEFAULT")
    if result != {"RUNNING_MODAL"}:
        fail(f"bake did not start in the background: {result}")
    bpy.app.timers.register(poll, first_interval=0.05)


def poll():
    s = bpy.context.scene.molten
    state["polls"] += 1
    state["progress"].append(s.progress)
    if state["cancelled_at"] is None and s.progress * FRAMES >= 5:
        state["cancelled_at"] = s.progress
        bpy.ops.molten.cancel_bake()
    if s.baking and state["polls"] < 3000:
        return 0.05
    bpy.app.timers.register(check, first_interval=0.1)
    return None


def check():
    s = bpy.context.scene.molten
    manifest = json.load(open(os.path.join(bpy.path.abspath(s.cache_dir), "manifest.json")))
    written = manifest["frames_written"]
    moving = [p for p in state["progress"] if 0.0 < p < 1.0]
    print(f"molten ui test: {state['polls']} polls while baking, progress went {moving[:1]} .. {moving[-1:]}, "
          f"cancelled at {state['cancelled_at']}, manifest {manifest['status']} with {written} frames; "
          f"panel: {s.status}")
    if state["cancelled_at"] is None:
        fail("the panel's progress never reached frame 5")
    if manifest["status"] != "interrupted" or not 5 <= written < FRAMES:
        fail(f"cancel did not stop the bake: {manifest['status']}, {written} frames")
    if not moving:  # under Xvfb's software GL the window may redraw only every second or so
        fail("the panel showed no progress while the bake ran")
    if not s.status.startswith("interrupted"):
        fail(f"panel status: {s.status}")
    print("molten ui test: OK")
    bpy.ops.wm.quit_blender()


setup()
bpy.app.timers.register(start, first_interval=0.5)
