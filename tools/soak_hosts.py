#!/usr/bin/env python3
"""Chaos soak of a run split over two hosts (not in CI): host b's bridge killed and its link
stalled, run after run, beside random agent faults on host a.

Each run is one simulated minute in real-time mode (200 Hz) of a ring of N robots that never
converges, split over two "hosts" on this machine (each its own iceoryx2 namespace, connected
only by Zenoh over loopback, `insecure = true`): host a has the world and the first half of
the robots, with random faults (kill, stop, nan) among them; host b is a `bridge serve`
daemon with the other half. While it runs, host b's daemon is, at random times:

- killed (SIGKILL) and started again 1 s later: a lost machine that comes back;
- stopped (SIGSTOP) for 1.5 s, then continued: a link that carries nothing for a while (its
  TCP connection stays up; a cut cable that heals looks the same to the bridges).

After each run: the run did not fail; every tick of trajectory.csv has every robot; every
injected agent fault was detected and recovered; hosts.json has one period of silence of
host b per bridge event, each ended (b heard again); nothing of either namespace is left in
/dev/shm or its root once the daemon is stopped. The supervisor's, the world's and the
daemons' resident memory and descriptors are sampled every second. Prints and writes
soak-hosts.json.

    cargo build --release --features zenoh
    tools/soak_hosts.py --minutes 10 --faults-per-minute 6 --host-events-per-minute 4 --robots 32
"""

import argparse
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from soak import (RATE, finish, leftovers, missing_ticks, p50_p99, proc_sample, ring,  # noqa: E402
                  tally_faults, world_of)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def split_ring(n: int, ticks: int, faults: int, seed: int) -> str:
    """soak.ring with its robots split: 1..n/2 on host a (with the world), the rest on b.
    Random faults are drawn among host a's robots (only its supervisor can inject them)."""
    half = n // 2
    text = ring(n, ticks, faults, seed).replace(
        '[random_faults]\n', f'[random_faults]\nrobots = {list(range(1, half + 1))}\n')
    a, b = free_port(), free_port()
    while b == a:
        b = free_port()
    return text + (
        f'[hosts.a]\nendpoint = "tcp/127.0.0.1:{a}"\nworld = true\ninsecure = true\n'
        f'robots = {list(range(1, half + 1))}\n'
        f'[hosts.b]\nendpoint = "tcp/127.0.0.1:{b}"\ninsecure = true\n'
        f'robots = {list(range(half + 1, n + 1))}\nsilence_timeout_s = 10.0\n')


class HostB:
    """Host b's `bridge serve` daemon, in a namespace of its own, restartable."""

    def __init__(self, bridge: Path, config: Path, prefix: str, root: Path, logs: Path):
        self.cmd = [str(bridge), "serve", "--config", str(config), "--host", "b",
                    "--iox-prefix", prefix, "--iox-root", str(root), "--logs", str(logs)]
        self.log = open(logs.parent / "bridge-b.log", "ab")
        self.proc = None
        self.start()

    def start(self):
        self.proc = subprocess.Popen(self.cmd, stdout=self.log, stderr=self.log)

    def kill_and_restart(self, down_s: float):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()
        time.sleep(down_s)
        self.start()

    def stall(self, for_s: float):
        self.proc.send_signal(signal.SIGSTOP)
        time.sleep(for_s)
        self.proc.send_signal(signal.SIGCONT)

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


