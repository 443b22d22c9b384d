#!/usr/bin/env python3
"""The physical shot (scenes/volcano_lava_sph.json) at a reduced resolution (s = 0.03 m, about 6.4k
particles instead of 100k), through the CLI: SPH + thermal + yield basalt from a vent with an
effusion-rate curve, down the volcano DEM. It asserts, from the manifest and the last frame:
  - the vent emitted the integral of its rate curve within 2 % (and the manifest says so),
  - the flow front advanced, and its speed fell below 1 % of its peak before the end,
  - the solid fraction never decreased and the flow crusted (solid particles at the end),
  - the exposed particles are colder than the core (the crust forms at the surface first),
  - the flow thickened while the vent fed it (90th-percentile height above the terrain).
Usage: check_volcano_lava_sph.py MOLTEN_BINARY SOURCE_DIR"""
import json, math, os, subprocess, sys, tempfile

molten, source = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(source, "scripts"))
sys.path.insert(0, os.path.join(source, "tests", "regression"))
from measure_flow_descent import height, read_asc  # noqa: E402
from plyread import read_ply  # noqa: E402
# Instrumented builds (scripts/sanitize.sh) run several times slower and scale the limit.
TIME_SCALE = float(os.environ.get("MOLTEN_TEST_TIMEOUT_SCALE", "1"))

scene_path = os.path.join(source, "scenes", "volcano_lava_sph.json")
dem_path = os.path.join(source, "scenes", "data", "volcano_cone.asc")
SPACING = 0.03
failed = 0


def check(ok, what):
    global failed
    failed += 0 if ok else 1
    print(("ok   " if ok else "FAIL ") + what)


def curve_integral(keys, t_end):
    """Integral of the piecewise-linear rate keys over [0, t_end] (held beyond the keys)."""
    pts = [(k["time"], k["rate"]) for k in keys]
    total, t_prev, r_prev = 0.0, 0.0, pts[0][1]
    for t, r in pts + [(t_end, pts[-1][1])]:
        t = min(t, t_end)
        if t > t_prev:
            total += 0.5 * (r_prev + r) * (t - t_prev)
            t_prev = t
        r_prev = r
    return total


def exposure(cols, count, h):
    """Neighbours of each particle within h (a cell grid): few neighbours = exposed surface."""
    cells = {}
    for k in range(count):
        key = (int(math.floor(cols["x"][k] / h)), int(math.floor(cols["y"][k] / h)), int(math.floor(cols["z"][k] / h)))
        cells.setdefault(key, []).append(k)
    counts = [0] * count
    for (a, b, c), members in cells.items():
        near = [m for da in (-1, 0, 1) for db in (-1, 0, 1) for dc in (-1, 0, 1) for m in cells.get((a + da, b + db, c + dc), [])]
        for k in members:
            counts[k] = sum((cols["x"][m] - cols["x"][k]) ** 2 + (cols["y"][m] - cols["y"][k]) ** 2 +
                            (cols["z"][m] - cols["z"][k]) ** 2 < h * h for m in near) - 1
    return counts


scene = json.load(open(scene_path))
keys = scene["emitters"][0]["rate_keys"]
with tempfile.TemporaryDirectory() as tmp:
    cache = os.path.join(tmp, "cache")
    run = subprocess.run([molten, "run", scene_path, "-o", cache, "--threads", "2", "--set",
                          f"particle_spacing={SPACING}"], capture_output=True, text=True, timeout=900 * TIME_SCALE)
    check(run.returncode == 0, f"reduced shot runs (exit {run.returncode}) {run.stderr.strip()[-300:]}")
    manifest = json.load(open(os.path.join(cache, "manifest.json")))
    frames = manifest["frames"]
    end = frames[-1]["time"]
    asked = curve_integral(keys, end)
    emitted = manifest["emitted_volume_m3"]
    check(abs(manifest["requested_volume_m3"] / asked - 1.0) < 1e-3,
          f"manifest's requested volume {manifest['requested_volume_m3']:.5f} m^3 = the curve's integral {asked:.5f} m^3")
    check(abs(emitted / asked - 1.0) < 0.02, f"emitted {emitted:.5f} m^3 of the curve's {asked:.5f} m^3 "
          f"({100 * (emitted / asked - 1):+.2f} %, within 2 %)")
    # Front speed over 1 s windows (24 frames).
    fps = scene["time"]["fps"]
    front = [f["front_m"] for f in frames]
    speed = [(front[k] - front[k - fps]) for k in range(fps, len(front))]
    peak, last = max(speed), speed[-1]
    check(front[-1] > front[0] + 1.0, f"the front advanced from {front[0]:.3f} to {front[-1]:.3f} m")
    check(last < 0.01 * peak, f"front speed over the last second {1000 * last:.2f} mm/s < 1 % of its peak {1000 * peak:.1f} mm/s")
    solid = [f["solid_fraction"] for f in frames]
    drops = [k for k in range(1, len(solid)) if solid[k] < solid[k - 1]]
    check(not drops, f"solid fraction never decreases (first drop at frame {drops[0] + 1 if drops else '-'})")
    check(solid[-1] > 0.05, f"the flow crusted: solid fraction {solid[-1]:.3f} at the end")
    # The last frame: exposed (few neighbours) against covered particles.
    names = sorted(n for n in os.listdir(cache) if n.endswith(".ply"))
    cols, count, _ = read_ply(os.path.join(cache, names[-1]))
    n = exposure(cols, count, 2.0 * SPACING)
    median = sorted(n)[count // 2]
    surface = [cols["temperature"][k] for k in range(count) if n[k] < 0.6 * median]
    core = [cols["temperature"][k] for k in range(count) if n[k] >= median]
    ts, tc = sum(surface) / len(surface), sum(core) / len(core)
    check(len(surface) > 100 and ts < tc - 10.0,
          f"exposed particles ({len(surface)}) at {ts:.0f} K, colder than the core ({len(core)}) at {tc:.0f} K")
    frozen_surface = sum(cols["state"][k] for k in range(count) if n[k] < 0.6 * median) / len(surface)
    frozen_core = sum(cols["state"][k] for k in range(count) if n[k] >= median) / len(core)
    check(frozen_surface > frozen_core, f"solid share at the surface {frozen_surface:.3f} > in the core {frozen_core:.3f}")
    # Thickening while the vent feeds it: the 90th-percentile height above the DEM of the flow's
    # body (particles over 0.3 m from the vent, clear of its inflow zone) at 2 s and when the vent stops.
    dem = read_asc(dem_path)
    vent = scene["emitters"][0]["center"]
    def p90_at(t):
        k = next(k for k in range(len(frames)) if frames[k]["time"] >= t - 1e-9)
        c, m, _ = read_ply(os.path.join(cache, names[k]))
        body = sorted(c["z"][i] - height(dem, c["x"][i], c["y"][i]) for i in range(m)
                      if math.hypot(c["x"][i] - vent[0], c["y"][i] - vent[1]) > 0.3)
        return body[int(0.9 * len(body))]
    early, late = p90_at(2.0), p90_at(keys[-1]["time"])
    check(late > 1.2 * early, f"the flow thickened while fed: 90th-percentile height of its body {early:.3f} m at 2 s, "
          f"{late:.3f} m when the vent stops")
    print(f"{'FAILED' if failed else 'passed'}: {count} particles, front {front[-1]:.3f} m, solid {solid[-1]:.3f}, "
          f"emitted {emitted:.5f} of {asked:.5f} m^3")
sys.exit(1 if failed else 0)
