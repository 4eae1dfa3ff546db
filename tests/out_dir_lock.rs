//! Two commands given the same output directory: the second is refused at once (exit 2,
//! naming the directory and the first's pid) and the first's results are whole. (Both ran
//! into it, interleaving `trajectory.csv` rows and leaving `run.mcap` unreadable, and both
//! exited 0.) The lock goes with the process that held it.

mod common;

use std::process::Command;
use std::time::Duration;

use common::runs::{slow_converging, wait_until_ticking};
use common::{trajectory, Proc, Sandbox};

#[test]
fn a_second_run_on_the_same_out_is_refused_and_the_first_runs_results_are_whole() {
    let cfg = slow_converging();
    let mut first = Sandbox::new("out-lock-first");
    first.spawn(&["run", cfg.arg()]);
    wait_until_ticking(&mut first, 16 * 1024);
    let holder = first.child().pid();

    let second = Sandbox::new("out-lock-second");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
    cmd.arg("run")
        .arg(cfg.path())
        .arg("--iox-prefix")
        .arg(&second.prefix)
        .arg("--iox-root")
        .arg(&second.root)
        .arg("--out")
        .arg(&first.out);
    let refused = Proc::spawn("second supervisor", cmd).wait(Duration::from_secs(60));
    assert_eq!(
        refused.code, 2,
        "the second run must be refused:\n{}\n{}",
        refused.stdout, refused.stderr
    );
    assert!(
        refused.stderr.contains(&first.out.display().to_string())
            && refused.stderr.contains(&format!("pid {holder}")),
        "the refusal names the directory and the holder's pid:\n{}",
        refused.stderr
    );
    assert!(
        first.child().running(),
        "the first run ended before the second was refused; make it longer"
    );
    second.assert_clean();

    let done = first.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = first.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    // Every row whole (trajectory() checks seven fields), one per robot per tick, in order.
    let rows = trajectory(&first.out);
    let ticks = report["ticks"].as_u64().unwrap();
    assert_eq!(rows.len() as u64, ticks * 4, "one row per robot per tick");
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.tick, k as u64 / 4, "row {k} out of order: {row:?}");
    }
    let replay = first.out.join("replay");
    let replayed = first
        .command(&[
            "replay",
            first.out.join("run.mcap").to_str().unwrap(),
            "--out",
            replay.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        replayed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&replayed.stderr)
    );
    assert!(
        std::fs::read(replay.join("trajectory.csv")).unwrap()
            == std::fs::read(first.out.join("trajectory.csv")).unwrap(),
        "run.mcap rebuilds the run's trajectory"
    );
    first.assert_clean();

    // Released with its holder: the directory can be written again.
    let again = first.run(&["simulate", cfg.arg(), "--no-record"]);
    assert_eq!(again.code, 0, "{}\n{}", again.stdout, again.stderr);
}
