//! Bad `[hosts]` tables are refused by `supervisor check` and `run` with exit code 2 and a
//! message naming the file, the field and the value; a build without the bridge refuses any
//! `[hosts]` and says how to get one.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A valid formation of four robots (ids 1 to 4).
const BASE: &str = include_str!("../configs/paper-fig2-d-large.toml");

const HOSTS: &str = r#"[hosts.a]
endpoint = "tcp/127.0.0.1:7447"
world = true
insecure = true
robots = [1, 2]
[hosts.b]
endpoint = "tcp/127.0.0.1:7448"
insecure = true
robots = [3, 4]
"#;

/// (what, replace this in HOSTS, with this, words the message must contain)
#[cfg(feature = "zenoh")]
const CASES: &[(&str, &str, &str, &[&str])] = &[
    (
        "robot on two hosts",
        "robots = [3, 4]",
        "robots = [3, 4, 2]",
        &["hosts.b.robots", "= 2", "already placed on host \"a\""],
    ),
    (
        "unknown robot",
        "robots = [3, 4]",
        "robots = [3, 4, 9]",
        &["hosts.b.robots", "= 9", "no robot of the run"],
    ),
    (
        "robot on no host",
        "robots = [1, 2]",
        "robots = [1]",
        &["field `hosts`", "robot 2", "is on no host"],
    ),
    (
        "endpoint without port",
        "tcp/127.0.0.1:7448",
        "tcp/127.0.0.1",
        &["hosts.b.endpoint", "\"tcp/127.0.0.1\"", "<address>:<port>"],
    ),
    (
        "endpoint without transport",
        "tcp/127.0.0.1:7448",
        "127.0.0.1:7448",
        &["hosts.b.endpoint", "<quic|tcp|udp>/<address>:<port>"],
    ),
    (
        "transport not built",
        "tcp/127.0.0.1:7448",
        "ws/127.0.0.1:7448",
        &[
            "hosts.b.endpoint",
            "\"ws\"",
            "quic, tcp and udp transports only",
        ],
    ),
    (
        "tls/, which loses frames in Zenoh 1.10",
        "tcp/127.0.0.1:7448",
        "tls/127.0.0.1:7448",
        &["hosts.b.endpoint", "\"tls/127.0.0.1:7448\"", "zenoh#2557", "use quic/"],
    ),
    (
        "a host without credentials",
        "insecure = true\nrobots = [3, 4]",
        "robots = [3, 4]",
        &["field `hosts.b`", "without credentials", "tls = {", "insecure = true"],
    ),
    (
        "credentials and insecure",
        "insecure = true\nrobots = [3, 4]",
        "insecure = true\ntls = { ca = \"ca.pem\", cert = \"b.pem\", key = \"b.key\" }\nrobots = [3, 4]",
        &["hosts.b.insecure", "not both"],
    ),
    (
        "credentials on a plain endpoint",
        "insecure = true\nrobots = [3, 4]",
        "tls = { ca = \"ca.pem\", cert = \"b.pem\", key = \"b.key\" }\nrobots = [3, 4]",
        &["hosts.b.endpoint", "quic/<address>:<port>"],
    ),
    (
        "a quic endpoint without credentials",
        "tcp/127.0.0.1:7448",
        "quic/127.0.0.1:7448",
        &["hosts.b.endpoint", "needs this host's `tls` credentials"],
    ),
    (
        "hosts secured differently",
        "endpoint = \"tcp/127.0.0.1:7448\"\ninsecure = true",
        "endpoint = \"quic/127.0.0.1:7448\"\ntls = { ca = \"ca.pem\", cert = \"b.pem\", key = \"b.key\" }",
        &["field `hosts`", "a is insecure, b has tls", "secured the same way"],
    ),
    (
        "an empty key path",
        "endpoint = \"tcp/127.0.0.1:7448\"\ninsecure = true",
        "endpoint = \"quic/127.0.0.1:7448\"\ntls = { ca = \"ca.pem\", cert = \"b.pem\", key = \"\" }",
        &["hosts.b.tls.key", "must name a PEM file"],
    ),
    (
        "unknown key in tls",
        "insecure = true\nrobots = [3, 4]",
        "tls = { ca = \"ca.pem\", cert = \"b.pem\", key = \"b.key\", pass = \"x\" }\nrobots = [3, 4]",
        &["unknown field `pass`"],
    ),
    (
        "port out of range",
        "tcp/127.0.0.1:7448",
        "tcp/127.0.0.1:70000",
        &["hosts.b.endpoint", "\"70000\"", "1 to 65535"],
    ),
    (
        "port zero",
        "tcp/127.0.0.1:7448",
        "tcp/127.0.0.1:0",
        &["hosts.b.endpoint", "1 to 65535"],
    ),
    (
        "bad address",
        "tcp/127.0.0.1:7448",
        "tcp/127.0.0.1 evil:7448",
        &["hosts.b.endpoint", "is not an IPv4 address"],
    ),
    (
        "duplicate endpoints",
        "tcp/127.0.0.1:7448",
        "tcp/127.0.0.1:7447",
        &["hosts.b.endpoint", "host \"a\" has the same endpoint"],
    ),
    (
        "no world host",
        "world = true\n",
        "",
        &[
            "field `hosts`",
            "0 hosts with world = true",
            "exactly one host",
        ],
    ),
    (
        "two world hosts",
        "robots = [3, 4]",
        "robots = [3, 4]\nworld = true",
        &["field `hosts`", "2 hosts with world = true"],
    ),
    (
        "a remote host without robots",
        "robots = [3, 4]",
        "robots = []",
        &["hosts.b.robots", "at least one robot"],
    ),
    (
        "non-positive silence timeout",
        "robots = [3, 4]",
        "robots = [3, 4]\nsilence_timeout_s = 0.0",
        &["hosts.b.silence_timeout_s", "= 0", "positive"],
    ),
    (
        "bad host name",
        "[hosts.b]",
        "[hosts.\"b/c\"]",
        &["hosts.b/c", "letters, digits"],
    ),
    (
        "unknown key in a host",
        "robots = [3, 4]",
        "robots = [3, 4]\nrobot = [4]",
        &["unknown field `robot`"],
    ),
];

