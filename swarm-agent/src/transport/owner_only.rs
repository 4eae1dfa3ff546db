//! Nothing of a run reachable by another user, from the first instant. Every process of a
//! run creates files with umask 077 ([`set_umask`]), and before any iceoryx2 node of a
//! namespace exists, [`make_private`] makes its root a directory of this user alone (mode
//! 0700: nothing under it can be opened, listed or connected to by another user, whatever
//! mode iceoryx2 gives its own directories, 0750 and 0755, and files there) and creates
//! iceoryx2's management segment in `/dev/shm` owner-only
//! ([`mgmt_segment`]), the one file of a namespace outside
//! its root that iceoryx2 would make world-writable. iceoryx2's other files in `/dev/shm` are
//! created write-only by their owner and then made 0600 (or umask-masked), so there is no
//! instant at which another user can open one, and no mode to correct afterwards.

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::PathBuf;

use crate::transport::mgmt_segment;
use crate::transport::namespace::{Namespace, NamespaceError};

/// Makes every file this process (and its children) creates from now on owner-only.
pub fn set_umask() {
    // SAFETY: umask only sets the process's file-creation mask; it cannot fail.
    unsafe {
        libc::umask(0o077);
    }
}

/// Why a namespace could not be made private ([`make_private`]): its processes then do not
/// start, rather than run where another user can reach them.
#[derive(Debug, thiserror::Error)]
pub enum PrivateError {
    /// The namespace gives no iceoryx2 config.
    #[error(transparent)]
    Namespace(#[from] NamespaceError),
    /// The root or the management segment could not be created, read or made owner-only.
    #[error("{what} {}", path.display())]
    Io {
        /// What was being done.
        what: &'static str,
        /// The directory or file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The root or the management segment exists and is not this user's alone.
    #[error("iceoryx2 {what} {} {why}", path.display())]
    NotPrivate {
        /// `root` or `management segment`.
        what: &'static str,
        /// The directory or file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
}

/// Makes `ns` private to this user before iceoryx2 creates anything in it: its root made
/// (mode 0700) or, if it exists, checked to be this user's directory and made owner-only,
/// and iceoryx2's management segment created owner-only or checked to be. Every process of
/// a namespace calls it before its node ([`crate::transport::iox::node`]); the first does
/// the work, the others find it done.
pub fn make_private(ns: &Namespace) -> Result<(), PrivateError> {
    let cfg = ns.config()?;
    let root = ns.root.clone();
    let io = |what, path: &PathBuf| {
        let path = path.clone();
        move |source| PrivateError::Io { what, path, source }
    };
    std::fs::DirBuilder::new()
        .recursive(true)
        .mode(0o700)
        .create(&root)
        .map_err(io("create iceoryx2 root", &root))?;
    let meta = std::fs::metadata(&root).map_err(io("read iceoryx2 root", &root))?;
    let not_private = |why: String| PrivateError::NotPrivate {
        what: "root",
        path: root.clone(),
        why,
    };
    // SAFETY: geteuid cannot fail.
    let me = unsafe { libc::geteuid() };
    if !meta.is_dir() {
        return Err(not_private("is not a directory".into()));
    }
    if meta.uid() != me {
        return Err(not_private(format!(
            "belongs to uid {}, not to this user ({me})",
            meta.uid()
        )));
    }
    if meta.mode() & 0o077 != 0 {
        let owner_only = std::fs::Permissions::from_mode(meta.mode() & 0o700);
        std::fs::set_permissions(&root, owner_only).map_err(io("chmod iceoryx2 root", &root))?;
    }
    let segment = mgmt_segment::path(&cfg);
    mgmt_segment::create_owner_only(&cfg).map_err(io("create iceoryx2 segment", &segment))?;
    match mgmt_segment::check(&segment).map_err(io("read iceoryx2 segment", &segment))? {
        None => Ok(()),
        Some(why) => Err(PrivateError::NotPrivate {
            what: "management segment",
            path: segment,
            why,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_root_of_another_user_is_refused_and_an_open_one_is_closed() {
        let root = std::env::temp_dir().join(format!("swu-private-{}", std::process::id()));
        let ns = |root: PathBuf| Namespace {
            prefix: format!("swu_{:x}p_", std::process::id()),
            root,
        };
        std::fs::create_dir_all(&root).unwrap();
        std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o755)).unwrap();
        let made = make_private(&ns(root.clone()));
        let mode = std::fs::metadata(&root).unwrap().mode() & 0o777;
        let cleaned = crate::transport::iox::remove_namespace(&ns(root.clone()));
        made.unwrap();
        cleaned.unwrap();
        assert_eq!(mode, 0o700);
        // Another user's directory: one given away to `nobody` when this test runs as root,
        // else `/` (root's).
        // SAFETY: geteuid cannot fail.
        let foreign = if unsafe { libc::geteuid() } == 0 {
            std::fs::create_dir_all(&root).unwrap();
            std::os::unix::fs::chown(&root, Some(65534), Some(65534)).unwrap();
            root.clone()
        } else {
            PathBuf::from("/")
        };
        let refused = make_private(&ns(foreign));
        let _ = std::fs::remove_dir(&root);
        let refused = refused.unwrap_err().to_string();
        assert!(refused.contains("not to this user"), "{refused}");
    }
}
