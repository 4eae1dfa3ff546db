//! `supervisor test PATH…`: every config with an `[expect]` among the files and folders given,
//! run as a child `supervisor run` each (several at once, each in its own iceoryx2
//! namespace and run directory), judged against its expectations; a line per scenario, a
//! closing count, optionally a JUnit file. A failing scenario keeps its run directory.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use swarm::config::model::Scenario;
use swarm::run::expect::{judge, Check, Measured};
use swarm::transport::namespace::Namespace;

use crate::cli::TestArgs;
use crate::suite::collect::{collect, Found};
use crate::suite::output::{self, Status, Verdict};
use swarm::ops::children::{stop_all, RunChild};

/// How long a child `supervisor run` has to stop its run in order after SIGTERM.
const STOP_GRACE: Duration = Duration::from_secs(15);

/// One child run of a scenario.
struct Job {
    scenario: usize,
    dir: PathBuf,
    namespace: Namespace,
}

/// What one child run gave.
struct RunDone {
    wall: Duration,
    checks: Vec<Check>,
    /// Why it could not be judged at all (no report, refused config, interrupted).
    problem: Option<String>,
    dir: PathBuf,
}

/// Runs the command; its exit code: 0 all passed, 1 some failed, 2 bad arguments or
/// configs, 3 interrupted.
pub fn test(args: TestArgs) -> ExitCode {
    let root = args
        .out
        .clone()
        .unwrap_or_else(|| crate::output::outdir::default_dir("test"));
    let found = match collect(&args.paths, &root, args.repeat) {
        Ok(found) => found,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let _out = match crate::output::take_out(&root) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let base = match crate::output::namespace(args.iox_prefix.clone(), args.iox_root.clone()) {
        Ok(given) => given.unwrap_or_else(Namespace::unique),
        Err(code) => return code,
    };
    let mut queue = VecDeque::new();
    for (s, f) in found.iter().enumerate() {
        if let Found::Scenario { dir, .. } = f {
            for k in 0..args.repeat {
                let n = queue.len();
                queue.push_back(Job {
                    scenario: s,
                    dir: if args.repeat == 1 {
                        dir.clone()
                    } else {
                        dir.join(format!("r{}", k + 1))
                    },
                    namespace: Namespace {
                        prefix: format!("{}t{n}_", base.prefix),
                        root: PathBuf::from(format!("{}-t{n}", base.root.display())),
                    },
                });
            }
        }
    }
    let runs = queue.len();
    println!(
        "supervisor test: {runs} run(s) of {} scenario(s), {} at once, into {}",
        found
            .iter()
            .filter(|f| matches!(f, Found::Scenario { .. }))
            .count(),
        jobs.min(runs.max(1)),
        root.display()
    );
    swarm::ops::signals::install();
    let started = Instant::now();
    let mut done: Vec<Vec<RunDone>> = found.iter().map(|_| Vec::new()).collect();
    let mut verdicts: Vec<Option<Verdict>> = found.iter().map(|_| None).collect();
    let interrupted = drive(&args, &found, queue, jobs, |s, run| {
        done[s].push(run);
        if done[s].len() == args.repeat as usize {
            let v = conclude(&args, &found[s], std::mem::take(&mut done[s]));
            println!("{}", output::line(&v));
            verdicts[s] = Some(v);
        }
    });
    // Interrupted: the scenarios that ran in part are judged on the runs they had.
    for (s, runs) in done.into_iter().enumerate() {
        if !runs.is_empty() {
            let v = conclude(&args, &found[s], runs);
            println!("{}", output::line(&v));
            verdicts[s] = Some(v);
        }
    }
    let mut all = Vec::new();
    for (f, v) in found.iter().zip(verdicts) {
        match (f, v) {
            (_, Some(v)) => all.push(v),
            (Found::Skipped { path, needs }, None) => {
                let why = needs.as_deref().unwrap_or("no [expect]");
                println!("SKIP  {}  {why}", path.display());
                all.push(Verdict::skipped(path, needs.clone()));
            }
            (Found::Bad { path, error }, None) => {
                println!("ERROR {}  {error}", path.display());
                all.push(Verdict::bad(path, error));
            }
            (Found::Scenario { .. }, None) => {} // interrupted before it ran
        }
    }
    let summary = output::summary(&all, started.elapsed(), interrupted);
    println!("{summary}");
    if let Some(file) = &args.junit {
        let xml = output::junit(&all, started.elapsed());
        if let Err(e) = std::fs::write(file, xml) {
            eprintln!("error: write {}: {e}", file.display());
            return ExitCode::from(3);
        }
        println!("junit: {}", file.display());
    }
    // The output root goes when nothing was kept in it.
    let _ = std::fs::remove_dir(&root);
    let count = |s: Status| all.iter().filter(|v| v.status == s).count();
    if interrupted {
        ExitCode::from(3)
    } else if count(Status::Error) > 0 {
        ExitCode::from(2)
    } else if count(Status::Fail) + count(Status::Flaky) > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Runs the jobs, at most `jobs` at once, handing each finished one to `finished`; on
/// SIGINT/SIGTERM stops the running ones in order and returns `true`.
fn drive(
    args: &TestArgs,
    found: &[Found],
    mut queue: VecDeque<Job>,
    jobs: usize,
    mut finished: impl FnMut(usize, RunDone),
) -> bool {
    let mut running: Vec<(Job, RunChild, Instant)> = Vec::new();
    loop {
        if swarm::ops::signals::stop_requested() {
            let mut children: Vec<RunChild> = Vec::new();
            let mut stopped = Vec::new();
            for (job, child, start) in running.drain(..) {
                children.push(child);
                stopped.push((job, start));
            }
            stop_all(&mut children, STOP_GRACE);
            for (job, start) in stopped {
                let _ = swarm::transport::iox::remove_namespace(&job.namespace);
                finished(
                    job.scenario,
                    RunDone {
                        wall: start.elapsed(),
                        checks: Vec::new(),
                        problem: Some("interrupted".into()),
                        dir: job.dir,
                    },
                );
            }
            return true;
        }
        while running.len() < jobs {
            let Some(job) = queue.pop_front() else { break };
            let Found::Scenario { path, .. } = &found[job.scenario] else {
                continue;
            };
            let start = Instant::now();
            match spawn(args, path, &job) {
                Ok(child) => running.push((job, child, start)),
                Err(e) => finished(
                    job.scenario,
                    RunDone {
                        wall: Duration::ZERO,
                        checks: Vec::new(),
                        problem: Some(format!("{e:#}")),
                        dir: job.dir,
                    },
                ),
            }
        }
        if running.is_empty() {
            return false;
        }
        let mut k = 0;
        while k < running.len() {
            if let Some(status) = running[k].1.exited() {
                let (job, child, start) = running.swap_remove(k);
                let wall = start.elapsed();
                // A child that was killed leaves its files; one that ended has removed them.
                let _ = swarm::transport::iox::remove_namespace(&job.namespace);
                let Found::Scenario { scn, .. } = &found[job.scenario] else {
                    continue;
                };
                finished(job.scenario, judged(scn, &job, &child, status, wall));
            } else {
                k += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Starts `supervisor run` (this very binary) for `job`.
fn spawn(args: &TestArgs, config: &Path, job: &Job) -> anyhow::Result<RunChild> {
    std::fs::create_dir_all(&job.dir)?;
    let me = std::env::current_exe()?;
    let mut argv = vec![
        "run".to_string(),
        config.display().to_string(),
        "--out".into(),
        job.dir.display().to_string(),
    ];
    argv.extend(job.namespace.to_args());
    if let Some(t) = args.control.transport {
        argv.extend(["--transport".into(), value_name(&t)]);
    }
    argv.extend(["--wait".into(), value_name(&args.control.wait)]);
    if let Some(rate) = args.control.rate {
        argv.extend(["--rate".into(), format!("{rate:?}")]);
        if let Some(us) = args.control.max_age_us {
            argv.extend(["--max-age-us".into(), format!("{us:?}")]);
        }
    }
    if let Some(priority) = args.control.world_priority {
        argv.extend(["--world-priority".into(), priority.to_string()]);
    }
    if let Some(mode) = args.restart {
        argv.extend(["--restart".into(), mode.name().into()]);
    }
    if args.record_observations {
        argv.push("--record-observations".into());
    }
    let spawned = RunChild::spawn(
        format!("supervisor run {}", config.display()),
        &me,
        &argv,
        job.dir.join("supervisor.log"),
        None,
    );
    Ok(spawned?)
}

/// A flag value as the command line spells it.
fn value_name(value: &impl clap::ValueEnum) -> String {
    value
        .to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// Judges a finished child run from what it wrote.
fn judged(
    scn: &Scenario,
    job: &Job,
    child: &RunChild,
    status: std::process::ExitStatus,
    wall: Duration,
) -> RunDone {
    let mut run = RunDone {
        wall,
        checks: Vec::new(),
        problem: None,
        dir: job.dir.clone(),
    };
    let expect = scn.expect.as_ref().expect("a scenario has an [expect]");
    match Measured::read(&job.dir) {
        Ok(measured) => {
            run.checks = judge(expect, &measured);
            // The exit code must say what the report says (0 converged or completed, 1
            // trapped, collision or timeout, 3 failed).
            let code = match measured.verdict.as_str() {
                "converged" | "completed" => 0,
                "trapped" | "collision" | "timeout" => 1,
                _ => 3,
            };
            if status.code() != Some(code) {
                run.problem = Some(format!(
                    "supervisor run ended with {status}, but its report says {} (exit code {code})",
                    measured.verdict
                ));
            }
        }
        Err(e) => {
            run.problem = Some(format!(
                "supervisor run ended with {status} and wrote no report ({e}); its log:\n{}",
                child.log_tail(10)
            ))
        }
    }
    run
}

/// The verdict on a scenario from all its runs: removes its directory when it passed
/// (unless `--keep`).
fn conclude(args: &TestArgs, found: &Found, runs: Vec<RunDone>) -> Verdict {
    let Found::Scenario {
        path, name, dir, ..
    } = found
    else {
        unreachable!("only scenarios are run");
    };
    let passed = |r: &RunDone| r.problem.is_none() && r.checks.iter().all(|c| c.passed);
    let lockstep = args.control.rate.is_none();
    let differing = if lockstep && runs.len() > 1 && runs.iter().all(|r| r.problem.is_none()) {
        runs.iter()
            .skip(1)
            .filter(|r| !same_file(&runs[0].dir, &r.dir, "trajectory.csv"))
            .count()
    } else {
        0
    };
    let passes = runs.iter().filter(|r| passed(r)).count();
    let status = if differing > 0 || (passes > 0 && passes < runs.len()) {
        Status::Flaky
    } else if passes == runs.len() {
        Status::Pass
    } else {
        Status::Fail
    };
    let shown = runs.iter().find(|r| !passed(r)).unwrap_or(&runs[0]);
    let mut problem = shown.problem.clone();
    if differing > 0 {
        let note = format!(
            "trajectory.csv differs between runs: {differing} of {} runs after the first differ from it",
            runs.len() - 1
        );
        problem = Some(problem.map_or(note.clone(), |p| format!("{note}; {p}")));
    }
    let kept = if status == Status::Pass && !args.keep {
        let _ = std::fs::remove_dir_all(dir);
        None
    } else {
        Some(dir.clone())
    };
    Verdict {
        name: name.clone(),
        path: path.clone(),
        status,
        wall: runs.iter().map(|r| r.wall).sum(),
        runs: runs.len(),
        passes,
        checks: shown.checks.clone(),
        problem,
        kept,
    }
}

/// Whether `a/name` and `b/name` have the same bytes (both readable).
fn same_file(a: &Path, b: &Path, name: &str) -> bool {
    match (std::fs::read(a.join(name)), std::fs::read(b.join(name))) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
