//! Reading a file a user named (a config, a TLS PEM file, a recording, the first line of an
//! agent program): only a regular file (or a symlink to one), and at most a stated number of
//! bytes, so that `/dev/zero` is refused instead of filling memory and a FIFO is refused
//! instead of blocking the process forever.
//!
//! The path's type is checked before it is opened (a device is never opened), the file is
//! opened with `O_NONBLOCK` (opening a FIFO that was swapped in meanwhile does not wait for
//! a writer), and the type is checked again on the open descriptor (`fstat`), which is the
//! file actually read. At most `cap + 1` bytes are read: one more than the cap tells a file
//! that grew past it.

use std::fs::{File, Metadata};
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// Largest config file or TLS PEM file read: 4 MiB (the largest shipped config, 1,024
/// robots, is about 200 KB).
pub const CONFIG_CAP: u64 = 4 << 20;

/// Largest recording (`run.mcap`) `supervisor replay` reads: 4 GiB (it is read whole into
/// memory; a 1,024-robot run of 20,000 ticks records well under that).
pub const RECORDING_CAP: u64 = 4 << 30;

/// Why a file was not read. Its text is the reason alone ("is a FIFO, not a regular
/// file"): the caller names the file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The OS refused to stat, open or read it.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// It is not a regular file (or a symlink to one).
    #[error("is {0}, not a regular file")]
    NotRegular(&'static str),
    /// It holds more than the cap.
    #[error("is larger than {} (the most this reads from such a file)", size_text(*cap))]
    TooLarge {
        /// The cap, in bytes.
        cap: u64,
    },
    /// Its bytes are not UTF-8 text.
    #[error("is not UTF-8 text")]
    NotText,
}

/// The whole of regular file `path`, if it holds at most `cap` bytes.
pub fn read(path: &Path, cap: u64) -> Result<Vec<u8>, ReadError> {
    let file = open(path)?;
    let mut bytes = Vec::new();
    file.take(cap.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(ReadError::TooLarge { cap });
    }
    Ok(bytes)
}

/// [`read`] as UTF-8 text.
pub fn read_text(path: &Path, cap: u64) -> Result<String, ReadError> {
    String::from_utf8(read(path, cap)?).map_err(|_| ReadError::NotText)
}

/// At most the first `len` bytes of regular file `path` (fewer if it is shorter).
pub fn read_head(path: &Path, len: u64) -> Result<Vec<u8>, ReadError> {
    let file = open(path)?;
    let mut bytes = Vec::new();
    file.take(len).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// `path` opened for reading once it is known to be a regular file, checked before the open
/// and again on the descriptor.
fn open(path: &Path) -> Result<File, ReadError> {
    regular(&std::fs::metadata(path)?)?;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)?;
    regular(&file.metadata()?)?;
    Ok(file)
}

/// Refuses anything but a regular file, saying what it is.
fn regular(meta: &Metadata) -> Result<(), ReadError> {
    let t = meta.file_type();
    let kind = if t.is_file() {
        return Ok(());
    } else if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    };
    Err(ReadError::NotRegular(kind))
}

/// `bytes` in the largest binary unit that divides it ("4 MiB"), else in bytes.
fn size_text(bytes: u64) -> String {
    for (shift, unit) in [(30, "GiB"), (20, "MiB"), (10, "KiB")] {
        if bytes >= 1 << shift && bytes.is_multiple_of(1 << shift) {
            return format!("{} {unit}", bytes >> shift);
        }
    }
    format!("{bytes} bytes")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("swarm-bounded-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_under_the_cap_is_read_whole() {
        let dir = scratch("ok");
        let path = dir.join("a.toml");
        std::fs::write(&path, "version = 1\n").unwrap();
        assert_eq!(read_text(&path, 12).unwrap(), "version = 1\n");
        assert!(matches!(
            read(&path, 11),
            Err(ReadError::TooLarge { cap: 11 })
        ));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn devices_directories_and_fifos_are_refused_without_blocking() {
        let dir = scratch("kinds");
        let fifo = dir.join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo(3) on a path this test owns.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let said = |p: &Path| read(p, CONFIG_CAP).unwrap_err().to_string();
        assert_eq!(said(&fifo), "is a FIFO (named pipe), not a regular file");
        assert_eq!(
            said(Path::new("/dev/zero")),
            "is a character device, not a regular file"
        );
        assert_eq!(said(&dir), "is a directory, not a regular file");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn sizes_read_in_their_unit() {
        assert_eq!(size_text(CONFIG_CAP), "4 MiB");
        assert_eq!(size_text(RECORDING_CAP), "4 GiB");
        assert_eq!(size_text(1500), "1500 bytes");
    }
}
