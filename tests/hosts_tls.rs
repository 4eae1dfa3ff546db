//! Split runs over authenticated, encrypted links: `quic/` endpoints (TLS 1.3, mutual
//! authentication) with each host's certificate, key and CA made at test time by
//! `supervisor certs`. A host whose certificate is of another CA — or that trusts another
//! CA — is refused, counted and named in hosts.json, and the right host runs the same
//! trajectory as one machine.
#![cfg(feature = "zenoh")]

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use common::hosts::Daemon;
use common::{config, ConfigCopy, Sandbox};

/// A free UDP port on 127.0.0.1 (QUIC's), bound, read and released.
fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// The text of `paper-fig2-two-hosts.toml` over `quic/` on free ports, each host with its
/// `tls` files under `certs/`, host b's silence timeout `timeout_s`.
fn tls_text(timeout_s: f64) -> String {
    let (a, mut b) = (free_udp_port(), free_udp_port());
    while b == a {
        b = free_udp_port();
    }
    let text = std::fs::read_to_string(config("paper-fig2-two-hosts.toml")).unwrap();
    let tls = |h: &str| {
        format!(
            "tls = {{ ca = \"certs/ca.pem\", cert = \"certs/{h}.pem\", key = \"certs/{h}.key\" }}"
        )
    };
    let mut edits = vec![
        (
            "tcp/127.0.0.1:7447".to_string(),
            format!("quic/127.0.0.1:{a}"),
        ),
        (
            "tcp/127.0.0.1:7448".to_string(),
            format!("quic/127.0.0.1:{b}"),
        ),
    ];
    let insecure_a = text
        .lines()
        .find(|l| l.starts_with("insecure = true") && l.contains('#'))
        .expect("host a's insecure line")
        .to_string();
    edits.push((insecure_a + "\n", tls("a") + "\n"));
    edits.push((
        "insecure = true\nrobots = [3, 4]".into(),
        format!(
            "{}\nrobots = [3, 4]\nsilence_timeout_s = {timeout_s:?}",
            tls("b")
        ),
    ));
    edits
        .iter()
        .fold(text, |t, (from, to)| common::edit(&t, from, to))
}

