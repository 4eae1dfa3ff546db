//! The peer runtimes the benchmark compares iceoryx2 with carry exactly the same lockstep
//! work: a 4-robot formation for 200 ticks gives iceoryx2's trajectory.csv byte for byte
//! over Zenoh pub/sub (Zenoh's defaults and express messages) and over Cyclone DDS
//! (Cyclone's defaults and its loopback-only unicast configuration), and leaves nothing of
//! the run behind. dora-rs has its own file, tests/peers_dora.rs.
//!
//! The Zenoh tests are built only with the `zenoh` feature and the DDS tests only with the
//! `dds` feature (the peer transports are kept out of the default build); a build without
//! one refuses its peer, naming the feature. A build without `dds` records the DDS test as
//! skipped (tools/test lists it, and CI's SWARM_REQUIRE_DDS makes that a failure).

mod common;

#[cfg(any(feature = "zenoh", feature = "dds"))]
use common::peers::assert_same_trajectory_as_iceoryx2;
#[cfg(feature = "zenoh")]
use common::peers::{assert_peer_rows, bench_rows, small_bench};
use common::peers::{run_without_dora, RING4};
use common::{ConfigCopy, Sandbox};

#[cfg(feature = "zenoh")]
#[test]
fn zenoh_pubsub_gives_the_iceoryx2_trajectory_byte_for_byte_with_each_setting() {
    let mut transports = vec!["zenoh-pubsub", "zenoh-pubsub-express"];
    if cfg!(feature = "zenoh-shm") {
        transports.push("zenoh-pubsub-shm");
    }
    assert_same_trajectory_as_iceoryx2(&transports);
}

#[cfg(feature = "dds")]
#[test]
fn dds_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    assert_same_trajectory_as_iceoryx2(&["dds", "dds-lowlatency"]);
}

/// Above 32 agents per core the bench does not start Cyclone DDS (its all-to-all discovery
/// took 90 s of the 120 s connect limit for 65 processes on two cores): the peer table says
/// so with the reason, nothing is counted as failed, and the bench exits 0 with the floor's
/// row measured.
#[cfg(feature = "dds")]
#[test]
fn bench_says_why_it_does_not_run_dds_above_its_size() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let limit = 32 * cores;
    common::peers::assert_not_run_at("dds", limit + 1, limit, "connect limit");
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
    let asked = if cfg!(feature = "zenoh-shm") {
        "limit,iceoryx2,dora,zenoh-pubsub,zenoh-pubsub-shm,dds"
    } else {
        "limit,iceoryx2,dora,zenoh-pubsub,dds"
    };
    let args = small_bench(asked, &out, &[]);
    let done = run_without_dora(&mut sb, &args);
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
    let (rows, csv) = bench_rows(&sb.out);
    let zenoh = swarm::transport::zenoh_pubsub::ZENOH_VERSION;
    assert_peer_rows(
        &rows,
        &csv,
        &done.stdout,
        "zenoh-pubsub",
        ("zenoh", zenoh, "defaults"),
    );
    #[cfg(feature = "zenoh-shm")]
    assert_peer_rows(
        &rows,
        &csv,
        &done.stdout,
        "zenoh-pubsub-shm",
        ("zenoh", zenoh, "shared-memory"),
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
    let done = run_without_dora(&mut sb, &["bench", "--transport", asked, "--out", &out]);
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

/// Without the `zenoh-shm` feature, a run or a bench over Zenoh's shared memory is refused
/// (exit 2) naming the feature, before anything starts.
#[test]
#[cfg_attr(
    feature = "zenoh-shm",
    ignore = "for a build without the zenoh-shm feature: cargo test --release --test peers"
)]
fn a_build_without_zenoh_shm_refuses_its_peer_naming_the_feature() {
    assert_refused_naming_the_feature(
        "zenoh-pubsub-shm",
        "--features zenoh-shm",
        "--features zenoh-shm",
    );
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
