//! Fixtures of the peer-runtime tests (tests/peers.rs, tests/peers_dora.rs): the 4-robot
//! ring every peer must carry byte for byte as iceoryx2 does, a run of it over a transport,
//! a small bench's arguments, a run with the dora CLI pointed elsewhere, and the checks of
//! a peer's rows in bench.json, bench.csv and the peer table.

use std::path::Path;
use std::time::Duration;

use super::{ConfigCopy, Finished, Sandbox};

/// Four robots in a ring formation that does not converge within 200 ticks: every tick
/// carries real work, and the run ends on its tick limit (exit 1, "timeout").
pub const RING4: &str = "version = 1
description = \"four robots, 200 ticks\"
[run]
dt = 0.001
max_ticks = 200
[repulsive]
k_r = 1e-6
d = 0.01
[convergence]
tolerance = 1e-300
speed_tolerance = 1e-300
hold_time = 1.0
[formation]
robot_radius = 0.01
gain = 1.0
[[formation.robots]]
id = 1
start = [0.8, 0.0]
[[formation.robots]]
id = 2
start = [0.0, 0.8]
[[formation.robots]]
id = 3
start = [-0.8, 0.0]
[[formation.robots]]
id = 4
start = [0.0, -0.8]
[[formation.edges]]
robots = [1, 2]
offset = [0.4, -0.4]
[[formation.edges]]
robots = [2, 3]
offset = [0.4, 0.4]
[[formation.edges]]
robots = [3, 4]
offset = [-0.4, 0.4]
";

/// Runs the ring over `transport`; returns its sandbox once the run has ended on its tick
/// limit with every agent exiting 0 (over dora: `dora run`, which exits 0 only when every
/// node did) and nothing refused.
pub fn run_over(transport: &str) -> Sandbox {
    let config = ConfigCopy::write("ring4.toml", RING4);
    let mut sb = Sandbox::new(&format!("peers-{transport}"));
    let done = sb.run(&["run", config.arg(), "--no-record", "--transport", transport]);
    assert_eq!(
        done.code, 1,
        "{transport}: {}\n{}",
        done.stdout, done.stderr
    );
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "timeout", "{report:#}");
    assert_eq!(
        report["transport"],
        format!("{transport}, event wait"),
        "{report:#}"
    );
    if transport.starts_with("dora") {
        assert_eq!(
            report["world_exit"], "exit status: 0",
            "{transport}: {report:#}"
        );
        let log = std::fs::read_to_string(sb.out.join("logs/dora.log")).unwrap();
        assert!(!log.contains("agent failed"), "{transport}: {log}");
    } else {
        for agent in report["agents"].as_array().unwrap() {
            assert_eq!(agent["exit"], "exit status: 0", "{transport}: {agent}");
        }
    }
    sb
}

/// The ring over each of `transports` gives iceoryx2's trajectory.csv byte for byte (800
/// rows), and each run leaves nothing behind.
pub fn assert_same_trajectory_as_iceoryx2(transports: &[&str]) {
    let reference = run_over("iceoryx2");
    let theirs = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert_eq!(super::trajectory(&reference.out).len(), 4 * 200);
    for transport in transports {
        let sb = run_over(transport);
        let ours = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
        assert!(
            ours == theirs,
            "{transport}'s trajectory differs from iceoryx2's ({} bytes against {})",
            ours.len(),
            theirs.len()
        );
        sb.assert_clean();
    }
    reference.assert_clean();
}

/// `supervisor bench` of `transports` at 2 agents for 20 ticks, event waits, lockstep only,
/// into `out`, with `extra` arguments.
pub fn small_bench<'a>(transports: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "bench",
        "--transport",
        transports,
        "--agents",
        "2",
        "--ticks",
        "20",
        "--wait",
        "event",
        "--no-realtime",
        "--no-payload",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    args
}

