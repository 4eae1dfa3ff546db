//! A run's `--iox-root` is the run's own: the supervisor creates it and removes it at the
//! end, so it refuses (exit 2, naming it) a directory that already exists instead of taking
//! it, and with it the user's files, along at the end.

mod common;

use common::{config, Sandbox};

#[test]
fn an_existing_root_is_refused_and_left_as_it_was() {
    let sb = Sandbox::new("iox-root");
    let root = std::env::temp_dir().join(format!("swarm-test-precious-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("sub")).unwrap();
    std::fs::write(root.join("precious.txt"), "precious\n").unwrap();
    let path = config("paper-fig2-d-large.toml");
    let out = sb.out.clone();
    let done = std::process::Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .args(["run", path.to_str().unwrap(), "--no-record", "--iox-prefix"])
        .arg(&sb.prefix)
        .arg("--iox-root")
        .arg(&root)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    let precious = std::fs::read_to_string(root.join("precious.txt"));
    let sub = root.join("sub").is_dir();
    let _ = std::fs::remove_dir_all(&root);
    assert_eq!(done.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("--iox-root {}", root.display()))
            && stderr.contains("does not exist yet"),
        "{stderr}"
    );
    assert_eq!(precious.ok().as_deref(), Some("precious\n"));
    assert!(sub, "the user's sub-directory went");
    // Refused before anything started: no run directory, nothing of the namespace.
    assert!(!out.join("report.json").exists());
    sb.assert_clean();
}
