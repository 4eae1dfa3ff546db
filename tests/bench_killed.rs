//! A benchmark SIGKILLed while it measures the floor leaves only what `supervisor clean`
//! removes: the floor's tick-sync file is named as a file of the case's namespace. (It was
//! named `floor-ticksync`, which `clean` refused as not the namespace's own, so the root
//! stayed behind for good.) A benchmark sent SIGTERM stops as a whole, keeping the cases it
//! finished. (It ended only the running case and went on with the next.)

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::procs::{alive, collect_descendants, Stat};
use common::{namespace_files, Finished, Proc, Sandbox};

/// `supervisor clean`, failing the test when it takes more than a minute.
fn clean() -> Finished {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
    cmd.arg("clean");
    Proc::spawn("supervisor clean", cmd).wait(Duration::from_secs(60))
}

#[test]
fn a_bench_killed_during_the_floor_leaves_only_what_clean_removes() {
    let mut sb = Sandbox::new("bench-killed");
    let out = sb.out.to_str().unwrap().to_string();
    sb.spawn(&[
        "bench",
        "--agents",
        "4",
        "--ticks",
        "1000000000",
        "--transport",
        "limit",
        "--no-realtime",
        "--no-payload",
        "--out",
        &out,
    ]);
    let start = Instant::now();
    let sync_file = loop {
        let found = namespace_files(&sb.prefix, &sb.root)
            .into_iter()
            .filter(|p| p.is_dir())
            .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
            .map(|e| e.path())
            .find(|p| p.to_string_lossy().ends_with("ticksync"));
        if let Some(f) = found {
            break f;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the floor never created its tick-sync file"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // Everything of the bench dies at once: the supervisor, the floor's leader and its
    // followers, none of which gets to remove anything. The supervisor is stopped first:
    // it would otherwise see the floor die and remove the case's root before its own kill.
    sb.child().signal(libc::SIGSTOP);
    let pid = sb.child().pid();
    let mut procs: Vec<(i32, String, Stat)> = Vec::new();
    collect_descendants(pid, &mut procs);
    assert!(
        procs.iter().any(|p| p.1 == "floor"),
        "the floor runs: {procs:?}"
    );
    for p in &procs {
        // SAFETY: kill(2) on processes this test's supervisor started, found by parent.
        unsafe {
            libc::kill(p.0, libc::SIGKILL);
        }
    }
    sb.child().kill();
    while procs.iter().any(|p| alive(p.0, p.2.start, pid)) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the floor outlived the kill"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(sync_file.exists(), "the kill left the floor's file behind");
    let name = sync_file
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert!(
        name.starts_with(&sb.prefix),
        "{name} is named as a file of the bench's namespace"
    );

    let done = clean();
    assert_eq!(done.code, 0, "{}{}", done.stdout, done.stderr);
    assert!(
        done.stdout
            .lines()
            .any(|l| l.starts_with(&format!("removed {}", sb.prefix))),
        "clean removed the floor's namespace:\n{}",
        done.stdout
    );
    sb.assert_clean();
}

#[test]
fn a_bench_sent_sigterm_stops_after_its_running_case_and_keeps_the_finished_ones() {
    let mut sb = Sandbox::new("bench-stopped");
    let out = sb.out.to_str().unwrap().to_string();
    // A floor case, then an iceoryx2 case (seconds long: the signal comes within
    // milliseconds of its agents' start), then a Unix-socket case that must never start.
    sb.spawn(&[
        "bench",
        "--agents",
        "2",
        "--ticks",
        "100000",
        "--transport",
        "limit,iceoryx2,uds",
        "--no-realtime",
        "--no-payload",
        "--out",
        &out,
    ]);
    let pid = sb.child().pid();
    let start = Instant::now();
    let iceoryx2_case = sb.out.join("cases").join("iceoryx2-event-ring-2");
    loop {
        let mut procs = Vec::new();
        collect_descendants(pid, &mut procs);
        if iceoryx2_case.exists() && procs.iter().any(|p| p.1 == "agent") {
            break;
        }
        assert!(
            sb.child().running() && start.elapsed() < Duration::from_secs(60),
            "the iceoryx2 case never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    sb.child().signal(libc::SIGTERM);
    let done = sb.wait(Duration::from_secs(60));
    assert_eq!(done.code, 3, "{}{}", done.stdout, done.stderr);
    assert!(
        done.stderr.contains("interrupted") && done.stderr.contains("1 case measured"),
        "the error says what was kept:\n{}",
        done.stderr
    );
    let text = std::fs::read_to_string(sb.out.join("bench.json")).expect("bench.json");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    let transports: Vec<&str> = rows
        .iter()
        .map(|r| r["transport"].as_str().unwrap())
        .collect();
    assert_eq!(transports, ["limit"], "only the finished case is a row");
    assert!(
        !sb.out.join("cases").join("uds-event-ring-2").exists(),
        "the case after the signal never started"
    );
    let mut procs = Vec::new();
    collect_descendants(pid, &mut procs);
    assert!(procs.is_empty(), "processes left: {procs:?}");
    sb.assert_clean();
}
