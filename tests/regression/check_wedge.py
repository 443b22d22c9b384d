#!/usr/bin/env python3
"""Wedges without a cluster (docs/wedges.md): the wedge file's errors and each variant's are one line
each before anything runs; plan lists the variants; `wedge run -j 2` runs them, skips finished ones,
and after Ctrl-C resumes the interrupted ones to the same state hash as an uninterrupted run;
collect's summary.csv and inundation raster agree with the manifests and the frames; submit with no
sbatch, or an sbatch that refuses, leaves nothing behind, and an accepting sbatch (a stand-in that
records its argv) gets one --array job whose tasks run the variants.
Usage: check_wedge.py MOLTEN_BINARY SOURCE_DIR"""
import json, os, signal, stat, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(__file__))
from wedgecheck import Report, inundation, png_size, read_asc, read_csv

molten, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
volcano = os.path.join(source, "scenes", "volcano_vent.json")
dem = os.path.join(source, "scenes", "data", "volcano_cone.asc")
report = Report()
VENTS = [[0.8, 0.0, 1.5], [1.0, 0.1, 1.5], [1.2, -0.1, 1.5], [1.4, 0.0, 1.5]]


def write(path, wedge):
    with open(path, "w") as f:
        json.dump(wedge, f, indent=1)
    return path


