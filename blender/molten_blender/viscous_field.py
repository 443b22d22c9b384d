""""Viscous field" mode: the seed field applied to Blender's own particle system every frame, the
closest analogue of the seed's Maya field node. After each frame change, for every object with
molten.field_enabled, the live particles' positions, velocities and ages are read from the evaluated
particle system, molten.SeedField gives a force per particle, and v += F / m * dt (one step per
frame, dt = Blender's particle time step per frame, settings.timestep * time_tweak) is written back. Limits (docs/blender.md): one kick per frame, not per
sub-step; Blender integrates positions itself afterwards; it needs an unbaked particle cache played
forward frame by frame (scrubbing or a baked cache replays Blender's own state); colliders act through
Blender's particle collision, not molten's."""
import bpy
import numpy as np
from bpy.app.handlers import persistent

from .engine import molten

_fields = {}  # object name -> molten.SeedField (each object has its own scratch)
kicks = []  # (object name, frame, particles kicked), for diagnostics and tests


def field_for(obj, fps):
    field = _fields.get(obj.name)
    if field is None or field[0] != fps:
        field = _fields[obj.name] = (fps, molten.SeedField(radius=0.05, fps=fps))
    return field[1]


def particle_time_step(psys):
    """Seconds of particle time per frame: Blender moves particles by settings.timestep (default
    0.04 s, i.e. 1/25 s, whatever the scene's fps) times the time tweak, not by 1/fps."""
    return psys.settings.timestep * psys.settings.time_tweak


def read_particles(psys):
    parts = psys.particles
    n = len(parts)
    x, v = np.empty(3 * n, np.float32), np.empty(3 * n, np.float32)
    birth, alive = np.empty(n, np.float32), np.empty(n, np.int32)
    parts.foreach_get("location", x)
    parts.foreach_get("velocity", v)
    parts.foreach_get("birth_time", birth)
    parts.foreach_get("alive_state", alive)
    return x.reshape(-1, 3), v.reshape(-1, 3), birth, alive


def apply_field(obj, psys, frame):
    """One field kick on the live particles of psys. Returns the number of particles kicked.
    Nothing at or before the point cache's start frame: Blender resets the system there."""
    if frame <= psys.point_cache.frame_start:
        return 0
    x, v, birth, alive = read_particles(psys)
    live = alive == 3  # ParticleData.alive_state 'ALIVE' reads back as 3 through foreach_get
    if not live.any():
        return 0
    dt = particle_time_step(psys)
    mass = max(psys.settings.mass, 1e-9)
    ages = np.maximum((frame - birth[live]) * dt, 0.0)
    masses = np.full(int(live.sum()), mass)
    forces = field_for(obj, 1.0 / dt).evaluate(x[live], v[live], masses, ages, dt, max(frame, 0))
    v[live] += (forces * (dt / mass)).astype(np.float32)
    psys.particles.foreach_set("velocity", np.ascontiguousarray(v).ravel())
    return int(live.sum())


@persistent
def on_frame_change(scene, depsgraph=None):
    from . import playback
    if playback.suspended:  # the exporter is stepping frames to sample collider motion
        return
    if depsgraph is None:
        depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in scene.objects:
        if obj.molten.field_enabled and obj.particle_systems:
            evaluated = obj.evaluated_get(depsgraph)
            for psys in evaluated.particle_systems:
                kicks.append((obj.name, scene.frame_current, apply_field(obj, psys, scene.frame_current)))


def register():
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)


def unregister():
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    _fields.clear()
