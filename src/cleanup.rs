//! Removing what dead runs left behind, without touching a live run (`supervisor clean`, and
//! the sweep at the start of every `supervisor run`).
//!
//! A run's namespace is an iceoryx2 file prefix in `/dev/shm` and a root directory (see
//! [`crate::iox::Namespace`]): `sw_<id>_` with root `sw_<id>` for runs, `swt_<id>_` with root
//! `swt_<id>` for tests, and `<prefix><x><k>_` with root `<root>-<x><k>` for the runs a sweep
//! (`x` = `r`) or a bench (`b`) derives from a base. Roots are looked for in `/dev/shm` and
//! in the temp dir (where they have lived). A run that is SIGKILLed (or whose machine loses
//! power) leaves all of it; this module finds such namespaces and removes them.
//!
//! **Grouping.** Every file iceoryx2 puts in `/dev/shm` is named `<prefix><hash>_<rest>`,
//! where `<hash>` is 40 lowercase hex digits; so the exact prefix of a file is what precedes
//! the first such `_<40 hex>_` ([`shm_prefix`]). Cutting at the first `_` after `sw_` would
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
//! [`crate::iox::remove_namespace`]): its dead nodes' stale resources through iceoryx2, then
//! every `/dev/shm` file with exactly its prefix, then its root directory. A root that holds
//! a file that neither carries the prefix nor is one of the datagram transport's sockets
//! ([`crate::link::uds_dir`]) is not a run's, and its namespace is left alone.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

use crate::iox::Namespace;
use crate::link::uds_dir;

/// Where iceoryx2 keeps its shared-memory files on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// How a prefix (and root directory name) of a swarm namespace starts: runs, then tests.
pub const NAMESPACE_STARTS: [&str; 2] = ["sw_", "swt_"];

/// Length of the hex hash iceoryx2 puts right after the prefix in every `/dev/shm` file name.
const HASH_LEN: usize = 40;

/// The exact iceoryx2 prefix of `/dev/shm` file `name` if it belongs to a swarm namespace:
/// the part before the first `<40 hex digits>_` that follows a `_`.
///
/// `sw_1a2b_9204…(40)_node.0_10_0.global_mgmt` → `sw_1a2b_`;
/// `sw_1a2b_r3_0354…(40)_17.data` → `sw_1a2b_r3_` (a sweep replay, not its base).
pub fn shm_prefix(name: &str) -> Option<&str> {
    let bytes = name.as_bytes();
    let is_hash = |s: &[u8]| {
        s.iter()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(b))
    };
    (1..bytes.len())
        .filter(|&p| bytes[p - 1] == b'_')
        .find(|&p| {
            bytes.len() > p + HASH_LEN
                && is_hash(&bytes[p..p + HASH_LEN])
                && bytes[p + HASH_LEN] == b'_'
        })
        .map(|p| &name[..p])
        .filter(|prefix| is_swarm_prefix(prefix))
}

