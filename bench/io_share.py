#!/usr/bin/env python3
"""Output's share of a `molten run` (docs/performance.md): runs a scene with several binaries or
--checkpoint-every settings, alternated, and prints per run the wall time, the simulation time
(the manifest's per-frame wall_s, which times Simulation::advanceFrame alone), the rest as the
share of the run not spent simulating, and the checkpoints written.
Usage: io_share.py SCENE FRAMES REPEATS LABEL=BINARY[:CHECKPOINT_EVERY] ... [-- molten run args]"""
import json, os, statistics, subprocess, sys, tempfile, time

scene, frames, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
rest = sys.argv[4:]
extra = rest[rest.index("--") + 1:] if "--" in rest else []
configs = []
for spec in (rest[:rest.index("--")] if "--" in rest else rest):
    label, target = spec.split("=", 1)
    binary, _, every = target.partition(":")
    configs.append((label, binary, every))

rows = {label: [] for label, _, _ in configs}
with tempfile.TemporaryDirectory() as tmp:
    for r in range(repeats):
        for label, binary, every in configs:
            out = os.path.join(tmp, f"{label}_{r}")
            args = [binary, "run", scene, "-o", out, "--frames", frames] + extra
            if every:
                args += ["--checkpoint-every", every]
            started = time.monotonic()
            subprocess.run(args, check=True, capture_output=True)
            process = time.monotonic() - started
            m = json.load(open(os.path.join(out, "manifest.json")))
            wall = m["timings"]["wall_s"]
            sim = sum(f["wall_s"] for f in m["frames"])
            checkpoints = m["timings"].get("output", {}).get("checkpoints", len(m["frames"]))
            rows[label].append((process, wall, sim, 1.0 - sim / wall, checkpoints,
                                m["timings"].get("output_s"), m["state_hash"]))
            print(f"{label:>10} rep {r}: process {process:7.2f} s  run {wall:7.2f} s  simulate {sim:7.2f} s  "
                  f"not simulating {100 * (1 - sim / wall):5.1f} %  checkpoints {checkpoints}", flush=True)
print(f"medians over {repeats} alternated repetitions (load {os.getloadavg()[0]:.1f} at the end):")
for label, values in rows.items():
    med = lambda k: statistics.median(v[k] for v in values)
    output = [v[5] for v in values if v[5] is not None]
    print(f"{label:>10}: process {med(0):7.2f} s  run {med(1):7.2f} s  simulate {med(2):7.2f} s  "
          f"not simulating {100 * med(3):5.1f} %  checkpoints {values[0][4]}"
          + (f"  run-thread output {statistics.median(output):.3f} s" if output else "")
          + f"  hash {values[0][6]}")