fn supervisor(args: &[&str], path: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .args(args)
        .arg(path)
        .output()
        .expect("run supervisor");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch_dir(tag: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("swarm-hosts-configs-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[cfg(feature = "zenoh")]
#[test]
fn a_good_placement_checks() {
    let dir = scratch_dir("good");
    let path = dir.join("good.toml");
    std::fs::write(&path, format!("{BASE}{HOSTS}")).unwrap();
    let (code, err) = supervisor(&["check"], &path);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 0, "{err}");
}

#[cfg(feature = "zenoh")]
#[test]
fn every_bad_placement_is_refused_with_its_field_named() {
    let dir = scratch_dir("bad");
    let mut failures = Vec::new();
    for (k, (what, from, to, words)) in CASES.iter().enumerate() {
        assert!(HOSTS.contains(from), "case {what:?}: HOSTS lacks {from:?}");
        let path = dir.join(format!("case-{k}.toml"));
        std::fs::write(&path, format!("{BASE}{}", HOSTS.replacen(from, to, 1))).unwrap();
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        // `run` validates before it starts anything, as `check` does.
        let verb: &[&str] = if k == 0 { &["run"] } else { &["check"] };
        let (code, err) = supervisor(verb, &path);
        let named = words.iter().all(|w| err.contains(w)) && err.contains(&file);
        if code != 2 || !named || err.contains("panicked") {
            failures.push(format!("{what}: exit {code}, message: {err}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Without the `zenoh` feature the supervisor has no bridge to start: any [hosts] is refused.
/// Built with the feature, it is listed as ignored, naming the command that runs it.
#[test]
#[cfg_attr(
    feature = "zenoh",
    ignore = "for a build without the zenoh feature: cargo test --release --test hosts_configs"
)]
fn a_build_without_the_bridge_refuses_hosts() {
    let dir = scratch_dir("nobridge");
    let path = dir.join("split.toml");
    std::fs::write(&path, format!("{BASE}{HOSTS}")).unwrap();
    let (code, err) = supervisor(&["check"], &path);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("field `hosts`") && err.contains("--features zenoh"),
        "{err}"
    );
}

/// The same refusal, from the library, whichever features this test was built with.
#[test]
fn the_placement_check_refuses_hosts_without_the_bridge() {
    let path = Path::new("split.toml");
    let scn = swarm::config::model::Scenario::from_toml(path, BASE).unwrap();
    let file = swarm::config::load::parse(path, &format!("{BASE}{HOSTS}")).unwrap();
    let without =
        swarm::config::validate::hosts::placement(path, file.hosts.as_ref(), &scn.robots, false);
    let message = without.unwrap_err().to_string();
    assert!(
        message.contains("split.toml: field `hosts` = 2 hosts")
            && message.contains("--features zenoh"),
        "{message}"
    );
    let with =
        swarm::config::validate::hosts::placement(path, file.hosts.as_ref(), &scn.robots, true)
            .unwrap()
            .unwrap();
    assert_eq!(with.world_host().name, "a");
    assert_eq!(
        with.remote_hosts()
            .map(|h| h.robots.clone())
            .collect::<Vec<_>>(),
        vec![vec![3, 4]]
    );
    assert!(with.is_local(1) && with.is_local(2) && !with.is_local(3) && !with.is_local(4));
}