/// `text` as the config file, with a new CA and both hosts' files made by `supervisor certs`.
fn with_certs(text: &str) -> ConfigCopy {
    let copy = ConfigCopy::write("paper-fig2-two-hosts.toml", text);
    let out = Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .args(["certs", copy.arg()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    copy
}

/// The directory of a config copy's certificates.
fn certs(copy: &ConfigCopy) -> std::path::PathBuf {
    copy.path().parent().unwrap().join("certs")
}

/// Host b first served with the certificate and key of another CA (the same config text,
/// so the same fingerprint, in another directory): the world side refuses it and counts it;
/// then b's right daemon comes, and the run converges with the one-machine trajectory.
#[test]
fn a_host_with_a_wrong_certificate_is_refused_and_the_right_one_runs() {
    let text = tls_text(30.0);
    let right = with_certs(&text);
    let wrong = with_certs(&text);
    let mut sb = Sandbox::new("tls-wrong-cert");
    let mut impostor = Daemon::start(&sb, wrong.path(), "b", 1);
    impostor.wait_for("serving", Duration::from_secs(30));
    sb.spawn(&["run", right.arg()]);
    // Its listener sees the world's connector abort the handshake.
    impostor.wait_for(
        "a TLS handshake at this host's endpoint failed",
        Duration::from_secs(30),
    );
    let said = impostor.text();
    assert_eq!(impostor.stop(), Some(0), "{said}");
    assert!(said.contains("UnknownIssuer"), "{said}");
    let mut daemon = Daemon::start(&sb, right.path(), "b", 2);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let hosts = sb.hosts();
    let b = &hosts["hosts"][0];
    assert_eq!(b["name"], "b", "{hosts}");
    assert_eq!(b["state"], "live", "{hosts}");
    assert_eq!(b["refused_frames"], 0, "{hosts}");
    assert!(b["refused_links"].as_u64().unwrap() >= 1, "{hosts}");
    let why = b["link_refusal"].as_str().unwrap();
    assert!(
        why.contains("invalid peer certificate: UnknownIssuer"),
        "{hosts}"
    );
    assert!(
        done.stdout.contains("TLS handshakes refused"),
        "{}",
        done.stdout
    );

    let mut one = Sandbox::new("tls-single");
    let single = one.run(&["run", config("paper-fig2-d-large.toml").to_str().unwrap()]);
    assert_eq!(single.code, 0, "{}", single.stderr);
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(one.out.join("trajectory.csv")).unwrap();
    assert!(
        a == b,
        "over QUIC and on one machine the trajectories differ"
    );
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    assert!(daemon.leftovers().is_empty());
    sb.assert_clean();
    one.assert_clean();
}

/// Host b with the right certificate but trusting another CA: it refuses the world's
/// certificate; the world side counts the links b closed while they opened, and past b's
/// silence_timeout_s the run fails naming b and the refusals.
#[test]
fn a_host_that_refuses_the_worlds_certificate_fails_the_run_naming_it() {
    let text = tls_text(2.0);
    let right = with_certs(&text);
    let other = with_certs(&text);
    let distrustful = ConfigCopy::write("paper-fig2-two-hosts.toml", &text);
    let dir = certs(&distrustful);
    std::fs::create_dir_all(&dir).unwrap();
    for (from, file) in [(&right, "b.pem"), (&right, "b.key"), (&other, "ca.pem")] {
        std::fs::copy(certs(from).join(file), dir.join(file)).unwrap();
    }
    let mut sb = Sandbox::new("tls-distrust");
    let mut daemon = Daemon::start(&sb, distrustful.path(), "b", 1);
    daemon.wait_for("serving", Duration::from_secs(30));
    let done = sb.run(&["run", right.arg()]);
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "failed");
    let summary = report["summary"].as_str().unwrap();
    assert!(
        summary.contains("host b") && summary.contains("TLS handshakes with it were refused"),
        "{summary}"
    );
    let b = &report["hosts"]["hosts"][0];
    assert_eq!(b["state"], "failed", "{b}");
    assert!(b["refused_links"].as_u64().unwrap() >= 1, "{b}");
    assert!(
        b["link_refusal"]
            .as_str()
            .unwrap()
            .contains("closed by the host"),
        "{b}"
    );
    // The host's own log has rustls's reason.
    assert!(
        daemon
            .text()
            .contains("invalid peer certificate: UnknownIssuer"),
        "{}",
        daemon.text()
    );
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    sb.assert_clean();
}

/// `supervisor check` on the world's host reads its TLS files: a missing one, a key other
/// users can read, are refused naming the field and the path.
#[test]
fn check_refuses_missing_or_open_credentials_with_the_path() {
    let copy = with_certs(&tls_text(5.0));
    let check = || {
        let out = Command::new(env!("CARGO_BIN_EXE_supervisor"))
            .args(["check", copy.arg()])
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let key = certs(&copy).join("a.key");
    set_mode(&key, 0o644);
    let (code, err) = check();
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("hosts.a.tls.key")
            && err.contains(&key.display().to_string())
            && err.contains("chmod 600"),
        "{err}"
    );
    set_mode(&key, 0o600);
    let cert = certs(&copy).join("a.pem");
    std::fs::remove_file(&cert).unwrap();
    let (code, err) = check();
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("hosts.a.tls.cert")
            && err.contains(&cert.display().to_string())
            && err.contains("cannot read"),
        "{err}"
    );
}

fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

/// A TLS path that is a FIFO or a device (a symlink to `/dev/zero`) is refused by `check`
/// at once, naming the field and the path: it used to block on the FIFO forever, and to
/// read `/dev/zero` until the kernel killed the supervisor.
#[test]
fn check_refuses_a_fifo_or_a_device_as_a_tls_file_at_once() {
    let copy = with_certs(&tls_text(5.0));
    let check = || {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
        cmd.args(["check", copy.arg()]);
        common::Proc::spawn("supervisor check", cmd).wait(Duration::from_secs(60))
    };
    let ca = certs(&copy).join("ca.pem");
    std::fs::remove_file(&ca).unwrap();
    let c = std::ffi::CString::new(ca.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) on a path of this test's directory.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let done = check();
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(
        done.stderr.contains("hosts.a.tls.ca")
            && done.stderr.contains(&ca.display().to_string())
            && done.stderr.contains("is a FIFO"),
        "{}",
        done.stderr
    );
    std::fs::remove_file(&ca).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &ca).unwrap();
    let done = check();
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(
        done.stderr.contains("hosts.a.tls.ca") && done.stderr.contains("is a character device"),
        "{}",
        done.stderr
    );
}
