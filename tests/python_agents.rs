//! Python agents (python/swarm_agent over the iceoryx2 Python bindings) through the real
//! world and supervisor: the paper's law in Python gives the Rust agents' trajectory byte for
//! byte, on both transports it speaks; Python, Rust-example and built-in agents mix in one
//! run, and drive unicycles and double integrators alike (through the observation's self
//! entry) and read the headings and velocities of the robots they sense (their motion
//! entries); a Python program that opens its port with the wrong type is refused by iceoryx2's
//! type check and named; NaN from Python is contained like NaN from Rust.
//!
//! Needs `python/.venv` (docs/guides/controllers.md: "The Python set-up"). Without it each test says
//! so and returns, unless `SWARM_REQUIRE_PYTHON` is set (CI sets it), where it fails.

mod common;

use std::path::PathBuf;

use common::{config, edit, trajectory, ConfigCopy, Sandbox};

/// The venv's Python, or `None` (after saying why) when it is not set up.
fn python() -> Option<PathBuf> {
    let python = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("python/.venv/bin/python");
    if python.exists() {
        return Some(python);
    }
    let why = format!(
        "{} is missing: python3 -m venv python/.venv && python/.venv/bin/pip install ./python",
        python.display()
    );
    common::skip::skip(common::skip::Need::Python, &why);
    None
}

/// A path inside the repository, quoted for TOML.
fn repo(path: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path);
    format!("{:?}", p.display().to_string())
}

/// Runs `cfg` with `args` and returns the sandbox (exit code checked against `code`).
fn run(tag: &str, cfg: &str, args: &[&str], code: i32) -> Sandbox {
    let mut sb = Sandbox::new(tag);
    let mut all = vec!["run", cfg];
    all.extend(args);
    let done = sb.run(&all);
    assert_eq!(done.code, code, "{tag}: {}\n{}", done.stdout, done.stderr);
    sb
}

fn same_trajectory(a: &Sandbox, b: &Sandbox) -> bool {
    std::fs::read(a.out.join("trajectory.csv")).unwrap()
        == std::fs::read(b.out.join("trajectory.csv")).unwrap()
}

#[test]
fn the_paper_law_in_python_gives_the_rust_trajectory_byte_for_byte() {
    if python().is_none() {
        return;
    }
    let rust = run(
        "py-ref",
        config("paper-fig2-d-large.toml").to_str().unwrap(),
        &[],
        0,
    );
    let shipped = config("paper-fig2-python.toml");
    for transport in ["iceoryx2-events", "uds"] {
        let sb = run(
            &format!("py-{transport}"),
            shipped.to_str().unwrap(),
            &["--transport", transport],
            0,
        );
        assert_eq!(sb.report()["outcome"]["verdict"], "converged");
        assert!(
            same_trajectory(&sb, &rust),
            "{transport}: Python and Rust differ"
        );
        for agent in sb.report()["agents"].as_array().unwrap() {
            assert_eq!(agent["exit"], "exit status: 0", "{agent}");
        }
        sb.assert_clean();
    }
    // The default transport is one the config's agents speak; the futex path is refused.
    let sb = run("py-default", shipped.to_str().unwrap(), &[], 0);
    assert!(same_trajectory(&sb, &rust));
    let mut refused = Sandbox::new("py-futex");
    let done = refused.run(&["run", shipped.to_str().unwrap(), "--transport", "iceoryx2"]);
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(done.stderr.contains("agent.transports"), "{}", done.stderr);
    rust.assert_clean();
}

#[test]
fn python_rust_example_and_built_in_agents_mix_in_one_run() {
    let Some(python) = python() else { return };
    let python = format!("{:?}", python.display().to_string());
    let paper_law = PathBuf::from(env!("CARGO_BIN_EXE_supervisor"))
        .with_file_name("examples")
        .join("paper_law");
    let text = std::fs::read_to_string(config("paper-fig2-d-large.toml")).unwrap();
    let text = edit(
        &text,
        "id = 2\n",
        &format!(
            "id = 2\nagent = [{python}, {}]\n",
            repo("python/examples/formation.py")
        ),
    );
    let text = edit(
        &text,
        "id = 3\n",
        &format!("id = 3\nagent = [{:?}]\n", paper_law.display().to_string()),
    );
    let text = edit(
        &text,
        "[formation]\n",
        "[agent]\ntransports = [\"iceoryx2-events\", \"uds\"]\n\n[formation]\n",
    );
    let mixed = ConfigCopy::write("paper-fig2-mixed.toml", &text);
    let rust = run(
        "mix-ref",
        config("paper-fig2-d-large.toml").to_str().unwrap(),
        &[],
        0,
    );
    let sb = run("mix", mixed.arg(), &[], 0);
    assert!(
        same_trajectory(&sb, &rust),
        "a mixed swarm must move as the built-in one"
    );
    sb.assert_clean();
    rust.assert_clean();
}

