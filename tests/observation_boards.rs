//! Observations on the futex path's boards (docs/PROTOCOL.md §2, §5) through the real
//! world, supervisor and agents: in one run the built-in agents read their boards while two
//! programs that never open one (as a program built against an earlier library, or written
//! to the protocol without boards) are served through their queues, and the swarm moves byte
//! for byte as a run with every observation on the queue; an agent that looks for a board
//! the world did not create is served through the queue too (no agent waits for a board
//! nobody writes); a world whose open-files limit has no room for every board gives boards
//! to as many robots as fit and serves the rest through their queues, byte for byte as
//! before; and a bad `SWARM_OBSERVATIONS` is refused by name (exit 2) before anything starts.

mod common;

use std::path::PathBuf;

use common::{config, logs_text, trajectory_bytes, ConfigCopy, Sandbox};

/// The Rust example that runs the paper's law through the agent API (built by `cargo test`).
fn paper_law() -> String {
    let path = PathBuf::from(env!("CARGO_BIN_EXE_supervisor"))
        .with_file_name("examples")
        .join("paper_law");
    format!("{:?}", path.display().to_string())
}

/// `supervisor run CFG --transport iceoryx2` with `SWARM_OBSERVATIONS` set to `observations`
/// (unset: `None`), in a sandbox tagged `tag`.
fn run(tag: &str, cfg: &str, observations: Option<&str>) -> (Sandbox, common::Finished) {
    let mut sb = Sandbox::new(tag);
    let mut cmd = sb.command(&["run", cfg, "--transport", "iceoryx2"]);
    cmd.env_remove("SWARM_OBSERVATIONS");
    if let Some(value) = observations {
        cmd.env("SWARM_OBSERVATIONS", value);
    }
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    (sb, done)
}

/// The world's log of the run in `sb`.
fn world_log(sb: &Sandbox) -> String {
    std::fs::read_to_string(sb.out.join("logs/world.log")).unwrap_or_default()
}

/// grid16 with robots 2 and 3 run by the paper-law example under `SWARM_OBSERVATIONS=value`.
fn grid16_with_examples(value: &str) -> ConfigCopy {
    let program = |id: u32| {
        format!(
            "id = {id}\nagent = [\"/usr/bin/env\", \"SWARM_OBSERVATIONS={value}\", {}]\n",
            paper_law()
        )
    };
    ConfigCopy::edited(
        "grid16.toml",
        &[("id = 2\n", &program(2)), ("id = 3\n", &program(3))],
    )
}

#[test]
fn board_and_queue_agents_in_one_run_move_as_an_all_queue_run() {
    let grid16 = config("grid16.toml");
    let (queue, done) = run("obs-queue", grid16.to_str().unwrap(), Some("queue"));
    assert_eq!(done.code, 0, "{}", done.stderr);
    assert!(
        !world_log(&queue).contains("through its board"),
        "SWARM_OBSERVATIONS=queue: no board is written\n{}",
        world_log(&queue)
    );

    let (boards, done) = run("obs-board", grid16.to_str().unwrap(), None);
    assert_eq!(done.code, 0, "{}", done.stderr);
    assert_eq!(
        trajectory_bytes(&boards),
        trajectory_bytes(&queue),
        "every robot on its board moves as on the queue"
    );

    let mixed = grid16_with_examples("queue");
    let (sb, done) = run("obs-mixed", mixed.arg(), None);
    assert_eq!(
        done.code,
        0,
        "a queue-only agent among board readers: {}\n{}",
        done.stderr,
        logs_text(&sb.out)
    );
    let log = world_log(&sb);
    for (robot, way) in [(1, "board"), (2, "queue"), (3, "queue"), (16, "board")] {
        let line = format!("observations go through its {way} robot={robot}");
        assert!(log.contains(&line), "world log lacks {line:?}:\n{log}");
    }
    assert_eq!(
        trajectory_bytes(&sb),
        trajectory_bytes(&queue),
        "a swarm of board and queue agents moves as an all-queue one"
    );
    for sb in [&queue, &boards, &sb] {
        sb.assert_clean();
    }
}

#[test]
fn an_agent_looking_for_a_board_the_world_did_not_create_is_served_through_the_queue() {
    let grid16 = config("grid16.toml");
    let (reference, done) = run("obs-ref", grid16.to_str().unwrap(), Some("queue"));
    assert_eq!(done.code, 0, "{}", done.stderr);
    // The world has the boards off; robots 2 and 3 look for theirs, as an agent of this
    // library does in a run of a world without boards.
    let cfg = grid16_with_examples("board");
    let (sb, done) = run("obs-noboard", cfg.arg(), Some("queue"));
    assert_eq!(done.code, 0, "{}\n{}", done.stderr, logs_text(&sb.out));
    assert!(
        !world_log(&sb).contains("through its board"),
        "the world wrote no board\n{}",
        world_log(&sb)
    );
    assert_eq!(trajectory_bytes(&sb), trajectory_bytes(&reference));
    reference.assert_clean();
    sb.assert_clean();
}

#[test]
fn a_bad_observations_switch_is_refused_by_name() {
    let (sb, done) = run(
        "obs-bad",
        config("grid16.toml").to_str().unwrap(),
        Some("boards"),
    );
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(
        done.stderr.contains("SWARM_OBSERVATIONS=\"boards\""),
        "the variable and its value are named: {}",
        done.stderr
    );
    sb.assert_clean();
}

#[test]
fn robots_beyond_the_open_files_limit_read_the_queue_and_move_as_with_boards() {
    let grid16 = config("grid16.toml");
    let (queue, done) = run("obs-fdref", grid16.to_str().unwrap(), Some("queue"));
    assert_eq!(done.code, 0, "{}", done.stderr);

    // 16 robots' queues take 16 * 16 + 64 = 320 descriptors of the world's budget
    // (world/descriptors.rs); a limit of 360 leaves room for (360 - 320) / 6 = 6 boards.
    let mut sb = Sandbox::new("obs-fdlimit");
    let mut cmd = sb.command(&["run", grid16.to_str().unwrap(), "--transport", "iceoryx2"]);
    cmd.env_remove("SWARM_OBSERVATIONS");
    // SAFETY: between fork and exec the closure only calls setrlimit, which is
    // async-signal-safe, on a struct it owns.
    unsafe {
        use std::os::unix::process::CommandExt;
        cmd.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 360,
                rlim_max: 360,
            };
            if libc::setrlimit(libc::RLIMIT_NOFILE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    sb.spawn_command(cmd);
    let done = sb.wait(std::time::Duration::from_secs(300));
    assert_eq!(done.code, 0, "{}\n{}", done.stderr, logs_text(&sb.out));
    let log = world_log(&sb);
    assert!(
        log.contains("observation boards for the first 6 robots only"),
        "the world says how many robots got a board:\n{log}"
    );
    for robot in 1..=16 {
        let line = format!("observations go through its board robot={robot}\n");
        assert_eq!(
            log.contains(&line),
            robot <= 6,
            "robot {robot}: a board for the first 6 only:\n{log}"
        );
    }
    assert_eq!(
        trajectory_bytes(&sb),
        trajectory_bytes(&queue),
        "robots with and without boards move as an all-queue run"
    );
    queue.assert_clean();
    sb.assert_clean();
}
