//! What is left of a run's recording when its end goes wrong:
//! - a derived file (here `report.html`) that cannot be written leaves `run.mcap`,
//!   `report.json` and `trajectory.csv` complete, and the error names the file and says so
//!   (it was written last-but-one, before `run.mcap` was closed, which a replay then refused);
//! - a SIGKILLed supervisor's `run.mcap` replays to verdict `incomplete` with every tick of
//!   its complete chunks, the first rows of the same config's complete run (it was refused
//!   whole: `Chunk ended in the middle of a record`);
//! - a replay whose standard output is closed before it prints (`supervisor replay … | head
//!   -1`) ends as `cat` would, without a panic, with every file written.

mod common;

use std::process::Output;
use std::time::{Duration, Instant};

use common::procs::{alive, collect_descendants, Stat};
use common::runs::{held, wait_until_ticking};
use common::{config, Sandbox};

/// `supervisor replay RECORDING --out OUT` through `sb`.
fn replay(sb: &Sandbox, recording: &std::path::Path, out: &std::path::Path) -> Output {
    sb.command(&[
        "replay",
        recording.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output()
    .unwrap()
}

#[test]
fn a_derived_file_that_cannot_be_written_leaves_the_recording_whole() {
    let mut sb = Sandbox::new("derived-fails");
    // report.html cannot be created where a directory of that name is.
    std::fs::create_dir_all(sb.out.join("report.html")).unwrap();
    let path = config("paper-fig2-d-large.toml");
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    let html = sb.out.join("report.html");
    assert!(
        done.stderr.contains(&html.display().to_string())
            && done.stderr.contains("the recording is intact"),
        "the error names the file and says the recording is intact:\n{}",
        done.stderr
    );
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let out = sb.out.join("replay");
    let replayed = replay(&sb, &sb.out.join("run.mcap"), &out);
    let stdout = String::from_utf8_lossy(&replayed.stdout);
    assert_eq!(
        replayed.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&replayed.stderr)
    );
    assert!(stdout.contains("judged again from the states"), "{stdout}");
    assert!(
        std::fs::read(out.join("trajectory.csv")).unwrap()
            == std::fs::read(sb.out.join("trajectory.csv")).unwrap(),
        "run.mcap rebuilds the run's trajectory.csv"
    );
    sb.assert_clean();
}

#[test]
fn a_sigkilled_runs_recording_replays_to_incomplete_with_its_complete_chunks() {
    // Fig. 2 (right) held 150 s at its target: about 31,000 ticks, killed after about 5,000.
    let cfg = held("paper-fig2-d-large.toml", 150.0, 100_000);
    let mut reference = Sandbox::new("killed-reference");
    let done = reference.run(&["simulate", cfg.arg(), "--no-record"]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let whole = std::fs::read(reference.out.join("trajectory.csv")).unwrap();

    let mut sb = Sandbox::new("killed-record");
    sb.spawn(&["run", cfg.arg()]);
    wait_until_ticking(&mut sb, 2 * 1024 * 1024);
    let pid = sb.child().pid();
    let mut run: Vec<(i32, String, Stat)> = Vec::new();
    collect_descendants(pid, &mut run);
    sb.child().kill();
    // Its world and agents die with it (PDEATHSIG); the sandbox then removes its files.
    let start = Instant::now();
    while run.iter().any(|r| alive(r.0, r.2.start, pid)) {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the run's processes outlived the supervisor"
        );
        std::thread::sleep(Duration::from_millis(10));
    }

    let out = sb.out.join("replay");
    let replayed = replay(&sb, &sb.out.join("run.mcap"), &out);
    let stdout = String::from_utf8_lossy(&replayed.stdout);
    let stderr = String::from_utf8_lossy(&replayed.stderr);
    assert_eq!(replayed.status.code(), Some(3), "{stdout}\n{stderr}");
    let text = std::fs::read_to_string(out.join("report.json")).expect("report.json");
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(report["outcome"]["verdict"], "incomplete");
    let ticks = report["ticks"].as_u64().unwrap();
    assert!(ticks > 0, "the complete chunks hold ticks: {stdout}");
    assert!(
        stdout.contains("verdict incomplete") && stdout.contains(&format!("{ticks} ticks")),
        "the replay says incomplete and how many ticks:\n{stdout}"
    );
    let rebuilt = std::fs::read(out.join("trajectory.csv")).unwrap();
    let rows = rebuilt.iter().filter(|&&b| b == b'\n').count() as u64 - 1;
    assert_eq!(rows, ticks * 4, "one row per robot per recovered tick");
    assert!(
        whole.starts_with(&rebuilt),
        "the rebuilt trajectory is the first {rows} rows of the complete run's"
    );

    // The killed run's lock went with it: its directory can be written again.
    let again = sb.run(&["simulate", cfg.arg(), "--no-record"]);
    assert_eq!(again.code, 0, "{}\n{}", again.stdout, again.stderr);
}

#[test]
fn a_replay_into_a_closed_pipe_writes_every_file_and_does_not_panic() {
    let mut sb = Sandbox::new("replay-pipe");
    let path = config("paper-fig2-d-large.toml");
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let out = sb.out.join("replay");
    let mut cmd = sb.command(&[
        "replay",
        sb.out.join("run.mcap").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    cmd.stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = cmd.spawn().unwrap();
    // The reader goes away before the first line, as `head -1` does after it.
    drop(child.stdout.take());
    let replayed = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&replayed.stderr);
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    use std::os::unix::process::ExitStatusExt;
    assert!(
        replayed.status.signal() == Some(libc::SIGPIPE) || replayed.status.code() == Some(0),
        "ended by SIGPIPE (or done before it printed): {:?} {stderr}",
        replayed.status
    );
    assert_eq!(
        std::fs::read(out.join("trajectory.csv")).unwrap(),
        std::fs::read(sb.out.join("trajectory.csv")).unwrap(),
        "the replayed trajectory is whole"
    );
    assert!(out.join("report.json").is_file(), "report.json is written");
    sb.assert_clean();
}
