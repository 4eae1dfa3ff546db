//! A test that cannot run on this machine says so where a person sees it, and `tools/test`
//! (the README's test command) lists it in its summary with the command that enables it.
//!
//! cargo's harness hides what a passing test prints, so a skip that only printed would pass
//! unseen. [`skip`] therefore writes straight to stderr, past the capture, and appends one
//! line to the file `SWARM_SKIP_LOG` names (`tools/test` sets it). Where CI sets the need's
//! `SWARM_REQUIRE_*` variable, a skip fails the test instead.

use std::io::Write;

/// What a skipped test lacked; each names the variable that makes it required and the
/// command that provides it.
#[derive(Clone, Copy, Debug)]
pub enum Need {
    /// `python/.venv` with the `swarm_agent` package.
    Python,
    /// A headless Chromium (or `SWARM_BROWSER`).
    Browser,
    /// Root: a second user, network namespaces.
    Root,
    /// A build with the `dds` feature (the system's Cyclone DDS and its idlc).
    Dds,
    /// The dora peer transport: the `swarm-dora` binaries and the dora CLI.
    Dora,
}

impl Need {
    /// The variable under which a skip fails the test instead (CI sets them).
    fn required_by(self) -> &'static str {
        match self {
            Need::Python => "SWARM_REQUIRE_PYTHON",
            Need::Browser => "SWARM_REQUIRE_BROWSER",
            Need::Root => "SWARM_REQUIRE_ROOT",
            Need::Dds => "SWARM_REQUIRE_DDS",
            Need::Dora => "SWARM_REQUIRE_DORA",
        }
    }

    /// The need's name in the skip log (tools/test groups by it).
    fn label(self) -> &'static str {
        match self {
            Need::Python => "python",
            Need::Browser => "browser",
            Need::Root => "root",
            Need::Dds => "dds",
            Need::Dora => "dora",
        }
    }
}

/// Records that the calling test does not run for lack of `need` (`why` says what exactly
/// is missing); fails the test instead when the need's `SWARM_REQUIRE_*` variable is set.
pub fn skip(need: Need, why: &str) {
    let why = why.replace(['\n', '\t'], " ");
    assert!(
        std::env::var_os(need.required_by()).is_none(),
        "{why} (and {} is set)",
        need.required_by()
    );
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let test = format!("{}::{test}", env!("CARGO_CRATE_NAME"));
    let _ = writeln!(std::io::stderr(), "skipped: {test}: {why}");
    if let Some(log) = std::env::var_os("SWARM_SKIP_LOG") {
        let line = format!("{}\t{test}\t{why}\n", need.label());
        // One write of one short line to a file opened for appending: lines of concurrent
        // tests do not interleave.
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
        {
            let _ = f.write_all(line.as_bytes());
        }
    }
}