/// Whether `prefix` has the shape of a swarm namespace prefix: `sw_` or `swt_`, a non-empty
/// id of letters, digits and `_`, and a trailing `_`.
pub fn is_swarm_prefix(prefix: &str) -> bool {
    NAMESPACE_STARTS.iter().any(|start| {
        prefix.strip_prefix(start).is_some_and(|rest| {
            rest.len() > 1
                && rest.ends_with('_')
                && !rest.starts_with('_')
                && rest.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
    })
}

/// Whether `tail` names a derived namespace: one lowercase letter and a decimal number
/// (`r3` for a sweep's replay 3, `b0` for a bench's case 0).
fn is_derivation(tail: &str) -> bool {
    let mut chars = tail.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && !chars.as_str().is_empty()
        && chars.as_str().bytes().all(|b| b.is_ascii_digit())
}

/// The root directory name that goes with `prefix`: `sw_<id>_` → `sw_<id>`, and a derived
/// `sw_<id>_r<k>_` → `sw_<id>-r<k>` (the inverse of [`prefix_for_root_name`]).
pub fn root_name_for(prefix: &str) -> Option<String> {
    if !is_swarm_prefix(prefix) {
        return None;
    }
    let stem = &prefix[..prefix.len() - 1];
    if let Some((base, tail)) = stem.rsplit_once('_') {
        if is_derivation(tail) && is_swarm_prefix(&format!("{base}_")) {
            return Some(format!("{base}-{tail}"));
        }
    }
    Some(stem.to_string())
}

/// The prefix that goes with root directory name `name`: `sw_<id>` → `sw_<id>_`, and
/// `sw_<id>-r<k>` → `sw_<id>_r<k>_` (the inverse of [`root_name_for`]); `None` for a name
/// that is not a swarm root.
pub fn prefix_for_root_name(name: &str) -> Option<String> {
    let prefix = match name.rsplit_once('-') {
        Some((base, tail)) if is_derivation(tail) => format!("{base}_{tail}_"),
        _ => format!("{name}_"),
    };
    (is_swarm_prefix(&prefix) && root_name_for(&prefix).as_deref() == Some(name)).then_some(prefix)
}

/// Whether a process given `--iox-prefix base` is part of namespace `prefix`: the same
/// namespace, or one a sweep or bench derives from it (`<base><x><k>_`).
pub fn prefix_covered_by(base: &str, prefix: &str) -> bool {
    base == prefix
        || prefix
            .strip_prefix(base)
            .and_then(|rest| rest.strip_suffix('_'))
            .is_some_and(is_derivation)
}

/// The pids a supervisor that made run namespace `prefix` with [`Namespace::unique`] may
/// have had: its id is the pid in hex followed by the time in hex, so every proper leading
/// part of the id is a candidate. Empty for test namespaces (`swt_`, made by the test process).
pub fn supervisor_pid_candidates(prefix: &str) -> Vec<u32> {
    let Some(rest) = prefix.strip_prefix("sw_") else {
        return Vec::new();
    };
    let id = rest.split('_').next().unwrap_or_default();
    if !id.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Vec::new();
    }
    (1..id.len())
        .filter_map(|n| u32::from_str_radix(&id[..n], 16).ok())
        .filter(|&pid| pid > 1)
        .collect()
}

/// Groups `/dev/shm` file names by their exact namespace prefix ([`shm_prefix`]). Names
/// that start like a swarm namespace but have no iceoryx2 hash are returned apart, untouched.
pub fn group_shm_names<I>(names: I) -> (BTreeMap<String, Vec<String>>, Vec<String>)
where
    I: IntoIterator<Item = String>,
{
    let mut groups: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut strangers = Vec::new();
    for name in names {
        if !NAMESPACE_STARTS.iter().any(|s| name.starts_with(s)) {
            continue;
        }
        match shm_prefix(&name) {
            Some(prefix) => groups.entry(prefix.to_string()).or_default().push(name),
            None => strangers.push(name),
        }
    }
    for names in groups.values_mut() {
        names.sort();
    }
    strangers.sort();
    (groups, strangers)
}

/// A process as `/proc` shows it, with what matters for deciding whether a run is alive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcessInfo {
    /// Its pid.
    pub pid: u32,
    /// Its command name (`/proc/<pid>/stat`, at most 15 bytes).
    pub comm: String,
    /// Every value it was given with `--iox-prefix`.
    pub iox_prefixes: Vec<String>,
    /// Files in `/dev/shm` or under the temp dir it has open or mapped.
    pub files: Vec<PathBuf>,
}

impl fmt::Display for ProcessInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "pid {} ({})", self.pid, self.comm)
    }
}

/// A node of a namespace as iceoryx2 lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeInfo {
    /// The node's name (`world`, `agent-3`, `supervisor`, …), empty if unknown.
    pub name: String,
    /// The pid of the process that created it, if its details could be read.
    pub pid: Option<u32>,
}

