//! The peer runtimes the benchmark compares iceoryx2 with carry exactly the same lockstep
//! work: a 4-robot formation for 200 ticks gives iceoryx2's trajectory.csv byte for byte
//! over Zenoh pub/sub (Zenoh's defaults and express messages), over Cyclone DDS (Cyclone's
//! defaults and its loopback-only unicast configuration) and over dora-rs (dora's defaults
//! and every message through shared memory), and leaves nothing of the run behind.
//!
//! The Zenoh tests are built only with the `zenoh` feature and the DDS tests only with the
//! `dds` feature (the peer transports are kept out of the default build); a build without
//! one refuses its peer, naming the feature. A build without `dds` records the DDS test as
//! skipped (tools/test lists it, and CI's SWARM_REQUIRE_DDS makes that a failure). The dora
//! tests need the `swarm-dora` binaries (`cargo build --release -p swarm-dora`) and the dora
//! CLI; without them they skip (a failure under `SWARM_REQUIRE_DORA`), and the supervisor
//! refuses dora naming both.

mod common;

use common::skip::{skip, Need};
use common::{ConfigCopy, Sandbox};

/// Four robots in a ring formation that does not converge within 200 ticks: every tick
/// carries real work, and the run ends on its tick limit (exit 1, "timeout").
const RING4: &str = "version = 1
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
fn run_over(transport: &str) -> Sandbox {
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

/// `supervisor bench` of `transports` at 2 agents for 20 ticks, event waits, lockstep only,
/// into `out`, with `extra` arguments.
fn small_bench<'a>(transports: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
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

/// Why this machine cannot run the dora transport (`None`: it can): the `swarm-dora`
/// binaries beside the supervisor, and the dora CLI (`$SWARM_DORA`, else `dora` on PATH).
fn dora_missing() -> Option<String> {
    let dir = std::path::Path::new(env!("CARGO_BIN_EXE_supervisor"))
        .parent()
        .unwrap();
    if !dir.join("dora-world").exists() || !dir.join("dora-agent").exists() {
        return Some("the dora nodes are not built (cargo build --release -p swarm-dora)".into());
    }
    let cli = match std::env::var_os("SWARM_DORA") {
        Some(path) => std::path::PathBuf::from(path).is_file(),
        None => std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
            .any(|d| d.join("dora").is_file()),
    };
    (!cli).then(|| "no dora CLI (pip install dora-rs-cli==1.1.0; SWARM_DORA or PATH)".into())
}

#[test]
fn dora_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    if let Some(why) = dora_missing() {
        return skip(Need::Dora, &why);
    }
    let reference = run_over("iceoryx2");
    let theirs = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert_eq!(common::trajectory(&reference.out).len(), 4 * 200);
    for transport in ["dora", "dora-shm"] {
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

/// A peer case that fails does not end the bench: with a "dora" that exits 1 at once, the
/// dora case is named in failed-cases.txt and under the peer table, the iceoryx2 case after
/// it is still measured, every measured row is in bench.json, and the bench exits 3 naming
/// the failure.
#[test]
fn a_failed_peer_case_is_named_and_the_bench_goes_on() {
    let dir = std::path::Path::new(env!("CARGO_BIN_EXE_supervisor"))
        .parent()
        .unwrap();
    if !dir.join("dora-world").exists() || !dir.join("dora-agent").exists() {
        return skip(
            Need::Dora,
            "the dora nodes are not built (cargo build --release -p swarm-dora)",
        );
    }
    let mut sb = Sandbox::new("peers-failed-case");
    let out = sb.out.to_str().unwrap().to_string();
    let fake = sb.out.with_extension("fake-dora");
    std::fs::write(&fake, "#!/bin/sh\necho 'fake dora: refusing' >&2\nexit 1\n").unwrap();
    std::fs::set_permissions(&fake, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let mut cmd = sb.command(&small_bench(
        "limit,dora,iceoryx2",
        &out,
        &["--repeat", "1"],
    ));
    cmd.env("SWARM_DORA", &fake);
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    let _ = std::fs::remove_file(&fake);
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stderr.contains("1 peer case failed"),
        "{}",
        done.stderr
    );
    let failed = std::fs::read_to_string(sb.out.join("failed-cases.txt")).unwrap();
    assert!(failed.starts_with("dora with 2 agents failed"), "{failed}");
    assert_eq!(failed.lines().count(), 1, "{failed}");
    assert!(
        done.stdout.contains("dora with 2 agents failed"),
        "{}",
        done.stdout
    );
    let text = std::fs::read_to_string(sb.out.join("bench.json")).unwrap();
    let rows: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    let transports: Vec<&str> = rows
        .iter()
        .map(|r| r["transport"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(transports, ["limit", "iceoryx2"], "{text}");
    sb.assert_clean();
}

/// `supervisor bench --transport dora,dora-shm`: three rounds each (the peer table's
/// default), each row naming the peer `dora`, its version and its setting in bench.json
/// and bench.csv, every round's 20 ticks measured, and the peer table giving iceoryx2's
/// ratio to both.
#[test]
fn bench_measures_dora_with_either_setting_naming_peer_version_and_setting() {
    if let Some(why) = dora_missing() {
        return skip(Need::Dora, &why);
    }
    let mut sb = Sandbox::new("peers-bench-dora");
    let out = sb.out.to_str().unwrap().to_string();
    let done = sb.run(&small_bench("iceoryx2,dora,dora-shm", &out, &[]));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let text = std::fs::read_to_string(sb.out.join("bench.json")).unwrap();
    let rows: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    let csv = std::fs::read_to_string(sb.out.join("bench.csv")).unwrap();
    let table = done
        .stdout
        .split("peer runtimes")
        .nth(1)
        .expect("the peer table");
    for (transport, setting) in [("dora", "defaults"), ("dora-shm", "zero-copy-threshold-0")] {
        let of: Vec<&serde_json::Value> = rows
            .iter()
            .filter(|r| r["transport"] == transport && r["recorded"] == false)
            .collect();
        assert_eq!(of.len(), 3, "three rounds by default: {rows:?}");
        for (round, r) in of.iter().enumerate() {
            assert_eq!(r["repeat"], round as u64);
            assert_eq!(r["peer"], "dora");
            assert_eq!(r["peer_version"], "1.1.0");
            assert_eq!(r["setting"], setting);
            assert_eq!(r["ticks"], 20, "{r}");
        }
        let line = csv
            .lines()
            .find(|l| l.starts_with(&format!("{transport},")))
            .unwrap_or_else(|| panic!("a {transport} line in {csv}"));
        assert!(line.ends_with(&format!(",dora,1.1.0,{setting}")), "{line}");
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("{transport} ")))
            .unwrap_or_else(|| panic!("a {transport} row in the peer table: {table}"));
        let ratio: f64 = row
            .split_whitespace()
            .nth(7)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("iceoryx2's ratio in {row:?}"));
        assert!(ratio > 0.0, "{row}");
    }
    sb.assert_clean();
}

/// Without the dora nodes or the dora CLI, a run over dora is refused (exit 2) before
/// anything starts, and the bench names what is missing with how to enable it. A missing
/// CLI is simulated by pointing SWARM_DORA at no file.
#[test]
fn dora_without_its_cli_is_refused_naming_how_to_enable_it() {
    let config = ConfigCopy::write("ring4.toml", RING4);
    let mut sb = Sandbox::new("peers-nodora");
    let mut cmd = sb.command(&["run", config.arg(), "--transport", "dora"]);
    cmd.env("SWARM_DORA", sb.out.join("no-such-dora"));
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    for words in [
        "SWARM_DORA=",
        "cargo build --release -p swarm-dora",
        "dora-rs-cli==1.1.0",
    ] {
        assert!(done.stderr.contains(words), "{words:?} in {}", done.stderr);
    }
    assert!(!sb.out.join("trajectory.csv").exists());
    let out = sb.out.join("bench");
    let mut cmd = sb.command(&[
        "bench",
        "--transport",
        "dora,dora-shm",
        "--out",
        out.to_str().unwrap(),
    ]);
    cmd.env("SWARM_DORA", sb.out.join("no-such-dora"));
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    for peer in ["dora", "dora-shm"] {
        let line = format!("not measured: {peer}: ");
        assert!(
            done.stderr.contains(&line) && done.stderr.contains("dora-rs-cli==1.1.0"),
            "{peer}: {}",
            done.stderr
        );
    }
    sb.assert_clean();
}

#[cfg(feature = "zenoh")]
#[test]
fn zenoh_pubsub_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    assert_same_trajectory_as_iceoryx2(&["zenoh-pubsub", "zenoh-pubsub-express"]);
}

