//! Judging a finished run against its config's `[expect]`: what the run measured
//! ([`Measured`], from the in-memory [`Report`] or from the `report.json` a run wrote) beside
//! each expectation, one [`Check`] per expectation with its verdict.

use std::path::Path;

use crate::config::model::expect::Expectations;
use crate::run::report::Report;

/// What a finished run measured, as far as expectations concern it.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The verdict's name (`converged`, `trapped`, …).
    pub verdict: String,
    /// What collided, when the verdict is `collision`.
    pub collision: Option<String>,
    /// Ticks judged.
    pub ticks: u64,
    /// Smallest separation over the run (infinite when there was nothing to separate from).
    pub min_separation: f64,
    /// Final goal distance or largest formation error.
    pub final_error: f64,
    /// Deadline misses summed over the robots.
    pub deadline_misses: u64,
    /// Every injected fault as `(label, result)`, e.g. `("kill:2@300", "recovered")`.
    pub faults: Vec<(String, String)>,
    /// Whether bound (6)/(11) held; `None` where no bound applies (a user's task).
    pub bound_holds: Option<bool>,
    /// Each robot's id and position at the last tick (the trajectory's last rows).
    pub final_positions: Vec<(u32, [f64; 2])>,
}

/// Why a run's `report.json` could not be read as a [`Measured`].
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    /// The file is missing or unreadable.
    #[error("read {}: {source}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not the JSON a run writes.
    #[error("{}: {reason}", path.display())]
    Shape {
        /// The file.
        path: std::path::PathBuf,
        /// What is missing or malformed.
        reason: String,
    },
}

impl Measured {
    /// From a run's report in memory.
    pub fn from_report(report: &Report) -> Self {
        let collision = match &report.outcome {
            crate::run::verdict::Outcome::Collision { between } => Some(between.clone()),
            _ => None,
        };
        Self {
            verdict: report.outcome.name().to_string(),
            collision,
            ticks: report.ticks,
            min_separation: report.measures.min_separation,
            final_error: report.measures.final_error,
            deadline_misses: report.agents.iter().map(|a| a.deadline_misses).sum(),
            faults: report
                .faults
                .iter()
                .map(|f| (f.fault.clone(), f.result.clone()))
                .collect(),
            bound_holds: report.bound.as_ref().map(|b| b.bound.holds),
            final_positions: report
                .agents
                .iter()
                .map(|a| (a.id, a.final_position))
                .collect(),
        }
    }

    /// From the `report.json` of run directory `dir`.
    pub fn read(dir: &Path) -> Result<Self, MeasureError> {
        let path = dir.join("report.json");
        let text = std::fs::read_to_string(&path).map_err(|source| MeasureError::Read {
            path: path.clone(),
            source,
        })?;
        let shape = |reason: String| MeasureError::Shape {
            path: path.clone(),
            reason,
        };
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| shape(e.to_string()))?;
        Self::from_json(&value).map_err(shape)
    }

    /// From a parsed `report.json`; says which field is missing or malformed.
    pub fn from_json(r: &serde_json::Value) -> Result<Self, String> {
        let missing = |field: &str| format!("no {field}");
        let f64_at = |v: &serde_json::Value, field: &str| v.as_f64().ok_or_else(|| missing(field));
        let u64_at = |v: &serde_json::Value, field: &str| v.as_u64().ok_or_else(|| missing(field));
        let str_at = |v: &serde_json::Value, field: &str| {
            v.as_str().map(str::to_string).ok_or_else(|| missing(field))
        };
        let agents = r["agents"].as_array().ok_or_else(|| missing("agents"))?;
        let mut deadline_misses = 0;
        let mut final_positions = Vec::with_capacity(agents.len());
        for a in agents {
            deadline_misses += u64_at(&a["deadline_misses"], "agents[].deadline_misses")?;
            let id = u64_at(&a["id"], "agents[].id")? as u32;
            let p = &a["final_position"];
            let x = f64_at(&p[0], "agents[].final_position")?;
            let y = f64_at(&p[1], "agents[].final_position")?;
            final_positions.push((id, [x, y]));
        }
        let mut faults = Vec::new();
        for f in r["faults"].as_array().into_iter().flatten() {
            faults.push((
                str_at(&f["fault"], "faults[].fault")?,
                str_at(&f["result"], "faults[].result")?,
            ));
        }
        Ok(Self {
            verdict: str_at(&r["outcome"]["verdict"], "outcome.verdict")?,
            collision: r["outcome"]["between"].as_str().map(str::to_string),
            ticks: u64_at(&r["ticks"], "ticks")?,
            // JSON has no infinity: serde_json writes the infinite separation (nothing to
            // separate from) as null.
            min_separation: r["measures"]["min_separation"]
                .as_f64()
                .unwrap_or(f64::INFINITY),
            final_error: f64_at(&r["measures"]["final_error"], "measures.final_error")?,
            deadline_misses,
            faults,
            bound_holds: match &r["bound"] {
                serde_json::Value::Null => None,
                b => Some(b["holds"].as_bool().ok_or_else(|| missing("bound.holds"))?),
            },
            final_positions,
        })
    }
}

