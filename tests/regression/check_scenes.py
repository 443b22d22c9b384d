#!/usr/bin/env python3
"""Runs every shipped scene for a few frames with the molten CLI and reads the cache back with an
independent PLY reader: frame count, particle counts against the manifest, columns, finite values.
Usage: check_scenes.py MOLTEN_BINARY SCENES_DIR"""
import json, math, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(__file__))
from plyread import read_ply

REQUIRED = ["x", "y", "z", "vx", "vy", "vz", "age", "id"]
FRAMES = 4


def check(molten, scene, out):
    run = subprocess.run([molten, "run", scene, "-o", out, "--frames", str(FRAMES), "--threads", "2"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"{scene}: exit {run.returncode}: {run.stderr}"
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    assert manifest["status"] == "complete", manifest["status"]
    assert manifest["frames_written"] == FRAMES
    for entry in manifest["frames"]:
        columns, count, comments = read_ply(os.path.join(out, entry["file"]))
        assert count == entry["particles"], (count, entry["particles"])
        for name in REQUIRED:
            assert name in columns, f"{entry['file']}: no column {name}"
        for name, values in columns.items():
            assert len(values) == count
            assert all(math.isfinite(v) for v in values), f"{entry['file']}: non-finite {name}"
        ids = columns["id"]
        assert len(set(ids)) == count, "ids are not unique"
        assert f"frame {entry['frame']}" in comments
        ages = columns["age"]
        assert not ages or (max(ages) <= entry["time"] + 1e-4 and min(ages) >= 0.0)
    assert count > 0, "no particles by the last frame"
    sub_steps = sum(e["sub_steps"] for e in manifest["frames"])
    if sub_steps:  # SPH: the run-level solver summary agrees with the frames
        solver = manifest["solver"]
        assert solver["sub_steps"] == sub_steps, (solver["sub_steps"], sub_steps)
        assert solver["worst_max_density_error"] == max(e["max_density_error"] for e in manifest["frames"])
        assert 0.0 < solver["min_dt"] <= min(e["min_dt"] for e in manifest["frames"])
        assert "density" in columns, "SPH caches carry the density column"
    else:
        assert "solver" not in manifest, "a solver summary for a model without sub-steps"
    probe = subprocess.run([molten, "probe", out, "--csv"], capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, f"molten probe: exit {probe.returncode}: {probe.stderr}"
    rows = [line.split(",") for line in probe.stdout.splitlines()]
    assert rows[0] == ["frame", "time_s", "particles", "front_x_m"], rows[0]
    assert [int(r[2]) for r in rows[1:]] == [e["particles"] for e in manifest["frames"]], "probe particle counts"
    assert [float(r[1]) for r in rows[1:]] == [e["time"] for e in manifest["frames"]], "probe times"
    assert float(rows[-1][3]) == max(columns["x"]), "probe front is not the largest x"
    return count, sorted(columns)


def main():
    molten, scenes = sys.argv[1], sys.argv[2]
    passed = failed = 0
    for name in sorted(os.listdir(scenes)):
        if not name.endswith(".json"):
            continue
        with tempfile.TemporaryDirectory() as tmp:
            try:
                count, cols = check(molten, os.path.join(scenes, name), os.path.join(tmp, "cache"))
                print(f"ok   {name}: {count} particles, columns {' '.join(cols)}")
                passed += 1
            except AssertionError as e:
                print(f"FAIL {name}: {e}")
                failed += 1
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed or not passed else 0)


main()