/// The ring over `transports` gives iceoryx2's trajectory.csv byte for byte, and each run
/// leaves nothing behind.
#[cfg(any(feature = "zenoh", feature = "dds"))]
fn assert_same_trajectory_as_iceoryx2(transports: &[&str]) {
    let reference = run_over("iceoryx2");
    let theirs = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert_eq!(common::trajectory(&reference.out).len(), 4 * 200);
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

#[cfg(feature = "dds")]
#[test]
fn dds_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    assert_same_trajectory_as_iceoryx2(&["dds", "dds-lowlatency"]);
}

/// Built without the `dds` feature, the DDS trajectory test above does not exist: this one
/// says so in tools/test's list of skipped tests (and fails under SWARM_REQUIRE_DDS).
#[cfg(not(feature = "dds"))]
#[test]
fn dds_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    common::skip::skip(
        common::skip::Need::Dds,
        "built without the dds feature (the system's Cyclone DDS: sudo apt-get install cyclonedds-dev cyclonedds-tools)",
    );
}

/// `supervisor bench --transport dora,zenoh-pubsub,dds`: the peers this build lacks are
/// named with how to enable them, Zenoh (and DDS, in a build with it) is measured in three
/// rounds (the peer table's default) with its peer, version and setting in bench.json and
/// bench.csv, and the peer table gives iceoryx2's ratio to it.
#[cfg(feature = "zenoh")]
#[test]
fn bench_measures_zenoh_in_three_rounds_and_names_the_peers_it_lacks() {
    let mut sb = Sandbox::new("peers-bench");
    let out = sb.out.to_str().unwrap().to_string();
    // A dora CLI that is not there: the bench names dora as missing on every machine.
    let mut cmd = sb.command(&small_bench(
        "limit,iceoryx2,dora,zenoh-pubsub,dds",
        &out,
        &[],
    ));
    cmd.env("SWARM_DORA", sb.out.join("no-such-dora"));
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let mut lacking = vec![("dora", "dora-rs-cli==1.1.0")];
    if !cfg!(feature = "dds") {
        lacking.push(("dds", "apt-get install cyclonedds-dev"));
    }
    for (peer, how) in lacking {
        let line = format!("not measured: {peer}: ");
        assert!(
            done.stderr.contains(&line) && done.stdout.contains(&line) && done.stderr.contains(how),
            "{peer} named with {how:?}:\n{}\n{}",
            done.stdout,
            done.stderr
        );
    }
    let text = std::fs::read_to_string(sb.out.join("bench.json")).unwrap();
    let rows: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    let csv = std::fs::read_to_string(sb.out.join("bench.csv")).unwrap();
    let zenoh = swarm::transport::zenoh_pubsub::ZENOH_VERSION;
    assert_peer_rows(
        &rows,
        &csv,
        &done.stdout,
        "zenoh-pubsub",
        ("zenoh", zenoh, "defaults"),
    );
    #[cfg(feature = "dds")]
    assert_peer_rows(
        &rows,
        &csv,
        &done.stdout,
        "dds",
        (
            "cyclonedds",
            swarm::transport::dds::CYCLONEDDS_VERSION,
            "defaults",
        ),
    );
    sb.assert_clean();
}

