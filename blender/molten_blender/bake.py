"""Bake: the molten run loop (Scene.run, the same cache as `molten run`) in a worker thread, with
progress in the scene panel and the window manager's progress bar, cancellable with Esc or the
Cancel button. The engine releases the GIL while it steps, so Blender's UI stays responsive.
In background mode (blender -b) there is no event loop, so the bake runs in the calling thread."""
import os
import threading

import bpy

from . import playback, scene_export
from .engine import molten


class BakeJob:
    """One bake: owns the molten Scene; the worker thread touches no bpy data."""

    def __init__(self, scene_text, cache_dir, frames, threads, mesh=None):
        self.scene = molten.parse_scene(scene_text, os.path.join(cache_dir, "scene.json"))
        self.cache_dir, self.frames, self.threads = cache_dir, frames, threads
        self.mesh = mesh  # None, or mesh_cache keywords: surfaces of the written frames after the run
        self.frame, self.summary, self.mesh_summary, self.error = 0, None, None, None
        self.stage = "simulating"
        self.cancel = threading.Event()
        self.thread = None

    def _progress(self, p):
        self.frame = p["frame"]
        return not self.cancel.is_set()  # False stops the run after this frame

    def run(self):
        try:
            # A re-bake replaces the earlier cache whole (no stale frames of a longer bake).
            self.summary = self.scene.run(self.cache_dir, frames=self.frames, threads=self.threads,
                                          progress=self._progress, overwrite=True)
            if self.mesh is not None and self.summary["frames_written"] > 0 and not self.cancel.is_set():
                self.stage = "meshing"
                self.mesh_summary = molten.mesh_cache(self.cache_dir, threads=self.threads, **self.mesh)
        except Exception as e:  # reported in the UI by the modal operator
            self.error = str(e)

    def start(self):
        self.thread = threading.Thread(target=self.run, name="molten bake", daemon=True)
        self.thread.start()

    def done(self):
        return self.thread is None or not self.thread.is_alive()


_job = None  # the bake in flight (one at a time per Blender session)


def prepare(context):
    """Exports the marked objects, writes CACHE/scene.json, validates it: a BakeJob, or raises."""
    settings = context.scene.molten
    cache_dir = bpy.path.abspath(settings.cache_dir)
    os.makedirs(cache_dir, exist_ok=True)
    text = scene_export.scene_json(context.scene, cache_dir)
    with open(os.path.join(cache_dir, "scene.json"), "w") as f:
        f.write(text)
    mesh = None
    if settings.mesh_after_bake:
        mesh = {k: v for k, v in (("radius", settings.mesh_radius), ("voxel", settings.mesh_voxel)) if v > 0}
    return BakeJob(text, cache_dir, settings.frames, settings.threads, mesh)


def finish(context, job):
    settings = context.scene.molten
    settings.baking = False
    if job.error:
        settings.status = job.error
        return False
    s = job.summary
    settings.status = f"{s['status']}: {s['frames_written']} frames, {s['particles']} particles, {s['wall_s']:.1f} s"
    if job.mesh_summary:
        m = job.mesh_summary
        settings.status += f"; meshed {m['first_frame']}-{m['last_frame']} ({m['seconds_per_frame']:.1f} s/frame)"
    settings.progress = s["frames_written"] / max(job.frames, 1)
    error = playback.start(context)
    if error:
        settings.status += f"; playback: {error}"
    return True


class MOLTEN_OT_bake(bpy.types.Operator):
    bl_idname = "molten.bake"
    bl_label = "Bake"
    bl_description = "Simulate the marked objects with molten and write the cache (Esc cancels)"

    _timer = None

    def execute(self, context):
        global _job
        if _job is not None and not _job.done():
            self.report({"ERROR"}, "molten: a bake is already running")
            return {"CANCELLED"}
        try:
            job = prepare(context)
        except (ValueError, OSError) as e:  # molten.Error is a ValueError
            context.scene.molten.status = str(e)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        context.scene.molten.baking, context.scene.molten.progress = True, 0.0
        if bpy.app.background or context.window is None:
            job.run()
            ok = finish(context, job)
            self.report({"INFO"} if ok else {"ERROR"}, context.scene.molten.status)
            return {"FINISHED"} if ok else {"CANCELLED"}
        _job = job
        job.start()
        wm = context.window_manager
        wm.progress_begin(0, job.frames)
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        job = _job
        if event.type == "ESC":
            job.cancel.set()
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        settings = context.scene.molten
        settings.progress = job.frame / max(job.frames, 1)
        settings.status = (f"meshing frames 1-{job.frame}" if job.stage == "meshing" else
                           f"baking frame {job.frame}/{job.frames}") + (" (cancelling)" if job.cancel.is_set() else "")
        context.window_manager.progress_update(job.frame)
        for area in context.screen.areas:
            area.tag_redraw()
        if not job.done():
            return {"PASS_THROUGH"}
        context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()
        ok = finish(context, job)
        self.report({"INFO"} if ok else {"ERROR"}, settings.status)
        return {"FINISHED"}


class MOLTEN_OT_cancel_bake(bpy.types.Operator):
    bl_idname = "molten.cancel_bake"
    bl_label = "Cancel Bake"
    bl_description = "Stop the running bake after the current frame (frames already written are kept)"

    def execute(self, context):
        if _job is not None and not _job.done():
            _job.cancel.set()
        return {"FINISHED"}


CLASSES = (MOLTEN_OT_bake, MOLTEN_OT_cancel_bake)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    if _job is not None:
        _job.cancel.set()
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
