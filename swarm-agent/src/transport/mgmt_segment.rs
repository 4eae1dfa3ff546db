//! iceoryx2's management segment of a namespace, made owner-only before iceoryx2 makes it
//! world-writable.
//!
//! The first iceoryx2 node of a prefix creates one shared-memory file in `/dev/shm` that
//! every later node opens to count itself (`<prefix><sha1 of its type>_node.<version>
//! .global_mgmt`). iceoryx2 0.10 gives that file mode 0666 on purpose (its
//! `enable_global_access`), and `/dev/shm` is flat: no directory of the run can hide it. A
//! descriptor another user opens in the instant it is 0666 keeps writing after any later
//! chmod. So [`create_owner_only`] makes the file first, exactly as iceoryx2 lays it out
//! (created write-only, filled, then made readable), at mode 0600; iceoryx2's
//! open-or-create then opens it. `the_name_is_the_one_iceoryx2_creates` (below) checks the
//! name, size and version against the file iceoryx2 makes itself, so an iceoryx2 upgrade
//! that changes them fails a test instead of silently reopening the window.

use std::io::ErrorKind;
use std::os::unix::fs::{FileExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::PathBuf;

use iceoryx2::prelude::*;
use iceoryx2_bb_elementary::package_version::PackageVersion;
use iceoryx2_cal::hash::{sha1::Sha1, Hash};

/// The Rust type iceoryx2 stores in the segment; its name's hash is part of the file name.
const SEGMENT_TYPE: &str = "iceoryx2::node::global_management_segment::State";
/// iceoryx2's name of the segment, between the type hash and the version.
const SEGMENT_NAME: &str = "node";

/// The segment's layout: iceoryx2's storage header (the version that created it; 0 while
/// it is being filled), then its node counter.
#[repr(C)]
struct Segment {
    version: u64,
    node_counter: u32,
}

/// Bytes of the segment file (what iceoryx2 sizes it to).
pub const SEGMENT_LEN: usize = std::mem::size_of::<Segment>();

/// The segment's file of the namespace `cfg` configures.
pub fn path(cfg: &Config) -> PathBuf {
    let text = |bytes: &[u8]| String::from_utf8_lossy(bytes).into_owned();
    let hash = Sha1::new(SEGMENT_TYPE.as_bytes()).value();
    let version = PackageVersion::get();
    PathBuf::from(crate::transport::namespace::SHM_DIR).join(format!(
        "{}{}_{SEGMENT_NAME}.{}_{}_{}{}",
        text(cfg.global.prefix.as_bytes()),
        text(hash.as_base64url().as_bytes()),
        version.major(),
        version.minor(),
        version.patch(),
        text(cfg.global.node.global_mgmt_suffix.as_bytes()),
    ))
}

/// The version iceoryx2 writes into the segment's header once it is filled.
pub fn version() -> u64 {
    PackageVersion::get().to_u64()
}

/// Creates the segment of `cfg`'s namespace, mode 0600, unless it exists; returns its path.
/// An existing one is left to iceoryx2 (which waits for one still being filled); [`check`]
/// says whether it is this user's alone.
pub fn create_owner_only(cfg: &Config) -> std::io::Result<PathBuf> {
    let path = path(cfg);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        // Write-only until filled: iceoryx2 opens a segment only once its owner may read it.
        .mode(0o200)
        .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
        .open(&path);
    let file = match file {
        Ok(file) => file,
        Err(e) if e.kind() == ErrorKind::AlreadyExists => return Ok(path),
        Err(e) => return Err(e),
    };
    let filled = (|| {
        file.set_len(SEGMENT_LEN as u64)?;
        file.write_all_at(&version().to_ne_bytes(), 0)?;
        file.set_permissions(std::fs::Permissions::from_mode(0o600))
    })();
    if let Err(e) = filled {
        let _ = std::fs::remove_file(&path);
        return Err(e);
    }
    Ok(path)
}

/// What is wrong with the segment at `path` for a namespace of this user alone, if anything:
/// another user's file (made there before this run), or one others may open.
pub fn check(path: &std::path::Path) -> std::io::Result<Option<String>> {
    let meta = std::fs::symlink_metadata(path)?;
    // SAFETY: geteuid cannot fail.
    let me = unsafe { libc::geteuid() };
    Ok(if !meta.file_type().is_file() {
        Some("is not a regular file".into())
    } else if meta.uid() != me {
        Some(format!(
            "belongs to uid {}, not to this user ({me})",
            meta.uid()
        ))
    } else if meta.mode() & 0o077 != 0 {
        Some(format!(
            "has mode {:o}: another user may have it open",
            meta.mode() & 0o777
        ))
    } else {
        None
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transport::namespace::{runtime_dir, Namespace};

    /// A namespace of this test alone.
    fn namespace(tag: &str) -> Namespace {
        let id = format!("{:x}{tag}", std::process::id());
        Namespace {
            prefix: format!("swu_{id}_"),
            root: runtime_dir().join(format!("swu_{id}")),
        }
    }

    fn node(cfg: &Config) -> Node<ipc::Service> {
        NodeBuilder::new()
            .config(cfg)
            .create::<ipc::Service>()
            .expect("node")
    }

    fn mode(path: &std::path::Path) -> u32 {
        std::fs::metadata(path).unwrap().permissions().mode() & 0o777
    }

    #[test]
    fn the_name_is_the_one_iceoryx2_creates() {
        let ns = namespace("name");
        let cfg = ns.config().unwrap();
        let node = node(&cfg);
        let path = path(&cfg);
        let bytes = std::fs::read(&path);
        let made = mode(&path);
        drop(node);
        crate::transport::iox::remove_namespace(&ns).unwrap();
        let bytes = bytes.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(bytes.len(), SEGMENT_LEN);
        assert_eq!(bytes[..8], version().to_ne_bytes());
        // What this module is for: iceoryx2 left to itself makes it world-writable.
        assert_eq!(made, 0o666);
    }

    #[test]
    fn iceoryx2_counts_its_nodes_in_the_owner_only_segment() {
        let ns = namespace("count");
        let cfg = ns.config().unwrap();
        let path = create_owner_only(&cfg).unwrap();
        assert_eq!(mode(&path), 0o600);
        assert_eq!(check(&path).unwrap(), None);
        let nodes = [node(&cfg), node(&cfg)];
        let bytes = std::fs::read(&path).unwrap();
        let after = mode(&path);
        drop(nodes);
        crate::transport::iox::remove_namespace(&ns).unwrap();
        assert_eq!(after, 0o600);
        assert_eq!(bytes[8..12], 2u32.to_ne_bytes());
    }

    #[test]
    fn a_segment_others_may_open_is_named() {
        let ns = namespace("open");
        let path = path(&ns.config().unwrap());
        std::fs::write(&path, [0u8; SEGMENT_LEN]).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o666)).unwrap();
        let said = check(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(
            said.as_deref(),
            Some("has mode 666: another user may have it open")
        );
    }
}
