//! What `supervisor test` prints and writes: one line per scenario, the closing count, and
//! the JUnit XML file (written by hand: a few elements and attributes, escaped here; no XML
//! crate is worth a dependency for that).

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use swarm::config::model::agent::PYTHON_SETUP;
use swarm::run::expect::Check;

/// How a scenario ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every run met every expectation (and, in lockstep, gave the same trajectory).
    Pass,
    /// Some expectation failed, or a run could not be judged.
    Fail,
    /// Its runs disagreed: different trajectories in lockstep, or some passed and some failed.
    Flaky,
    /// Not run: its config has no `[expect]`, or needs a set-up not made (the `problem`).
    Skipped,
    /// Its config could not be loaded.
    Error,
}

impl Status {
    fn word(self) -> &'static str {
        match self {
            Self::Pass => "PASS",
            Self::Fail => "FAIL",
            Self::Flaky => "FLAKY",
            Self::Skipped => "SKIP",
            Self::Error => "ERROR",
        }
    }
}

/// The verdict on one config.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// The scenario's name (its config's stem, made unique).
    pub name: String,
    /// The config file.
    pub path: PathBuf,
    /// How it ended.
    pub status: Status,
    /// Wall time of all its runs.
    pub wall: Duration,
    /// Runs made.
    pub runs: usize,
    /// Runs that met every expectation.
    pub passes: usize,
    /// The expectations beside the measured values (of the first failing run, else the first).
    pub checks: Vec<Check>,
    /// What else went wrong (no report, differing trajectories, a config refused).
    pub problem: Option<String>,
    /// The run directory kept, if any.
    pub kept: Option<PathBuf>,
}

impl Verdict {
    fn of(path: &Path, status: Status, problem: Option<String>) -> Self {
        Self {
            name: path.file_stem().map_or_else(
                || path.display().to_string(),
                |s| s.to_string_lossy().into(),
            ),
            path: path.to_path_buf(),
            status,
            wall: Duration::ZERO,
            runs: 0,
            passes: 0,
            checks: Vec::new(),
            problem,
            kept: None,
        }
    }

    /// A config not run: without `[expect]` (`needs` is `None`), or needing a set-up.
    pub fn skipped(path: &Path, needs: Option<String>) -> Self {
        Self::of(path, Status::Skipped, needs)
    }

    /// A config that could not be loaded, and why.
    pub fn bad(path: &Path, error: &str) -> Self {
        Self::of(path, Status::Error, Some(error.to_string()))
    }

    /// The failed expectations (and the problem), one per entry.
    fn failures(&self) -> Vec<String> {
        let mut out: Vec<String> = self.problem.iter().cloned().collect();
        for c in self.checks.iter().filter(|c| !c.passed) {
            out.push(format!(
                "{}: measured {}, expected {}",
                c.name, c.measured, c.expected
            ));
        }
        out
    }
}

/// `PASS  name  1.61 s  verdict converged (want converged) · …`, failing checks marked ✗.
pub fn line(v: &Verdict) -> String {
    let mut out = format!(
        "{:<5} {}  {:.2} s",
        v.status.word(),
        v.name,
        v.wall.as_secs_f64()
    );
    if v.runs > 1 {
        let _ = write!(out, " ({} runs, {} passed)", v.runs, v.passes);
    }
    let checks: Vec<String> = v
        .checks
        .iter()
        .map(|c| {
            let mark = if c.passed { "" } else { "✗ " };
            format!("{mark}{} {} (want {})", c.name, c.measured, c.expected)
        })
        .collect();
    if !checks.is_empty() {
        let _ = write!(out, "  {}", checks.join(" · "));
    }
    if let Some(problem) = &v.problem {
        let _ = write!(out, "  ✗ {}", problem.replace('\n', "\n      "));
    }
    if let Some(dir) = &v.kept {
        let _ = write!(out, "  → kept {}", dir.display());
    }
    out
}

/// `N passed, M failed, S skipped (no [expect]) in T s`, with flaky and bad configs counted
/// among the failed and named apart, and the configs skipped for a set-up not made counted
/// apart with the command that makes it.
pub fn summary(all: &[Verdict], wall: Duration, interrupted: bool) -> String {
    let count = |s: Status| all.iter().filter(|v| v.status == s).count();
    let failed = count(Status::Fail) + count(Status::Flaky) + count(Status::Error);
    let mut out = format!("{} passed, {failed} failed", count(Status::Pass));
    let mut notes = Vec::new();
    if count(Status::Flaky) > 0 {
        notes.push(format!("{} flaky", count(Status::Flaky)));
    }
    if count(Status::Error) > 0 {
        notes.push(format!("{} bad config(s)", count(Status::Error)));
    }
    if !notes.is_empty() {
        let _ = write!(out, " ({})", notes.join(", "));
    }
    let skipped: Vec<&Verdict> = all.iter().filter(|v| v.status == Status::Skipped).collect();
    let _ = write!(out, ", {} skipped", skipped.len());
    let unset = skipped.iter().filter(|v| v.problem.is_some()).count();
    if unset == 0 {
        out.push_str(" (no [expect])");
    } else {
        // The Python venv is the one set-up a config can need (ConfigError::NotSetUp).
        let _ = write!(
            out,
            " ({} no [expect], {unset} need the Python set-up: {PYTHON_SETUP})",
            skipped.len() - unset
        );
    }
    let _ = write!(out, " in {:.1} s", wall.as_secs_f64());
    if interrupted {
        out.push_str("; interrupted");
    }
    out
}

