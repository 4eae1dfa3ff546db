//! A skipped test is never silent: `common::skip` writes the test's name and reason to the
//! log `tools/test` summarises, and under the need's `SWARM_REQUIRE_*` variable (CI) a skip
//! is a failure. Each case runs this test binary again on [`a_test_that_lacks_a_browser`].

mod common;

use std::process::Command;

/// Set in the child run only: outside it the helper test has nothing to lack.
const CHILD: &str = "SWARM_SKIP_LOG_CHILD";

/// Skips for lack of a browser when run as the child of the cases below.
#[test]
#[ignore = "run by the cases below as a child process"]
fn a_test_that_lacks_a_browser() {
    if std::env::var_os(CHILD).is_some() {
        common::skip::skip(common::skip::Need::Browser, "no chromium\tfor this case");
    }
}

/// Runs the helper test in a child with `envs`; its exit status and the log's contents.
fn child(envs: &[(&str, &str)]) -> (bool, String) {
    // An empty file in a directory of its own, removed when this returns.
    let file = common::ConfigCopy::write("skips.log", "");
    let log = file.path();
    let mut cmd = Command::new(std::env::current_exe().unwrap());
    cmd.args(["--exact", "a_test_that_lacks_a_browser", "--ignored"])
        .env(CHILD, "1")
        .env("SWARM_SKIP_LOG", log)
        .env_remove("SWARM_REQUIRE_BROWSER");
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    (
        out.status.success(),
        std::fs::read_to_string(log).unwrap_or_default(),
    )
}

#[test]
fn a_skip_is_logged_with_the_test_its_need_and_its_reason() {
    let (passed, log) = child(&[]);
    assert!(passed, "a skip passes where nothing requires the browser");
    assert_eq!(
        log,
        "browser\tskip_log::a_test_that_lacks_a_browser\tno chromium for this case\n"
    );
}

#[test]
fn a_skip_fails_where_the_need_is_required() {
    let (passed, log) = child(&[("SWARM_REQUIRE_BROWSER", "1")]);
    assert!(!passed, "SWARM_REQUIRE_BROWSER turns a skip into a failure");
    assert_eq!(
        log, "",
        "a required need that is missing is a failure, not a skip"
    );
}
