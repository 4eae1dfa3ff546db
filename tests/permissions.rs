//! No file of a run is readable or writable by another user: during a run, every file of its
//! namespace in /dev/shm (iceoryx2's `…global_mgmt` file included) and everything under its
//! root is owner-only, and so is everything in its run directory afterwards.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
            seen = modes(&namespace_files(&sb.prefix, &sb.root));
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(seen.len() > 50, "the run's files never appeared: {seen:?}");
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