/// The JUnit XML report: one `<testsuite>` with a `<testcase>` per scenario (and per bad
/// config, as an `<error>`); configs without `[expect]` are no scenarios and are left out.
pub fn junit(all: &[Verdict], wall: Duration) -> String {
    let cases: Vec<&Verdict> = all.iter().filter(|v| v.status != Status::Skipped).collect();
    let count = |f: &dyn Fn(&Verdict) -> bool| cases.iter().filter(|v| f(v)).count();
    let failures = count(&|v| matches!(v.status, Status::Fail | Status::Flaky));
    let errors = count(&|v| v.status == Status::Error);
    let head = format!(
        "tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"0\" time=\"{:.3}\"",
        cases.len(),
        wall.as_secs_f64()
    );
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(xml, "<testsuites name=\"swarm\" {head}>");
    let _ = writeln!(xml, "  <testsuite name=\"supervisor test\" {head}>");
    for v in cases {
        let folder = v
            .path
            .parent()
            .and_then(Path::file_name)
            .map_or_else(|| "scenarios".into(), |f| f.to_string_lossy().into_owned());
        let _ = write!(
            xml,
            "    <testcase name=\"{}\" classname=\"swarm.{}\" file=\"{}\" time=\"{:.3}\">",
            escape(&v.name),
            escape(&folder),
            escape(&v.path.display().to_string()),
            v.wall.as_secs_f64()
        );
        let mut detail: Vec<String> = v
            .checks
            .iter()
            .map(|c| {
                let mark = if c.passed { "ok" } else { "FAILED" };
                format!(
                    "{mark} {}: measured {}, expected {}",
                    c.name, c.measured, c.expected
                )
            })
            .collect();
        if let Some(dir) = &v.kept {
            detail.push(format!("run directory kept: {}", dir.display()));
        }
        let detail = escape(&detail.join("\n"));
        match v.status {
            Status::Pass => {
                let _ = write!(xml, "\n      <system-out>{detail}</system-out>\n    ");
            }
            Status::Fail | Status::Flaky => {
                let kind = if v.status == Status::Flaky {
                    "flaky"
                } else {
                    "expectation"
                };
                let _ = write!(
                    xml,
                    "\n      <failure message=\"{}\" type=\"{kind}\">{detail}</failure>\n    ",
                    escape(&v.failures().join("; "))
                );
            }
            Status::Error => {
                let _ = write!(
                    xml,
                    "\n      <error message=\"{}\" type=\"config\"/>\n    ",
                    escape(&v.failures().join("; "))
                );
            }
            Status::Skipped => {}
        }
        xml.push_str("</testcase>\n");
    }
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

pub use swarm::run::html_report::sections::escape;

#[cfg(test)]
mod tests {
    use super::*;

    fn check(name: &str, passed: bool) -> Check {
        Check {
            name: name.into(),
            expected: "≤ 10".into(),
            measured: "12 <&> \"q\"".into(),
            passed,
        }
    }

    #[test]
    fn escape_leaves_no_markup_and_no_forbidden_character() {
        assert_eq!(
            escape("a<b>&\"c'\n\u{1}é"),
            "a&lt;b&gt;&amp;&quot;c&apos;&#10;é"
        );
    }

    #[test]
    fn junit_counts_and_marks_failures_escaped() {
        let mut pass = Verdict::skipped(Path::new("configs/a.toml"), None);
        pass.status = Status::Pass;
        pass.checks = vec![check("max_ticks", true)];
        let mut fail = Verdict::skipped(Path::new("configs/b&c.toml"), None);
        fail.status = Status::Fail;
        fail.checks = vec![check("max_ticks", false)];
        fail.kept = Some("runs/x/b".into());
        let bad = Verdict::bad(Path::new("d.toml"), "d.toml: unknown field `x`");
        let skipped = Verdict::skipped(Path::new("e.toml"), None);
        let xml = junit(&[pass, fail, bad, skipped], Duration::from_millis(1500));
        assert!(
            xml.contains(
                "<testsuite name=\"supervisor test\" tests=\"3\" failures=\"1\" errors=\"1\""
            ),
            "{xml}"
        );
        assert_eq!(xml.matches("<testcase ").count(), 3, "{xml}");
        assert!(xml.contains("name=\"b&amp;c\""), "{xml}");
        assert!(xml.contains("<failure message=\"max_ticks: measured 12 &lt;&amp;&gt; &quot;q&quot;, expected ≤ 10\""), "{xml}");
        assert!(xml.contains("run directory kept: runs/x/b"), "{xml}");
        assert!(
            xml.contains("<error message=\"d.toml: unknown field `x`\""),
            "{xml}"
        );
        assert!(!xml.contains("e.toml"), "{xml}");
    }

    #[test]
    fn the_line_marks_failing_checks_and_names_the_kept_directory() {
        let mut v = Verdict::skipped(Path::new("b.toml"), None);
        v.status = Status::Fail;
        v.checks = vec![check("verdict", true), check("max_ticks", false)];
        v.kept = Some("runs/t/b".into());
        let l = line(&v);
        assert!(l.starts_with("FAIL  b  0.00 s"), "{l}");
        assert!(
            l.contains("verdict 12 <&> \"q\" (want ≤ 10) · ✗ max_ticks"),
            "{l}"
        );
        assert!(l.ends_with("→ kept runs/t/b"), "{l}");
    }
}