impl fmt::Display for NodeInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = if self.name.is_empty() {
            "?"
        } else {
            &self.name
        };
        match self.pid {
            Some(pid) => write!(f, "{name} pid {pid}"),
            None => write!(f, "{name}"),
        }
    }
}

/// Everything known about one namespace, from which [`judge`] decides.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Evidence {
    /// Nodes iceoryx2 reports as alive.
    pub alive_nodes: Vec<NodeInfo>,
    /// Nodes iceoryx2 reports as alive although no process has their pid: their lock is
    /// held by another process that is removing them (a concurrent clean-up).
    pub cleaning_nodes: Vec<NodeInfo>,
    /// Nodes iceoryx2 reports as dead (their process is gone, their files are not).
    pub dead_nodes: Vec<NodeInfo>,
    /// Nodes whose state iceoryx2 could not determine (`Inaccessible`, `Undefined`).
    pub unknown_nodes: Vec<String>,
    /// Why the nodes could not be listed, if they could not.
    pub list_error: Option<String>,
    /// Other processes that have a file of the namespace open or mapped.
    pub users: Vec<ProcessInfo>,
    /// Processes that name the namespace on their command line.
    pub named_by: Vec<ProcessInfo>,
    /// Sockets under the namespace's root that a process holds open (iceoryx2's event
    /// sockets, the Unix datagram transport's sockets).
    pub open_sockets: Vec<PathBuf>,
    /// A live `supervisor` whose pid may be the one in the namespace's id.
    pub supervisor: Option<ProcessInfo>,
    /// Files in the root that are not the namespace's: the directory is not (only) a run's.
    pub foreign_files: Vec<PathBuf>,
}

/// Decides from `e` whether the namespace is dead: `Ok(())` to remove it, or `Err(why)` to
/// leave it. Anything that hints at a live process wins.
pub fn judge(e: &Evidence) -> Result<(), String> {
    let list = |v: &[NodeInfo]| {
        v.iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let procs = |v: &[ProcessInfo]| {
        v.iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if !e.alive_nodes.is_empty() {
        return Err(format!("alive: live nodes {}", list(&e.alive_nodes)));
    }
    if !e.cleaning_nodes.is_empty() {
        return Err(format!(
            "being removed by another process (nodes {} are locked, their processes are gone)",
            list(&e.cleaning_nodes)
        ));
    }
    if !e.unknown_nodes.is_empty() {
        return Err(format!(
            "state of node {} cannot be determined (another user's run?)",
            e.unknown_nodes.join(", ")
        ));
    }
    if let Some(why) = &e.list_error {
        return Err(format!("its nodes cannot be listed: {why}"));
    }
    if !e.users.is_empty() {
        return Err(format!("alive: files in use by {}", procs(&e.users)));
    }
    if let Some(socket) = e.open_sockets.first() {
        return Err(format!("alive: socket {} is open", socket.display()));
    }
    if !e.named_by.is_empty() {
        return Err(format!("alive: {} runs in it", procs(&e.named_by)));
    }
    if let Some(p) = &e.supervisor {
        return Err(format!("its supervisor may still be running ({p})"));
    }
    if let Some(f) = e.foreign_files.first() {
        return Err(format!(
            "its root holds files that are not of this namespace (e.g. {})",
            f.display()
        ));
    }
    Ok(())
}

/// What `clean` did (or, in a dry run, would do) with one namespace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Action {
    /// Dead; its files were removed.
    Removed,
    /// Dead; a dry run, so nothing was removed.
    WouldRemove,
    /// Left as it is, and why.
    Left(String),
}

/// One namespace found on the machine and what happened to it.
#[derive(Debug, Clone)]
pub struct NamespaceReport {
    /// Its iceoryx2 prefix.
    pub prefix: String,
    /// Its root directories found when `clean` started (usually one, or none).
    pub roots: Vec<PathBuf>,
    /// Its files found in `/dev/shm` when `clean` started.
    pub shm_files: usize,
    /// Its dead nodes as iceoryx2 listed them.
    pub dead_nodes: Vec<NodeInfo>,
    /// The decision and what came of it.
    pub action: Action,
    /// Paths removed: `/dev/shm` files (after iceoryx2's own clean-up of the dead nodes)
    /// and the root directories.
    pub removed: Vec<PathBuf>,
    /// What iceoryx2's own clean-up of the dead nodes reported, if it failed (not an error:
    /// the files are removed afterwards in any case; e.g. another process was cleaning them).
    pub notes: Vec<String>,
    /// Files that could not be removed (the namespace may be partly removed).
    pub errors: Vec<String>,
}

/// The result of one [`clean_dead_runs`].
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Whether this was a dry run (nothing removed).
    pub dry_run: bool,
    /// Every namespace found, in prefix order.
    pub namespaces: Vec<NamespaceReport>,
    /// `/dev/shm` names and temp-dir entries that look like a swarm namespace but are not
    /// iceoryx2 files of one, and were left alone.
    pub strangers: Vec<PathBuf>,
}

