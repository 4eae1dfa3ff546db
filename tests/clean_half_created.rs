//! `supervisor clean` stays bounded on a dead run that iceoryx2 cannot clean up by itself.
//!
//! A run SIGKILLed while its agents were still starting leaves shared-memory files that
//! iceoryx2 began to create and never finished: write-only (mode 0200) and, when the kill came
//! before their size was set, empty. As root, iceoryx2 0.10 reopens such an empty file every
//! millisecond without end while it removes a dead node's ports; `clean` hung there for
//! minutes. Both tests make that state from a real run killed with SIGKILL:
//!
//! - an empty write-only `.connection` file: `clean` removes it first, then the rest (exit 0);
//! - an empty *readable* one (a state `clean` does not recognise, on which iceoryx2 spins all
//!   the same): `clean --give-up-after 1` gives the namespace up, names it and what is left,
//!   and exits 3.
//!
//! `clean` acts on the whole machine, so the two tests take [`MACHINE`] from the kill to the
//! end: the stuck namespace of one must not be in the other's `clean`.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::process::Command;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use common::procs::{alive, collect_descendants, Stat};
use common::runs::{endless, wait_until_ticking};
use common::{ConfigCopy, Finished, Proc, Sandbox};

static MACHINE: Mutex<()> = Mutex::new(());

fn machine() -> MutexGuard<'static, ()> {
    MACHINE.lock().unwrap_or_else(|e| e.into_inner())
}

/// A run in `sb`, SIGKILLed once it ticks, with every process of it gone: its namespace is
/// left whole. Returns the files in /dev/shm with its prefix and a file of it held open,
/// so that no other cleaner takes the dead namespace before the test has prepared it.
fn dead_run(sb: &mut Sandbox, cfg: &ConfigCopy) -> (Vec<PathBuf>, std::fs::File) {
    sb.spawn(&["run", cfg.arg()]);
    wait_until_ticking(sb, 16 * 1024);
    let pid = sb.child().pid();
    let mut run: Vec<(i32, String, Stat)> = Vec::new();
    let files = shm_files(&sb.prefix);
    let held = std::fs::File::open(&files[0]).unwrap();
    collect_descendants(pid, &mut run);
    sb.child().kill();
    let start = Instant::now();
    while run.iter().any(|r| alive(r.0, r.2.start, pid)) {
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "the run outlived its supervisor"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    (files, held)
}

/// The files in /dev/shm whose name starts with `prefix`, sorted.
fn shm_files(prefix: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect();
    files.sort();
    files
}

/// Empties the first `.connection` file of `files` (as if its creator died before setting
/// its size) and gives it `mode`; returns it.
fn empty_connection(files: &[PathBuf], mode: u32) -> PathBuf {
    let file = files
        .iter()
        .find(|f| f.extension().is_some_and(|e| e == "connection"))
        .expect("a run that ticks has connections")
        .clone();
    std::fs::File::create(&file).unwrap(); // truncates
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(mode)).unwrap();
    file
}

/// The line of `clean`'s output about namespace `prefix`.
fn line_for<'a>(done: &'a Finished, prefix: &str) -> &'a str {
    done.stdout
        .lines()
        .find(|l| l.contains(prefix))
        .unwrap_or_else(|| panic!("clean did not report {prefix}:\n{}", done.stdout))
}

/// `supervisor clean <args…>`, failing the test when it takes more than a minute.
fn clean(args: &[&str]) -> Finished {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
    cmd.arg("clean").args(args);
    Proc::spawn("supervisor clean", cmd).wait(Duration::from_secs(60))
}

#[test]
fn clean_removes_what_iceoryx2_never_finished_creating() {
    let _machine = machine();
    let cfg = endless();
    let mut sb = Sandbox::new("half-created");
    let (files, held) = dead_run(&mut sb, &cfg);
    let half = empty_connection(&files, 0o200);
    drop(held);

    let done = clean(&[]);
    assert_eq!(done.code, 0, "{}{}", done.stdout, done.stderr);
    let line = line_for(&done, &sb.prefix);
    assert!(
        line.starts_with(&format!("removed {} ", sb.prefix)),
        "{line}"
    );
    assert!(line.contains("first 1 half-created file(s)"), "{line}");
    assert!(line.contains(&half.display().to_string()), "{line}");
    sb.assert_clean();
}

#[test]
fn clean_gives_up_on_a_namespace_iceoryx2_cannot_finish() {
    let _machine = machine();
    let cfg = endless();
    let mut sb = Sandbox::new("stuck");
    let (files, held) = dead_run(&mut sb, &cfg);
    empty_connection(&files, 0o600);
    drop(held);

    let started = Instant::now();
    let done = clean(&["--give-up-after", "1"]);
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "clean took {:?}",
        started.elapsed()
    );
    assert_eq!(done.code, 3, "{}{}", done.stdout, done.stderr);
    let line = line_for(&done, &sb.prefix);
    let expected = format!("could not finish removing {} ", sb.prefix);
    assert!(line.starts_with(&expected), "{line}");
    let left = shm_files(&sb.prefix).len();
    assert!(left > 0, "the namespace was removed all the same");
    let why = format!(
        "error: {0}: iceoryx2's clean-up of the dead nodes of {0} made no progress for 1s",
        sb.prefix
    );
    assert!(done.stderr.contains(&why), "{}", done.stderr);
    let left_text = format!("left: {left} files of it in /dev/shm ({}…)", sb.prefix);
    assert!(done.stderr.contains(&left_text), "{}", done.stderr);
    assert!(
        done.stderr.contains(&sb.root.display().to_string()),
        "{}",
        done.stderr
    );
    // Sandbox's drop removes the rest.
}