/// Shipped config `name` cut to 600 ticks, as it is and with every agent the Python program
/// `program` (a repository path) run by `python` (quoted) over Unix sockets, `agent` added to
/// its `[agent]` table.
fn cut_with_python(
    name: &str,
    python: &str,
    program: &str,
    agent: &str,
) -> (ConfigCopy, ConfigCopy) {
    let text = std::fs::read_to_string(config(name)).unwrap();
    let text = edit(&text, "max_ticks = 100000", "max_ticks = 600");
    let rust_config = ConfigCopy::write(name, &text);
    let table = format!(
        "[agent]\ncommand = [{python}, {}]\ntransports = [\"uds\"]\n{agent}\n[formation]\n",
        repo(program)
    );
    let text = edit(&text, "[formation]\n", &table);
    (rust_config, ConfigCopy::write(name, &text))
}

#[test]
fn the_paper_law_in_python_drives_unicycles_and_double_integrators_as_rust_does() {
    let Some(python) = python() else { return };
    let python = format!("{:?}", python.display().to_string());
    for name in [
        "paper-fig2-unicycle.toml",
        "paper-fig2-double-integrator.toml",
    ] {
        let (rust_config, python_config) =
            cut_with_python(name, &python, "python/examples/formation.py", "");
        let rust = run("py-dyn-ref", rust_config.arg(), &[], 1);
        let sb = run("py-dyn", python_config.arg(), &[], 1);
        let header = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
        assert!(header.starts_with("tick,time,id,x,y,vx,vy,"), "{name}");
        assert!(
            same_trajectory(&sb, &rust),
            "{name}: Python and Rust differ"
        );
        sb.assert_clean();
        rust.assert_clean();
    }
}

#[test]
fn python_agents_read_the_headings_and_velocities_of_the_robots_they_sense() {
    let Some(python) = python() else { return };
    let python = format!("{:?}", python.display().to_string());
    for (name, kind) in [
        ("paper-fig2-unicycle.toml", "h"),
        ("paper-fig2-double-integrator.toml", "v"),
    ] {
        let (rust_config, python_config) = cut_with_python(
            name,
            &python,
            "tests/fixtures/motion_log.py",
            "params = { log = \"motion-{id}.csv\" }\n",
        );
        let rust = run(
            "py-motion-ref",
            rust_config.arg(),
            &["--record-observations"],
            1,
        );
        let sb = run("py-motion", python_config.arg(), &[], 1);
        assert!(
            same_trajectory(&sb, &rust),
            "{name}: Python and Rust differ"
        );
        sb.assert_clean();
        let mut lines = 0;
        for id in 1..=4 {
            // What the built-in agent received, as the Python log's `tick,id,kind,x,y` with
            // the floats as bits (Rust and Python write exponents differently).
            let line = |f: &[&str]| {
                let bits = |v: &str| v.parse::<f64>().unwrap().to_bits();
                format!("{},{},{},{},{}", f[0], f[1], f[2], bits(f[3]), bits(f[4]))
            };
            let sent: Vec<String> = common::observation_log(&rust, id)
                .iter()
                .filter(|f| matches!(f[2].as_str(), "16" | "32"))
                .map(|f| line(&[&f[0], &f[1], kind, &f[6], &f[7]]))
                .collect();
            // The agent runs in its config's directory, where its log is.
            let log = python_config
                .path()
                .with_file_name(format!("motion-{id}.csv"));
            let read = std::fs::read_to_string(log).unwrap();
            let read: Vec<String> = read
                .lines()
                .map(|l| line(&l.split(',').collect::<Vec<_>>()))
                .collect();
            assert_eq!(read, sent, "{name}: robot {id}'s sensed motions");
            lines += sent.len();
        }
        assert!(lines > 0, "{name}: the robots must sense each other");
    }
}

