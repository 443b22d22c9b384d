#!/usr/bin/env python3
"""Issue 17: the edges of the input. Each hostile input gives one clear error line (validate and
run alike), within a time limit, with no output directory; a run never mixes its frames with an
earlier cache; a kill at any instant leaves a manifest and checkpoint a resume can continue.
Usage: check_limits.py MOLTEN_BINARY SCENES_DIR"""
import json, os, re, shutil, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(__file__))
from plyread import read_ply

molten, scenes = sys.argv[1], sys.argv[2]
goo = os.path.join(scenes, "goo_dam_break.json")
base = json.load(open(goo))
results = {"passed": 0, "failed": 0}


def report(ok, what, detail=""):
    results["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what + ("" if ok else f": {detail}"))


def molten_run(args, timeout=60):
    try:
        return subprocess.run([molten] + args, capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None


def expect_error(what, args, needles, out_dir, timeout=30, max_len=600):
    """Both validate and run refuse, with one line holding every needle, and write nothing."""
    for command in ("validate", "run"):
        full = [command] + args + (["-o", out_dir] if command == "run" else [])
        run = molten_run(full, timeout)
        if run is None:
            report(False, f"{what} ({command})", f"no answer within {timeout} s")
            continue
        err = run.stderr.decode("utf-8", "replace")
        lines = [l for l in err.splitlines() if l.strip()]
        ok = (run.returncode == 1 and len(lines) == 1 and all(n in lines[0] for n in needles)
              and len(lines[0]) < max_len and not os.path.exists(out_dir))
        report(ok, f"{what} ({command}): {lines[0][:160] if lines else '(no message)'}",
               f"exit {run.returncode}, stderr {err[:400]!r}, output exists {os.path.exists(out_dir)}")


def scene_with(tmp, name, change=None, text=None):
    path = os.path.join(tmp, name)
    if text is None:
        scene = json.loads(json.dumps(base))
        change(scene)
        text = json.dumps(scene)
    open(path, "w").write(text)
    return path


with tempfile.TemporaryDirectory() as tmp:
    never = os.path.join(tmp, "never")
    def without(*keys):
        return json.dumps({k: v for k, v in base.items() if k not in keys})
    deep = 100000
    # Crashes: deeply nested JSON as a value, under an unknown key, inside a comment.
    for what, tail in [("as a value", '"model": ' + "[" * deep + "]" * deep),
                       ("under an unknown key", '"zzz": ' + '{"a":' * deep + "1" + "}" * deep),
                       ("inside a _comment", '"_comment": ' + "[" * deep + "]" * deep)]:
        path = scene_with(tmp, "deep.json", text=without("model", "_comment")[:-1] + ", " + tail + "}")
        expect_error(f"1e5-deep JSON {what}", [path], [path, "nested deeper than 64 levels"], never)
    path = scene_with(tmp, "dup.json", text=without("time")[:-1] + ', "time": {"fps": 24, "frames": 2, "frames": 3}}')
    expect_error("a repeated key", [path], [path, "time.frames: duplicate key"], never)
    # Non-UTF-8 text from the command line: an override and a file name.
    expect_error("non-UTF-8 --set", [goo, "--set", b"name=lava\xff"], [goo, "not valid UTF-8"], never)
    odd = os.path.join(tmp.encode(), b"goo\xfe.json")
    shutil.copy(goo, odd)
    expect_error("non-UTF-8 file name", [odd], ["not valid UTF-8; rename it"], never)
    # Limits before allocation: particle budget, kernel reach, empty scenes.
    expect_error("a fill box of 1e6 m", [goo, "--set", "emitters.0.max=[1e6,1e6,1e6]"],
                 [goo, "emitters[0] 'block'", "particles over 48 frames", "max_particles"], never)
    expect_error("a fill box of 1e12 m", [goo, "--set", "emitters.0.max=[1e12,1e12,1e12]"],
                 [goo, "emitters[0] 'block'", "max_particles"], never)
    expect_error("the budget follows --max-particles", [goo, "--max-particles", "1000"],
                 [goo, "about 3072 particles", "max_particles = 1000"], never)
    expect_error("spacing 1e-4 (radius 2 spacings)", [goo, "--set", "particle_spacing=1e-4", "--set",
                                                      "model.radius=2e-4"], [goo, "particles over 48 frames"], never)
    expect_error("spacing 1e-4 (radius 1000 spacings)", [goo, "--set", "particle_spacing=1e-4"],
                 [goo, "model.radius", "more than 8 particle spacings"], never)
    expect_error("spacing 1e-320", [goo, "--set", "particle_spacing=1e-320"], [goo, "model.radius"], never)
    expect_error("a fill smaller than the spacing", [goo, "--set", "emitters.0.max=[0.01,0.01,0.01]"],
                 [goo, "emitters[0] ('block'): the region holds no lattice point"], never)
    coil = os.path.join(scenes, "honey_coiling.json")
    expect_error("a nozzle radius of 1e4 m", [coil, "--set", "emitters.0.radius=1e4"],
                 [coil, "emitters[0] ('nozzle'): one layer of the opening"], never)
    fast = json.load(open(coil))
    del fast["emitters"][0]["flow_rate"]
    fast["emitters"][0]["particle_rate"] = 1e12
    fast_path = scene_with(tmp, "fast_nozzle.json", text=json.dumps(fast))
    expect_error("a nozzle particle_rate of 1e12", [fast_path], [fast_path, "emitters[0] 'nozzle'"], never)
    vent = os.path.join(scenes, "volcano_vent.json")
    expect_error("a vent radius of 1e9 m", [vent, "--set", "emitters.0.radius=1e9", "--set", "emitters.0.radius_b=1e9"],
                 [vent, "emitters[0] ('flank_vent')"], never)
    # validate checks what run checks: the preview section.
    expect_error("an unknown preview key", [goo, "--set", 'output.preview={"zzz": 1}'],
                 [goo, "output.preview.zzz: unknown key"], never)
    run = molten_run(["run", goo, "-o", never, "--frames", "0"])
    err = run.stderr.decode()
    report(run.returncode != 0 and "must be a number > 0 (got 0)" in err and len(err) < 200,
           "--frames 0 says what is wrong in one short line", err)
    # The fuzzer's findings (tests/fuzz/findings/): each is one error line now, not a hang, an abort
    # or a message split over lines.
    findings = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fuzz", "findings")
    for name, needle in [("clavet_radius_far_above_spacing.json", "more than 8 particle spacings"),
                         ("long_file_name_terminates.json", "file not found (File name too long)"),
                         ("multiline_error_key.json", "model.radius\\nx: unknown key"),
                         ("multiline_error_value.json", 'unknown value "cla\\nvet"')]:
        path = os.path.join(findings, name)
        expect_error(f"fuzz finding {name}", [path], [needle], never, max_len=10000)  # names the 4 kB file name
    # A fill overlapping a solid: the points inside are left out, with a warning naming the count.
    sphere = ["--set", 'colliders.0={"type": "sphere", "name": "rock", "center": [0.1, 0.1, 0.1], "radius": 0.2}']
    run = molten_run(["validate", goo] + sphere)
    err = run.stderr.decode()
    report(run.returncode == 0 and "160 fill points lie inside collider 'rock' and are left out" in err,
           "a fill inside a solid collider is a warning with the count", err)
    expect_error("... and an error under --strict", [goo, "--strict"] + sphere,
                 ["160 fill points", "an error under --strict"], never)
    # A nozzle asked for more than its opening passes: a warning with the figures; the main job none.
    flow = os.path.join(scenes, "lava_flow.json")
    run = molten_run(["validate", flow, "--set", "emitters.0.speed=1.0"])
    err = run.stderr.decode()
    report(run.returncode == 0 and "asks 0.1 m^3/s, more than the nozzle passes at speed 1 m/s (0.0784 m^3/s: 49 "
           "particles a layer" in err, "a nozzle asked for more than it passes is a warning with its capacity", err)
    run = molten_run(["validate", flow])
    report(run.returncode == 0 and "warning" not in run.stderr.decode(), "the main job has no warning",
           run.stderr.decode())
    # A Clavet relaxation that overshoots: a warning naming the sub-steps that bring its gain down,
    # and the run with them goes through the 48 frames that diverged at frame 16 at the scene's 10.
    stiff = ["--set", "model.stiffness=2000"]
    run = molten_run(["validate", goo] + stiff)
    err = run.stderr.decode()
    advised = re.search(r"use time.substeps >= (\d+)", err)
    report(run.returncode == 0 and "relaxation's gain" in err and "is 1.91 at dt = 0.004167 s" in err and advised,
           "a Clavet stiffness above its step's limit is a warning with the sub-steps to use", err)
    if advised:
        cache = os.path.join(tmp, "stiff")
        run = molten_run(["run", goo, "-o", cache, "--set", f"time.substeps={advised.group(1)}"] + stiff, timeout=300)
        frames = json.load(open(os.path.join(cache, "manifest.json")))["frames_written"] if run and run.returncode == 0 else 0
        report(frames == 48, f"... and the run with time.substeps={advised.group(1)} writes all 48 frames ({frames})",
               run.stderr.decode() if run else "timeout")
    cache = os.path.join(tmp, "rock")
    run = molten_run(["run", goo, "-o", cache, "--frames", "1"] + sphere)
    count = read_ply(os.path.join(cache, "frame_0001.ply"))[1] if run.returncode == 0 else 0
    report(count == 3072 - 160, f"the run leaves those points out ({count} of 3072 particles)", run.stderr.decode())

    # Two runs into one directory at once: the second is refused and the first writes its cache.
    busy = os.path.join(tmp, "busy")
    first = subprocess.Popen([molten, "run", goo, "-o", busy, "--frames", "20", "--threads", "1", "--set",
                              "time.substeps=100"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while not os.path.exists(os.path.join(busy, "frame_0001.ply")) and first.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    run = molten_run(["run", goo, "-o", busy, "--frames", "2", "--overwrite"])
    err = run.stderr.decode()
    first_err = first.communicate(timeout=300)[1].decode()
    written = json.load(open(os.path.join(busy, "manifest.json")))["frames_written"] if first.returncode == 0 else 0
    report(run.returncode == 1 and "another molten run is writing this cache" in err and written == 20,
           f"a second run into a directory being written is refused; the first writes its 20 frames ({written})",
           err + first_err)

    # One cache per directory.
    cache = os.path.join(tmp, "cache")
    subprocess.run([molten, "run", goo, "-o", cache, "--frames", "5"], capture_output=True, check=True)
    before = sorted(os.listdir(cache))
    run = molten_run(["run", goo, "-o", cache, "--frames", "2"])
    err = run.stderr.decode()
    report(run.returncode == 1 and "holds another cache (5 frames of" in err and "--overwrite" in err
           and sorted(os.listdir(cache)) == before, "a run into another cache's directory refuses, naming --overwrite",
           err)
    # A film path that names one of the cache's files is refused, and the file is left as it was.
    frame = os.path.join(cache, "frame_0001.ply")
    before_bytes = open(frame, "rb").read()
    run = molten_run(["render", cache, "--film", frame, "--width", "64", "--height", "36"])
    err = run.stderr.decode()
    report(run.returncode == 1 and "the film's file name must end in .mp4" in err and open(frame, "rb").read() == before_bytes,
           "a --film path naming a frame is refused and the frame kept", err)
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = os.path.join(cache, f"frame_0003.ply.tmp{dead.pid}")
    open(stale, "w").write("half a frame")
    run = molten_run(["run", goo, "-o", cache, "--frames", "2", "--overwrite"])
    manifest = json.load(open(os.path.join(cache, "manifest.json")))
    left = sorted(f for f in os.listdir(cache))
    report(run.returncode == 0 and left == ["checkpoint.bin", "frame_0001.ply", "frame_0002.ply", "manifest.json"]
           and manifest["frames_written"] == 2, f"--overwrite replaces the cache whole and removes stale temporaries: {left}",
           run.stderr.decode())
    # The checkpoint carries a checksum: one flipped byte is refused.
    checkpoint = os.path.join(cache, "checkpoint.bin")
    data = bytearray(open(checkpoint, "rb").read())
    data[len(data) // 2] ^= 1
    open(checkpoint, "wb").write(bytes(data))
    run = molten_run(["run", goo, "-o", cache, "--frames", "3", "--resume"])
    err = run.stderr.decode()
    report(run.returncode == 1 and "checksum mismatch" in err, "a flipped byte in checkpoint.bin is refused", err)

    # Kills at any instant: manifest ahead of the checkpoint (kill between the two writes, as molten
    # writes them now) and checkpoint ahead of the manifest (as an older molten wrote them).
    straight, killed = os.path.join(tmp, "straight"), os.path.join(tmp, "killed")
    subprocess.run([molten, "run", goo, "-o", straight, "--frames", "4"], capture_output=True, check=True)
    subprocess.run([molten, "run", goo, "-o", killed, "--frames", "2"], capture_output=True, check=True)
    saved = open(os.path.join(killed, "checkpoint.bin"), "rb").read()
    subprocess.run([molten, "run", goo, "-o", killed, "--frames", "3", "--resume"], capture_output=True, check=True)
    open(os.path.join(killed, "checkpoint.bin"), "wb").write(saved)  # the frame-3 checkpoint never landed
    run = molten_run(["run", goo, "-o", killed, "--frames", "4", "--resume"])
    manifest = json.load(open(os.path.join(killed, "manifest.json")))
    listed = [e["frame"] for e in manifest["frames"]]
    same = all(open(os.path.join(killed, f"frame_{k:04d}.ply"), "rb").read() ==
               open(os.path.join(straight, f"frame_{k:04d}.ply"), "rb").read() for k in range(1, 5))
    report(run.returncode == 0 and listed == [1, 2, 3, 4] and same,
           f"manifest ahead of the checkpoint: resume lists {listed}, frames equal the straight run's: {same}",
           run.stderr.decode())
    path = os.path.join(killed, "manifest.json")
    manifest["frames"] = manifest["frames"][:2]
    manifest["frames_written"] = 2
    open(path, "w").write(json.dumps(manifest))  # the checkpoint is at frame 4, the manifest lost 3 and 4
    run = molten_run(["run", goo, "-o", killed, "--frames", "5", "--resume"])
    manifest = json.load(open(path))
    listed = [e["frame"] for e in manifest["frames"]]
    counts = [e.get("particles") for e in manifest["frames"]]
    report(run.returncode == 0 and listed == [1, 2, 3, 4, 5] and counts == [3072] * 5
           and manifest["frames"][2].get("recovered") is True,
           f"checkpoint ahead of the manifest: resume recovers frames from the files: {listed}", run.stderr.decode())

    # SIGKILL after a frame that has no checkpoint (--checkpoint-every 3): the resume goes back to
    # the last checkpoint, simulates the later frames again and rewrites them byte for byte.
    fine = ["--threads", "1", "--set", "particle_spacing=0.035", "--checkpoint-every", "3"]
    straight, killed = os.path.join(tmp, "straight9"), os.path.join(tmp, "killed9")
    subprocess.run([molten, "run", goo, "-o", straight, "--frames", "9"] + fine, capture_output=True, check=True)
    proc = subprocess.Popen([molten, "run", goo, "-o", killed, "--frames", "9"] + fine, stderr=subprocess.DEVNULL)
    written, deadline = 0, time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        try:
            written = json.load(open(os.path.join(killed, "manifest.json"))).get("frames_written", 0)
        except (OSError, ValueError):
            written = 0
        if written >= 4 and written % 3 != 0:
            proc.kill()
            break
        time.sleep(0.01)
    proc.wait()
    manifest = json.load(open(os.path.join(killed, "manifest.json")))
    written = manifest["frames_written"]
    checkpoint = struct.unpack_from("<i", open(os.path.join(killed, "checkpoint.bin"), "rb").read(), 24)[0]
    run = molten_run(["run", goo, "-o", killed, "--frames", "9", "--resume"] + fine, timeout=120)
    same = run is not None and run.returncode == 0 and all(
        open(os.path.join(killed, f"frame_{k:04d}.ply"), "rb").read() ==
        open(os.path.join(straight, f"frame_{k:04d}.ply"), "rb").read() for k in range(1, 10))
    hashes = [json.load(open(os.path.join(d, "manifest.json")))["state_hash"] for d in (killed, straight)]
    report(proc.returncode == -9 and checkpoint % 3 == 0 and checkpoint < written and same and hashes[0] == hashes[1],
           f"SIGKILL after frame {written} (checkpoint at {checkpoint}): the resume rewrites frames "
           f"{checkpoint + 1}..9 byte for byte", f"exit {proc.returncode}, same {same}, hashes {hashes}")

print(f"{results['passed']} passed, {results['failed']} failed")
sys.exit(1 if results["failed"] else 0)
