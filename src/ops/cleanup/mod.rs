//! Removing what dead runs left behind, without touching a live run (`supervisor clean`, and
//! the sweep at the start of every `supervisor run`).
//!
//! A run's namespace is an iceoryx2 file prefix in `/dev/shm` and a root directory (see
//! [`crate::transport::namespace::Namespace`]): `sw_<id>_` with root `sw_<id>` for runs, `swt_<id>_` with root
//! `swt_<id>` for tests, and `<prefix><x><k>_` with root `<root>-<x><k>` for the runs a sweep
//! (`x` = `r`) or a bench (`b`) derives from a base. Roots are looked for in `/dev/shm` and
//! in the temp dir (where they have lived). A run that is SIGKILLed (or whose machine loses
//! power) leaves all of it; this module finds such namespaces and removes them.
//!
//! **Grouping.** Every file iceoryx2 puts in `/dev/shm` is named `<prefix><hash>_<rest>`,
//! where `<hash>` is 40 lowercase hex digits; so the exact prefix of a file is what precedes
//! the first such `_<40 hex>_` (`shm_prefix`). Cutting at the first `_` after `sw_` would
//! be wrong: it would put a sweep replay `sw_<id>_r3_` (and, for tests, every `swt_<pid>_<n>_`
//! of one test process) in one group with its base, and a dead base would then take a live
//! replay's files with it.
//!
//! **Alive or dead.** A namespace is left alone when any of these says a process of it may
//! be alive, and removed only when none does:
//! 1. iceoryx2 lists one of its nodes as `Alive`, `Inaccessible` or `Undefined`, or cannot
//!    list them at all;
//! 2. a process (other than this one) has one of its files open or mapped (`/proc/*/fd`,
//!    `/proc/*/maps`), or holds a socket bound under its root (`/proc/net/unix`: iceoryx2's
//!    event sockets, the datagram transport's `uds/` sockets);
//! 3. a process names it on its command line (`--iox-prefix <prefix>`, or the base prefix a
//!    sweep or bench derives it from): world and agents always do, and so does a supervisor
//!    given a namespace;
//! 4. for `sw_<id>_`, whose id starts with the creating supervisor's pid in hex: a live
//!    process called `supervisor` has a pid whose hex form starts the id.
//!
//! Checks 2–4 cover the moments when a run has no live node although its supervisor is
//! alive: before its first node exists, and after its nodes are dropped while it removes its
//! files. Directories are listed *before* processes are looked at, so a run whose files were
//! seen has a process that is seen. Zombies count as dead: an exited process holds nothing.
//!
//! A dead namespace is removed the way a run removes its own (see
//! [`crate::transport::iox::remove_namespace`]): the files iceoryx2 never finished creating
//! (still write-only: a process was killed while creating them; iceoryx2 would wait for them
//! without end), its dead nodes' stale resources through iceoryx2, then every `/dev/shm` file
//! with exactly its prefix, then its root directory. iceoryx2's step is given up when it goes
//! [`crate::transport::iox::DEAD_NODE_STALL`] without finishing a node: the namespace is then
//! left as it is and reported as not finished (`supervisor clean` exits 3), and the clean-up
//! goes on with the next one. A root that holds
//! a file that neither carries the prefix nor is one of the datagram transport's sockets
//! ([`crate::wire::names::uds_dir`]) is not a run's, and its namespace is left alone.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::transport::iox;
use crate::transport::namespace::Namespace;

mod evidence;
mod names;
mod report;

pub use evidence::*;
use names::*;
pub use report::*;

/// Finds every swarm namespace on this machine (`/dev/shm` and the temp dir), removes the
/// dead ones (only reports them when `dry_run`), and leaves the live ones alone. A dead
/// namespace whose iceoryx2 clean-up finishes no node for `stall` is left unfinished (see
/// [`crate::transport::dead_nodes::remove_dead_nodes`]; [`iox::DEAD_NODE_STALL`] is the usual value).
///
/// Safe to call while other runs are starting, running or finishing, and from several
/// processes at once (what one cleaner removed the other finds gone, which is not an error).
pub fn clean_dead_runs(dry_run: bool, stall: Duration) -> Report {
    clean(Path::new(SHM_DIR), &std::env::temp_dir(), dry_run, stall)
}

/// [`clean_dead_runs`] over the namespace files in `shm` and the roots in `shm` and `temp`.
fn clean(shm: &Path, temp: &Path, dry_run: bool, stall: Duration) -> Report {
    let mut report = Report {
        dry_run,
        ..Report::default()
    };
    let places: Vec<&Path> = if shm == temp {
        vec![shm]
    } else {
        vec![shm, temp]
    };
    // 1. Directories first (see the module doc: a run seen here has a process seen below).
    let mut shm_names = Vec::new();
    let mut prefixes = BTreeSet::new();
    for &place in &places {
        for name in dir_names(place) {
            if !NAMESPACE_STARTS.iter().any(|s| name.starts_with(s)) {
                continue;
            }
            if place.join(&name).is_dir() {
                match prefix_for_root_name(&name) {
                    Some(prefix) => {
                        prefixes.insert(prefix);
                    }
                    None => report.strangers.push(place.join(name)),
                }
            } else if place == shm {
                shm_names.push(name);
            }
        }
    }
    let (groups, strangers) = group_shm_names(shm_names);
    report
        .strangers
        .extend(strangers.into_iter().map(|n| shm.join(n)));
    prefixes.extend(groups.keys().cloned());
    // 2. Then the processes.
    let processes = processes(&places);
    let sockets = open_unix_sockets(&places);
    for prefix in prefixes {
        let Some(root_name) = root_name_for(&prefix) else {
            continue;
        };
        let namespaces: Vec<Namespace> = places
            .iter()
            .map(|place| place.join(&root_name))
            .filter(|root| root.is_dir())
            .map(|root| Namespace {
                prefix: prefix.clone(),
                root,
            })
            .collect();
        let evidence = gather(&prefix, &namespaces, shm, &processes, &sockets);
        let mut entry = NamespaceReport {
            shm_files: groups.get(&prefix).map_or(0, Vec::len),
            roots: namespaces.iter().map(|ns| ns.root.clone()).collect(),
            dead_nodes: evidence.dead_nodes.clone(),
            action: match judge(&evidence) {
                Err(why) => Action::Left(why),
                Ok(()) if dry_run => Action::WouldRemove,
                Ok(()) => Action::Removed,
            },
            half_created: Vec::new(),
            removed: Vec::new(),
            notes: Vec::new(),
            errors: Vec::new(),
            prefix,
        };
        if entry.action == Action::Removed {
            remove_dead(&namespaces, shm, stall, &mut entry);
        }
        report.namespaces.push(entry);
    }
    report
}

