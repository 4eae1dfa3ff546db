//! `supervisor test` through the real binaries: a folder with a passing, a deliberately
//! failing and an expectation-less scenario (exit code, the measured value printed, the
//! failing run's directory kept and named, the passing one's removed, the JUnit file);
//! `--repeat` in lockstep; `[expect]` refused like the rest of a config.

mod common;

use std::path::{Path, PathBuf};

use common::{config, edit, Sandbox};

/// A folder of config files for one test, removed on drop.
struct Folder(PathBuf);

impl Folder {
    fn new(tag: &str) -> Self {
        let sb = Sandbox::new(tag);
        let dir = PathBuf::from(format!("{}-configs", sb.out.display()));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn arg(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(config(name)).unwrap()
}

/// A shipped config without its `[expect]` (and the comment above it).
fn without_expect(text: &str) -> String {
    let at = text
        .find("\n# What `supervisor test` checks")
        .expect("a shipped config with [expect]");
    text[..at + 1].to_string()
}

/// The stdout line of scenario `name`.
fn line_of<'a>(stdout: &'a str, name: &str) -> &'a str {
    stdout
        .lines()
        .find(|l| l.split_whitespace().nth(1) == Some(name))
        .unwrap_or_else(|| panic!("no line for {name}:\n{stdout}"))
}

#[test]
fn a_failing_scenario_fails_the_suite_keeps_its_run_and_shows_in_junit() {
    let folder = Folder::new("suite-configs");
    // trapped-despite-bound ends trapped after 2830 ticks: 100 is impossible.
    let impossible = edit(
        &shipped("trapped-despite-bound.toml"),
        "max_ticks = 2950",
        "max_ticks = 100",
    );
    folder.write("impossible.toml", &impossible);
    folder.write("passing.toml", &shipped("paper-fig1-trapped.toml"));
    folder.write(
        "plain.toml",
        &without_expect(&shipped("paper-fig1-trapped.toml")),
    );
    let mut sb = Sandbox::new("suite");
    let junit = PathBuf::from(format!("{}.junit.xml", sb.out.display()));
    let done = sb.run(&["test", folder.arg(), "--junit", junit.to_str().unwrap()]);
    let junit_text = std::fs::read_to_string(&junit);
    let _ = std::fs::remove_file(&junit);
    let all = format!("stdout:\n{}\nstderr:\n{}", done.stdout, done.stderr);
    assert_eq!(done.code, 1, "{all}");

    let failing = line_of(&done.stdout, "impossible");
    assert!(failing.starts_with("FAIL "), "{failing}");
    assert!(
        failing.contains("✗ max_ticks 2830 (want ≤ 100)"),
        "the measured tick count beside the expectation: {failing}"
    );
    assert!(
        failing.contains("verdict trapped (want trapped) ·"),
        "passing checks are shown too: {failing}"
    );
    let kept = sb.out.join("impossible");
    assert!(
        failing.ends_with(&format!("→ kept {}", kept.display())),
        "{failing}"
    );
    for file in [
        "report.json",
        "trajectory.csv",
        "trajectory.svg",
        "logs/world.log",
    ] {
        assert!(kept.join(file).exists(), "kept run lacks {file}");
    }
    assert!(
        line_of(&done.stdout, "passing").starts_with("PASS "),
        "{all}"
    );
    assert!(!sb.out.join("passing").exists(), "a passing run is removed");
    assert!(
        done.stdout.contains("SKIP  ") && done.stdout.contains("plain.toml  no [expect]"),
        "{all}"
    );
    assert!(
        done.stdout
            .contains("1 passed, 1 failed, 1 skipped (no [expect])"),
        "{all}"
    );

    let xml = junit_text.expect("the JUnit file");
    let doc = roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{e}:\n{xml}"));
    let suite = doc
        .descendants()
        .find(|n| n.has_tag_name("testsuite"))
        .expect("a <testsuite>");
    assert_eq!(suite.attribute("tests"), Some("2"), "{xml}");
    assert_eq!(suite.attribute("failures"), Some("1"), "{xml}");
    let cases: Vec<_> = suite
        .children()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    assert_eq!(cases.len(), 2, "one testcase per scenario: {xml}");
    for case in &cases {
        let time: f64 = case.attribute("time").unwrap().parse().unwrap();
        assert!(time >= 0.0);
    }
    let failed = cases
        .iter()
        .find(|c| c.attribute("name") == Some("impossible"))
        .expect("the failing testcase");
    let failure = failed
        .children()
        .find(|n| n.has_tag_name("failure"))
        .expect("a <failure>");
    assert!(
        failure
            .attribute("message")
            .unwrap()
            .contains("max_ticks: measured 2830, expected ≤ 100"),
        "{xml}"
    );
    assert!(
        failure
            .text()
            .unwrap()
            .contains(&kept.display().to_string()),
        "{xml}"
    );
    let passed = cases
        .iter()
        .find(|c| c.attribute("name") == Some("passing"))
        .expect("the passing testcase");
    assert!(!passed.children().any(|n| n.has_tag_name("failure")));
    sb.assert_clean();
}

#[test]
fn repeated_lockstep_runs_pass_with_identical_trajectories() {
    let folder = Folder::new("repeat-configs");
    folder.write("fig2.toml", &shipped("paper-fig2-d-large.toml"));
    let mut sb = Sandbox::new("repeat");
    let done = sb.run(&["test", folder.arg(), "--repeat", "2", "--keep"]);
    let all = format!("stdout:\n{}\nstderr:\n{}", done.stdout, done.stderr);
    assert_eq!(done.code, 0, "{all}");
    let line = line_of(&done.stdout, "fig2");
    assert!(line.starts_with("PASS "), "{line}");
    assert!(line.contains("(2 runs, 2 passed)"), "{line}");
    // --keep keeps both runs: the suite compared their trajectories; so does this test.
    let read = |k: u32| std::fs::read(sb.out.join(format!("fig2/r{k}/trajectory.csv"))).unwrap();
    assert_eq!(read(1), read(2));
    sb.assert_clean();
}

#[test]
fn an_unknown_expectation_is_refused_naming_the_field() {
    let folder = Folder::new("bad-expect");
    let text = edit(
        &shipped("paper-fig1-trapped.toml"),
        "verdict = \"trapped\"",
        "verdict = \"trapped\"\nmax_tick = 10",
    );
    let path = folder.write("typo.toml", &text);
    let mut sb = Sandbox::new("bad-expect");
    let done = sb.run(&["check", path.to_str().unwrap()]);
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(
        done.stderr.contains("typo.toml") && done.stderr.contains("unknown field `max_tick`"),
        "{}",
        done.stderr
    );
    // In a suite it is a bad config: named, counted, exit 2, nothing run.
    let done = sb.run(&["test", folder.arg()]);
    assert_eq!(done.code, 2, "{}", done.stdout);
    assert!(
        done.stdout.contains(&format!("ERROR {}", path.display()))
            && done.stdout.contains("unknown field `max_tick`"),
        "{}",
        done.stdout
    );
    assert!(
        done.stdout.contains("0 passed, 1 failed (1 bad config(s))"),
        "{}",
        done.stdout
    );
    sb.assert_clean();
}

#[test]
fn a_path_that_does_not_exist_is_a_usage_error() {
    let mut sb = Sandbox::new("no-path");
    let missing = Path::new(env!("CARGO_MANIFEST_DIR")).join("no-such-folder");
    let done = sb.run(&["test", missing.to_str().unwrap()]);
    assert_eq!(done.code, 2);
    assert!(
        done.stderr
            .contains("no-such-folder: no such file or folder"),
        "{}",
        done.stderr
    );
}
