//! docs/PROTOCOL.md and docs/MATH.md are enough to write an agent from: the standard-library
//! Python agent `tests/fixtures/docs_agent.py`, written from those two documents alone (no
//! python/swarm_agent, no third-party module), runs every robot of paper-fig2-d-large over
//! Unix sockets and gives the built-in agent's trajectory byte for byte.
//!
//! Needs only the system's `python3`.

mod common;

use std::path::PathBuf;

use common::{config, ConfigCopy, Sandbox};

/// paper-fig2-d-large with `docs_agent.py` as every robot's program.
fn with_docs_agent() -> ConfigCopy {
    let agent = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/docs_agent.py");
    let table = format!(
        "[agent]\ncommand = [\"python3\", {:?}]\ntransports = [\"uds\"]\n\n[formation]\n",
        agent.display().to_string()
    );
    ConfigCopy::edited("paper-fig2-d-large.toml", &[("[formation]\n", &table)])
}

#[test]
fn an_agent_written_from_the_documents_gives_the_built_in_trajectory_byte_for_byte() {
    let mut reference = Sandbox::new("docs-ref");
    let cfg = config("paper-fig2-d-large.toml");
    let done = reference.run(&["run", cfg.to_str().unwrap(), "--transport", "uds"]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);

    let copy = with_docs_agent();
    let mut sb = Sandbox::new("docs-agent");
    let done = sb.run(&["run", copy.arg(), "--transport", "uds"]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged", "{report:#}");
    for agent in report["agents"].as_array().unwrap() {
        assert_eq!(agent["exit"], "exit status: 0", "{agent}");
    }
    assert_eq!(report["refused_input"]["total"], 0, "{report:#}");
    let ours = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let theirs = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    if ours != theirs {
        let (a, b) = (
            common::trajectory(&sb.out),
            common::trajectory(&reference.out),
        );
        let first = a.iter().zip(&b).position(|(x, y)| {
            (x.tick, x.id, x.x, x.y, x.vx, x.vy) != (y.tick, y.id, y.x, y.y, y.vx, y.vy)
        });
        panic!(
            "the documents' agent differs from the built-in one: first different row {first:?} \
             ({} rows against {})",
            a.len(),
            b.len()
        );
    }
    sb.assert_clean();
    reference.assert_clean();
}