impl Report {
    /// Whether every removal that was attempted succeeded.
    pub fn ok(&self) -> bool {
        self.namespaces.iter().all(|n| n.errors.is_empty())
    }

    /// The namespaces that were removed (or, in a dry run, would be).
    pub fn cleaned(&self) -> impl Iterator<Item = &NamespaceReport> {
        self.namespaces
            .iter()
            .filter(|n| matches!(n.action, Action::Removed | Action::WouldRemove))
    }

    /// The report of namespace `prefix`, if it was found.
    pub fn namespace(&self, prefix: &str) -> Option<&NamespaceReport> {
        self.namespaces.iter().find(|n| n.prefix == prefix)
    }

    /// Logs removals (info), namespaces left (debug) and errors (warn) through `tracing`:
    /// what a `supervisor run` wants before it starts, silent when nothing was dead.
    pub fn log(&self) {
        for n in &self.namespaces {
            match &n.action {
                Action::Left(why) => tracing::debug!(prefix = %n.prefix, "left: {why}"),
                _ => tracing::info!("{}", n.line()),
            }
            for e in &n.errors {
                tracing::warn!(prefix = %n.prefix, "clean: {e}");
            }
        }
    }
}

impl NamespaceReport {
    /// One line saying what was done with this namespace and why.
    pub fn line(&self) -> String {
        let roots: Vec<String> = self.roots.iter().map(|r| r.display().to_string()).collect();
        let found = match roots.is_empty() {
            false => format!(
                "{} files in {SHM_DIR}, root {}",
                self.shm_files,
                roots.join(", ")
            ),
            true => format!("{} files in {SHM_DIR}, no root", self.shm_files),
        };
        let nodes = if self.dead_nodes.is_empty() {
            "no node".to_string()
        } else {
            let names: Vec<String> = self.dead_nodes.iter().map(|n| n.to_string()).collect();
            format!("dead nodes: {}", names.join(", "))
        };
        match &self.action {
            Action::Left(why) => format!("left {} ({found}): {why}", self.prefix),
            Action::WouldRemove => format!("would remove {} ({found}): dead, {nodes}", self.prefix),
            Action::Removed => {
                let files = self
                    .removed
                    .iter()
                    .filter(|p| !self.roots.contains(p))
                    .count();
                let root = if self.roots.iter().any(|r| self.removed.contains(r)) {
                    " and the root"
                } else {
                    ""
                };
                let mut errors = String::new();
                if !self.notes.is_empty() {
                    errors += &format!(" (note: {})", self.notes.join("; "));
                }
                if !self.errors.is_empty() {
                    errors +=
                        &format!("; {} errors: {}", self.errors.len(), self.errors.join("; "));
                }
                format!(
                    "removed {} ({found}): dead, {nodes}; iceoryx2 removed the dead nodes' \
                     resources, then {files} remaining files{root}{errors}",
                    self.prefix
                )
            }
        }
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for n in &self.namespaces {
            writeln!(f, "{}", n.line())?;
        }
        for s in &self.strangers {
            writeln!(
                f,
                "left {}: not an iceoryx2 file of a swarm namespace",
                s.display()
            )?;
        }
        let cleaned = self.cleaned().count();
        let verb = if self.dry_run {
            "would remove"
        } else {
            "removed"
        };
        write!(
            f,
            "{verb} {cleaned} dead namespace(s), left {}",
            self.namespaces.len() - cleaned
        )
    }
}

