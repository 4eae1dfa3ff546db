//! Usage errors and what a refusal prints: a namespace iceoryx2 cannot use is a usage
//! error (exit 2) for every binary that takes one, as is a bad config handed to `bridge
//! serve`; a refusal quoting a 10,000-character value stays a few lines; `check` prints a
//! config's numbers in their shortest round-trip form.

mod common;

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use common::{config, ConfigCopy, Finished, Proc};

/// `program <args…>` to its exit (killed, failing the test, after a minute).
fn run(program: &str, args: &[&str]) -> Finished {
    let mut cmd = Command::new(program);
    cmd.args(args);
    Proc::spawn(program, cmd).wait(Duration::from_secs(60))
}

/// A root for a namespace that is refused before anything is created under it.
fn root() -> PathBuf {
    std::env::temp_dir().join(format!("swarm-usage-{}", std::process::id()))
}

#[track_caller]
fn usage_error(done: &Finished, words: &[&str]) {
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    for w in words {
        assert!(done.stderr.contains(w), "no {w:?} in {}", done.stderr);
    }
}

#[test]
fn a_bad_iox_prefix_is_a_usage_error_for_every_binary() {
    let cfg = config("paper-fig2-d-large.toml");
    let cfg = cfg.to_str().unwrap();
    let root = root();
    let root = root.to_str().unwrap();
    let supervisor = env!("CARGO_BIN_EXE_supervisor");
    let ns = ["--iox-prefix", "bad-prefix!", "--iox-root", root];
    let words = ["bad-prefix!", "letters, digits and `_`"];
    for command in [
        vec!["run", cfg],
        vec!["sweep", cfg, "--starts", "2"],
        vec!["test", cfg],
        vec!["bench", "--agents", "2", "--ticks", "10"],
    ] {
        let args: Vec<&str> = command.iter().chain(&ns).copied().collect();
        usage_error(&run(supervisor, &args), &words);
    }
    let world = ["--config", cfg];
    let args: Vec<&str> = world.iter().chain(&ns).copied().collect();
    usage_error(&run(env!("CARGO_BIN_EXE_world"), &args), &words);
    let agent = "--id 1 --index 0 --robots 1 --law formation --gain 1 --k-r 1e-9 --c 1e-4 --d 3e-4";
    let agent: Vec<&str> = agent.split(' ').collect();
    let args: Vec<&str> = agent.iter().chain(&ns).copied().collect();
    usage_error(&run(env!("CARGO_BIN_EXE_agent"), &args), &words);
    // Too long for a Unix socket path under it.
    let long = format!("{root}/{}", "r".repeat(80));
    let args = ["run", cfg, "--iox-prefix", "ok_", "--iox-root", &long];
    usage_error(
        &run(supervisor, &args),
        &["at most 60 fit in a Unix socket path"],
    );
    assert!(
        !std::path::Path::new(root).exists(),
        "a refused run made its root"
    );
}

#[cfg(feature = "zenoh")]
#[test]
fn bridge_serve_refuses_its_input_with_exit_code_2() {
    let bridge = env!("CARGO_BIN_EXE_bridge");
    let two = config("paper-fig2-two-hosts.toml");
    let two = two.to_str().unwrap();
    let root = root();
    let root = root.to_str().unwrap();
    let serve = |config: &str, host: &str, prefix: &str| {
        run(
            bridge,
            &[
                "serve",
                "--config",
                config,
                "--host",
                host,
                "--iox-prefix",
                prefix,
                "--iox-root",
                root,
                "--once",
            ],
        )
    };
    usage_error(&serve(two, "b", "bad-prefix!"), &["bad-prefix!"]);
    usage_error(
        &serve(two, "zz", "swu_"),
        &["\"zz\"", "is not in the [hosts]"],
    );
    usage_error(&serve(two, "a", "swu_"), &["runs the world"]);
    usage_error(
        &serve("/dev/zero", "b", "swu_"),
        &["/dev/zero", "is a character device"],
    );
    let one = config("paper-fig2-d-large.toml");
    usage_error(
        &serve(one.to_str().unwrap(), "b", "swu_"),
        &["has no [hosts]"],
    );
    let bad = ConfigCopy::edited("paper-fig2-two-hosts.toml", &[("dt = 0.005", "dt = -1.0")]);
    usage_error(&serve(bad.arg(), "b", "swu_"), &["run.dt"]);
}

#[test]
fn a_refusal_quoting_a_long_value_is_cut_and_says_how_long_it_was() {
    let long = "x".repeat(10_000);
    let supervisor = env!("CARGO_BIN_EXE_supervisor");
    // toml's own message (the value, its line and the `^` under it) and one of validation.
    for (from, to) in [
        ("dt = 0.005", format!("dt = \"{long}\"")),
        ("id = 3\n", format!("id = 3\nagent = [\"{long}\"]\n")),
    ] {
        let cfg = ConfigCopy::edited("paper-fig2-d-large.toml", &[(from, &to)]);
        let done = run(supervisor, &["check", cfg.arg()]);
        usage_error(&done, &["characters)", "paper-fig2-d-large.toml"]);
        assert!(
            done.stderr.len() < 2_000,
            "{} bytes: {}",
            done.stderr.len(),
            &done.stderr[..2_000]
        );
    }
}

#[test]
fn check_prints_a_tiny_dt_in_its_shortest_form() {
    let cfg = ConfigCopy::edited("paper-fig2-d-large.toml", &[("dt = 0.005", "dt = 1e-300")]);
    let done = run(env!("CARGO_BIN_EXE_supervisor"), &["check", cfg.arg()]);
    assert_eq!(done.code, 0, "{}", done.stderr);
    assert!(done.stdout.contains("dt = 1e-300,"), "{}", done.stdout);
    assert!(done.stdout.len() < 5_000, "{}", done.stdout);
}
