//! Each agent's log keeps at most `[agent] log_cap_bytes` of what the agent printed, with a
//! last line saying how much was dropped, and the agent is never blocked by it: a program
//! that prints megabytes still runs its robot to convergence.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;

use common::{config, edit, ConfigCopy, Sandbox};

/// The rendezvous example behind a script that first prints 5 MB to stdout.
#[test]
fn a_flooding_agent_keeps_a_capped_log_and_its_robot_converges() {
    let example = PathBuf::from(env!("CARGO_BIN_EXE_supervisor"))
        .with_file_name("examples")
        .join("rendezvous");
    assert!(example.exists(), "{} is not built", example.display());
    let text = std::fs::read_to_string(config("rendezvous.toml")).unwrap();
    let text = edit(
        &text,
        "command = [\"../target/release/examples/rendezvous\"",
        "log_cap_bytes = 65536\ncommand = [\"./flood.sh\"",
    );
    let cfg = ConfigCopy::write("rendezvous.toml", &text);
    let script = cfg.path().parent().unwrap().join("flood.sh");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nhead -c 5000000 /dev/zero | tr '\\0' x\necho\nexec {:?} \"$@\"\n",
            example.display().to_string()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut sb = Sandbox::new("flooding-agent");
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let mut logs = 0;
    for entry in std::fs::read_dir(sb.out.join("logs")).unwrap().flatten() {
        if !entry.file_name().to_string_lossy().starts_with("agent-") {
            continue;
        }
        logs += 1;
        let text = std::fs::read_to_string(entry.path()).unwrap();
        assert!(
            text.len() < 65536 + 400,
            "{}: {} bytes",
            entry.path().display(),
            text.len()
        );
        assert!(
            text.contains("this log reached its cap of 65536 bytes")
                && text.contains("bytes written after that were dropped"),
            "{}: {}",
            entry.path().display(),
            &text[65536.min(text.len())..]
        );
    }
    assert_eq!(logs, 6, "one log per robot");
    sb.assert_clean();
}
