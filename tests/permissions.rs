//! No file of a run is readable or writable by another user, at any instant: every file of
//! its namespace in /dev/shm (iceoryx2's `…global_mgmt` file included) is owner-only, its
//! root is a directory of the user alone (so nothing under it can be reached, whatever mode
//! iceoryx2 gives it), and everything in its run directory is owner-only afterwards. Checked
//! by listing the modes, and by another user trying to reach them all while runs go, on the
//! supervisor's host and on a `bridge serve` host.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::other_user::{other_user, Polled, Poller};
use common::{config, namespace_files, Sandbox};

/// Every file and directory under `paths`, with its mode.
fn modes(paths: &[PathBuf]) -> Vec<(PathBuf, u32)> {
    fn walk(p: &Path, out: &mut Vec<(PathBuf, u32)>) {
        let Ok(meta) = std::fs::symlink_metadata(p) else {
            return;
        };
        out.push((p.to_path_buf(), meta.permissions().mode() & 0o777));
        if meta.is_dir() {
            for e in std::fs::read_dir(p).into_iter().flatten().flatten() {
                walk(&e.path(), out);
            }
        }
    }
    let mut out = Vec::new();
    for p in paths {
        walk(p, &mut out);
    }
    out
}

/// A run's files in /dev/shm and its root, with their modes (what another user could reach;
/// whatever is under the root cannot be while the root is owner-only).
fn reachable_modes(sb: &Sandbox) -> Vec<(PathBuf, u32)> {
    namespace_files(&sb.prefix, &sb.root)
        .into_iter()
        .filter_map(|p| {
            let meta = std::fs::symlink_metadata(&p).ok()?;
            Some((p, meta.permissions().mode() & 0o777))
        })
        .collect()
}

#[test]
fn every_file_of_a_run_is_owner_only() {
    let mut sb = Sandbox::new("perms");
    let path = config("paper-fig2-d-large.toml");
    // Paced, so that the run is still going when its files are listed.
    sb.spawn(&["run", path.to_str().unwrap(), "--pace", "2"]);
    let until = Instant::now() + Duration::from_secs(60);
    let mut seen = Vec::new();
    while Instant::now() < until {
        let files = modes(&namespace_files(&sb.prefix, &sb.root));
        // The agents are connected once their nodes' directories are there.
        if files
            .iter()
            .filter(|(p, _)| p.to_string_lossy().contains("global_mgmt"))
            .count()
            == 1
            && files.len() > 50
        {
            std::thread::sleep(Duration::from_millis(800));
            seen = reachable_modes(&sb);
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(seen.len() > 20, "the run's files never appeared: {seen:?}");
    assert!(seen.iter().any(|(p, _)| *p == sb.root), "{seen:?}");
    let open: Vec<_> = seen.iter().filter(|(_, m)| m & 0o077 != 0).collect();
    assert!(
        open.is_empty(),
        "files another user may read or write: {open:#?}"
    );
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let outputs = modes(std::slice::from_ref(&sb.out));
    assert!(outputs.len() > 5, "{outputs:?}");
    let open: Vec<_> = outputs.iter().filter(|(_, m)| m & 0o077 != 0).collect();
    assert!(
        open.is_empty(),
        "run outputs another user may read: {open:#?}"
    );
    sb.assert_clean();
}

/// The entry point of the copy of this test binary that [`Poller`] starts as another user.
#[test]
fn poller() {
    common::other_user::serve_if_asked();
}

/// Asserts that the poll reached nothing, and that it saw the files of the namespaces whose
/// prefixes are `prefixes` (so that it was polling while they existed): for each, its
/// iceoryx2 management file, the one iceoryx2 makes world-writable when it creates it.
fn assert_reached_nothing(polled: &Polled, prefixes: &[&str]) {
    assert!(
        polled.opened.is_empty(),
        "another user reached files of the run ({} passes): {:#?}",
        polled.passes,
        polled.opened
    );
    for prefix in prefixes {
        assert!(
            polled
                .seen
                .iter()
                .any(|n| n.starts_with(prefix) && n.ends_with("global_mgmt")),
            "the poller never saw the management file of {prefix}: {}",
            polled.text
        );
    }
}

/// Another user, polling from before the run starts to after it ends, never opens a file of
/// the run (read-write or read-only), never lists one of its directories and never connects
/// to one of its sockets: iceoryx2's `…global_mgmt` file included, which iceoryx2 itself
/// would make world-writable. On both transports (the Unix-socket one binds its sockets
/// under the root).
#[test]
fn another_user_reaches_no_file_of_a_run_at_any_instant() {
    let Some(user) = other_user() else {
        return;
    };
    for transport in ["iceoryx2", "uds"] {
        let mut sb = Sandbox::new("otheruser");
        let poller = Poller::start(user, &[(&sb.prefix, &sb.root)]);
        let path = config("paper-fig2-d-large.toml");
        let done = sb.run(&["run", path.to_str().unwrap(), "--transport", transport]);
        let polled = poller.finish();
        assert_eq!(
            done.code, 0,
            "{transport}\n{}\n{}",
            done.stdout, done.stderr
        );
        assert_reached_nothing(&polled, &[&sb.prefix]);
        sb.assert_clean();
    }
}

/// The same on a remote host: `bridge serve`'s own namespace and the namespace of the run it
/// serves, from before the daemon starts to after the run has ended.
#[cfg(feature = "zenoh")]
#[test]
fn another_user_reaches_no_file_of_a_bridge_host_at_any_instant() {
    use common::hosts::{daemon_namespace, split_config, Daemon};
    let Some(user) = other_user() else {
        return;
    };
    let port = || {
        std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map(|a| format!("127.0.0.1:{}", a.port()))
            .expect("a free port")
    };
    let (a, mut b) = (port(), port());
    while b == a {
        b = port();
    }
    let path = split_config("paper-fig2-two-hosts.toml", &a, &b, &[]);
    let mut sb = Sandbox::new("otherhost");
    let (prefix, root) = daemon_namespace(&sb, 1);
    let poller = Poller::start(user, &[(&sb.prefix, &sb.root), (&prefix, &root)]);
    let mut daemon = Daemon::start(&sb, path.path(), "b", 1);
    let done = sb.run(&["run", path.arg()]);
    // The daemon idle again after the run, its run's namespace gone.
    std::thread::sleep(Duration::from_millis(500));
    let polled = poller.finish();
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let served = format!("{prefix}r1_");
    assert_reached_nothing(&polled, &[&sb.prefix, &prefix, &served]);
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    let left = daemon.leftovers();
    assert!(left.is_empty(), "the daemon left {left:?}");
    sb.assert_clean();
}