/// `transport` has three rounds of 20 ticks in bench.json, each naming `(peer, version,
/// setting)` as bench.csv's line does too, and a row in the peer table with iceoryx2's ratio
/// to it.
#[cfg(feature = "zenoh")]
fn assert_peer_rows(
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

/// A bench of peers none of which this build has exits 2 naming each, and runs nothing.
#[test]
fn bench_of_only_missing_peers_is_refused_naming_each() {
    let mut sb = Sandbox::new("peers-missing");
    let out = sb.out.to_str().unwrap().to_string();
    let asked = if cfg!(feature = "dds") {
        "dora"
    } else {
        "dora,dds"
    };
    // A dora CLI that is not there: dora is missing on every machine.
    let mut cmd = sb.command(&["bench", "--transport", asked, "--out", &out]);
    cmd.env("SWARM_DORA", sb.out.join("no-such-dora"));
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    for peer in asked.split(',') {
        assert!(
            done.stderr.contains(&format!("not measured: {peer}: ")),
            "{}",
            done.stderr
        );
    }
    assert!(!sb.out.join("bench.json").exists());
}

/// Without the `zenoh` feature, a run or a bench over Zenoh pub/sub is refused (exit 2)
/// naming the feature, before anything starts. Built with the feature, it is listed as
/// ignored, naming the command that runs it.
#[test]
#[cfg_attr(
    feature = "zenoh",
    ignore = "for a build without the zenoh feature: cargo test --release --test peers"
)]
fn a_build_without_zenoh_refuses_its_peer_naming_the_feature() {
    assert_refused_naming_the_feature("zenoh-pubsub", "--features zenoh", "--features zenoh");
}

/// Without the `dds` feature, a run or a bench over Cyclone DDS is refused (exit 2) naming
/// the feature and the packages it needs, before anything starts.
#[test]
#[cfg_attr(
    feature = "dds",
    ignore = "for a build without the dds feature: cargo test --release --test peers"
)]
fn a_build_without_dds_refuses_its_peer_naming_the_feature() {
    assert_refused_naming_the_feature(
        "dds-lowlatency",
        "--features dds",
        "apt-get install cyclonedds-dev cyclonedds-tools",
    );
}

/// `run` and `bench` over `transport` exit 2 with stderr naming `feature` and `how`.
fn assert_refused_naming_the_feature(transport: &str, feature: &str, how: &str) {
    let config = ConfigCopy::write("ring4.toml", RING4);
    let mut sb = Sandbox::new(&format!("peers-no-{transport}"));
    let done = sb.run(&["run", config.arg(), "--transport", transport]);
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stderr.contains(feature) && done.stderr.contains(how),
        "{}",
        done.stderr
    );
    assert!(!sb.out.join("trajectory.csv").exists());
    let out = sb.out.join("bench");
    let done = sb.run(&[
        "bench",
        "--transport",
        transport,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stderr
            .contains(&format!("not measured: {transport}: "))
            && done.stderr.contains(feature)
            && done.stderr.contains(how),
        "{}",
        done.stderr
    );
    sb.assert_clean();
}
