#!/usr/bin/env python3
"""Chaos soak (not in CI): a swarm under random faults for minutes, run after run.

Each run is one simulated minute in real-time mode (200 Hz) of a ring of N robots that never
converges (so it lasts the minute), with F random faults (kill, stop, nan) drawn from a seed of
its own and restarts on. While it runs, the supervisor's and the world's resident memory and
open descriptors are sampled every second. After it: every tick of trajectory.csv is there
for every robot, every fault was detected and recovered, nothing of its namespace is left in
/dev/shm or its root. Prints and writes (soak.json) the figures.

    tools/soak.py --minutes 10 --faults-per-minute 10 --robots 64
"""

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

RATE = 200


def ring(n: int, ticks: int, faults: int, seed: int) -> str:
    """A ring formation of n robots that does not converge within `ticks`."""
    s = (f'version = 1\ndescription = "soak: ring of {n}"\n[run]\ndt = 0.001\nmax_ticks = {ticks}\n'
         'deadline_ms = 25\n'
         '[repulsive]\nk_r = 1e-6\nd = 0.01\n[convergence]\ntolerance = 1e-300\n'
         'speed_tolerance = 1e-300\nhold_time = 1.0\n'
         '[restart]\npolicy = "on-failure"\nmax_restarts = 100\nhang_ticks = 20\nreset_after_s = 1.0\n'
         'backoff = { initial_ms = 20, factor = 2.0, cap_ms = 500 }\n'
         f'[random_faults]\nseed = {seed}\ncount = {faults}\nkinds = ["kill", "stop", "nan"]\n'
         f'ticks = [{RATE}, {ticks - 2 * RATE}]\n'
         f'[formation]\nrobot_radius = 0.01\ngain = 1.0\n')
    r = n * 0.2
    at = lambda k, rr, ph: (rr * math.cos(2 * math.pi * k / n + ph), rr * math.sin(2 * math.pi * k / n + ph))
    for k in range(n):
        x, y = at(k, r, 0.0)
        s += f"[[formation.robots]]\nid = {k + 1}\nstart = [{x!r}, {y!r}]\n"
    for k in range(n):
        j = (k + 1) % n
        (ax, ay), (bx, by) = at(k, r * 0.5, 0.3), at(j, r * 0.5, 0.3)
        s += f"[[formation.edges]]\nrobots = [{k + 1}, {j + 1}]\noffset = [{ax - bx!r}, {ay - by!r}]\n"
    return s


def proc_sample(pid: int):
    """(RSS kB, open descriptors) of a live process, or None."""
    try:
        rss = next(int(l.split()[1]) for l in open(f"/proc/{pid}/status") if l.startswith("VmRSS:"))
        return rss, len(os.listdir(f"/proc/{pid}/fd"))
    except (OSError, StopIteration):
        return None


def world_of(pid: int):
    """The world process among the supervisor's children."""
    try:
        children = open(f"/proc/{pid}/task/{pid}/children").read().split()
    except OSError:
        return None
    for c in children:
        try:
            if open(f"/proc/{c}/comm").read().strip() == "world":
                return int(c)
        except OSError:
            pass
    return None