/// Finds every swarm namespace on this machine (`/dev/shm` and the temp dir), removes the
/// dead ones (only reports them when `dry_run`), and leaves the live ones alone.
///
/// Safe to call while other runs are starting, running or finishing, and from several
/// processes at once (what one cleaner removed the other finds gone, which is not an error).
pub fn clean_dead_runs(dry_run: bool) -> Report {
    clean(Path::new(SHM_DIR), &std::env::temp_dir(), dry_run)
}

/// [`clean_dead_runs`] over the namespace files in `shm` and the roots in `shm` and `temp`.
fn clean(shm: &Path, temp: &Path, dry_run: bool) -> Report {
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
            removed: Vec::new(),
            notes: Vec::new(),
            errors: Vec::new(),
            prefix,
        };
        if entry.action == Action::Removed {
            remove_dead(&namespaces, shm, &mut entry);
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
        evidence
            .foreign_files
            .extend(foreign_files(&ns.root, prefix));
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

/// Adds the nodes of `ns` to `e`, by state.
fn list_nodes(ns: &Namespace, e: &mut Evidence) {
    let cfg = match ns.config() {
        Ok(cfg) => cfg,
        Err(err) => {
            e.list_error = Some(format!("{err:#}"));
            return;
        }
    };
    let info = |details: &Option<iceoryx2::node::NodeDetails>| NodeInfo {
        name: details
            .as_ref()
            .map(|d| d.name().as_str().to_string())
            .unwrap_or_default(),
        pid: details
            .as_ref()
            .and_then(|d| u32::try_from(d.process_id().value()).ok()),
    };
    let listed = Node::<ipc::Service>::list(&cfg, |state| {
        match &state {
            NodeState::Alive(view) => e.alive_nodes.push(info(view.details())),
            NodeState::Dead(view) => e.dead_nodes.push(info(view.details())),
            NodeState::Inaccessible(id) => e.unknown_nodes.push(format!("{id:?} (inaccessible)")),
            NodeState::Undefined(id) => e.unknown_nodes.push(format!("{id:?} (undefined)")),
        }
        CallbackProgression::Continue
    });
    if let Err(err) = listed {
        e.list_error = Some(format!("{err:?}"));
    }
}

/// Removes a dead namespace (`namespaces`: its prefix with each root it has): the stale
/// resources of its dead nodes, its `/dev/shm` files, its roots ([`judge`] has checked that
/// everything in them is the namespace's). Missing files are not errors: another cleaner
/// may be at work on the same namespace.
fn remove_dead(namespaces: &[Namespace], shm: &Path, entry: &mut NamespaceReport) {
    for ns in namespaces {
        let Ok(cfg) = ns.config() else {
            continue;
        };
        let _ = Node::<ipc::Service>::list(&cfg, |state| {
            if let NodeState::Dead(view) = state {
                if let Err(err) = view.try_remove_stale_resources() {
                    entry
                        .notes
                        .push(format!("iceoryx2 clean-up of a dead node: {err:?}"));
                }
            }
            CallbackProgression::Continue
        });
    }
    let mut remove = |path: PathBuf, result: std::io::Result<()>| match result {
        Ok(()) => entry.removed.push(path),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {}
        Err(err) => entry
            .errors
            .push(format!("remove {}: {err}", path.display())),
    };
    for name in dir_names(shm) {
        if shm_prefix(&name) == Some(entry.prefix.as_str()) {
            let path = shm.join(name);
            let result = std::fs::remove_file(&path);
            remove(path, result);
        }
    }
    for ns in namespaces {
        remove(ns.root.clone(), std::fs::remove_dir_all(&ns.root));
    }
}

/// Files under `root` that are neither iceoryx2's (name starting with `prefix`) nor the
/// run's Unix datagram sockets (in [`uds_dir`]); directories do not count, symbolic links
/// are not followed.
fn foreign_files(root: &Path, prefix: &str) -> Vec<PathBuf> {
    let sockets = uds_dir(root);
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.filter_map(|e| e.ok()) {
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            if is_dir {
                stack.push(e.path());
            } else if dir != sockets && !e.file_name().to_string_lossy().starts_with(prefix) {
                found.push(e.path());
            }
        }
    }
    found
}

