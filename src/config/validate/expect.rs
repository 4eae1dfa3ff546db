//! `[expect]`: what a run must show, checked against the run it is written for (its robots,
//! its tick limit, its faults).

use crate::config::error::{Checker, ConfigError};
use crate::config::model::expect::{Expectations, FinalPosition, VERDICTS};
use crate::config::model::recovery::Fault;
use crate::config::model::Robot;
use crate::config::schema::expect::ExpectSection;

/// Checks `[expect]` for a run of `robots` that injects `faults`; `None` when the config has
/// no `[expect]`.
pub(crate) fn expectations(
    ck: &Checker,
    section: Option<&ExpectSection>,
    robots: &[Robot],
    faults: &[Fault],
) -> Result<Option<Expectations>, ConfigError> {
    let Some(s) = section else {
        return Ok(None);
    };
    if *s == ExpectSection::default() {
        return Err(ck.fail_shown(
            "expect",
            "{}",
            "an empty [expect] expects nothing: give at least one of verdict, max_ticks, \
             min_separation_above, final_error_below, no_collision, deadline_misses_at_most, \
             faults_recovered, bound_holds, final_positions",
        ));
    }
    let mut verdicts = Vec::new();
    if let Some(v) = &s.verdict {
        let values = v.values();
        if values.is_empty() {
            return Err(ck.fail("expect.verdict", values, "give at least one verdict"));
        }
        for name in values {
            if name == "interrupted" {
                return Err(ck.fail(
                    "expect.verdict",
                    &name,
                    "a run is interrupted only when the supervisor is asked to stop; no scenario can expect it",
                ));
            }
            if !VERDICTS.contains(&name.as_str()) {
                return Err(ck.fail(
                    "expect.verdict",
                    &name,
                    format!("not a verdict (the verdicts: {})", VERDICTS.join(", ")),
                ));
            }
            if verdicts.contains(&name) {
                return Err(ck.fail("expect.verdict", &name, "given twice"));
            }
            verdicts.push(name);
        }
    }
    if let Some(t) = s.max_ticks {
        // Above run.max_ticks it only says less than the run can show; a config edited to
        // run shorter (tests, command-line edits) keeps its expectations valid.
        if t == 0 {
            return Err(ck.fail("expect.max_ticks", t, "must be at least 1"));
        }
    }
    let min_separation_above = s
        .min_separation_above
        .map(|v| ck.non_negative("expect.min_separation_above", v))
        .transpose()?;
    let final_error_below = s
        .final_error_below
        .map(|v| ck.positive("expect.final_error_below", v))
        .transpose()?;
    let no_collision = match s.no_collision {
        Some(false) => {
            return Err(ck.fail(
                "expect.no_collision",
                false,
                "leave it out to not check it, or expect verdict = \"collision\"",
            ))
        }
        Some(true) if verdicts == ["collision"] => {
            return Err(ck.fail(
                "expect.no_collision",
                true,
                "contradicts expect.verdict = \"collision\"",
            ))
        }
        Some(true) => true,
        None => false,
    };
    let faults_recovered = match s.faults_recovered {
        Some(false) => {
            return Err(ck.fail(
                "expect.faults_recovered",
                false,
                "leave it out to not check it",
            ))
        }
        Some(true) if faults.is_empty() => {
            return Err(ck.fail(
                "expect.faults_recovered",
                true,
                "the config injects no fault ([[faults]] or [random_faults])",
            ))
        }
        Some(true) => true,
        None => false,
    };
    let mut final_positions: Vec<FinalPosition> = Vec::new();
    for (k, p) in s.final_positions.iter().enumerate() {
        let field = |name: &str| format!("expect.final_positions[{k}].{name}");
        if !robots.iter().any(|r| r.id == p.robot) {
            let ids: Vec<u32> = robots.iter().map(|r| r.id).collect();
            return Err(ck.fail(
                field("robot"),
                p.robot,
                format!("no robot has this id (ids: {ids:?})"),
            ));
        }
        if final_positions.iter().any(|q| q.robot == p.robot) {
            return Err(ck.fail(
                field("robot"),
                p.robot,
                "this robot already has an expected final position",
            ));
        }
        final_positions.push(FinalPosition {
            robot: p.robot,
            position: ck.point(&field("position"), p.position)?,
            tolerance: ck.positive(&field("tolerance"), p.tolerance)?,
        });
    }
    Ok(Some(Expectations {
        verdicts,
        max_ticks: s.max_ticks,
        min_separation_above,
        final_error_below,
        no_collision,
        deadline_misses_at_most: s.deadline_misses_at_most,
        faults_recovered,
        bound_holds: s.bound_holds,
        final_positions,
    }))
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::config::model::Scenario;

    const NAVIGATION: &str = r#"version = 1
[run]
dt = 0.01
max_ticks = 1000
[repulsive]
k_r = 0.02
d = 3.0
c = 1.0
[convergence]
tolerance = 0.01
speed_tolerance = 1e-3
hold_time = 1.0
[navigation]
k_a = 0.2
start = [0.0, -6.0]
goal = [0.0, 6.0]
"#;

    fn with(expect: &str) -> Result<Scenario, String> {
        let text = format!("{NAVIGATION}{expect}");
        Scenario::from_toml(Path::new("x.toml"), &text).map_err(|e| e.to_string())
    }

    #[test]
    fn a_full_expect_section_is_read() {
        let scn = with(
            "[expect]\nverdict = [\"converged\", \"timeout\"]\nmax_ticks = 900\n\
             min_separation_above = 0.5\nfinal_error_below = 0.01\nno_collision = true\n\
             deadline_misses_at_most = 0\nbound_holds = true\n\
             [[expect.final_positions]]\nrobot = 1\nposition = [0.0, 6.0]\ntolerance = 0.01\n",
        )
        .unwrap();
        let e = scn.expect.unwrap();
        assert_eq!(e.verdicts, ["converged", "timeout"]);
        assert_eq!(e.max_ticks, Some(900));
        assert!(e.no_collision && !e.faults_recovered);
        assert_eq!(e.final_positions[0].robot, 1);
        assert!(with("[expect]\nverdict = \"trapped\"\n")
            .unwrap()
            .expect
            .is_some());
        assert!(with("").unwrap().expect.is_none());
    }

    #[test]
    fn bad_expectations_are_refused_naming_field_and_value() {
        for (expect, words) in [
            ("[expect]\n", "x.toml: field `expect` = {}: an empty [expect]"),
            ("[expect]\nverdikt = \"converged\"\n", "unknown field `verdikt`"),
            ("[expect]\nverdict = \"done\"\n", "field `expect.verdict` = \"done\": not a verdict"),
            ("[expect]\nverdict = \"interrupted\"\n", "`expect.verdict` = \"interrupted\""),
            ("[expect]\nverdict = []\n", "`expect.verdict` = []"),
            ("[expect]\nverdict = [\"trapped\", \"trapped\"]\n", "given twice"),
            ("[expect]\nmax_ticks = 0\n", "`expect.max_ticks` = 0"),
            ("[expect]\nfinal_error_below = -1.0\n", "`expect.final_error_below` = -1.0"),
            ("[expect]\nmin_separation_above = nan\n", "`expect.min_separation_above` = NaN"),
            ("[expect]\nno_collision = false\n", "`expect.no_collision` = false"),
            ("[expect]\nverdict = \"collision\"\nno_collision = true\n", "contradicts"),
            ("[expect]\nfaults_recovered = true\n", "injects no fault"),
            ("[expect]\nfaults_recovered = false\n", "`expect.faults_recovered` = false"),
            ("[expect]\ndeadline_misses_at_most = -1\n", "deadline_misses_at_most"),
            (
                "[[expect.final_positions]]\nrobot = 2\nposition = [0.0, 0.0]\ntolerance = 1.0\n",
                "`expect.final_positions[0].robot` = 2: no robot has this id (ids: [1])",
            ),
            (
                "[[expect.final_positions]]\nrobot = 1\nposition = [0.0, 0.0]\ntolerance = 0.0\n",
                "`expect.final_positions[0].tolerance` = 0.0",
            ),
            (
                "[[expect.final_positions]]\nrobot = 1\nposition = [0.0, 0.0]\n",
                "missing field `tolerance`",
            ),
            (
                "[[expect.final_positions]]\nrobot = 1\nposition = [0.0, 0.0]\ntolerance = 1.0\nspeed = 1\n",
                "unknown field `speed`",
            ),
        ] {
            let err = with(expect).expect_err(expect);
            assert!(err.contains(words), "{expect:?}: {err}");
            assert!(err.starts_with("x.toml"), "{err}");
        }
    }
}
