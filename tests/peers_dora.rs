//! dora-rs as a peer runtime of the benchmark carries exactly the same lockstep work: a
//! 4-robot formation for 200 ticks gives iceoryx2's trajectory.csv byte for byte with dora's
//! defaults and with every message through shared memory, and leaves nothing of the run
//! behind; the bench measures both settings, a failed dora case is named while the bench
//! goes on, and a machine without dora is told how to get it.
//!
//! The tests need the `swarm-dora` binaries (`cargo build --release -p swarm-dora`) and the
//! dora CLI (`$SWARM_DORA`, else `dora` on PATH); without them they skip (a failure under
//! `SWARM_REQUIRE_DORA`), and the supervisor refuses dora naming both. The other peer
//! runtimes' tests are in tests/peers.rs.

mod common;

use common::peers::{
    assert_not_run_at, assert_peer_rows, assert_same_trajectory_as_iceoryx2, bench_rows, run_over,
    run_with_dora_cli, run_without_dora, small_bench, RING4,
};
use common::skip::{skip, Need};
use common::{ConfigCopy, Sandbox};

/// The reason the `swarm-dora` binaries are not beside the supervisor (`None`: they are).
fn dora_nodes_missing() -> Option<String> {
    let dir = std::path::Path::new(env!("CARGO_BIN_EXE_supervisor"))
        .parent()
        .unwrap();
    (!dir.join("dora-world").exists() || !dir.join("dora-agent").exists())
        .then(|| "the dora nodes are not built (cargo build --release -p swarm-dora)".into())
}

/// Why this machine cannot run the dora transport (`None`: it can): the `swarm-dora`
/// binaries beside the supervisor, and the dora CLI (`$SWARM_DORA`, else `dora` on PATH).
fn dora_missing() -> Option<String> {
    if let Some(why) = dora_nodes_missing() {
        return Some(why);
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
    assert_same_trajectory_as_iceoryx2(&["dora", "dora-shm"]);
}

/// `dora run`'s daemon and nodes open their Zenoh sessions (one per node in dora 1.1) from
/// the run's one-machine configuration: no listener, no multicast scouting. With dora's
/// default scouting every node dialled every other, and 65 of them never started.
#[test]
fn dora_nodes_neither_listen_nor_scout_on_zenoh() {
    if let Some(why) = dora_missing() {
        return skip(Need::Dora, &why);
    }
    let sb = run_over("dora");
    let config = std::fs::read_to_string(sb.out.join("dora/zenoh.json5")).unwrap();
    assert!(config.contains("multicast: { enabled: false }"), "{config}");
    let log = std::fs::read_to_string(sb.out.join("logs/dora.log")).unwrap();
    for scouting in [
        "Zenoh can be reached at",
        "Scouting delay elapsed",
        "scouted peer",
    ] {
        assert!(!log.contains(scouting), "{scouting:?} in {log}");
    }
    sb.assert_clean();
}

/// A peer case that fails does not end the bench: with a "dora" that exits 1 at once, the
/// dora case is named in failed-cases.txt and under the peer table, the iceoryx2 case after
/// it is still measured, every measured row is in bench.json, and the bench exits 3 naming
/// the failure.
#[test]
fn a_failed_peer_case_is_named_and_the_bench_goes_on() {
    if let Some(why) = dora_nodes_missing() {
        return skip(Need::Dora, &why);
    }
    let mut sb = Sandbox::new("peers-failed-case");
    let out = sb.out.to_str().unwrap().to_string();
    let fake = sb.out.with_extension("fake-dora");
    std::fs::write(&fake, "#!/bin/sh\necho 'fake dora: refusing' >&2\nexit 1\n").unwrap();
    std::fs::set_permissions(&fake, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let args = small_bench("limit,dora,iceoryx2", &out, &["--repeat", "1"]);
    let done = run_with_dora_cli(&mut sb, &args, &fake);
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
    let (rows, _) = bench_rows(&sb.out);
    let transports: Vec<&str> = rows
        .iter()
        .map(|r| r["transport"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(transports, ["limit", "iceoryx2"], "{rows:?}");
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
    let (rows, csv) = bench_rows(&sb.out);
    for (transport, setting) in [("dora", "defaults"), ("dora-shm", "zero-copy-threshold-0")] {
        let named = ("dora", "1.1.0", setting);
        assert_peer_rows(&rows, &csv, &done.stdout, transport, named);
    }
    sb.assert_clean();
}

/// Above 64 agents the bench does not start dora (with 256 robots `dora run` could not
/// spawn its nodes): the peer table says so with the reason, nothing is counted as failed,
/// and the bench exits 0 with the floor's row measured.
#[test]
fn bench_says_why_it_does_not_run_dora_above_64_agents() {
    if let Some(why) = dora_missing() {
        return skip(Need::Dora, &why);
    }
    assert_not_run_at("dora", 65, 64, "Argument list too long");
}

/// Without the dora nodes or the dora CLI, a run over dora is refused (exit 2) before
/// anything starts, and the bench names what is missing with how to enable it. A missing
/// CLI is simulated by pointing SWARM_DORA at no file.
#[test]
fn dora_without_its_cli_is_refused_naming_how_to_enable_it() {
    let config = ConfigCopy::write("ring4.toml", RING4);
    let mut sb = Sandbox::new("peers-nodora");
    let done = run_without_dora(&mut sb, &["run", config.arg(), "--transport", "dora"]);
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
    let args = [
        "bench",
        "--transport",
        "dora,dora-shm",
        "--out",
        out.to_str().unwrap(),
    ];
    let done = run_without_dora(&mut sb, &args);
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
