//! Removing what dead iceoryx2 nodes of a run left behind: every dead node of a namespace
//! (the run's end, `supervisor clean`) or one crashed agent's (before its restart). iceoryx2
//! does the removal; this bounds it, since iceoryx2 can retry a file without end.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use std::path::PathBuf;

use iceoryx2::node::{NodeListFailure, NodeView};
use iceoryx2::prelude::*;

use crate::transport::namespace::{Namespace, NamespaceError};

/// Why removing what dead nodes left behind failed ([`remove_namespace`](crate::transport::iox::remove_namespace),
/// [`remove_dead_node`]): files left over hold shared memory and, for a crashed agent, the
/// ports its restart needs.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// The run's namespace gives no iceoryx2 config.
    #[error(transparent)]
    Namespace(#[from] NamespaceError),
    /// iceoryx2 could not list the namespace's nodes.
    #[error("list the nodes of {prefix}")]
    List {
        /// The namespace's file prefix.
        prefix: String,
        /// What iceoryx2 said.
        #[source]
        source: NodeListFailure,
    },
    /// iceoryx2's removal of the dead nodes' stale resources stopped making progress (see
    /// [`remove_dead_nodes`]); what it had not removed yet is left.
    #[error(
        "iceoryx2's clean-up of the dead nodes of {prefix} made no progress for {}s (at node \
         {node}, after {done} dead node(s))",
        stall.as_secs()
    )]
    Stuck {
        /// The namespace's file prefix.
        prefix: String,
        /// How long it went without finishing a node.
        stall: Duration,
        /// The node it was at (`name pid N`, or `?`).
        node: String,
        /// How many dead nodes it had finished.
        done: usize,
    },
    /// The clean-up's thread could not be started, or panicked.
    #[error("{0}")]
    Thread(String),
    /// A file or directory of the namespace could not be removed.
    #[error("remove {}", path.display())]
    Remove {
        /// The file or directory.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}

/// Removes the stale resources of every dead node of `ns` through iceoryx2, and returns what
/// iceoryx2 reported for nodes it could not clean (not errors: the caller removes the files
/// afterwards in any case).
///
/// iceoryx2 runs on a thread of its own; when it finishes no dead node for `stall`, it is
/// given up with [`CleanupError::Stuck`]. The thread cannot be stopped: it goes on in the
/// background until the files it waits on are gone or the process exits, and while it does,
/// iceoryx2 refuses every other clean-up of a dead node in this process (it lets one at a
/// time run), which then only leaves a note.
pub fn remove_dead_nodes(ns: &Namespace, stall: Duration) -> Result<Vec<String>, CleanupError> {
    match dead_node_pass(ns, stall, None) {
        Ok(pass) => Ok(pass.notes),
        // The files are removed afterwards all the same.
        Err(e @ (CleanupError::Thread(_) | CleanupError::List { .. })) => Ok(vec![e.to_string()]),
        Err(e) => Err(e),
    }
}

/// What one pass over a namespace's dead nodes did.
#[derive(Debug, Default)]
struct DeadNodePass {
    /// Dead nodes it looked at.
    found: usize,
    /// Of those, the ones whose stale resources were removed.
    removed: usize,
    /// What iceoryx2 said about the others.
    notes: Vec<String>,
}

/// Removes the stale resources of the dead nodes of `ns` (only those named `only`, if given)
/// on a thread of its own, bounded by `stall` (see [`remove_dead_nodes`]).
fn dead_node_pass(
    ns: &Namespace,
    stall: Duration,
    only: Option<String>,
) -> Result<DeadNodePass, CleanupError> {
    let cfg = ns.config()?;
    let prefix = ns.prefix.clone();
    let listed = bounded(&ns.prefix, stall, move |progress: &Progress| {
        let mut pass = DeadNodePass::default();
        let listed = Node::<ipc::Service>::list(&cfg, |state| {
            if let NodeState::Dead(view) = state {
                let named = view
                    .details()
                    .as_ref()
                    .map(|d| d.name().as_str().to_string());
                if only.as_ref().is_none_or(|n| named.as_ref() == Some(n)) {
                    let node = node_label(&view);
                    *progress.1.lock().unwrap_or_else(|e| e.into_inner()) = node.clone();
                    pass.found += 1;
                    match view.try_remove_stale_resources() {
                        Ok(()) => pass.removed += 1,
                        Err(err) => pass
                            .notes
                            .push(format!("iceoryx2 clean-up of dead node {node}: {err}")),
                    }
                    progress.0.fetch_add(1, Ordering::Relaxed);
                }
            }
            CallbackProgression::Continue
        });
        listed.map(|_| pass)
    })?;
    listed.map_err(|source| CleanupError::List { prefix, source })
}

/// How far a [`bounded`] task has got: items finished, and the one it is at.
type Progress = Arc<(AtomicUsize, Mutex<String>)>;

/// Runs `task` on a thread of its own and waits for it while it makes progress (it counts
/// each item it finishes in its [`Progress`]); when it finishes no item for `stall`, gives
/// it up with [`CleanupError::Stuck`] and leaves it running (a thread cannot be stopped).
fn bounded<T: Send + 'static>(
    prefix: &str,
    stall: Duration,
    task: impl FnOnce(&Progress) -> T + Send + 'static,
) -> Result<T, CleanupError> {
    let progress: Progress = Arc::new((AtomicUsize::new(0), Mutex::new(String::from("?"))));
    let (tx, rx) = mpsc::channel();
    let at = Arc::clone(&progress);
    std::thread::Builder::new()
        .name("iox-dead-nodes".into())
        .spawn(move || {
            let _ = tx.send(task(&at));
        })
        .map_err(|err| CleanupError::Thread(format!("no thread for iceoryx2's clean-up: {err}")))?;
    let (mut done, mut since) = (0, Instant::now());
    loop {
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(result) => return Ok(result),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(CleanupError::Thread(
                    "iceoryx2's clean-up of the dead nodes panicked".into(),
                ))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        let now = progress.0.load(Ordering::Relaxed);
        if now != done {
            (done, since) = (now, Instant::now());
        } else if since.elapsed() >= stall {
            return Err(CleanupError::Stuck {
                prefix: prefix.to_string(),
                stall,
                node: progress.1.lock().unwrap_or_else(|e| e.into_inner()).clone(),
                done,
            });
        }
    }
}