#[test]
fn a_python_port_of_the_wrong_type_is_refused_and_named() {
    let Some(python) = python() else { return };
    let python = format!("{:?}", python.display().to_string());
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[
            (
                "id = 2\n",
                &format!(
                    "id = 2\nagent = [{python}, {}]\n",
                    repo("tests/fixtures/wrong_command_type.py")
                ),
            ),
            (
                "[formation]\n",
                "[agent]\ntransports = [\"iceoryx2-events\"]\n\n[formation]\n",
            ),
        ],
    );
    let sb = run("py-wrong-type", cfg.arg(), &[], 3);
    let summary = sb.report()["summary"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(
        summary.contains("robot 2") && summary.contains("IncompatibleTypes"),
        "{summary}"
    );
    sb.assert_clean();
}

#[test]
fn nan_from_python_is_rejected_and_the_robot_holds_still() {
    let Some(python) = python() else { return };
    let python = format!("{:?}", python.display().to_string());
    let program = "from swarm_agent import run; run(lambda obs: (float('nan'), 0.0))";
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[
            ("max_ticks = 100000", "max_ticks = 300"),
            (
                "id = 2\n",
                &format!("id = 2\nagent = [{python}, \"-c\", {program:?}]\n"),
            ),
            (
                "[formation]\n",
                "[agent]\ntransports = [\"iceoryx2-events\"]\n\n[formation]\n",
            ),
        ],
    );
    let sb = run("py-nan", cfg.arg(), &[], 1);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "timeout");
    assert_eq!(
        report["rejected_commands"], report["ticks"],
        "every robot-2 command rejected"
    );
    let rows = trajectory(&sb.out);
    let robot2: Vec<_> = rows.iter().filter(|r| r.id == 2).collect();
    assert!(
        rows.iter().all(|r| r.x.is_finite() && r.y.is_finite())
            && robot2
                .iter()
                .all(|r| r.x == robot2[0].x && r.y == robot2[0].y),
        "robot 2 must hold still and nothing may become non-finite"
    );
    sb.assert_clean();
}

#[test]
fn a_twenty_line_python_rendezvous_matches_the_rust_example() {
    if python().is_none() {
        return;
    }
    let rust = run(
        "rv-rust",
        config("rendezvous.toml").to_str().unwrap(),
        &["--transport", "iceoryx2-events"],
        0,
    );
    let sb = run(
        "rv-python",
        config("rendezvous-python.toml").to_str().unwrap(),
        &[],
        0,
    );
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    for file in ["report.json", "trajectory.svg"] {
        assert!(sb.out.join(file).exists(), "{file} missing");
    }
    assert!(
        same_trajectory(&sb, &rust),
        "Python and Rust rendezvous differ"
    );
    sb.assert_clean();
    rust.assert_clean();
}

#[test]
fn garbage_observations_to_a_python_agent_are_dropped_and_the_run_goes_on() {
    if python().is_none() {
        return;
    }
    let shipped = config("paper-fig2-python.toml");
    let reference = run(
        "py-garbage-ref",
        shipped.to_str().unwrap(),
        &["--transport", "uds"],
        0,
    );
    common::agent_survives_garbage(
        "py-garbage",
        &shipped,
        &reference,
        "refused a malformed observation datagram",
    );
    reference.assert_clean();
}

/// The supervisor's SIGTERM at the end of a run often reaches a Python agent that has just
/// seen the world go away and is on its way out. That must still be a clean exit (status 0,
/// stdout flushed), whether the stop comes right after `run` returns or while the
/// interpreter tears down (CI once saw a Python agent of a converged run "killed by signal
/// 15"). The fixture plays the world with a socket that takes the hello and goes away.
#[test]
fn a_stop_reaching_a_python_agent_on_its_way_out_is_a_clean_exit() {
    let Some(python) = python() else { return };
    let sb = Sandbox::new("py-stop-late");
    std::fs::create_dir_all(&sb.root).unwrap();
    let fixture =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/stop_after_run.py");
    let out = std::process::Command::new(python)
        .arg(fixture)
        .arg(&sb.root)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{:?}\n{stdout}\n{stderr}",
        out.status
    );
    assert!(
        stdout.contains("SIGTERM after run: SystemExit(0)"),
        "{stdout}\n{stderr}"
    );
    // The scratch root goes with the sandbox (its socket file stays, as a real agent's does).
}
