#!/usr/bin/env python3
"""A wedge through a real Slurm (docs/wedges.md): starts a single-node cluster on this machine
(scripts/start_local_slurm.sh: munged, slurmctld, slurmd, all under a temporary folder), submits a
4-variant wedge as one array job, waits for it, checks `wedge status` and the collected summary
against the caches, checks that a job Slurm refuses leaves nothing behind, and stops the daemons.
Exit 77 (skipped, with the reason) only where Slurm is not installed or the test is not root.
Usage: check_wedge_slurm.py MOLTEN_BINARY SOURCE_DIR"""
import json, os, shutil, signal, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(__file__))
from wedgecheck import Report, inundation, read_asc, read_csv

molten, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
volcano = os.path.join(source, "scenes", "volcano_vent.json")
dem = os.path.join(source, "scenes", "data", "volcano_cone.asc")
start_script = os.path.join(source, "scripts", "start_local_slurm.sh")
VENTS = [[0.8, 0.0, 1.5], [1.0, 0.1, 1.5], [1.2, -0.1, 1.5], [1.4, 0.0, 1.5]]

missing = [p for p in ("munged", "slurmctld", "slurmd", "sbatch", "squeue") if shutil.which(p) is None]
if missing:
    print(f"SKIP: Slurm is not installed here ({', '.join(missing)} missing; apt-get install slurm-wlm munge)")
    sys.exit(77)
if os.geteuid() != 0:
    print("SKIP: starting slurmctld and slurmd needs root")
    sys.exit(77)

report = Report()
began = time.time()
# ctest's timeout sends SIGTERM: leave through the finally clause that stops the daemons.
signal.signal(signal.SIGTERM, lambda *_: sys.exit("terminated"))


class NoCluster(Exception):
    pass