/// Paths of the Unix sockets that some process holds open (`/proc/net/unix`), bound under
/// one of `places`: a socket file stays on disk after its process dies, its entry here does
/// not.
fn open_unix_sockets(places: &[&Path]) -> BTreeSet<PathBuf> {
    std::fs::read_to_string("/proc/net/unix")
        .unwrap_or_default()
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().nth(7))
        .map(PathBuf::from)
        .filter(|p| places.iter().any(|place| p.starts_with(place)))
        .collect()
}

/// Every live (not zombie) process, with its `--iox-prefix` arguments and the files it has
/// open or mapped that lie in a swarm namespace's place (an entry of one of `places` whose
/// name starts like a namespace, or anything below one). Unreadable processes are skipped.
fn processes(places: &[&Path]) -> Vec<ProcessInfo> {
    let relevant = |p: &Path| {
        places.iter().any(|place| {
            p.strip_prefix(place).ok().is_some_and(|rest| {
                rest.components().next().is_some_and(|c| {
                    let c = c.as_os_str().to_string_lossy();
                    NAMESPACE_STARTS.iter().any(|s| c.starts_with(s))
                })
            })
        })
    };
    let mut out = Vec::new();
    for name in dir_names(Path::new("/proc")) {
        let Ok(pid) = name.parse::<u32>() else {
            continue;
        };
        let proc_dir = Path::new("/proc").join(&name);
        let Ok(stat) = std::fs::read_to_string(proc_dir.join("stat")) else {
            continue;
        };
        let Some((comm, state)) = parse_stat_comm_state(&stat) else {
            continue;
        };
        if matches!(state, 'Z' | 'X' | 'x') {
            continue;
        }
        let cmdline = std::fs::read(proc_dir.join("cmdline")).unwrap_or_default();
        let args: Vec<String> = cmdline
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        let mut iox_prefixes = Vec::new();
        for (i, a) in args.iter().enumerate() {
            if a == "--iox-prefix" {
                if let Some(v) = args.get(i + 1) {
                    iox_prefixes.push(v.clone());
                }
            } else if let Some(v) = a.strip_prefix("--iox-prefix=") {
                iox_prefixes.push(v.to_string());
            }
        }
        let mut files = BTreeSet::new();
        for fd in std::fs::read_dir(proc_dir.join("fd"))
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok())
        {
            if let Ok(target) = std::fs::read_link(fd.path()) {
                if relevant(&target) {
                    files.insert(target);
                }
            }
        }
        for line in std::fs::read_to_string(proc_dir.join("maps"))
            .unwrap_or_default()
            .lines()
        {
            if let Some(i) = line.find(" /") {
                let path = line[i + 1..].trim_end_matches(" (deleted)");
                let path = Path::new(path);
                if relevant(path) {
                    files.insert(path.to_path_buf());
                }
            }
        }
        out.push(ProcessInfo {
            pid,
            comm: comm.to_string(),
            iox_prefixes,
            files: files.into_iter().collect(),
        });
    }
    out
}

