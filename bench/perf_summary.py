#!/usr/bin/env python3
"""Issue 19's figures in one run: the Clavet and SPH size and thread rows, the matched SPH dam
break through the CLI (wall time per simulated second, peak memory, compression, front) and the
1M-particle peaks, printed as the markdown tables of docs/performance.md.

    python3 bench/perf_summary.py [--build build] [--quick]

Speed figures need an idle machine (`uptime` is printed first and last); every ratio is taken
within this one run. --quick skips the 1M and 3M rows (about half a minute instead of 5).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def bench_json(binary, filt, repetitions):
    cmd = [binary, f"--benchmark_filter={filt}", "--benchmark_format=json"]
    if repetitions > 1:
        cmd += [f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true"]
    rows = {}
    for b in json.loads(run(cmd).stdout)["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        rows[b["run_name"]] = b
    return rows


def timed(cmd):
    """Runs cmd under /usr/bin/time -v: (stdout + stderr, wall s, peak RSS in bytes)."""
    out = run(["/usr/bin/time", "-v"] + cmd).stderr
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", out).group(1)) * 1024
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (?:(\d+):)?(\d+):([\d.]+)", out)
    wall = int(m.group(1) or 0) * 3600 + int(m.group(2)) * 60 + float(m.group(3))
    return out, wall, rss


def uptime():
    return run(["uptime"]).stdout.strip()


def clavet_rows(build, quick):
    sizes = "(10000|100000)" if quick else "(10000|100000|1000000|3000000)"
    rows = bench_json(f"{build}/bench/bench_clavet", f"(DamBreak|Sweep)/n:{sizes}/", 3)
    step, sweep = {}, {}
    for name, b in rows.items():
        n = int(re.search(r"n:(\d+)", name).group(1))
        t = int(re.search(r"threads:(\d+)", name).group(1))
        ms = b["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        (step if "DamBreak" in name else sweep)[(n, t)] = (ms, b)
    print("\n### Clavet (bench_clavet, medians of 3, wall time)\n")
    print("| particles | threads | step ms | M particle-steps/s | per particle-step vs 100k | sweep ms | step in sweeps | neighbours |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    base = step[(100000, 2)][0] / step[(100000, 2)][1]["particles"]
    for (n, t) in sorted(step, key=lambda k: (k[1] != 2, k[0])):
        ms, b = step[(n, t)]
        per = ms / b["particles"]
        rel = f"{per / base:.2f}" if t == 2 else ""
        sw = sweep.get((n, t), (float("nan"), None))[0]
        print(f"| {b['particles']:,.0f} | {t} | {ms:.1f} | {b['items_per_second'] / 1e6:.2f} | {rel} | {sw:.2f} | "
              f"{ms / sw:.2f} | {b['neighbours']:.1f} |")
    if (100000, 1) in step:
        print(f"\nStrong scaling at 100k: {step[(100000, 1)][0] / step[(100000, 2)][0]:.2f}x from 1 to 2 threads.")


def sph_rows(build, quick):
    print("\n### SPH (bench_sph `matched`, 3 timed 0.005 s sub-steps after the first, one process a row)\n")
    print("| particles | threads | s per sub-step | ns per particle-step | vs ~100k | CG / density its a sub-step | model B/particle | peak RSS MB |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for side, threads in [(22, 2), (39, 1), (39, 2), (46, 2)] + ([] if quick else [(100, 2)]):
        rows += list(bench_json(f"{build}/bench/bench_sph", f"matched/side:{side}/threads:{threads}/", 1).values())
    base = next(b for b in rows if "side:46/" in b["run_name"])["ns_per_particle_step"]
    for b in rows:
        t = re.search(r"threads:(\d+)", b["run_name"]).group(1)
        print(f"| {b['particles']:,.0f} | {t} | {b['s_per_sub_step']:.3f} | {b['ns_per_particle_step']:,.0f} | "
              f"{b['ns_per_particle_step'] / base:.2f} | {b['cg_its']:.1f} / {b['pressure_its']:.1f} | "
              f"{b['B_model']:,.0f} | {b['peak_rss_MB']:.1f} |")
    longer_rows(build, "matchedLonger", ["side:46/"] + ([] if quick else ["side:100/"]))


def longer_rows(build, family, sizes):
    """The same rows over 20 timed sub-steps (0.1 s after the release frame), relative to the first size."""
    print(f"\nThe same over 20 timed sub-steps (0.1 s after the release frame; `{family}`):\n")
    print("| particles | s per sub-step | ns per particle-step | vs ~100k | CG / density its a sub-step |")
    print("|---:|---:|---:|---:|---:|")
    rows = []
    for size in sizes:
        rows += list(bench_json(f"{build}/bench/bench_sph", f"{family}/{size}threads:2/", 1).values())
    base = rows[0]["ns_per_particle_step"]
    for b in rows:
        print(f"| {b['particles']:,.0f} | {b['s_per_sub_step']:.3f} | {b['ns_per_particle_step']:,.0f} | "
              f"{b['ns_per_particle_step'] / base:.2f} | {b['cg_its']:.1f} / {b['pressure_its']:.1f} |")


def sph_wide_rows(build, quick):
    print("\n### SPH at its own spacing, block and tank widened (bench_sph `wide`, 2 threads, one process a row)\n")
    print("| particles | s per sub-step | ns per particle-step | vs ~100k | CG / density its a sub-step | model B/particle | peak RSS MB |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for percent in [41, 130] + ([] if quick else [410]):
        rows += list(bench_json(f"{build}/bench/bench_sph", f"wide/percent:{percent}/threads:2/", 1).values())
    base = next(b for b in rows if "percent:130/" in b["run_name"])["ns_per_particle_step"]
    for b in rows:
        print(f"| {b['particles']:,.0f} | {b['s_per_sub_step']:.3f} | {b['ns_per_particle_step']:,.0f} | "
              f"{b['ns_per_particle_step'] / base:.2f} | {b['cg_its']:.1f} / {b['pressure_its']:.1f} | "
              f"{b['B_model']:,.0f} | {b['peak_rss_MB']:.1f} |")
    longer_rows(build, "wideLonger", ["percent:130/"] + ([] if quick else ["percent:410/"]))


def cli_rows(build, quick):
    molten = f"{build}/molten"
    scene = f"{ROOT}/scenes/benchmarks/sph_dam_break_matched.json"
    with tempfile.TemporaryDirectory() as tmp:
        out = f"{tmp}/sph"
        _, wall, rss = timed([molten, "run", scene, "-o", out, "--threads", "2", "--overwrite"])
        manifest = json.load(open(f"{out}/manifest.json"))
        frames = manifest["frames"]
        simulated = frames[-1]["time"]
        compression = max(f["max_density_error"] for f in frames)
        sub = sum(f["sub_steps"] for f in frames)
        its = [sum(f[k] for f in frames) / sub for k in ("pressure_iterations", "divergence_iterations", "viscosity_iterations")]
        probe = run([molten, "probe", out, "--axis", "x"]).stdout.strip().splitlines()[-1].split()
        n = frames[-1]["particles"]
        print("\n### The matched SPH dam break through the CLI (2 threads)\n")
        print("| wall s per simulated s | peak RSS MB | B per particle | worst compression | front at 0.5 s | sub-steps | density / divergence / CG its a sub-step |")
        print("|---:|---:|---:|---:|---:|---:|---:|")
        print(f"| {wall / simulated:.1f} | {rss / 1e6:.1f} | {rss / n:,.0f} | {100 * compression:.3f} % | "
              f"{float(probe[-1]):.3f} m | {sub} | {its[0]:.2f} / {its[1]:.2f} / {its[2]:.2f} |")
        if quick:
            return
        print("\n### Peak memory at 1M particles through the CLI (2 threads, bytes per particle at 1024 B a kB)\n")
        print("| model | particles | peak RSS MB | B per particle |")
        print("|---|---:|---:|---:|")
        _, _, rss = timed([molten, "run", scene, "-o", f"{tmp}/sph1m", "--threads", "2", "--frames", "1", "--overwrite",
                           "--set", "particle_spacing=0.00975", "--set", "time.fps=200"])
        print(f"| SPH | 1,000,000 | {rss / 1e6:.0f} | {rss / 1e6:,.0f} |")
        _, _, rss = timed([molten, "run", f"{ROOT}/scenes/benchmarks/clavet_dam_break_1m.json", "-o", f"{tmp}/clv1m",
                           "--threads", "2", "--overwrite"])
        print(f"| Clavet | 1,000,000 | {rss / 1e6:.0f} | {rss / 1e6:,.0f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=f"{ROOT}/build")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    print(f"load before: {uptime()}")
    clavet_rows(a.build, a.quick)
    sph_rows(a.build, a.quick)
    sph_wide_rows(a.build, a.quick)
    cli_rows(a.build, a.quick)
    print(f"\nload after: {uptime()}")


if __name__ == "__main__":
    sys.exit(main())
