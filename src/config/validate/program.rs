//! Finding a user's agent program and checking that the kernel can start it: a regular file
//! with an execute bit, and, for a script, an interpreter (its `#!` line) that exists and is
//! executable itself. Each refusal says which of these failed, so that `supervisor check`
//! says what `execve` would only answer with "No such file or directory".

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use crate::config::bounded_read::{self, ReadError};

/// Most bytes of a `#!` line the kernel reads (Linux's `BINPRM_BUF_SIZE`).
const SHEBANG_MAX: u64 = 256;

/// `program` as it will be started: a path (relative to `dir`) if it has a `/`, else the
/// first executable regular file of that name on `PATH`; checked as [`startable`] says. The
/// error is the reason, naming the file.
pub(crate) fn find(program: &str, dir: &Path) -> Result<PathBuf, String> {
    let path = if program.contains('/') {
        dir.join(program)
    } else {
        let search = std::env::var_os("PATH").unwrap_or_default();
        std::env::split_paths(&search)
            .map(|d| d.join(program))
            .find(|p| kind(p) == Ok(Kind::Executable))
            .ok_or_else(|| {
                format!(
                    "agent program {program:?} not found: no executable file of that name on PATH={}",
                    search.to_string_lossy()
                )
            })?
    };
    startable(&path, dir)?;
    Ok(path)
}

/// What a path is, as far as starting it goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// A regular file with an execute bit.
    Executable,
    /// A regular file without one.
    NotExecutable,
    /// A directory.
    Directory,
}

/// The kind of `path` (following symlinks), or why it is none of them.
fn kind(path: &Path) -> Result<Kind, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if meta.is_dir() {
        Ok(Kind::Directory)
    } else if !meta.is_file() {
        Err("is not a regular file".into())
    } else if meta.permissions().mode() & 0o111 == 0 {
        Ok(Kind::NotExecutable)
    } else {
        Ok(Kind::Executable)
    }
}

/// Whether the kernel can start `path`: an executable regular file whose `#!` interpreter,
/// if it has one, is an executable regular file too (and, for `#!/usr/bin/env NAME`, NAME is
/// on `PATH`). A relative interpreter is taken from `dir`, where the program runs.
fn startable(path: &Path, dir: &Path) -> Result<(), String> {
    let shown = path.display();
    match kind(path).map_err(|why| format!("agent program {shown}: {why}"))? {
        Kind::Executable => {}
        Kind::Directory => return Err(format!("agent program {shown} is a directory")),
        Kind::NotExecutable => {
            return Err(format!(
            "agent program {shown} is not executable (chmod +x it, or name its interpreter first)"
        ))
        }
    }
    let Some((interpreter, first_arg)) = shebang(path)? else {
        return Ok(());
    };
    let named = dir.join(&interpreter);
    let why = match kind(&named) {
        Ok(Kind::Executable) => None,
        Ok(Kind::Directory) => Some("is a directory".to_string()),
        Ok(Kind::NotExecutable) => Some("is not executable".to_string()),
        Err(why) => Some(why),
    };
    if let Some(why) = why {
        return Err(format!(
            "agent program {shown} names the interpreter {interpreter} on its `#!` line, which {}",
            if why.starts_with("No such file") {
                "does not exist".to_string()
            } else {
                format!("cannot run: {why}")
            }
        ));
    }
    if let (true, Some(name)) = (interpreter.ends_with("/env"), first_arg) {
        let search = std::env::var_os("PATH").unwrap_or_default();
        let on_path =
            std::env::split_paths(&search).any(|d| kind(&d.join(&name)) == Ok(Kind::Executable));
        if !on_path && !name.contains('/') {
            return Err(format!(
                "agent program {shown} runs the interpreter {name} (`#!{interpreter} {name}`), which is not on PATH={}",
                search.to_string_lossy()
            ));
        }
    }
    Ok(())
}

/// The interpreter of script `path` and the first argument after it that is not an option,
/// if the file starts with `#!`. A file this process may run but not read is taken as is.
fn shebang(path: &Path) -> Result<Option<(String, Option<String>)>, String> {
    let head = match bounded_read::read_head(path, SHEBANG_MAX) {
        Ok(head) => head,
        Err(ReadError::Io(e)) if e.kind() == std::io::ErrorKind::PermissionDenied => {
            return Ok(None)
        }
        Err(e) => return Err(format!("agent program {}: {e}", path.display())),
    };
    let Some(line) = head.strip_prefix(b"#!") else {
        return Ok(None);
    };
    let line = line.split(|&b| b == b'\n').next().unwrap_or_default();
    let line = String::from_utf8_lossy(line);
    let mut words = line.split_ascii_whitespace();
    let Some(interpreter) = words.next() else {
        return Err(format!(
            "agent program {} has a `#!` line naming no interpreter",
            path.display()
        ));
    };
    let first_arg = words.find(|w| !w.starts_with('-')).map(str::to_string);
    Ok(Some((interpreter.to_string(), first_arg)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    fn script(dir: &Path, name: &str, text: &str, mode: u32) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
        path
    }

    #[test]
    fn each_reason_a_program_cannot_start_is_said() {
        let dir = std::env::temp_dir().join(format!("swarm-program-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        script(&dir, "ok.sh", "#!/bin/sh\nexit 0\n", 0o755);
        script(&dir, "bad.sh", "#!/nonexistent/python3 -u\n", 0o755);
        script(&dir, "plain.sh", "#!/bin/sh\n", 0o644);
        script(
            &dir,
            "env.sh",
            "#!/usr/bin/env -S no-such-interpreter-x1 -u\n",
            0o755,
        );
        assert_eq!(find("./ok.sh", &dir), Ok(dir.join("./ok.sh")));
        let said = |p: &str| find(p, &dir).unwrap_err();
        assert!(
            said("./bad.sh").contains(
                "interpreter /nonexistent/python3 on its `#!` line, which does not exist"
            ),
            "{}",
            said("./bad.sh")
        );
        assert!(said("./plain.sh")
            .contains("is not executable (chmod +x it, or name its interpreter first)"));
        assert!(said("./sub").ends_with("is a directory"));
        assert!(
            said("./env.sh").contains("no-such-interpreter-x1"),
            "{}",
            said("./env.sh")
        );
        assert!(said("./missing.sh").contains("No such file"));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
