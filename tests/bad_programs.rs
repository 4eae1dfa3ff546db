//! An agent program the kernel could not start is refused before anything starts, by
//! `check` and by `run` (exit 2, naming the robot, the program and the cause), instead of a
//! `run` that spawned the world and failed with exit 3 naming no robot: a script whose `#!`
//! interpreter does not exist, a script without its execute bit, a directory.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::time::Duration;

use common::{config, ConfigCopy, Sandbox};

/// paper-fig2-d-large with robot 3's agent `./<name>`, a file of `text` and `mode` beside the
/// config (or a directory of that name when `text` is `None`).
fn with_program(name: &str, text: Option<&str>, mode: u32) -> ConfigCopy {
    let base = std::fs::read_to_string(config("paper-fig2-d-large.toml")).unwrap();
    let copy = ConfigCopy::write(
        "paper-fig2-d-large.toml",
        &common::edit(
            &base,
            "id = 3\n",
            &format!("id = 3\nagent = [\"./{name}\"]\n"),
        ),
    );
    let path = copy.path().parent().unwrap().join(name);
    match text {
        Some(text) => {
            std::fs::write(&path, text).unwrap();
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
        }
        None => std::fs::create_dir(&path).unwrap(),
    }
    copy
}

/// `check` and `run` of `cfg` both exit 2 with every one of `words` said, and `run` starts
/// nothing (no report, nothing of the run left).
#[track_caller]
fn refused_by_check_and_run(cfg: &ConfigCopy, words: &[&str]) {
    for command in ["check", "run"] {
        let mut sb = Sandbox::new(&format!("bad-program-{command}"));
        sb.spawn(&[command, cfg.arg()]);
        let done = sb.wait(Duration::from_secs(120));
        assert_eq!(done.code, 2, "{command}: {}\n{}", done.stdout, done.stderr);
        for w in words {
            assert!(
                done.stderr.contains(w),
                "{command}: no {w:?} in {}",
                done.stderr
            );
        }
        assert!(!sb.out.join("report.json").exists(), "{command} ran");
        sb.assert_clean();
    }
}

#[test]
fn a_script_whose_interpreter_does_not_exist_is_refused() {
    let cfg = with_program(
        "badshebang.sh",
        Some("#!/nonexistent/bin/python3\nprint('never')\n"),
        0o755,
    );
    refused_by_check_and_run(
        &cfg,
        &[
            "formation.robots[2].agent",
            "robot 3",
            "badshebang.sh",
            "/nonexistent/bin/python3",
            "does not exist",
        ],
    );
}

#[test]
fn a_script_without_its_execute_bit_is_refused_saying_what_to_do() {
    let cfg = with_program("plain.sh", Some("#!/bin/sh\nexit 0\n"), 0o644);
    refused_by_check_and_run(
        &cfg,
        &[
            "robot 3",
            "plain.sh",
            "is not executable (chmod +x it, or name its interpreter first)",
        ],
    );
}

#[test]
fn a_directory_as_the_program_is_refused() {
    let cfg = with_program("controller", None, 0);
    refused_by_check_and_run(&cfg, &["robot 3", "controller", "is a directory"]);
}