/// Command name and state letter from the text of `/proc/<pid>/stat` (the name is in
/// parentheses and may itself contain spaces and parentheses).
pub fn parse_stat_comm_state(stat: &str) -> Option<(&str, char)> {
    let open = stat.find('(')?;
    let close = stat.rfind(')')?;
    let comm = stat.get(open + 1..close)?;
    let state = stat.get(close + 1..)?.trim_start().chars().next()?;
    Some((comm, state))
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: &str = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5";

    #[test]
    fn prefix_is_cut_before_the_iceoryx2_hash() {
        let f = |p: &str, rest: &str| format!("{p}{H}_{rest}");
        assert_eq!(
            shm_prefix(&f("sw_1a2b3c_", "node.0_10_0.global_mgmt")),
            Some("sw_1a2b3c_")
        );
        assert_eq!(
            shm_prefix(&f("sw_1a2b3c_r3_", "17.data")),
            Some("sw_1a2b3c_r3_")
        );
        assert_eq!(
            shm_prefix(&f("swt_4d2_7_", "1_2.connection")),
            Some("swt_4d2_7_")
        );
        assert_eq!(
            shm_prefix(&f("swt_4d2_7_r12_", "5.dynamic")),
            Some("swt_4d2_7_r12_")
        );
        assert_eq!(shm_prefix(&f("swt_4d27_", "5.dynamic")), Some("swt_4d27_"));
        // Not ours, or no hash.
        assert_eq!(shm_prefix(&f("iox2_", "5.dynamic")), None);
        assert_eq!(shm_prefix("sw_1a2b3c_node.0_10_0.global_mgmt"), None);
        assert_eq!(shm_prefix(&format!("sw_{H}_x")), None);
    }

    #[test]
    fn grouping_keeps_sweep_replays_and_test_runs_apart() {
        let names = [
            format!("sw_ab_{H}_1.data"),
            format!("sw_ab_r1_{H}_1.data"),
            format!("sw_ab_r10_{H}_1.data"),
            format!("swt_ab_1_{H}_1.data"),
            format!("swt_ab_10_{H}_1.data"),
            format!("swt_ab_10_{H}_2.data"),
            "sw_stray".to_string(),
            "iox2_other".to_string(),
        ];
        let (groups, strangers) = group_shm_names(names.iter().cloned());
        let keys: Vec<&str> = groups.keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "sw_ab_",
                "sw_ab_r10_",
                "sw_ab_r1_",
                "swt_ab_10_",
                "swt_ab_1_"
            ]
        );
        assert_eq!(groups["swt_ab_10_"].len(), 2);
        assert_eq!(strangers, ["sw_stray"]);
    }

    #[test]
    fn roots_and_prefixes_map_both_ways() {
        for (prefix, root) in [
            ("sw_1a2b_", "sw_1a2b"),
            ("sw_1a2b_r3_", "sw_1a2b-r3"),
            ("sw_1a2b_b12_", "sw_1a2b-b12"),
            ("swt_4d2_7_b0_", "swt_4d2_7-b0"),
            ("swt_4d2_7_", "swt_4d2_7"),
            ("swt_4d2_7_r0_", "swt_4d2_7-r0"),
            ("swt_4d27_", "swt_4d27"),
        ] {
            assert_eq!(root_name_for(prefix).as_deref(), Some(root), "{prefix}");
            assert_eq!(
                prefix_for_root_name(root).as_deref(),
                Some(prefix),
                "{root}"
            );
        }
        for not_root in ["sw_", "sw_-r3", "swarm-test-x", "sw_a b", "sw__x"] {
            assert_eq!(prefix_for_root_name(not_root), None, "{not_root}");
        }
    }

    #[test]
    fn a_sweep_base_covers_its_replays_only() {
        assert!(prefix_covered_by("sw_ab_", "sw_ab_"));
        assert!(prefix_covered_by("sw_ab_", "sw_ab_r4_"));
        assert!(!prefix_covered_by("sw_ab_", "sw_abc_"));
        assert!(!prefix_covered_by("sw_ab_r1_", "sw_ab_r10_"));
        assert!(!prefix_covered_by("swt_1_", "swt_1_2_"));
        assert!(prefix_covered_by("swt_1_2_", "swt_1_2_b0_"));
        assert!(!prefix_covered_by("swt_1_2_", "swt_1_2_b_"));
    }

    #[test]
    fn supervisor_pids_are_the_leading_parts_of_the_id() {
        assert_eq!(supervisor_pid_candidates("sw_4f2a_"), [0x4, 0x4f, 0x4f2]);
        assert_eq!(supervisor_pid_candidates("sw_4f2a_r2_"), [0x4, 0x4f, 0x4f2]);
        assert!(supervisor_pid_candidates("swt_4f2a_1_").is_empty());
    }

    #[test]
    fn anything_alive_keeps_a_namespace() {
        let node = NodeInfo {
            name: "world".into(),
            pid: Some(7),
        };
        let proc = ProcessInfo {
            pid: 9,
            comm: "agent".into(),
            iox_prefixes: vec![],
            files: vec![],
        };
        let dead = Evidence {
            dead_nodes: vec![node.clone()],
            ..Evidence::default()
        };
        assert_eq!(judge(&dead), Ok(()));
        assert_eq!(judge(&Evidence::default()), Ok(()));
        let cases = [
            Evidence {
                alive_nodes: vec![node.clone()],
                ..dead.clone()
            },
            Evidence {
                cleaning_nodes: vec![node.clone()],
                ..dead.clone()
            },
            Evidence {
                unknown_nodes: vec!["1".into()],
                ..dead.clone()
            },
            Evidence {
                list_error: Some("x".into()),
                ..dead.clone()
            },
            Evidence {
                users: vec![proc.clone()],
                ..dead.clone()
            },
            Evidence {
                named_by: vec![proc.clone()],
                ..dead.clone()
            },
            Evidence {
                open_sockets: vec!["/tmp/sw_1/uds/world".into()],
                ..dead.clone()
            },
            Evidence {
                supervisor: Some(proc.clone()),
                ..dead.clone()
            },
            Evidence {
                foreign_files: vec!["/tmp/sw_1/notes.txt".into()],
                ..dead.clone()
            },
        ];
        for e in cases {
            assert!(judge(&e).is_err(), "{e:?}");
        }
    }

    #[test]
    fn a_root_with_other_files_is_not_a_runs() {
        let root = std::env::temp_dir().join(format!("cleanup-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for dir in ["nodes/123", "services", "uds"] {
            std::fs::create_dir_all(root.join(dir)).unwrap();
        }
        for file in [
            "P_1.event",
            "nodes/P_2.node_monitor",
            "nodes/123/P_node.details",
            "uds/world",
            "uds/a0",
        ] {
            std::fs::write(root.join(file), b"").unwrap();
        }
        let clean = foreign_files(&root, "P_");
        std::fs::write(root.join("nodes/notes.txt"), b"").unwrap();
        let foreign = foreign_files(&root, "P_");
        std::fs::remove_dir_all(&root).unwrap();
        assert!(clean.is_empty(), "{clean:?}");
        assert_eq!(foreign, [root.join("nodes/notes.txt")]);
    }

    #[test]
    fn stat_names_with_parentheses_parse() {
        assert_eq!(
            parse_stat_comm_state("12 (a (b) c) S 1 2"),
            Some(("a (b) c", 'S'))
        );
        assert_eq!(
            parse_stat_comm_state("12 (world) Z 1"),
            Some(("world", 'Z'))
        );
    }
}