def schedule(rng: random.Random, count: int, start: float, end: float, gap: float):
    """`count` event times in [start, end], at least `gap` apart (fewer if they do not fit)."""
    times = []
    for _ in range(count * 20):
        if len(times) == count:
            break
        t = rng.uniform(start, end)
        if all(abs(t - u) >= gap for u in times):
            times.append(t)
    return sorted(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--faults-per-minute", type=int, default=6)
    ap.add_argument("--host-events-per-minute", type=int, default=4)
    ap.add_argument("--robots", type=int, default=32)
    ap.add_argument("--out", type=Path, default=Path("runs/soak-hosts"))
    ap.add_argument("--bin", type=Path, default=Path("target/release"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    ticks = RATE * 60
    started = time.monotonic()
    samples = {"supervisor": [], "world": [], "bridge-b": []}
    problems, runs = [], []
    injected = recovered = host_events = silences_seen = cleaned = 0
    detection, recovery, silence_s = [], [], []
    k = 0
    while time.monotonic() - started < args.minutes * 60:
        k += 1
        name = f"run{k:03d}"
        rng = random.Random(5000 + k)
        config = args.out / f"{name}.toml"
        config.write_text(split_ring(args.robots, ticks, args.faults_per_minute, seed=1000 + k))
        # Swarm-shaped namespaces (`sw_<id>_`), so that `supervisor clean` knows them too.
        tag = f"sw_soakh{os.getpid()}x{k}"
        pa, ra = f"{tag}a_", Path(f"/dev/shm/{tag}a")
        pb, rb = f"{tag}b_", Path(f"/dev/shm/{tag}b")
        out = args.out / name
        shutil.rmtree(out, ignore_errors=True)
        (out / "b-logs").mkdir(parents=True)
        host_b = HostB(args.bin / "bridge", config, pb, rb, out / "b-logs")
        cmd = [str(args.bin / "supervisor"), "run", str(config), "--rate", str(RATE), "--out", str(out),
               "--no-record", "--iox-prefix", pa, "--iox-root", str(ra)]
        events = [(t, rng.choice(["kill", "stall"]))
                  for t in schedule(rng, args.host_events_per_minute, 5.0, 50.0, 8.0)]
        print(f"{name}: {args.robots} robots over two hosts, {args.faults_per_minute} agent faults, "
              f"host b: {', '.join(f'{e} at {t:.0f} s' for t, e in events)}", flush=True)
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t0 = time.monotonic()
        done_events = []
        while proc.poll() is None:
            now = time.monotonic() - t0
            if events and now >= events[0][0]:
                _, kind = events.pop(0)
                host_b.kill_and_restart(1.0) if kind == "kill" else host_b.stall(1.5)
                done_events.append(kind)
            for who, pid in (("supervisor", proc.pid), ("world", world_of(proc.pid)), ("bridge-b", host_b.proc.pid)):
                if pid and (s := proc_sample(pid)):
                    samples[who].append((time.monotonic() - started, *s))
            time.sleep(0.25)
        host_b.stop()
        host_events += len(done_events)
        report = json.loads((out / "report.json").read_text())
        if proc.returncode not in (0, 1) or report["outcome"]["verdict"] == "failed":
            problems.append(f"{name}: exit {proc.returncode}, {report['outcome']}")
        n, ok = tally_faults(report, name, problems, detection, recovery)
        injected += n
        recovered += ok
        hosts = json.loads((out / "hosts.json").read_text()) if (out / "hosts.json").exists() else {}
        b = next((h for h in hosts.get("hosts", []) if h.get("name") == "b"), None)
        silences = (b or {}).get("silences", [])
        silences_seen += len(silences)
        for s in silences:
            if s.get("to_s") is None:
                problems.append(f"{name}: a silence of host b never ended: {s}")
            else:
                silence_s.append(s["to_s"] - s["from_s"])
        if len(silences) < len(done_events):
            problems.append(f"{name}: {len(done_events)} bridge events, {len(silences)} silences in hosts.json")
        missing = missing_ticks(out, report["ticks"], args.robots)
        if missing:
            problems.append(f"{name}: {len(missing)} ticks without every robot (first {missing[0]})")
        # Host b's daemon runs each run in a namespace of its own, derived from its base:
        # `<prefix>r<k>_` and `<root>-r<k>`.
        left = leftovers(pa, ra) + leftovers(pb, rb) + [
            str(p) for p in Path("/dev/shm").glob(f"{pb}r*")] + [str(p) for p in rb.parent.glob(f"{rb.name}-r*")]
        if left:
            # What a SIGKILLed daemon could not remove: `supervisor clean` must find it dead.
            subprocess.run([str(args.bin / "supervisor"), "clean"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=120)
            still = [p for p in left if Path(p).exists()]
            cleaned += len(left) - len(still)
            if still:
                problems.append(f"{name}: left behind, and still after supervisor clean: {still[:3]}")
        runs.append({"run": name, "exit": proc.returncode, "ticks": report["ticks"],
                     "verdict": report["outcome"]["verdict"], "agent_faults": n,
                     "host_events": done_events, "silences": len(silences)})
        shutil.rmtree(out / "logs", ignore_errors=True)
    summary = {
        "robots": args.robots, "minutes": round((time.monotonic() - started) / 60, 2), "runs": len(runs),
        "agent_faults_injected": injected, "agent_faults_recovered": recovered,
        "detection_ms": p50_p99(detection),
        "recovery_ms": p50_p99(recovery),
        "host_events": host_events, "host_b_silences": silences_seen,
        "left_by_killed_daemons_removed_by_clean": cleaned,
        "silence_s": p50_p99(silence_s),
        "problems": problems, "per_run": runs,
    }
    return finish(args.out / "soak-hosts.json", summary, samples, ok=not problems and recovered == injected)


if __name__ == "__main__":
    sys.exit(main())
