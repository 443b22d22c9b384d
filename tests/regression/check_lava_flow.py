#!/usr/bin/env python3
"""The main job (scenes/lava_flow.json) shows what its README caption says: lava runs down the
terrain's valley, meets the boulder and splits around it, reaches the plain, and cools so that older
lava is cooler (darker in the incandescence map) and slower, at the edges as well as overall.
Prints the figures the README caption quotes.
Usage: check_lava_flow.py MOLTEN_BINARY SCENES_DIR"""
import json, math, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(__file__))
from plyread import read_ply

molten, scenes = sys.argv[1], sys.argv[2]
scene_path = os.path.join(scenes, "lava_flow.json")
scene = json.load(open(scene_path))
boulder = next(c for c in scene["colliders"] if c["name"] == "boulder")
centre, radius = boulder["center"], boulder["radius"]
spacing = scene["particle_spacing"]
FOOT = 2.4  # m: where the slope meets the plain (scripts/make_lava_flow_dem.py)
results = {"passed": 0, "failed": 0}


def report(ok, what):
    results["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what)


def mean(values):
    return sum(values) / len(values) if values else float("nan")


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "lava_flow")
    run = subprocess.run([molten, "run", scene_path, "-o", out, "--threads", "2"], capture_output=True, text=True,
                         timeout=900)
    if run.returncode != 0:
        print(f"FAIL the main job: exit {run.returncode}: {run.stderr[-600:]}")
        sys.exit(1)
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    last = manifest["frames"][-1]
    cols, n, _ = read_ply(os.path.join(out, last["file"]))
    x, y, z, age, T = cols["x"], cols["y"], cols["z"], cols["age"], cols["temperature"]
    speed = [math.sqrt(a * a + b * b + c * c) for a, b, c in zip(cols["vx"], cols["vy"], cols["vz"])]
    everyone = range(n)

    touching = sum(1 for i in everyone if math.dist((x[i], y[i], z[i]), centre) < radius + 1.5 * spacing)
    report(touching >= 100, f"the flow meets the boulder: {touching} particles within 1.5 spacings of its surface")
    behind = [i for i in everyone if x[i] > centre[0]]
    sides = [sum(1 for i in behind if y[i] > radius), sum(1 for i in behind if y[i] < -radius)]
    report(min(sides) >= 0.25 * len(behind) and min(sides) >= 200,
           f"it splits around it: {sides[0]} and {sides[1]} of the {len(behind)} particles past it run beside it")
    report(max(x) > FOOT, f"the front reaches the plain: {max(x):.2f} m (the slope's foot at {FOOT} m)")

    order = sorted(everyone, key=lambda i: age[i])
    young, old = order[: n // 3], order[-(n // 3):]
    v_young, v_old = mean([speed[i] for i in young]), mean([speed[i] for i in old])
    t_young, t_old = mean([T[i] for i in young]), mean([T[i] for i in old])
    report(v_old < 0.2 * v_young and t_old < t_young - 50.0,
           f"older is slower and cooler: the oldest third (mean age {mean([age[i] for i in old]):.1f} s) moves "
           f"{v_old:.3f} m/s at {t_old:.0f} K, the youngest third ({mean([age[i] for i in young]):.1f} s) "
           f"{v_young:.3f} m/s at {t_young:.0f} K: {v_young / max(v_old, 1e-9):.0f}x slower, {t_young - t_old:.0f} K cooler")

    section = sorted((i for i in everyone if 0.0 < x[i] < 0.5), key=lambda i: abs(y[i]))
    k = max(1, len(section) // 5)
    inner, edge = section[:k], section[-k:]
    t_in, t_edge = mean([T[i] for i in inner]), mean([T[i] for i in edge])
    a_in, a_edge = mean([age[i] for i in inner]), mean([age[i] for i in edge])
    v_in, v_edge = mean([speed[i] for i in inner]), mean([speed[i] for i in edge])
    report(t_edge < t_in - 20.0 and a_edge > a_in and v_edge < v_in,
           f"the edges are older, cooler and slower: across the slope at 0 < x < 0.5 m the outer fifth is "
           f"{a_edge:.1f} s old at {t_edge:.0f} K and {v_edge:.2f} m/s, the centre fifth {a_in:.1f} s at {t_in:.0f} K "
           f"and {v_in:.2f} m/s")
    report(os.path.exists(os.path.join(out, "preview.mp4")), "the run wrote its preview film")

print(f"{results['passed']} passed, {results['failed']} failed")
sys.exit(1 if results["failed"] else 0)