def cli(*args, cwd, env, timeout=60):
    return subprocess.run([molten, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def wait_for_job(job, env, limit=60):
    """Until squeue lists no pending or running task of the job; returns the tasks' final states."""
    end = time.time() + limit
    while time.time() < end:
        q = subprocess.run(["squeue", "-h", "-r", "-t", "all", "-j", job, "-o", "%K %T"], env=env,
                           capture_output=True, text=True, timeout=20)
        states = dict(line.split() for line in q.stdout.splitlines() if line.strip())
        if len(states) == 4 and all(s in ("COMPLETED", "FAILED", "CANCELLED", "TIMEOUT") for s in states.values()):
            return states
        time.sleep(0.25)
    return None


def daemons_alive(cluster):
    alive = []
    for name in ("slurmd", "slurmctld", "munged"):
        pid_file = os.path.join(cluster, f"{name}.pid")
        if os.path.exists(pid_file):
            pid = open(pid_file).read().strip()
            if pid and os.path.exists(f"/proc/{pid}"):
                alive.append(name)
    return alive


with tempfile.TemporaryDirectory() as tmp:
    cluster = os.path.join(tmp, "cluster")
    pids = {}
    try:
        up = subprocess.run([start_script, cluster], capture_output=True, text=True, timeout=60)
        ok = report(up.returncode == 0 and up.stdout.strip() == f"SLURM_CONF={cluster}/slurm.conf",
                    f"a single-node Slurm starts ({time.time() - began:.1f} s)", up.stdout + up.stderr)
        for name in ("slurmd", "slurmctld", "munged"):
            if os.path.exists(os.path.join(cluster, f"{name}.pid")):
                pids[name] = open(os.path.join(cluster, f"{name}.pid")).read().strip()
        if not ok:
            raise NoCluster
        env = {**os.environ, "SLURM_CONF": os.path.join(cluster, "slurm.conf")}
        work = os.path.join(tmp, "work")
        os.makedirs(work)
        wedge = os.path.join(work, "vents.json")
        json.dump({"name": "vents", "scene": volcano, "directory": "out/vents", "frames": 24,
                   "axes": [{"key": "emitters.0.center", "values": VENTS}],
                   "slurm": {"cpus_per_task": 1, "time": "00:02:00"}}, open(wedge, "w"))

        refused = cli("wedge", "submit", wedge, "--partition", "nosuch", cwd=work, env=env)
        queued = subprocess.run(["squeue", "-h"], env=env, capture_output=True, text=True, timeout=20).stdout
        report(refused.returncode != 0 and refused.stderr.strip() == "molten: error: sbatch refused the job (sbatch: "
               "error: invalid partition specified: nosuch); nothing was submitted" and queued == ""
               and not os.path.exists(os.path.join(work, "out")),
               "a job Slurm refuses: one line, nothing queued, no files", refused.stderr + queued)

        submitted = time.time()
        sub = cli("wedge", "submit", wedge, cwd=work, env=env)
        job = sub.stdout.strip().rsplit(" ", 1)[-1]
        report(sub.returncode == 0 and sub.stdout.startswith("wedge vents: submitted Slurm job ") and job.isdigit(),
               f"submit: one array job ({job})", sub.stdout + sub.stderr)
        twice = cli("wedge", "submit", wedge, cwd=work, env=env)
        report(twice.returncode != 0 and f"Slurm job {job} of this wedge is still queued or running" in twice.stderr
               and len(twice.stderr.splitlines()) == 1 and os.path.exists(os.path.join(work, "out/vents/slurm/job.json")),
               "submit while the array is queued: refused, the job's files kept", twice.stderr)
        states = wait_for_job(job, env)
        report(states == {str(k): "COMPLETED" for k in range(4)},
               f"the array's 4 tasks complete ({time.time() - submitted:.1f} s after submission)", states)

        status = cli("wedge", "status", wedge, cwd=work, env=env)
        lines = status.stdout.splitlines()
        report(status.returncode == 0 and lines[0] == f"wedge vents: Slurm job {job}"
               and sum("slurm COMPLETED  cache complete 24/24" in l for l in lines) == 4
               and "4 variants: 4 complete; 0 Slurm tasks queued or running" in status.stdout,
               "status: squeue's states and the manifests'", status.stdout + status.stderr)
        again = cli("wedge", "submit", wedge, cwd=work, env=env)
        report(again.returncode == 0 and "every variant is finished; nothing to submit" in again.stdout,
               "submit again: nothing left to submit", again.stdout + again.stderr)

        collect = cli("wedge", "collect", wedge, cwd=work, env=env)
        rows = read_csv(os.path.join(work, "out/vents/summary.csv"))
        dirs = [os.path.join(work, "out/vents", r["variant"]) for r in rows]
        manifests = [json.load(open(os.path.join(d, "manifest.json"))) for d in dirs]
        good = collect.returncode == 0 and "4 of 4 variants complete" in collect.stdout and len(rows) == 4
        for row, m, v in zip(rows, manifests, VENTS):
            good = good and (json.loads(row["emitters.0.center"]) == v and row["status"] == "complete"
                             and int(row["particles"]) == m["frames"][-1]["particles"] > 0
                             and abs(float(row["front_m"]) - m["frames"][-1]["front_m"]) <= 1e-5
                             and m["overrides"] == [f"emitters.0.center={json.dumps(v, separators=(',', ':'))}"])
        report(good, "collect after the array: summary.csv rows match the variants' manifests",
               collect.stdout + collect.stderr + str(rows[:1]))
        header, grid = read_asc(os.path.join(work, "out/vents/inundation.asc"))
        want = inundation(dem, dirs)
        differing = sum(abs(a - b) > 1e-9 for ra, rb in zip(grid, want) for a, b in zip(ra, rb))
        report(len(grid) == 73 and len(grid[0]) == 73 and differing <= 2 and max(map(max, grid)) == 1.0,
               f"collect: the inundation raster matches the frames ({sum(v > 0 for r in grid for v in r)} nodes "
               f"reached, {differing} differ)", header)
    except NoCluster:
        pass
    finally:
        subprocess.run([start_script, "--stop", cluster], capture_output=True, text=True, timeout=60)
        left = [n for n, pid in pids.items() if pid and os.path.exists(f"/proc/{pid}")]
        report(pids and not left, "the daemons are stopped", left)
print(f"{report.passed} passed, {report.failed} failed in {time.time() - began:.1f} s")
sys.exit(1 if report.failed or not report.passed else 0)
