//! Faults, through the real binaries: no orphans, no leftovers, no impostors.
//!
//! - a SIGKILLed supervisor takes every process of its run with it, and `supervisor clean`
//!   then removes every file of that run;
//! - `supervisor clean` leaves a live run alone;
//! - two swarms started at once do not see each other;
//! - a process that is not robot 1's agent cannot publish robot 1's commands;
//! - SIGINT to the supervisor ends its run `interrupted`, with nothing left.
//!
//! Every run has its own namespace (`common::Sandbox`). `supervisor clean` acts on the whole
//! machine, so the tests of this file that could race with it — killing a run and looking at
//! its leftovers, running `clean`, starting a supervisor (which may clean at its start) —
//! take [`MACHINE`] for that moment.

mod common;

use std::process::{Command, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use common::procs::{alive, collect_descendants, foreign_supervisors, Stat};
use common::runs::{endless, slow_converging, wait_until_ticking};
use common::{config, ConfigCopy, Finished, Sandbox};
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::reader::ReaderCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::writer::WriterCreateError;
use iceoryx2::prelude::*;
use swarm::transport::namespace::Namespace;

/// Serialises what `supervisor clean` could see half-done: supervisor start-ups, the moments
/// between killing a run and checking its leftovers, and `clean` itself.
static MACHINE: Mutex<()> = Mutex::new(());

fn machine() -> MutexGuard<'static, ()> {
    MACHINE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Starts `supervisor <args…>` in `sb` and waits until the run has created its iceoryx2 root
/// (past any clean-up a supervisor does at its start), holding [`MACHINE`].
fn start(sb: &mut Sandbox, args: &[&str]) {
    let _machine = machine();
    sb.spawn(args);
    let start = Instant::now();
    while !sb.root.exists() && sb.child().running() && start.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// `supervisor run` of `cfg` in a sandbox of its own, [`start`]ed, in lockstep.
fn under_way(tag: &str, cfg: &ConfigCopy) -> Sandbox {
    let mut sb = Sandbox::new(tag);
    start(&mut sb, &["run", cfg.arg()]);
    wait_until_ticking(&mut sb, 16 * 1024);
    sb
}

/// Waits for `sb`'s supervisor and asserts exit 0, `converged`, and nothing of the run left.
fn finish_converged(sb: &mut Sandbox) {
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(
        done.code, 0,
        "stdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    sb.assert_clean();
}

/// `supervisor clean <args…>`.
fn clean(args: &[&str]) -> Finished {
    let out = Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .arg("clean")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("run supervisor clean");
    Finished::from(out)
}

#[test]
fn a_sigkilled_supervisor_leaves_no_process_and_clean_removes_its_files() {
    let mut sb = Sandbox::new("sigkill");
    let cfg = endless();
    start(&mut sb, &["run", cfg.arg()]);
    let pid = sb.child().pid();
    let robots = swarm::config::model::Scenario::load(cfg.path())
        .expect("config")
        .robots
        .len();

    // Collect the run's processes while it runs.
    let mut run: Vec<(i32, String, Stat)> = Vec::new();
    let start = Instant::now();
    loop {
        collect_descendants(pid, &mut run);
        let worlds = run.iter().filter(|r| r.1 == "world").count();
        let agents = run.iter().filter(|r| r.1 == "agent").count();
        if worlds == 1 && agents == robots {
            break;
        }
        assert!(sb.child().running(), "supervisor ended early");
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "children not all seen: {run:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    wait_until_ticking(&mut sb, 16 * 1024);

    let _machine = machine();
    collect_descendants(pid, &mut run);
    sb.child().kill();
    let start = Instant::now();
    let survivors = loop {
        let survivors: Vec<_> = run.iter().filter(|r| alive(r.0, r.2.start, pid)).collect();
        if survivors.is_empty() || start.elapsed() > Duration::from_secs(3) {
            break survivors;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    for s in &survivors {
        // Do not leave them behind if the test fails: they are this run's (same start time).
        // SAFETY: kill(2) on a pid whose start time was just checked.
        unsafe {
            libc::kill(s.0, libc::SIGKILL);
        }
    }
    assert!(
        survivors.is_empty(),
        "alive 3 s after the supervisor's SIGKILL: {survivors:?}"
    );

    // SIGKILL leaves the whole namespace behind; `clean --dry-run` names it and keeps it.
    let left = sb.all_files();
    assert!(
        !left.is_empty() && sb.root.exists(),
        "a SIGKILLed run leaves its files"
    );
    let alone = foreign_supervisors().is_empty();
    let dry = clean(&["--dry-run"]);
    assert_eq!(dry.code, 0, "clean --dry-run: {}{}", dry.stdout, dry.stderr);
    // A supervisor this test binary did not start (another `cargo test`, a user's run) may
    // be cleaning the same dead run right now; then only the end result is checked.
    if alone && foreign_supervisors().is_empty() {
        assert!(
            dry.stdout.contains(&format!("would remove {} ", sb.prefix)),
            "{}",
            dry.stdout
        );
        assert_eq!(sb.all_files(), left, "a dry run removed something");
    }

    let done = clean(&[]);
    assert_eq!(done.code, 0, "clean: {}{}", done.stdout, done.stderr);
    if alone && foreign_supervisors().is_empty() {
        assert!(
            done.stdout.contains(&format!("removed {} ", sb.prefix)),
            "{}",
            done.stdout
        );
    } else {
        // Whoever was removing it has finished by now, or a second clean does it.
        let again = clean(&[]);
        assert_eq!(again.code, 0, "clean: {}{}", again.stdout, again.stderr);
    }
    sb.assert_clean();
}

#[test]
fn clean_leaves_a_live_run_alone() {
    let cfg = slow_converging();
    let mut sb = under_way("clean-live", &cfg);
    {
        let _machine = machine();
        let before = sb.all_files();
        assert!(
            !before.is_empty() && sb.root.exists(),
            "a live run has files"
        );
        let done = clean(&[]);
        assert_eq!(done.code, 0, "clean: {}{}", done.stdout, done.stderr);
        let line = done
            .stdout
            .lines()
            .find(|l| l.contains(&sb.prefix))
            .unwrap_or_else(|| panic!("clean did not report {}:\n{}", sb.prefix, done.stdout));
        assert!(line.starts_with(&format!("left {} ", sb.prefix)), "{line}");
        assert!(line.contains("alive"), "{line}");
        let missing: Vec<_> = before.iter().filter(|p| !p.exists()).collect();
        assert!(
            sb.child().running(),
            "the run ended during the check; make it longer"
        );
        assert!(
            missing.is_empty(),
            "clean removed files of a live run: {missing:?}"
        );
    }
    finish_converged(&mut sb);
}

#[test]
fn two_swarms_at_once_do_not_see_each_other() {
    let configs = ["paper-fig2-d-large.toml", "grid16.toml"];
    let mut together: Vec<Sandbox> = configs.iter().map(|_| Sandbox::new("together")).collect();
    for (name, sb) in configs.iter().zip(&mut together) {
        start(sb, &["run", config(name).to_str().unwrap()]);
    }
    for (name, sb) in configs.iter().zip(&mut together) {
        let done = sb.wait(Duration::from_secs(120));
        assert_eq!(done.code, 0, "{name}: {}", done.stderr);
        assert_eq!(sb.report()["outcome"]["verdict"], "converged", "{name}");
        sb.assert_clean();
    }
    for (name, sb) in configs.iter().zip(&together) {
        let mut solo = Sandbox::new("solo");
        start(&mut solo, &["run", config(name).to_str().unwrap()]);
        let done = solo.wait(Duration::from_secs(120));
        assert_eq!(done.code, 0, "{name} solo: {}", done.stderr);
        solo.assert_clean();
        let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
        let b = std::fs::read(solo.out.join("trajectory.csv")).unwrap();
        assert!(a.len() > 1000, "{name}: trajectory too short");
        assert!(
            a == b,
            "{name}: the trajectory run beside another swarm differs from the solo one"
        );
        assert_eq!(sb.report()["outcome"], solo.report()["outcome"], "{name}");
    }
}

#[test]
fn nobody_else_can_publish_a_robots_commands() {
    let cfg = slow_converging();
    let mut sb = under_way("impostor", &cfg);
    {
        let ns = Namespace {
            prefix: sb.prefix.clone(),
            root: sb.root.clone(),
        };
        // Not iox::node: that installs iceoryx2's signal handlers, which would make this
        // whole test process ignore Ctrl-C.
        let node = NodeBuilder::new()
            .name(&NodeName::new("impostor").unwrap())
            .config(&ns.config().unwrap())
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .expect("a node in the run's namespace");
        let commands = swarm::transport::services::open_command(&node, 1)
            .expect("open robot 1's command service");
        assert_eq!(commands.dynamic_config().number_of_publishers(), 1);
        let publisher = commands.publisher_builder().create();
        assert_eq!(
            publisher.err(),
            Some(PublisherCreateError::ExceedsMaxSupportedPublishers),
            "a second publisher of robot 1's commands was allowed"
        );
        let eavesdropper = commands.subscriber_builder().create();
        assert_eq!(
            eavesdropper.err(),
            Some(SubscriberCreateError::ExceedsMaxSupportedSubscribers),
            "a second reader of robot 1's commands was allowed"
        );
        // The futex path's command board: the agent holds its one writer, the world its one
        // reader.
        let board = swarm::transport::services::open_command_board(&node, 1)
            .expect("open robot 1's command board");
        assert_eq!(
            board.writer_builder().create().err(),
            Some(WriterCreateError::ExceedsMaxSupportedWriters),
            "a second writer of robot 1's command board was allowed"
        );
        assert_eq!(
            board.reader_builder().create().err(),
            Some(ReaderCreateError::ExceedsMaxSupportedReaders),
            "a second reader of robot 1's command board was allowed"
        );
        let observations = swarm::transport::services::open_observation(&node, 1)
            .expect("open robot 1's observations");
        assert_eq!(
            observations.publisher_builder().create().err(),
            Some(PublisherCreateError::ExceedsMaxSupportedPublishers),
            "a second publisher of robot 1's observations (a fake world) was allowed"
        );
        assert!(
            sb.child().running(),
            "the run ended before the impostor was done; make it longer"
        );
    }
    finish_converged(&mut sb);

    // Nothing the impostor did reached the robots: the same run in one process agrees.
    let sim = Sandbox::new("impostor-sim");
    let done = sim
        .command(&["simulate", cfg.arg()])
        .output()
        .expect("simulate");
    assert_eq!(
        done.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let run = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let alone = std::fs::read(sim.out.join("trajectory.csv")).unwrap();
    assert!(
        run == alone,
        "the run with an impostor differs from the in-process run"
    );
}

#[test]
fn sigint_to_the_supervisor_ends_the_run_interrupted_and_clean() {
    // Its supervisor's start-up clean must not race the SIGKILL test's leftover checks.
    let _machine = machine();
    // A run that would last minutes: the 200,000-tick Fig. 2 config with an impossible tolerance.
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-small.toml",
        &[(
            "tolerance = 1e-4        # largest",
            "tolerance = 1e-300        # largest",
        )],
    );
    let mut sb = Sandbox::new("sigint");
    sb.spawn(&["run", cfg.arg()]);
    // Wait until states are being recorded, then interrupt.
    wait_until_ticking(&mut sb, 10_000);
    sb.child().signal(libc::SIGINT);
    let done = sb.wait(Duration::from_secs(30));
    assert_eq!(done.code, 3, "{}", done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "interrupted", "{report}");
    assert_eq!(report["world_exit"], "exit status: 0");
    assert!(report["ticks"].as_u64().unwrap() > 0);
    sb.assert_clean();
}

#[test]
fn an_agent_spawned_for_a_supervisor_that_is_gone_exits_at_once() {
    // The supervisor starts the built-in agent without a pre-exec hook and asks it, through
    // SWARM_PARENT_PID, to set its parent-death signal itself; an agent whose parent is not
    // that process (the supervisor died before the agent got there) must not stay.
    let agent_asked_by = |pid: u32| {
        Command::new(env!("CARGO_BIN_EXE_agent"))
            .env(swarm::ops::parent_death::ENV_PARENT_PID, pid.to_string())
            .stdin(Stdio::null())
            .output()
            .expect("run agent")
    };
    let gone = agent_asked_by(std::os::unix::process::parent_id());
    let stderr = String::from_utf8_lossy(&gone.stderr);
    assert_eq!(gone.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("is gone"), "{stderr}");
    // Asked by its real parent, it gets past the check to its command line (and refuses
    // the empty one: clap's exit code 2).
    let kept = agent_asked_by(std::process::id());
    assert_eq!(
        kept.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&kept.stderr)
    );
}
