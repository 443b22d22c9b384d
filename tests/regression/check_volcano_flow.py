#!/usr/bin/env python3
"""The volcano demo through the CLI: lava from the flank vent follows the steepest descent of the
DEM (scripts/measure_flow_descent.py), stays on the terrain, carries the vent temperature, gets past
the boulder, and renders a preview still.
Usage: check_volcano_flow.py MOLTEN_BINARY SOURCE_DIR"""
import os, subprocess, sys, tempfile

molten, source = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(source, "scripts"))
sys.path.insert(0, os.path.join(source, "tests", "regression"))
from measure_flow_descent import height, measure, read_asc  # noqa: E402
from plyread import read_ply  # noqa: E402

scene = os.path.join(source, "scenes", "volcano_vent.json")
dem_path = os.path.join(source, "scenes", "data", "volcano_cone.asc")
failed = 0


def check(ok, what):
    global failed
    failed += 0 if ok else 1
    print(("ok   " if ok else "FAIL ") + what)


with tempfile.TemporaryDirectory() as tmp:
    cache = os.path.join(tmp, "cache")
    # The scene by a path relative to the source tree, the render from elsewhere: the cached scene's
    # DEM and boulder must still be found (the manifest's scene_directory).
    run = subprocess.run([molten, "run", os.path.relpath(scene, source), "-o", cache, "--threads", "2"],
                         capture_output=True, text=True, timeout=300, cwd=source)
    check(run.returncode == 0, f"demo runs (exit {run.returncode}) {run.stderr.strip()[-200:]}")
    m = measure(cache, dem_path)
    check(m["mean_cos"] > 0.9, f"flow follows the steepest descent: mean cos {m['mean_cos']:.3f} > 0.9")
    check(m["within_30deg"] > 0.75, f"{100 * m['within_30deg']:.1f} % of displacement within 30 deg of downhill > 75 %")
    last = sorted(n for n in os.listdir(cache) if n.endswith(".ply"))[-1]
    cols, count, _ = read_ply(os.path.join(cache, last))
    dem = read_asc(dem_path)
    below = sum(cols["z"][k] < height(dem, cols["x"][k], cols["y"][k]) for k in range(count))
    check(count > 500 and below == 0, f"{count} particles, {below} below the terrain surface (want 0)")
    check(set(cols.get("temperature", [])) == {1400.0}, "every particle carries the vent temperature 1400 K")
    past = sum(x > 2.4 for x in cols["x"])
    check(past > 50, f"{past} particles got past the boulder (x > 2.4 m)")
    still = subprocess.run([molten, "render", cache, "-o", os.path.join(tmp, "png"), "--frames", "144"],
                           capture_output=True, text=True, timeout=120, cwd=tmp)
    png = os.path.join(tmp, "png", "frame_0144.png")
    check(still.returncode == 0 and os.path.getsize(png) > 1000, "preview still renders")
    said = still.stdout + still.stderr
    check("colliders not drawn" not in said, f"rendered from another directory, the terrain is drawn: {said.strip()[-200:]}")
print(f"{'FAILED' if failed else 'passed'}: {m}")
sys.exit(1 if failed else 0)