/// Everything that says whether namespace `prefix` (with its existing roots, one namespace
/// each) is alive: its nodes, and the `processes` (all of them, from [`processes`]) and open
/// `sockets` that belong to it.
fn gather(
    prefix: &str,
    namespaces: &[Namespace],
    shm: &Path,
    processes: &[ProcessInfo],
    sockets: &BTreeSet<PathBuf>,
) -> Evidence {
    let mut evidence = Evidence::default();
    for ns in namespaces {
        list_nodes(ns, &mut evidence);
        evidence.foreign_files.extend(ns.foreign_files());
    }
    // A dead node whose lock another cleaner holds looks alive: tell them apart by the pid.
    let (alive, cleaning): (Vec<NodeInfo>, Vec<NodeInfo>) =
        evidence.alive_nodes.drain(..).partition(|n| {
            n.pid
                .is_none_or(|pid| processes.iter().any(|p| p.pid == pid))
        });
    evidence.alive_nodes = alive;
    evidence.cleaning_nodes = cleaning;
    let under_a_root = |path: &Path| namespaces.iter().any(|ns| path.starts_with(&ns.root));
    let belongs = |path: &Path| {
        under_a_root(path)
            || (path.parent() == Some(shm)
                && path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .and_then(shm_prefix)
                    == Some(prefix))
    };
    let me = std::process::id();
    for p in processes {
        // This process's own use is transient (listing nodes) and not a run's.
        if p.pid != me && p.files.iter().any(|f| belongs(f)) {
            evidence.users.push(p.clone());
        }
        if p.iox_prefixes.iter().any(|b| prefix_covered_by(b, prefix)) {
            evidence.named_by.push(p.clone());
        }
    }
    evidence.open_sockets = sockets
        .iter()
        .filter(|s| under_a_root(s))
        .cloned()
        .collect();
    let candidates = supervisor_pid_candidates(prefix);
    evidence.supervisor = processes
        .iter()
        .find(|p| p.comm == "supervisor" && candidates.contains(&p.pid))
        .cloned();
    evidence
}

/// Names of the entries of `dir` (none if it cannot be read).
fn dir_names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default()
}

/// Removes a dead namespace (`namespaces`: its prefix with each root it has): the files
/// iceoryx2 never finished creating, the stale resources of its dead nodes, its `/dev/shm`
/// files, its roots ([`judge`] has checked that everything in them is the namespace's).
/// Missing files are not errors: another cleaner may be at work on the same namespace. When
/// iceoryx2's clean-up finishes no node for `stall`, the rest is left as it is and the entry
/// says so.
fn remove_dead(namespaces: &[Namespace], shm: &Path, stall: Duration, entry: &mut NamespaceReport) {
    let own_shm_files = || -> Vec<PathBuf> {
        dir_names(shm)
            .into_iter()
            .filter(|name| shm_prefix(name) == Some(entry.prefix.as_str()))
            .map(|name| shm.join(name))
            .collect()
    };
    entry.half_created = iox::remove_half_created(&own_shm_files());
    for ns in namespaces {
        match crate::transport::dead_nodes::remove_dead_nodes(ns, stall) {
            Ok(notes) => entry.notes.extend(notes),
            Err(stuck @ iox::CleanupError::Stuck { .. }) => {
                let left = own_shm_files().len();
                let roots: Vec<String> = namespaces
                    .iter()
                    .filter(|ns| ns.root.exists())
                    .map(|ns| ns.root.display().to_string())
                    .collect();
                let roots = match roots.is_empty() {
                    true => "no root".to_string(),
                    false => format!("root {}", roots.join(", ")),
                };
                let why = format!(
                    "{stuck}; left: {left} files of it in {SHM_DIR} ({}…), {roots} (remove them \
                     by hand once sure that no process uses them)",
                    entry.prefix
                );
                entry.errors.push(why.clone());
                entry.action = Action::Unfinished(why);
                return;
            }
            Err(_) => {} // no config for this namespace: nothing of iceoryx2's to clean
        }
    }
    let mut remove = |path: PathBuf, result: std::io::Result<()>| match result {
        Ok(()) => entry.removed.push(path),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {}
        Err(err) => entry
            .errors
            .push(format!("remove {}: {err}", path.display())),
    };
    for path in own_shm_files() {
        let result = std::fs::remove_file(&path);
        remove(path, result);
    }
    for ns in namespaces {
        remove(ns.root.clone(), std::fs::remove_dir_all(&ns.root));
    }
}