/// `name pid N` of a listed node, as far as its details are known.
fn node_label<V: NodeView>(view: &V) -> String {
    match view.details() {
        Some(d) => format!("{} pid {}", d.name().as_str(), d.process_id().value()),
        None => "?".into(),
    }
}

/// What became of a dead process's iceoryx2 node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DeadNodeCleanup {
    /// Whether iceoryx2 listed a node of that name as dead; `None` when the clean-up was
    /// given up (it stalled, or its thread could not run) before it could tell.
    pub found_dead: Option<bool>,
    /// Its stale resources (ports in every service's dynamic config, its samples, its
    /// files) were removed, so a successor can take the same ports.
    pub removed: bool,
}

/// Finds the dead nodes named `name` in `ns` and removes their stale resources.
///
/// Our iceoryx2 config turns the automatic dead-node scans off (see [`Namespace::config`]),
/// so this is how a crashed agent's single-publisher command port is freed for its restart.
/// Bounded like [`remove_dead_nodes`], by [`RESTART_CLEANUP_STALL`]: a clean-up iceoryx2
/// cannot finish (a port its process was creating when it died) is given up and logged,
/// and reported as not removed, so the restart goes ahead (and fails visibly if the port
/// is still taken) instead of the supervisor waiting without end.
pub fn remove_dead_node(ns: &Namespace, name: &str) -> Result<DeadNodeCleanup, CleanupError> {
    match dead_node_pass(ns, RESTART_CLEANUP_STALL, Some(name.to_string())) {
        Ok(pass) => {
            for note in &pass.notes {
                tracing::warn!(
                    node = name,
                    "could not remove a dead node's resources: {note}"
                );
            }
            Ok(DeadNodeCleanup {
                found_dead: Some(pass.found > 0),
                removed: pass.found > 0 && pass.removed == pass.found,
            })
        }
        Err(e @ (CleanupError::Stuck { .. } | CleanupError::Thread(_))) => {
            tracing::warn!(node = name, "gave up removing a dead node's resources: {e}");
            Ok(DeadNodeCleanup {
                found_dead: None,
                removed: false,
            })
        }
        Err(e) => Err(e),
    }
}

/// How long [`remove_dead_node`] (a restart) may wait for iceoryx2 without it finishing a
/// node; one takes milliseconds.
pub const RESTART_CLEANUP_STALL: Duration = Duration::from_secs(5);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clean_up_is_given_up_only_when_it_stops_making_progress() {
        // Wide margins: a loaded machine may run a thread late by tens of milliseconds.
        let stall = Duration::from_secs(1);
        // Longer than `stall` in all, but never that long without finishing an item.
        let steady = bounded("sw_t_", stall, |p: &Progress| {
            for _ in 0..8 {
                std::thread::sleep(Duration::from_millis(150));
                p.0.fetch_add(1, Ordering::Relaxed);
            }
            42
        });
        assert_eq!(steady.unwrap(), 42);

        let (release, held) = mpsc::channel::<()>();
        let started = Instant::now();
        let stuck = bounded("sw_t_", stall, move |p: &Progress| {
            p.0.fetch_add(2, Ordering::Relaxed);
            *p.1.lock().unwrap() = "agent-3 pid 7".into();
            let _ = held.recv(); // as iceoryx2 retrying an empty file without end
        });
        let waited = started.elapsed();
        drop(release);
        match stuck {
            Err(CleanupError::Stuck {
                prefix, node, done, ..
            }) => assert_eq!(
                (prefix.as_str(), node.as_str(), done),
                ("sw_t_", "agent-3 pid 7", 2)
            ),
            other => panic!("not given up: {other:?}"),
        }
        assert!(
            waited >= stall && waited < Duration::from_secs(10),
            "gave up after {waited:?}"
        );

        let panicked = bounded("sw_t_", stall, |_: &Progress| -> u8 {
            panic!("in the clean-up")
        });
        assert!(
            matches!(panicked, Err(CleanupError::Thread(_))),
            "{panicked:?}"
        );
    }
}
