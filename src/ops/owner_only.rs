//! Nothing of a run readable or writable by another user. Every process of a run creates
//! files with umask 077 ([`set_umask`]), and since iceoryx2 gives some of its files explicit
//! modes (its per-prefix `…global_mgmt` file 0666, its directories 0750), the supervisor
//! also takes the group and other bits off every file and directory of the run's namespace
//! ([`restrict`]) as soon as they exist and again while the run goes.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;

use crate::transport::namespace::Namespace;

/// Makes every file this process (and its children) creates from now on owner-only.
pub fn set_umask() {
    // SAFETY: umask only sets the process's file-creation mask; it cannot fail.
    unsafe {
        libc::umask(0o077);
    }
}

/// Takes the group and other permission bits off every file of `ns` in `/dev/shm` and
/// every file and directory under its root; returns how many it changed. Files that vanish
/// meanwhile are skipped.
pub fn restrict(ns: &Namespace) -> usize {
    let mut changed = 0;
    for file in ns.shm_files() {
        changed += usize::from(owner_only(&file));
    }
    changed + restrict_tree(&ns.root)
}

fn restrict_tree(dir: &Path) -> usize {
    let mut changed = usize::from(owner_only(dir));
    let Ok(entries) = std::fs::read_dir(dir) else {
        return changed;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            changed += restrict_tree(&path);
        } else {
            changed += usize::from(owner_only(&path));
        }
    }
    changed
}

/// Clears `path`'s group and other bits if it has any; true if it changed.
fn owner_only(path: &Path) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return false;
    };
    let mode = meta.permissions().mode();
    if mode & 0o077 == 0 || meta.file_type().is_symlink() {
        return false;
    }
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode & 0o700)).is_ok()
}