/// Runs `supervisor <args…>` in `sb` to the end (at most five minutes) with the dora CLI
/// at `cli` (`SWARM_DORA`).
pub fn run_with_dora_cli(sb: &mut Sandbox, args: &[&str], cli: &Path) -> Finished {
    let mut cmd = sb.command(args);
    cmd.env("SWARM_DORA", cli);
    sb.spawn_command(cmd);
    sb.wait(Duration::from_secs(300))
}

/// Runs `supervisor <args…>` in `sb` to the end with `SWARM_DORA` naming no file: dora is
/// missing on every machine.
pub fn run_without_dora(sb: &mut Sandbox, args: &[&str]) -> Finished {
    let nowhere = sb.out.join("no-such-dora");
    run_with_dora_cli(sb, args, &nowhere)
}

/// `transport` has three rounds of 20 ticks in bench.json, each naming `(peer, version,
/// setting)` as bench.csv's line does too, and a row in the peer table of `stdout` with
/// iceoryx2's ratio to it.
pub fn assert_peer_rows(
    rows: &[serde_json::Value],
    csv: &str,
    stdout: &str,
    transport: &str,
    (peer, version, setting): (&str, &str, &str),
) {
    let of: Vec<&serde_json::Value> = rows
        .iter()
        .filter(|r| r["transport"] == transport && r["recorded"] == false)
        .collect();
    assert_eq!(of.len(), 3, "three rounds by default: {rows:?}");
    for (round, r) in of.iter().enumerate() {
        assert_eq!(r["repeat"], round as u64);
        assert_eq!(r["peer"], peer);
        assert_eq!(r["peer_version"], version);
        assert_eq!(r["setting"], setting);
        assert_eq!(r["ticks"], 20, "{r}");
    }
    let line = csv
        .lines()
        .find(|l| l.starts_with(&format!("{transport},")))
        .unwrap_or_else(|| panic!("a {transport} line in {csv}"));
    assert!(
        line.ends_with(&format!(",{peer},{version},{setting}")),
        "{line}"
    );
    let table = stdout
        .split("peer runtimes")
        .nth(1)
        .expect("the peer table");
    let peer_row = table
        .lines()
        .find(|l| l.starts_with(&format!("{transport} ")))
        .unwrap_or_else(|| panic!("a {transport} row in the peer table: {table}"));
    let ratio: f64 = peer_row
        .split_whitespace()
        .nth(7)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("iceoryx2's ratio in {peer_row:?}"));
    assert!(ratio > 0.0, "{peer_row}");
}

/// The rows of the bench written to `out`: bench.json parsed, and bench.csv.
pub fn bench_rows(out: &Path) -> (Vec<serde_json::Value>, String) {
    let text = std::fs::read_to_string(out.join("bench.json")).unwrap();
    let rows = serde_json::from_str(&text).unwrap_or_else(|e| panic!("bench.json: {e}: {text}"));
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    (rows, csv)
}

/// `supervisor bench --transport limit,PEER --agents N` (one round) does not start `peer`
/// at `n` agents: the peer table says `not measured: PEER with N agents: not run above
/// LIMIT agents…` with `why` in it, nothing is counted as failed, and the bench exits 0
/// with only the floor's row.
pub fn assert_not_run_at(peer: &str, n: usize, limit: usize, why: &str) {
    let mut sb = Sandbox::new(&format!("peers-{peer}-size"));
    let out = sb.out.to_str().unwrap().to_string();
    let transports = format!("limit,{peer}");
    let agents = n.to_string();
    let mut args = small_bench(&transports, &out, &["--repeat", "1"]);
    let at = args.iter().position(|a| *a == "--agents").unwrap() + 1;
    args[at] = &agents;
    let done = sb.run(&args);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let note = format!("not measured: {peer} with {n} agents: not run above {limit} agents");
    assert!(done.stdout.contains(&note), "{note:?} in {}", done.stdout);
    assert!(done.stdout.contains(why), "{why:?} in {}", done.stdout);
    assert!(!sb.out.join("failed-cases.txt").exists());
    let (rows, _) = bench_rows(&sb.out);
    let measured: Vec<&str> = rows
        .iter()
        .map(|r| r["transport"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(measured, ["limit"], "{rows:?}");
    sb.assert_clean();
}
