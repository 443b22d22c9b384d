#!/usr/bin/env python3
"""Bad scenes and bad output paths: each gives a one-line error naming the key or path, a nonzero
exit code, and no output directory. Also: Ctrl-C stops after a frame with every frame intact.
Usage: check_bad_input.py MOLTEN_BINARY SCENES_DIR"""
import copy, json, math, os, signal, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(__file__))
from plyread import read_ply

molten, scenes = sys.argv[1], sys.argv[2]
base = json.load(open(os.path.join(scenes, "goo_dam_break.json")))
results = {"passed": 0, "failed": 0}


def report(ok, what, detail=""):
    results["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what + ("" if ok else f": {detail}"))


def edited(change):
    scene = copy.deepcopy(base)
    change(scene)
    return scene


def expect_error(what, args, needles, out_dir, env=None):
    run = subprocess.run([molten] + args, capture_output=True, text=True, timeout=120,
                         env=None if env is None else {**os.environ, **env})
    lines = [l for l in run.stderr.splitlines() if l.strip()]
    ok = (run.returncode != 0 and len(lines) == 1 and all(n in lines[0] for n in needles)
          and not os.path.exists(out_dir))
    report(ok, f"{what}: {lines[0] if lines else '(no message)'}",
           f"exit {run.returncode}, stderr {run.stderr!r}, output exists {os.path.exists(out_dir)}")


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "never")
    cases = [
        ("missing key", lambda s: s.pop("time"), ["time", "missing"]),
        ("unknown key", lambda s: s["model"].update(radiuss=0.1), ["model.radiuss", "unknown key"]),
        ("wrong type", lambda s: s.update(particle_spacing="0.05"), ["particle_spacing", "expected a number"]),
        ("overflowing number", lambda s: s["model"].update(stiffness=float("inf")), ["number overflow", "1e999"]),
        ("negative h", lambda s: s["model"].update(radius=-0.1), ["model.radius", "> 0"]),
        ("bad name", lambda s: s["model"].update(execution="fast"), ["model.execution", "\"fast\""]),
        ("nested path", lambda s: s["emitters"][0].update(jitter=0.9), ["emitters[0].jitter", "<= 0.5"]),
    ]
    for what, change, needles in cases:
        path = os.path.join(tmp, what.replace(" ", "_") + ".json")
        text = json.dumps(edited(change)).replace("Infinity", "1e999")  # JSON has no inf literal
        open(path, "w").write(text)
        expect_error(what, ["run", path, "-o", out], [path] + needles, out)
    # A wedge file given to `molten run` (or validate): named as one, with the command that takes it.
    wedge = os.path.join(tmp, "wedge.json")
    json.dump({"name": "w", "scene": "goo_dam_break.json", "axes": [{"key": "model.radius", "values": [0.1]}]},
              open(wedge, "w"))
    expect_error("wedge file", ["run", wedge, "-o", out], [wedge, "a wedge file", "molten wedge run " + wedge], out)
    # The OpenVDB plug-in (src/vdb/vdb_plugin.h) that cannot be found: the run stops before it starts.
    vdb_path = os.path.join(tmp, "vdb.json")
    json.dump(edited(lambda s: s.setdefault("output", {}).update(format="vdb")), open(vdb_path, "w"))
    missing = os.path.join(tmp, "nowhere", "libmolten_vdb.so")
    expect_error("VDB plug-in missing", ["run", vdb_path, "-o", out],
                 [vdb_path, "output.format", "plug-in libmolten_vdb.so could not be loaded", missing + " (missing)"],
                 out, env={"MOLTEN_VDB_PLUGIN": missing})
    big = os.path.join(tmp, "big.json")  # over strict_json's 64 MiB: refused before it is parsed
    with open(big, "w") as f:
        f.write(" " * (64 * 1024 * 1024 + 1))
    expect_error("oversized scene", ["run", big, "-o", out], [big, "67108865 bytes", "limit of 64 MiB"], out)
    os.remove(big)
    nan_path = os.path.join(tmp, "nan.json")
    open(nan_path, "w").write(json.dumps(base, indent=2).replace('"radius": 0.1', '"radius": NaN'))
    expect_error("NaN literal", ["run", nan_path, "-o", out], [nan_path, "invalid JSON"], out)
    expect_error("NaN by --set", ["run", os.path.join(scenes, "goo_dam_break.json"), "-o", out, "--set",
                                  "model.radius=NaN"], ["model.radius", "expected a number"], out)
    expect_error("overflow by --set", ["run", os.path.join(scenes, "goo_dam_break.json"), "-o", out, "--set",
                                       "model.stiffness=1e999"], ["model.stiffness", "expected a number"], out)
    # --- thermal: bad material input (docs/thermal.md) ---
    cooling = os.path.join(scenes, "lava_cooling.json")
    for what, assignment, needles in [
        ("unknown preset", "thermal.material.preset=basalt_atlantis",
         ["thermal.material.preset", "unknown preset 'basalt_atlantis'"]),
        ("negative conductivity", "thermal.material.conductivity=-1", ["thermal.material.conductivity", ">= 0"]),
        ("solidus above eruption", "thermal.material.solidus_temperature=1500",
         ["thermal.material.solidus_temperature", "below eruption_temperature"]),
    ]:
        expect_error(what, ["run", cooling, "-o", out, "--set", assignment], [cooling] + needles, out)
    # --- end thermal ---
    expect_error("unreadable file", ["run", os.path.join(tmp, "missing.json"), "-o", out],
                 ["missing.json", "cannot open"], out)
    expect_error("directory as scene", ["run", tmp, "-o", out], [tmp, "a directory, not a file"], out)
    expect_error("a scene given to molten wedge", ["wedge", "plan", os.path.join(scenes, "goo_dam_break.json")],
                 ["a scene file", "not a wedge", "molten run"], out)
    blocker = os.path.join(tmp, "a_file")
    open(blocker, "w").write("x")
    expect_error("unwritable output", ["run", os.path.join(scenes, "goo_dam_break.json"), "-o",
                                       os.path.join(blocker, "out")], [blocker, "cannot create"],
                 os.path.join(blocker, "out"))
    expect_error("validate reports too", ["validate", nan_path], [nan_path], out)
    # --- probe: a missing cache or manifest (docs/sph.md, "Reading a front from the cache") ---
    expect_error("probe of a missing directory", ["probe", os.path.join(tmp, "no_cache")],
                 [os.path.join(tmp, "no_cache"), "no such cache directory"], out)
    expect_error("probe of a directory without manifest", ["probe", tmp], [tmp, "no manifest.json"], out)
    # --- end probe ---

    # Ctrl-C: SIGINT during a run stops after the current frame; all written frames are intact.
    cache = os.path.join(tmp, "interrupted")
    proc = subprocess.Popen([molten, "run", os.path.join(scenes, "goo_dam_break.json"), "-o", cache,
                             "--frames", "400", "--threads", "1"], stderr=subprocess.PIPE, text=True)
    manifest_path = os.path.join(cache, "manifest.json")
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            if json.load(open(manifest_path)).get("frames_written", 0) >= 2:
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    manifest = json.load(open(manifest_path))
    written = manifest["frames_written"]
    intact = all(read_ply(os.path.join(cache, e["file"]))[1] == e["particles"] for e in manifest["frames"])
    leftovers = [f for f in os.listdir(cache) if ".tmp" in f]
    report(proc.returncode == 130 and manifest["status"] == "interrupted" and 2 <= written < 400
           and len(manifest["frames"]) == written and intact and not leftovers and "interrupted after frame" in err
           and "--resume" in err,
           f"Ctrl-C after {written} frames: exit {proc.returncode}, status {manifest['status']}",
           f"stderr {err!r}, leftovers {leftovers}")

    # --resume continues from the checkpoint: the result is bit for bit the uninterrupted run's.
    target = written + 2
    resumed = subprocess.run([molten, "run", os.path.join(scenes, "goo_dam_break.json"), "-o", cache,
                              "--frames", str(target), "--resume"], capture_output=True, text=True)
    straight = os.path.join(tmp, "straight")
    subprocess.run([molten, "run", os.path.join(scenes, "goo_dam_break.json"), "-o", straight, "--frames",
                    str(target)], capture_output=True, check=True)
    last = f"frame_{target:04d}.ply"
    same = (resumed.returncode == 0 and
            open(os.path.join(cache, last), "rb").read() == open(os.path.join(straight, last), "rb").read())
    report(same, f"--resume after the interrupt reproduces frame {target} exactly", resumed.stderr)
    scene = os.path.join(scenes, "lava_blob_incline.json")  # springs: the pair store is checkpointed too
    half, full = os.path.join(tmp, "half"), os.path.join(tmp, "full")
    subprocess.run([molten, "run", scene, "-o", half, "--frames", "3", "--threads", "1"], capture_output=True, check=True)
    again = subprocess.run([molten, "run", scene, "-o", half, "--frames", "6", "--resume"], capture_output=True, text=True)
    subprocess.run([molten, "run", scene, "-o", full, "--frames", "6"], capture_output=True, check=True)
    same = again.returncode == 0 and (open(os.path.join(half, "frame_0006.ply"), "rb").read() ==
                                      open(os.path.join(full, "frame_0006.ply"), "rb").read())
    report(same, "--resume with springs (1 thread, then 2) reproduces frame 6 exactly", again.stderr)
    # SPH: boundary particles and the solvers' warm starts are in the checkpoint too.
    sph = os.path.join(scenes, "lava_dam_break_sph.json")
    shalf, sfull = os.path.join(tmp, "sph_half"), os.path.join(tmp, "sph_full")
    coarse = ["--set", "particle_spacing=0.06"]
    subprocess.run([molten, "run", sph, "-o", shalf, "--frames", "3"] + coarse, capture_output=True, check=True)
    again = subprocess.run([molten, "run", sph, "-o", shalf, "--frames", "6", "--resume"] + coarse,
                           capture_output=True, text=True)
    subprocess.run([molten, "run", sph, "-o", sfull, "--frames", "6"] + coarse, capture_output=True, check=True)
    same = again.returncode == 0 and (open(os.path.join(shalf, "frame_0006.ply"), "rb").read() ==
                                      open(os.path.join(sfull, "frame_0006.ply"), "rb").read())
    report(same, "--resume of an SPH run (boundary, warm starts) reproduces frame 6 exactly", again.stderr)
    changed = subprocess.run([molten, "run", scene, "-o", half, "--frames", "8", "--resume", "--set",
                              "model.linear_viscosity=9"], capture_output=True, text=True)
    report(changed.returncode != 0 and "--resume-changed" in changed.stderr,
           "--resume refuses a changed scene and names --resume-changed", changed.stderr)

    # A diverging run stops with exit code 3, keeps what it wrote, and says how to continue.
    boom = os.path.join(tmp, "boom")
    run = subprocess.run([molten, "run", os.path.join(scenes, "goo_dam_break.json"), "-o", boom, "--frames", "40",
                          "--set", "model.stiffness=1e7", "--set", "model.near_stiffness=1e7"],
                         capture_output=True, text=True)
    manifest = json.load(open(os.path.join(boom, "manifest.json")))
    report(run.returncode == 3 and manifest["status"] == "diverged" and "time.substeps" in run.stderr
           and manifest["frames_written"] < 40
           and all(os.path.exists(os.path.join(boom, e["file"])) for e in manifest["frames"]),
           f"divergence stops the run after {manifest['frames_written']} frames", run.stderr)

    # The explicit thermal step sub-cycles within its stability limit: a thousandfold-accelerated
    # cooling (time_scale 1e6) runs and cools to the ambient 300 K without a NaN; past 1000
    # sub-steps a step (time_scale 1e9) is refused before any frame, naming the key and its limit.
    warm = os.path.join(tmp, "warm")
    run = subprocess.run([molten, "run", os.path.join(scenes, "lava_cooling.json"), "-o", warm, "--frames", "3",
                          "--set", "thermal.time_scale=1e6"], capture_output=True, text=True)
    cols, count, _ = read_ply(os.path.join(warm, "frame_0003.ply")) if run.returncode == 0 else ({"temperature": []}, 0, [])
    T = cols["temperature"]
    report(run.returncode == 0 and count > 0 and all(math.isfinite(t) and 299.0 < t < 301.0 for t in T),
           "time_scale 1e6: sub-cycled, every temperature finite and at the ambient 300 K",
           f"exit {run.returncode}: {run.stderr[-300:]} T {min(T) if T else None}..{max(T) if T else None}")
    hot = os.path.join(tmp, "hot")
    run = subprocess.run([molten, "run", os.path.join(scenes, "lava_cooling.json"), "-o", hot, "--frames", "3",
                          "--set", "thermal.time_scale=1e9"], capture_output=True, text=True)
    manifest = json.load(open(os.path.join(hot, "manifest.json")))
    frames = [f for f in os.listdir(hot) if f.startswith("frame_")]
    report(run.returncode == 3 and manifest["status"] == "diverged" and "thermal.time_scale" in run.stderr
           and "stability limit" in run.stderr and "stiffness" not in run.stderr
           and manifest["frames_written"] == 0 and not frames,
           "time_scale 1e9: refused before any frame, naming thermal.time_scale", f"exit {run.returncode}: {run.stderr}")

print(f"{results['passed']} passed, {results['failed']} failed")
sys.exit(1 if results["failed"] else 0)
