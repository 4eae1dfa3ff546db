//! Restarts through the real binaries: formations still converge, collision-free, with
//! agents SIGKILLed, SIGSTOPped (hung) and sending bad commands mid-run; the report lists
//! every fault with its detection and recovery; past the restart limit the run fails naming
//! the robot.

mod common;

use common::{config, ConfigCopy, Sandbox};
use serde_json::Value;

/// Runs `args` and returns the report, asserting the exit code and a clean namespace.
fn run(sb: &mut Sandbox, args: &[&str], code: i32) -> Value {
    let done = sb.run(args);
    assert_eq!(
        done.code, code,
        "stdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    sb.assert_clean();
    sb.report()
}

/// Asserts a converged run whose every injected fault was detected and recovered from.
fn assert_recovered(report: &Value, robot_radius: f64) {
    assert_eq!(report["outcome"]["verdict"], "converged", "{report:#}");
    let separation = report["measures"]["min_separation"].as_f64().unwrap();
    assert!(
        separation > 2.0 * robot_radius,
        "bodies overlapped: min separation {separation}"
    );
    for fault in report["faults"].as_array().unwrap() {
        assert_eq!(fault["result"], "recovered", "{fault:#}");
        let detection = fault["detection_ms"].as_f64().unwrap();
        let recovery = fault["recovery_ms"].as_f64().unwrap();
        assert!(
            detection >= 0.0 && recovery >= detection,
            "detection {detection} ms, recovery {recovery} ms: {fault:#}"
        );
    }
}

/// The restart records of `report` caused by faults of `kind`, with their causes.
fn restarts_of(report: &Value, kind: &str) -> Vec<Value> {
    let restarts = report["restarts"].as_array().unwrap();
    report["faults"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["kind"] == kind)
        .map(|f| restarts[f["restart"].as_u64().expect("a restart") as usize].clone())
        .collect()
}

fn assert_restart(restart: &Value, robot: u64, detected_by: &str) {
    assert_eq!(restart["robot"], robot, "{restart:#}");
    assert_eq!(restart["detected_by"], detected_by, "{restart:#}");
    assert_eq!(restart["iceoryx2_dead_node"], true, "{restart:#}");
    assert_eq!(restart["stale_resources_removed"], true, "{restart:#}");
    assert!(restart["restarted_s"].as_f64().is_some(), "{restart:#}");
    assert!(restart["recovered_s"].as_f64().is_some(), "{restart:#}");
}

#[test]
fn four_robots_converge_through_a_kill_and_a_hang() {
    let mut sb = Sandbox::new("recover4");
    let path = config("paper-fig2-faults.toml");
    let report = run(&mut sb, &["run", path.to_str().unwrap()], 0);
    assert_recovered(&report, 0.004);
    assert_eq!(report["faults"].as_array().unwrap().len(), 2);
    assert_restart(&restarts_of(&report, "kill")[0], 2, "exit");
    let hung = &restarts_of(&report, "stop")[0];
    assert_restart(hung, 4, "missed deadlines");
    assert!(hung["cause"].as_str().unwrap().contains("hung"), "{hung:#}");
    let restarts: Vec<u64> = report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["restarts"].as_u64().unwrap())
        .collect();
    assert!(restarts[1] >= 1 && restarts[3] >= 1, "{restarts:?}");
    // While its agent was down, robot 2 held still: at least as many zero-velocity rows.
    let absent = report["agents"][1]["absent_ticks"].as_u64().unwrap();
    let still = common::trajectory(&sb.out)
        .iter()
        .filter(|r| r.id == 2 && r.vx == 0.0 && r.vy == 0.0)
        .count() as u64;
    assert!(
        absent > 0 && still >= absent,
        "absent {absent}, still {still}"
    );
    // The crashed agent's log is kept beside its successor's.
    assert!(sb.out.join("logs/agent-2.log").exists());
    // Each successor writes its robot's command board in the next cell (the killed agent's
    // cell stays marked), not through the slower command queue, and the world follows it:
    // otherwise the successor's answers would go unread and the square would not form.
    for robot in [2, 4] {
        let log = std::fs::read_to_string(sb.out.join(format!("logs/agent-{robot}.restart1.log")))
            .expect("the successor's log");
        assert!(
            log.contains("cell=1") && !log.contains("go through the queue"),
            "robot {robot}'s successor:\n{log}"
        );
    }
}

#[test]
fn sixteen_robots_converge_through_kills_a_hang_and_bad_commands() {
    let mut sb = Sandbox::new("recover16");
    let path = config("grid16-faults.toml");
    let report = run(&mut sb, &["run", path.to_str().unwrap()], 0);
    assert_recovered(&report, 0.1);
    let kills = restarts_of(&report, "kill");
    assert_eq!(kills.len(), 2);
    assert_restart(&kills[0], 6, "exit");
    assert_restart(&kills[1], 14, "exit");
    assert_restart(&restarts_of(&report, "stop")[0], 11, "missed deadlines");
    // 100 ticks of NaN from robot 3: each rejected, none integrated (the trajectory is finite).
    let rejected = report["rejected_commands"].as_u64().unwrap();
    assert!((1..=100).contains(&rejected), "rejected {rejected}");
    let rows = common::trajectory(&sb.out);
    assert!(rows.iter().all(|r| r.x.is_finite() && r.y.is_finite()));
}

