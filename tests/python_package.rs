//! python/ as a package: a fresh venv with `pip install ./python` (nothing else) runs the
//! shipped Python config from outside the repository with the built-in agent's trajectory,
//! byte for byte; and a clone without the repository's venv gets its Python configs
//! skipped by `supervisor test`, with the set-up command, while a missing program of a
//! user's own stays a bad config.
//!
//! The install needs PyPI (the pinned iceoryx2 bindings, setuptools to build): when it
//! fails the test says so and returns, unless `SWARM_REQUIRE_PYTHON` is set (CI sets it).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use common::{config, edit, ConfigCopy, Sandbox};
use swarm::config::model::agent::PYTHON_SETUP;

/// The repository's path `path`.
fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A fresh venv at `dir` with `pip install <repo>/python` in it: its Python, or `None`
/// (after saying why) when the install failed and Python is not required.
fn fresh_venv(dir: &Path) -> Option<PathBuf> {
    let made = Command::new("python3")
        .args(["-m", "venv"])
        .arg(dir)
        .output()
        .expect("python3");
    let install = made.status.success().then(|| {
        Command::new(dir.join("bin/pip"))
            .args(["install", "--quiet", "--disable-pip-version-check"])
            .arg(repo("python"))
            .output()
            .expect("pip")
    });
    match install {
        Some(out) if out.status.success() => Some(dir.join("bin/python")),
        failed => {
            let out = failed.unwrap_or(made);
            let why = format!(
                "a fresh venv with pip install ./python failed (PyPI unreachable?): {}",
                String::from_utf8_lossy(&out.stderr)
            );
            common::skip::skip(common::skip::Need::Python, &why);
            None
        }
    }
}

#[test]
fn a_fresh_venv_with_the_package_runs_the_python_config_from_outside_the_repository() {
    let name = "paper-fig2-python.toml";
    let shipped = std::fs::read_to_string(config(name)).unwrap();
    let formation = repo("python/examples/formation.py");
    // The venv beside the copy, in the copy's own temporary directory (removed on drop).
    let probe = ConfigCopy::write(name, &shipped);
    let dir = probe.path().parent().unwrap().to_path_buf();
    let Some(python) = fresh_venv(&dir.join("venv")) else {
        return;
    };
    let help = Command::new(&python)
        .args(["-m", "swarm_agent", "--help"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(help.status.success(), "{text}");
    for said in [
        "run(controller)",
        "SWARM_ROBOT_ID",
        "SWARM_IOX_ROOT",
        "docs/PROTOCOL.md",
    ] {
        assert!(text.contains(said), "--help does not say {said}: {text}");
    }
    let copied = edit(
        &shipped,
        r#"command = ["../python/.venv/bin/python", "../python/examples/formation.py"]"#,
        &format!(
            "command = [{:?}, {:?}]",
            python.display().to_string(),
            formation.display().to_string()
        ),
    );
    std::fs::write(probe.path(), copied).unwrap();

    let mut reference = Sandbox::new("pkg-ref");
    let done = reference.run(&["run", config("paper-fig2-d-large.toml").to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}", done.stderr);

    let mut sb = Sandbox::new("pkg-venv");
    let mut cmd = sb.command(&["run", name]);
    cmd.current_dir(&dir);
    sb.spawn_command(cmd);
    let done = sb.wait(Duration::from_secs(300));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    assert!(
        std::fs::read(sb.out.join("trajectory.csv")).unwrap()
            == std::fs::read(reference.out.join("trajectory.csv")).unwrap(),
        "the installed package's run differs from the built-in agent's"
    );
    sb.assert_clean();
    reference.assert_clean();
}

#[test]
fn without_the_repositorys_venv_its_python_configs_are_skipped_and_a_users_missing_program_is_bad()
{
    // A clone without the venv: configs/ beside an empty python/ folder.
    let clone = ConfigCopy::write("README", "");
    let root = clone.path().parent().unwrap();
    std::fs::create_dir_all(root.join("configs")).unwrap();
    std::fs::create_dir_all(root.join("python")).unwrap();
    let python_config = root.join("configs/paper-fig2-python.toml");
    std::fs::copy(config("paper-fig2-python.toml"), &python_config).unwrap();

    let mut sb = Sandbox::new("pkg-skip");
    let done = sb.run(&["test", root.join("configs").to_str().unwrap()]);
    let all = format!("{}\n{}", done.stdout, done.stderr);
    assert_eq!(done.code, 0, "{all}");
    let line = done
        .stdout
        .lines()
        .find(|l| l.starts_with("SKIP"))
        .unwrap_or_else(|| {
            panic!("no SKIP line: {all}");
        });
    assert!(
        line.contains("paper-fig2-python.toml") && line.ends_with(PYTHON_SETUP),
        "{line}"
    );
    assert!(
        done.stdout.contains(&format!(
            "0 passed, 0 failed, 1 skipped (0 no [expect], 1 need the Python set-up: {PYTHON_SETUP})"
        )),
        "{all}"
    );
    // `check` and `run` still refuse it (exit 2), naming the field and the set-up.
    let done = sb.run(&["check", python_config.to_str().unwrap()]);
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(
        done.stderr.contains("field `agent.command`") && done.stderr.contains(PYTHON_SETUP),
        "{}",
        done.stderr
    );

    // A program of the user's own that does not exist is a bad config, even a Python one.
    let text = std::fs::read_to_string(&python_config).unwrap();
    let text = edit(&text, "../python/.venv/bin/python", "../my-venv/bin/python");
    std::fs::write(&python_config, text).unwrap();
    let done = sb.run(&["test", root.join("configs").to_str().unwrap()]);
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stdout.contains("ERROR") && done.stdout.contains("my-venv/bin/python"),
        "{}",
        done.stdout
    );
    sb.assert_clean();
}
