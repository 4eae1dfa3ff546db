//! Unit tests of [`super::judge`] and [`super::Measured::from_json`].

use nalgebra::Point2;

use super::*;
use crate::config::model::expect::FinalPosition;

fn measured() -> Measured {
    Measured {
        verdict: "converged".into(),
        collision: None,
        ticks: 1366,
        min_separation: 0.0107,
        final_error: 6.08e-5,
        deadline_misses: 0,
        faults: vec![
            ("kill:2@300".into(), "recovered".into()),
            ("stop:4@600".into(), "recovered".into()),
        ],
        bound_holds: Some(true),
        final_positions: vec![(1, [0.00104, 0.01301]), (2, [0.021, 0.013])],
    }
}

fn every() -> Expectations {
    Expectations {
        verdicts: vec!["converged".into()],
        max_ticks: Some(1500),
        min_separation_above: Some(0.01),
        final_error_below: Some(1e-4),
        no_collision: true,
        deadline_misses_at_most: Some(0),
        faults_recovered: true,
        bound_holds: Some(true),
        final_positions: vec![FinalPosition {
            robot: 1,
            position: Point2::new(0.001, 0.013),
            tolerance: 1e-4,
        }],
    }
}

fn failed(checks: &[Check]) -> Vec<&str> {
    checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.as_str())
        .collect()
}

#[test]
fn a_run_that_meets_every_expectation_passes_each_check() {
    let checks = judge(&every(), &measured());
    assert_eq!(checks.len(), 9, "one check per expectation: {checks:?}");
    assert!(failed(&checks).is_empty(), "{checks:?}");
    assert_eq!(checks[1].expected, "≤ 1500");
    assert_eq!(checks[1].measured, "1366");
    assert_eq!(checks[6].measured, "2/2 recovered");
}

#[test]
fn each_broken_expectation_fails_with_its_measured_value() {
    let mut m = measured();
    m.verdict = "collision".into();
    m.collision = Some("robots 1 and 2".into());
    m.ticks = 1501;
    m.min_separation = 0.01;
    m.final_error = 1e-4;
    m.deadline_misses = 3;
    m.faults[1].1 = "not recovered before the run ended".into();
    m.bound_holds = Some(false);
    m.final_positions[0].1 = [0.0012, 0.013];
    let checks = judge(&every(), &m);
    assert_eq!(
        failed(&checks),
        [
            "verdict",
            "max_ticks",
            "min_separation",
            "final_error",
            "no_collision",
            "deadline_misses",
            "faults_recovered",
            "bound_holds",
            "final_position[robot 1]"
        ]
    );
    assert_eq!(checks[0].measured, "collision (robots 1 and 2)");
    assert_eq!(checks[1].measured, "1501");
    assert_eq!(checks[3].measured, "0.0001");
    assert_eq!(checks[5].measured, "3");
    assert_eq!(
        checks[6].measured,
        "1/2 recovered (stop:4@600: not recovered before the run ended)"
    );
    assert!(
        checks[8].measured.contains("off by 0.0002"),
        "{}",
        checks[8].measured
    );
}

#[test]
fn any_of_several_verdicts_passes_and_unset_expectations_are_not_checked() {
    let e = Expectations {
        verdicts: vec!["trapped".into(), "timeout".into()],
        ..Expectations::default()
    };
    let mut m = measured();
    m.verdict = "timeout".into();
    let checks = judge(&e, &m);
    assert_eq!(checks.len(), 1);
    assert!(checks[0].passed);
    assert_eq!(checks[0].expected, "trapped or timeout");
    m.verdict = "converged".into();
    assert!(!judge(&e, &m)[0].passed);
}

#[test]
fn faults_recovered_fails_when_no_fault_was_recorded() {
    let e = Expectations {
        faults_recovered: true,
        ..Expectations::default()
    };
    let mut m = measured();
    m.faults.clear();
    let checks = judge(&e, &m);
    assert!(!checks[0].passed);
    assert_eq!(checks[0].measured, "0/0 recovered");
}

#[test]
fn a_robot_missing_from_the_report_fails_its_position() {
    let e = Expectations {
        final_positions: vec![FinalPosition {
            robot: 9,
            position: Point2::origin(),
            tolerance: 1.0,
        }],
        ..Expectations::default()
    };
    let checks = judge(&e, &measured());
    assert!(!checks[0].passed);
    assert_eq!(checks[0].measured, "robot not in the report");
}

#[test]
fn report_json_reads_back_with_a_null_separation_as_none() {
    let json = serde_json::json!({
        "outcome": { "verdict": "collision", "between": "robot 1 and obstacle 0" },
        "ticks": 42,
        "measures": { "min_separation": null, "final_error": 0.5 },
        "bound": { "holds": false },
        "agents": [ { "id": 1, "final_position": [1.0, 2.0], "deadline_misses": 2 },
                    { "id": 2, "final_position": [3.0, 4.0], "deadline_misses": 1 } ],
        "faults": [ { "fault": "kill:1@10", "result": "recovered" } ],
    });
    let m = Measured::from_json(&json).unwrap();
    assert_eq!(m.verdict, "collision");
    assert_eq!(m.collision.as_deref(), Some("robot 1 and obstacle 0"));
    assert_eq!(m.ticks, 42);
    assert!(m.min_separation.is_infinite());
    assert_eq!(m.deadline_misses, 3);
    assert_eq!(m.final_positions, [(1, [1.0, 2.0]), (2, [3.0, 4.0])]);
    assert_eq!(m.faults, [("kill:1@10".into(), "recovered".into())]);
    assert_eq!(m.bound_holds, Some(false));
    let e = Expectations {
        min_separation_above: Some(0.1),
        ..Expectations::default()
    };
    let check = &judge(&e, &m)[0];
    assert!(check.passed);
    assert_eq!(check.measured, "none");
}

#[test]
fn a_report_without_its_fields_is_named() {
    let err = Measured::from_json(&serde_json::json!({ "agents": [] })).unwrap_err();
    assert_eq!(err, "no outcome.verdict");
}

#[test]
fn numbers_print_in_six_significant_digits() {
    assert_eq!(number(0.2533181683403779), "0.253318");
    assert_eq!(number(6.082417505144579e-5), "6.08242e-5");
    assert_eq!(number(1366.0), "1366");
    assert_eq!(number(2.0e-4), "0.0002");
    assert_eq!(number(3.308285151984958e-10), "3.30829e-10");
    assert_eq!(number(f64::INFINITY), "none");
}