/// One expectation beside what the run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The expectation's key, e.g. `verdict` or `final_positions[robot 3]`.
    pub name: String,
    /// What was expected, e.g. `converged` or `≤ 1500`.
    pub expected: String,
    /// What the run measured.
    pub measured: String,
    /// Whether the measured value meets the expectation.
    pub passed: bool,
}

/// A number in six significant digits (`none` for an infinite separation).
pub fn number(v: f64) -> String {
    if v.is_infinite() {
        return "none".into();
    }
    let s = format!("{v:.5e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        let plain = format!("{v:.decimals$}");
        if plain.contains('.') {
            plain
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            plain
        }
    } else {
        let m = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{exp}")
    }
}

/// Judges `m` against every expectation of `e`, in the order of the schema.
pub fn judge(e: &Expectations, m: &Measured) -> Vec<Check> {
    let mut checks = Vec::new();
    let mut check = |name: &str, expected: String, measured: String, passed: bool| {
        checks.push(Check {
            name: name.to_string(),
            expected,
            measured,
            passed,
        })
    };
    if !e.verdicts.is_empty() {
        let measured = match &m.collision {
            Some(between) => format!("{} ({between})", m.verdict),
            None => m.verdict.clone(),
        };
        check(
            "verdict",
            e.verdicts.join(" or "),
            measured,
            e.verdicts.contains(&m.verdict),
        );
    }
    if let Some(t) = e.max_ticks {
        check(
            "max_ticks",
            format!("≤ {t}"),
            m.ticks.to_string(),
            m.ticks <= t,
        );
    }
    if let Some(v) = e.min_separation_above {
        check(
            "min_separation",
            format!("> {v}"),
            number(m.min_separation),
            m.min_separation > v,
        );
    }
    if let Some(v) = e.final_error_below {
        check(
            "final_error",
            format!("< {v}"),
            number(m.final_error),
            m.final_error < v,
        );
    }
    if e.no_collision {
        let (measured, passed) = match &m.collision {
            Some(between) => (format!("collision ({between})"), false),
            None if m.verdict == "collision" => ("collision".to_string(), false),
            None => ("none".to_string(), true),
        };
        check("no_collision", "none".into(), measured, passed);
    }
    if let Some(k) = e.deadline_misses_at_most {
        check(
            "deadline_misses",
            format!("≤ {k}"),
            m.deadline_misses.to_string(),
            m.deadline_misses <= k,
        );
    }
    if e.faults_recovered {
        let bad: Vec<String> = m
            .faults
            .iter()
            .filter(|(_, result)| result != "recovered")
            .map(|(label, result)| format!("{label}: {result}"))
            .collect();
        let n = m.faults.len();
        let mut measured = format!("{}/{n} recovered", n - bad.len());
        if !bad.is_empty() {
            measured = format!("{measured} ({})", bad.join("; "));
        }
        check(
            "faults_recovered",
            "every fault recovered".into(),
            measured,
            n > 0 && bad.is_empty(),
        );
    }
    if let Some(holds) = e.bound_holds {
        check(
            "bound_holds",
            holds.to_string(),
            m.bound_holds.map_or_else(
                || crate::run::report::NO_BOUND.to_string(),
                |h| h.to_string(),
            ),
            m.bound_holds == Some(holds),
        );
    }
    for p in &e.final_positions {
        let name = format!("final_position[robot {}]", p.robot);
        let expected = format!(
            "within {} of [{}, {}]",
            p.tolerance, p.position.x, p.position.y
        );
        match m.final_positions.iter().find(|(id, _)| *id == p.robot) {
            Some((_, [x, y])) => {
                let off = ((x - p.position.x).powi(2) + (y - p.position.y).powi(2)).sqrt();
                let measured = format!("[{}, {}] (off by {})", number(*x), number(*y), number(off));
                check(&name, expected, measured, off <= p.tolerance);
            }
            None => check(&name, expected, "robot not in the report".into(), false),
        }
    }
    checks
}

#[cfg(test)]
#[path = "expect_tests.rs"]
mod tests;