def pct(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def tally_faults(report, name, problems, detection, recovery):
    """Counts a run's injected faults; returns (injected, recovered). Unrecovered ones go to
    `problems`, detection and recovery times to their lists."""
    faults = report.get("faults", [])
    recovered = 0
    for f in faults:
        if f["result"] == "recovered":
            recovered += 1
        else:
            problems.append(f"{name}: {f['fault']}: {f['result']}")
        if f.get("detection_ms") is not None:
            detection.append(f["detection_ms"])
        if f.get("recovery_ms") is not None:
            recovery.append(f["recovery_ms"])
    return len(faults), recovered


def missing_ticks(out: Path, ticks: int, robots: int):
    """Ticks of the run in `out` whose rows in trajectory.csv are not one per robot."""
    counts = {}
    with open(out / "trajectory.csv") as t:
        next(t)
        for line in t:
            tick = int(line.split(",", 1)[0])
            counts[tick] = counts.get(tick, 0) + 1
    return [t for t in range(ticks) if counts.get(t) != robots]


def leftovers(prefix: str, root: Path):
    """What of a namespace is still in /dev/shm, and its root if it is still there."""
    return [p for p in os.listdir("/dev/shm") if p.startswith(prefix)] + ([str(root)] if root.exists() else [])


def p50_p99(values):
    return {"p50": pct(values, 0.5), "p99": pct(values, 0.99)}


def finish(path: Path, summary, samples, ok: bool) -> int:
    """Adds the processes' resources to `summary`, writes it to `path`, prints it without
    the per-run list, and returns the exit code (1 unless `ok`)."""
    summary.update(resources(samples))
    path.write_text(json.dumps(summary, indent=2))
    print(json.dumps({k: v for k, v in summary.items() if k != "per_run"}, indent=2))
    return 0 if ok else 1


def resources(samples):
    """Per process: RSS and descriptors at the first sample from 3 s on (the processes are
    up), at the last, and their maxima."""
    figures = {}
    for who, s in samples.items():
        s = [x for x in s if x[0] >= 3.0]
        if s:
            figures[who] = {"rss_kb_start": s[0][1], "rss_kb_end": s[-1][1], "rss_kb_max": max(x[1] for x in s),
                            "fds_start": s[0][2], "fds_end": s[-1][2], "fds_max": max(x[2] for x in s)}
    return figures


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--faults-per-minute", type=int, default=10)
    ap.add_argument("--robots", type=int, default=64)
    ap.add_argument("--out", type=Path, default=Path("runs/soak"))
    ap.add_argument("--supervisor", type=Path, default=Path("target/release/supervisor"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    ticks = RATE * 60
    started = time.monotonic()
    samples = {"supervisor": [], "world": []}
    runs, problems = [], []
    detection, recovery = [], []
    injected = recovered = 0
    k = 0
    while time.monotonic() - started < args.minutes * 60:
        k += 1
        name = f"run{k:03d}"
        config = args.out / f"{name}.toml"
        config.write_text(ring(args.robots, ticks, args.faults_per_minute, seed=1000 + k))
        # A swarm-shaped namespace (`sw_<id>_`), so that `supervisor clean` knows it too.
        prefix, root = f"sw_soak{os.getpid()}x{k}_", Path(f"/dev/shm/sw_soak{os.getpid()}x{k}")
        out = args.out / name
        shutil.rmtree(out, ignore_errors=True)
        cmd = [str(args.supervisor), "run", str(config), "--rate", str(RATE), "--out", str(out),
               "--no-record", "--iox-prefix", prefix, "--iox-root", str(root)]
        print(f"{name}: {args.robots} robots, {args.faults_per_minute} faults, one minute…", flush=True)
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        while proc.poll() is None:
            s = proc_sample(proc.pid)
            if s:
                samples["supervisor"].append((time.monotonic() - started, *s))
            w = world_of(proc.pid)
            if w and (s := proc_sample(w)):
                samples["world"].append((time.monotonic() - started, *s))
            time.sleep(1.0)
        report = json.loads((out / "report.json").read_text())
        n, ok = tally_faults(report, name, problems, detection, recovery)
        injected += n
        recovered += ok
        n_ticks = report["ticks"]
        missing = missing_ticks(out, n_ticks, args.robots)
        if missing:
            problems.append(f"{name}: {len(missing)} ticks without every robot (first {missing[0]})")
        left = leftovers(prefix, root)
        if left:
            problems.append(f"{name}: left behind {left[:3]}")
        runs.append({"run": name, "exit": proc.returncode, "ticks": n_ticks, "verdict": report["outcome"]["verdict"],
                     "faults": n})
        shutil.rmtree(out / "logs", ignore_errors=True)
    summary = {
        "robots": args.robots, "minutes": round((time.monotonic() - started) / 60, 2), "runs": len(runs),
        "faults_injected": injected, "faults_recovered": recovered,
        "detection_ms": p50_p99(detection),
        "recovery_ms": p50_p99(recovery),
        "problems": problems, "per_run": runs,
    }
    return finish(args.out / "soak.json", summary, samples, ok=not problems and recovered == injected)


if __name__ == "__main__":
    sys.exit(main())