def cli(*args, cwd, env=None, timeout=120):
    return subprocess.run([molten, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def expect_error(what, args, needles, cwd, lines=1, env=None, absent=("out",)):
    run = cli(*args, cwd=cwd, env=env)
    got = [l for l in run.stderr.splitlines() if l.strip()]
    left = [a for a in absent if os.path.exists(os.path.join(cwd, a))]
    ok = (run.returncode != 0 and len(got) == lines and all(l.startswith("molten: error: ") for l in got)
          and all(any(n in l for l in got) for n in needles) and not left)
    report(ok, f"{what}: {got[0] if got else '(no message)'}" + (f" (+{len(got) - 1} lines)" if len(got) > 1 else ""),
           f"exit {run.returncode}, stderr {run.stderr!r}, left behind {left}")


def bad_input(tmp):
    base = {"scene": volcano, "directory": "out/w", "frames": 4,
            "axes": [{"key": "model.radius", "values": [0.11, 0.12]}]}
    cases = [
        ("unknown key path in an axis", {"axes": [{"key": "model.viscosty", "values": [1, 2]}]},
         ['axes[0].key: "model.viscosty" is not a key the scene takes', "model.viscosty: unknown key"], 1),
        ("index past a list in an axis", {"axes": [{"key": "colliders.7.friction", "values": [0.1]}]},
         ["axes[0].key", "index 7 is out of range"], 1),
        ("empty axis", {"axes": [{"key": "model.radius", "values": []}]}, ["axes[0].values: the axis is empty"], 1),
        ("no axes", {"axes": []}, ["axes: a wedge needs at least one axis"], 1),
        ("values the scene rejects, per variant", {"axes": [{"key": "model.radius", "values": [0.11, -1, 0.12, "big"]}]},
         ["variant 001_radius=-1 (model.radius=-1)", "model.radius: must be > 0", "variant 003_radius=big",
          "model.radius: expected a number"], 2),
        ("a bad value for a key the base scene leaves out", {"axes": [{"key": "max_particles", "values": [0, 1e6]}]},
         ["variant 000_max_particles=0 (max_particles=0)", "max_particles"], 1),
        ("unknown wedge key", {"outputs": ["x"]}, ["outputs: unknown key"], 1),
        ("unknown key in a range", {"axes": [{"key": "model.radius", "range": {"from": 0.1, "to": 0.2, "count": 3,
                                                                              "step": 0.1}}]},
         ["axes[0].range.step: unknown key"], 1),
        ("wrong type", {"directory": 3}, ["directory: expected a string"], 1),
        ("two kinds of values", {"axes": [{"key": "model.radius", "values": [0.1], "range": {"from": 0.1, "to": 0.2,
                                                                                             "count": 2}}]},
         ["axes[0].values: give exactly one of values, range or random"], 1),
        ("zip of unequal axes", {"combine": "zip", "axes": [{"key": "model.radius", "values": [0.1, 0.12]},
                                                             {"key": "model.stiffness", "values": [20]}]},
         ["combine: zip needs axes of one length"], 1),
        ("random with min > max", {"axes": [{"key": "model.radius", "random": {"count": 3, "min": 0.2, "max": 0.1}}]},
         ["axes[0].random.max: must be >= min"], 1),
        ("unknown summary figure", {"summary": {"columns": ["front_m", "height"]}},
         ['summary.columns[1]: unknown figure "height"'], 1),
    ]
    for what, change, needles, lines in cases:
        path = write(os.path.join(tmp, what.replace(" ", "_").replace(",", "") + ".json"), {**base, **change})
        for command in ("validate", "run"):
            expect_error(f"{command}: {what}", ["wedge", command, path], [path] + needles, tmp, lines)
    expect_error("missing wedge file", ["wedge", "plan", os.path.join(tmp, "none.json")], ["none.json", "cannot open"], tmp)


def slurm_bad_input(tmp, wedge):
    empty = os.path.join(tmp, "empty_bin")
    os.makedirs(empty)
    env = {**os.environ, "PATH": empty}
    expect_error("submit where Slurm is not installed", ["wedge", "submit", wedge],
                 ["sbatch: not found on PATH", "nothing was submitted"], tmp, env=env)
    refusing = os.path.join(tmp, "refusing_bin")
    os.makedirs(refusing)
    fake = os.path.join(refusing, "sbatch")
    open(fake, "w").write("#!/bin/sh\necho 'sbatch: error: Batch job submission failed: Invalid partition name "
                          "specified' >&2\nexit 1\n")
    os.chmod(fake, 0o755)
    env = {**os.environ, "PATH": refusing + ":" + os.environ["PATH"]}
    expect_error("submit that sbatch refuses", ["wedge", "submit", wedge, "--partition", "gpu"],
                 ["sbatch refused the job (sbatch: error: Batch job submission failed: Invalid partition name "
                  "specified); nothing was submitted"], tmp, env=env)


def accepting_sbatch(tmp, wedge):
    """A stand-in sbatch that records its argv and accepts: the job's shape and the task script."""
    bindir = os.path.join(tmp, "accepting_bin")
    os.makedirs(bindir)
    record = os.path.join(tmp, "sbatch_argv.json")
    open(os.path.join(bindir, "sbatch"), "w").write(
        f"#!/usr/bin/env python3\nimport json, sys\njson.dump(sys.argv[1:], open({record!r}, 'w'))\nprint('4242')\n")
    os.chmod(os.path.join(bindir, "sbatch"), 0o755)
    env = {**os.environ, "PATH": bindir + ":" + os.environ["PATH"]}
    run = cli("wedge", "submit", wedge, "--partition", "short", "--time", "00:07:00", cwd=tmp, env=env)
    argv = json.load(open(record)) if os.path.exists(record) else []
    report(run.returncode == 0 and "submitted Slurm job 4242" in run.stdout, "submit: the job id from sbatch --parsable",
           f"{run.returncode} {run.stdout!r} {run.stderr!r}")
    want = ["--parsable", "--array=0,1,2,3", "--cpus-per-task=2", "--time=00:07:00", "--partition=short",
            "--job-name=molten-bad_vents"]
    report(all(w in argv for w in want) and argv[-1].endswith("/slurm/job.sh"),
           "submit: one --array job of every variant, CPUs from the wedge file, partition and time from the flags", argv)
    job = json.load(open(os.path.join(tmp, "out/submit/slurm/job.json")))
    report(job["job_id"] == "4242" and job["array"] == [0, 1, 2, 3], "submit: slurm/job.json records the job", job)
    words = open(os.path.join(tmp, "out/submit/slurm/tasks/2.argv"), "rb").read().split(b"\0")[:-1]
    want = [molten.encode(), b"run", volcano.encode(), b"-o", b"out/submit/002_center=1.2_-0.1_1.5", b"--threads",
            b"2", b"--frames", b"6", b"--set", b"emitters.0.center=[1.2,-0.1,1.5]"]
    report(words == want, "submit: task 2's argv is its variant's molten run", words)
    # The job script as a Slurm task would run it: task 2 runs variant 2, nothing else.
    task = subprocess.run(["bash", os.path.join(tmp, "out/submit/slurm/job.sh")], cwd=tmp, capture_output=True,
                          text=True, env={**os.environ, "SLURM_ARRAY_TASK_ID": "2"}, timeout=60)
    done = sorted(d for d in os.listdir(os.path.join(tmp, "out/submit")) if d != "slurm")
    report(task.returncode == 0 and done == ["002_center=1.2_-0.1_1.5"], "job.sh runs the variant of its array task",
           f"{task.returncode} {task.stderr[-300:]!r} {done}")


def plan_and_samples(tmp):
    path = write(os.path.join(tmp, "plan.json"), {
        "scene": volcano, "directory": "out/plan", "set": ["time.frames=3"],
        "axes": [{"key": "model.radius", "range": {"from": 0.1, "to": 0.12, "count": 3}},
                 {"key": "model.stiffness", "values": [20, 30]}]})
    run = cli("wedge", "plan", path, cwd=tmp)
    lines = run.stdout.splitlines()
    report(run.returncode == 0 and len(lines) == 7 and "6 variants" in lines[0] and "--set time.frames=3" in lines[0]
           and lines[1].split() == ["out/plan/000_radius=0.1_stiffness=20", "model.radius=0.1", "model.stiffness=20",
                                    "[not", "run]"]
           and lines[4].split()[:3] == ["out/plan/003_radius=0.11_stiffness=30", "model.radius=0.11",
                                        "model.stiffness=30"],
           "plan: a 3 x 2 product, the last axis fastest, a range's values", run.stdout)
    samples = {"key": "emitters.0.center", "random": {"count": 5, "seed": 9, "min": [0.7, -0.2, 1.5],
                                                      "max": [1.3, 0.2, 1.5]}}
    path = write(os.path.join(tmp, "random.json"), {"scene": volcano, "directory": "out/random", "combine": "zip",
                                                    "axes": [samples, {"key": "model.radius", "values": [0.1] * 5}]})
    first, again = cli("wedge", "plan", path, cwd=tmp).stdout, cli("wedge", "plan", path, cwd=tmp).stdout
    points = [json.loads(l.split()[1].split("=", 1)[1]) for l in first.splitlines()[1:]]
    stream = splitmix64(9)
    want = [[float(f"{lo + (hi - lo) * next(stream):.6g}") for lo, hi in ((0.7, 1.3), (-0.2, 0.2), (1.5, 1.5))]
            for _ in range(5)]
    report(first == again and points == want and len({tuple(p) for p in points}) == 5,
           "plan: seeded random samples are splitmix64's (an independent implementation), the same every time",
           f"{points} != {want}")


def splitmix64(seed):
    """Steele, Lea, Flood 2014, as docs/wedges.md names it: uniform doubles in [0, 1)."""
    mask, state = (1 << 64) - 1, seed
    while True:
        state = (state + 0x9E3779B97F4A7C15) & mask
        z = ((state ^ (state >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        yield ((z ^ (z >> 31)) >> 11) * 2.0 ** -53


def wait_for_frames(dirs, frames, limit=60):
    end = time.time() + limit
    while time.time() < end:
        try:
            if all(json.load(open(os.path.join(d, "manifest.json")))["frames_written"] >= frames for d in dirs):
                return True
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    return False


def local_runs(tmp):
    path = write(os.path.join(tmp, "local.json"), {
        "scene": volcano, "directory": "out/local", "frames": 24, "threads": 1,
        "axes": [{"key": "emitters.0.center", "values": VENTS}]})
    started = time.time()
    run = cli("wedge", "run", path, "-j", "2", cwd=tmp)
    seconds = time.time() - started
    dirs = [os.path.join(tmp, "out/local", d) for d in sorted(os.listdir(os.path.join(tmp, "out/local"))) if d != "logs"]
    manifests = [json.load(open(os.path.join(d, "manifest.json"))) for d in dirs]
    report(run.returncode == 0 and "4 complete, 0 skipped" in run.stdout and len(dirs) == 4
           and all(m["status"] == "complete" and m["frames_written"] == 24 for m in manifests),
           f"run -j 2: 4 variants complete in {seconds:.1f} s", f"{run.returncode} {run.stdout!r} {run.stderr[-500:]!r}")
    report(all(m["overrides"] == [f"emitters.0.center={json.dumps(v, separators=(',', ':'))}"] and
               m["scene_file"] == volcano and m["scene"]["emitters"][0]["center"] == v for m, v in zip(manifests, VENTS)),
           "each manifest records the base scene, the overrides and the scene after them",
           [m.get("overrides") for m in manifests])
    progress = [l for l in run.stderr.splitlines() if l.startswith("wedge local:") and " of 4 done" in l and "ETA" in l]
    started_lines = [l for l in run.stderr.splitlines() if ": started (emitters.0.center=" in l]
    finished = [l for l in run.stderr.splitlines() if ": complete (24 frames in " in l]
    report(len(progress) >= 3 and len(started_lines) == 4 and len(finished) == 4,
           f"run: a line per variant started and finished, and the overall line with an ETA ({progress[-1:]})",
           run.stderr[-600:])
    again = cli("wedge", "run", path, "-j", "2", cwd=tmp)
    report(again.returncode == 0 and "0 complete, 4 skipped" in again.stdout and again.stderr.count("skipped") == 4,
           "run again: every complete variant is skipped", again.stdout + again.stderr)

    changed = write(os.path.join(tmp, "local_changed.json"), {**json.load(open(path)), "set": ["model.stiffness=40"]})
    before = [os.path.getmtime(os.path.join(d, "manifest.json")) for d in dirs]
    stale = cli("wedge", "run", changed, cwd=tmp)
    lines = stale.stderr.splitlines()
    report(stale.returncode == 1 and len(lines) == 4 and all("holds a cache of a different scene" in l for l in lines)
           and before == [os.path.getmtime(os.path.join(d, "manifest.json")) for d in dirs],
           "run after the wedge changed: each variant's cache of the old scene is named, nothing runs", stale.stderr)

    summary = cli("wedge", "collect", path, cwd=tmp)
    rows = read_csv(os.path.join(tmp, "out/local/summary.csv"))
    good = summary.returncode == 0 and len(rows) == 4
    for row, m, v in zip(rows, manifests, VENTS):
        last = m["frames"][-1]
        good = good and (json.loads(row["emitters.0.center"]) == v and int(row["particles"]) == last["particles"]
                         and abs(float(row["front_m"]) - last["front_m"]) <= 1e-5 * max(1.0, last["front_m"])
                         and row["status"] == "complete" and row["frames"] == "24" and row["solid_fraction"] == ""
                         and row["shortfall"] == m.get("emission_shortfall", "")
                         and abs(float(row["step_s"]) - sum(f["wall_s"] for f in m["frames"])) < 2e-3
                         and abs(float(row["wall_s"]) - m["timings"]["wall_s"]) <= 1e-5 * m["timings"]["wall_s"])
    report(good, "collect: summary.csv has one row per variant with the manifests' figures",
           f"{summary.stderr!r} {rows[:1]}")
    header, grid = read_asc(os.path.join(tmp, "out/local/inundation.asc"))
    want = inundation(dem, dirs)
    differing = sum(abs(a - b) > 1e-9 for ra, rb in zip(grid, want) for a, b in zip(ra, rb))
    levels = {v for row in grid for v in row}
    dem_header, _ = read_asc(dem)
    report(header == dem_header | {"nodata_value": -9999.0} and levels <= {0, 0.25, 0.5, 0.75, 1} and 1 in levels
           and differing <= 2,
           f"collect: the inundation raster is on the DEM's grid, in quarters, and matches the frames "
           f"({sum(v > 0 for r in grid for v in r)} nodes reached, {sum(v == 1 for r in grid for v in r)} by all, "
           f"{differing} differ)", f"{header} {levels}")
    report(png_size(os.path.join(tmp, "out/local/inundation.png")) == (73 * 8, 73 * 8),
           "collect: inundation.png, 8 pixels per DEM node")


def interrupt_and_resume(tmp):
    path = write(os.path.join(tmp, "long.json"), {
        "scene": volcano, "directory": "out/long", "frames": 300, "threads": 1,
        "axes": [{"key": "emitters.0.center", "values": VENTS[:2]}]})
    proc = subprocess.Popen([molten, "wedge", "run", path, "-j", "2"], cwd=tmp, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    dirs = [os.path.join(tmp, "out/long", n) for n in ("000_center=0.8_0.0_1.5", "001_center=1.0_0.1_1.5")]
    reached = wait_for_frames(dirs, 10)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    states = [json.load(open(os.path.join(d, "manifest.json"))) for d in dirs]
    report(reached and proc.returncode == 130 and "2 interrupted" in out
           and all(m["status"] == "interrupted" and 10 <= m["frames_written"] < 300 for m in states),
           f"Ctrl-C: both variants stop after a frame (at {[m['frames_written'] for m in states]}), exit 130",
           f"{reached} {proc.returncode} {out!r} {err[-400:]!r}")
    resumed = cli("wedge", "run", path, "-j", "2", cwd=tmp)
    final = [json.load(open(os.path.join(d, "manifest.json"))) for d in dirs]
    report(resumed.returncode == 0 and resumed.stderr.count("resuming") == 2 and "2 complete" in resumed.stdout
           and all(m["status"] == "complete" and m["resumed_at"] == s["frames_written"] for m, s in zip(final, states)),
           "run again: the interrupted variants resume from their checkpoints", resumed.stdout + resumed.stderr[-400:])
    fresh = subprocess.run([molten, "run", volcano, "-o", "out/fresh", "--threads", "1", "--frames", "300", "--set",
                            "emitters.0.center=[0.8,0.0,1.5]"], cwd=tmp, capture_output=True, text=True, timeout=120)
    hash_fresh = json.load(open(os.path.join(tmp, "out/fresh/manifest.json")))["state_hash"]
    report(fresh.returncode == 0 and final[0]["state_hash"] == hash_fresh,
           f"the resumed variant ends in the uninterrupted run's state ({hash_fresh})", final[0]["state_hash"])


with tempfile.TemporaryDirectory() as tmp:
    bad_input(tmp)
    plan_and_samples(tmp)
    submit = write(os.path.join(tmp, "bad_vents.json"), {
        "name": "bad_vents", "scene": volcano, "directory": "out/submit", "frames": 6,
        "axes": [{"key": "emitters.0.center", "values": VENTS}], "slurm": {"cpus_per_task": 2, "partition": "long"}})
    slurm_bad_input(tmp, submit)
    accepting_sbatch(tmp, submit)
    local_runs(tmp)
    interrupt_and_resume(tmp)
print(f"{report.passed} passed, {report.failed} failed")
sys.exit(1 if report.failed or not report.passed else 0)