#[test]
fn unix_sockets_recover_too() {
    // Over UDS the world learns of a dead agent when its socket refuses an observation,
    // and of its successor by its hello.
    let mut sb = Sandbox::new("recoveruds");
    let path = config("paper-fig2-faults.toml");
    let args = ["run", path.to_str().unwrap(), "--transport", "uds"];
    let report = run(&mut sb, &args, 0);
    assert_recovered(&report, 0.004);
    assert_eq!(restarts_of(&report, "kill")[0]["robot"], 2);
    assert_eq!(restarts_of(&report, "stop")[0]["robot"], 4);
}

#[test]
fn random_faults_from_a_seed_are_injected_and_listed() {
    let mut sb = Sandbox::new("recoverrandom");
    let path = config("paper-fig2-faults.toml");
    let args = [
        "run",
        path.to_str().unwrap(),
        "--random-faults",
        "5:2@100-1000",
    ];
    let report = run(&mut sb, &args, 0);
    assert_eq!(report["outcome"]["verdict"], "converged", "{report:#}");
    let faults = report["faults"].as_array().unwrap();
    assert_eq!(
        faults.len(),
        4,
        "two from the config, two drawn: {faults:#?}"
    );
    for f in faults {
        let result = f["result"].as_str().unwrap();
        // A fault may land while its robot's agent is down already (from an earlier one).
        assert!(
            result == "recovered" || result.starts_with("skipped"),
            "{f:#}"
        );
    }
    // A skip needs an earlier fault on that robot that was injected: some were recovered.
    let recovered = faults.iter().filter(|f| f["result"] == "recovered").count();
    assert!(recovered >= 2, "{faults:#?}");
}

#[test]
fn under_policy_never_a_killed_agent_fails_the_run_naming_its_robot() {
    let mut sb = Sandbox::new("recovernever");
    let path = config("paper-fig2-d-large.toml");
    let args = ["run", path.to_str().unwrap(), "--fault", "kill:3@100"];
    let report = run(&mut sb, &args, 3);
    assert_eq!(report["outcome"]["verdict"], "failed");
    let reason = report["outcome"]["reason"].as_str().unwrap();
    assert!(
        reason.contains("robot 3") && reason.contains("SIGKILL") && reason.contains("never"),
        "{reason}"
    );
}

#[test]
fn past_max_restarts_the_run_fails_naming_the_robot() {
    let mut sb = Sandbox::new("recovermax");
    let cfg = ConfigCopy::edited(
        "paper-fig2-faults.toml",
        &[("max_restarts = 3", "max_restarts = 1")],
    );
    // Robot 2 is killed at tick 200 by the config, and again at 700 after its one restart.
    // Paced to 5× real time (1,000 ticks/s), so that the 500 ticks between the kills leave
    // the restart half a second: unpaced, a loaded machine once took longer than those 500
    // ticks (70 ms), the second kill found the agent still restarting and was skipped.
    let done = sb.run(&["run", cfg.arg(), "--fault", "kill:2@700", "--pace", "5"]);
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
    let report = sb.report();
    let reason = report["outcome"]["reason"].as_str().unwrap();
    assert!(
        reason.contains("robot 2") && reason.contains("max_restarts = 1"),
        "{reason}"
    );
    assert!(done.stdout.contains("robot 2"), "{}", done.stdout);
}

#[test]
fn a_robots_own_policy_overrides_the_swarms() {
    let mut sb = Sandbox::new("recoveroverride");
    let cfg = ConfigCopy::edited(
        "paper-fig2-faults.toml",
        &[(
            "[[faults]]\nrobot = 2\n",
            "[[restart.robots]]\nid = 2\npolicy = \"never\"\n\n[[faults]]\nrobot = 2\n",
        )],
    );
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
    let reason = sb.report()["outcome"]["reason"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        reason.contains("robot 2") && reason.contains("restart policy never"),
        "{reason}"
    );
}

#[test]
fn a_bad_fault_flag_is_refused_with_exit_2() {
    let sb = Sandbox::new("recoverflag");
    let path = config("paper-fig2-faults.toml");
    for (flag, words) in [
        ("kill:9@100", &["faults[2].robot", "9"][..]),
        ("boom:1@100", &["KIND:ROBOT@TICK"][..]),
        ("kill:1@999999999", &["faults[2].at_tick"][..]),
    ] {
        let out = sb
            .command(&["run", path.to_str().unwrap(), "--fault", flag])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {err}");
        assert!(words.iter().all(|w| err.contains(w)), "{flag}: {err}");
    }
}
