//! What says a namespace may be alive: its iceoryx2 nodes, the processes that hold its files
//! or name it, the sockets bound under its root; and the judgement drawn from all of it.

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

use super::dir_names;
use super::names::NAMESPACE_STARTS;
use crate::transport::namespace::Namespace;

/// A process as `/proc` shows it, with what matters for deciding whether a run is alive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ProcessInfo {
    /// Its pid.
    pub(crate) pid: u32,
    /// Its command name (`/proc/<pid>/stat`, at most 15 bytes).
    pub(crate) comm: String,
    /// Every value it was given with `--iox-prefix`.
    pub(crate) iox_prefixes: Vec<String>,
    /// Files in `/dev/shm` or under the temp dir it has open or mapped.
    pub(crate) files: Vec<PathBuf>,
}

impl fmt::Display for ProcessInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "pid {} ({})", self.pid, self.comm)
    }
}

/// A node of a namespace as iceoryx2 lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct NodeInfo {
    /// The node's name (`world`, `agent-3`, `supervisor`, …), empty if unknown.
    name: String,
    /// The pid of the process that created it, if its details could be read.
    pub(crate) pid: Option<u32>,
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
pub(crate) struct Evidence {
    /// Nodes iceoryx2 reports as alive.
    pub(crate) alive_nodes: Vec<NodeInfo>,
    /// Nodes iceoryx2 reports as alive although no process has their pid: their lock is
    /// held by another process that is removing them (a concurrent clean-up).
    pub(crate) cleaning_nodes: Vec<NodeInfo>,
    /// Nodes iceoryx2 reports as dead (their process is gone, their files are not).
    pub(crate) dead_nodes: Vec<NodeInfo>,
    /// Nodes whose state iceoryx2 could not determine (`Inaccessible`, `Undefined`).
    unknown_nodes: Vec<String>,
    /// Why the nodes could not be listed, if they could not.
    list_error: Option<String>,
    /// Other processes that have a file of the namespace open or mapped.
    pub(crate) users: Vec<ProcessInfo>,
    /// Processes that name the namespace on their command line.
    pub(crate) named_by: Vec<ProcessInfo>,
    /// Sockets under the namespace's root that a process holds open (iceoryx2's event
    /// sockets, the Unix datagram transport's sockets).
    pub(crate) open_sockets: Vec<PathBuf>,
    /// A live `supervisor` whose pid may be the one in the namespace's id.
    pub(crate) supervisor: Option<ProcessInfo>,
    /// Files in the root that are not the namespace's: the directory is not (only) a run's.
    pub(crate) foreign_files: Vec<PathBuf>,
}

/// Decides from `e` whether the namespace is dead: `Ok(())` to remove it, or `Err(why)` to
/// leave it. Anything that hints at a live process wins.
pub(crate) fn judge(e: &Evidence) -> Result<(), String> {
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

/// `err` and its sources, joined by `": "` (as the binaries print an error with `{:#}`).
fn chain(err: &(dyn std::error::Error + 'static)) -> String {
    let texts: Vec<String> = std::iter::successors(Some(err), |e| e.source())
        .map(|e| e.to_string())
        .collect();
    texts.join(": ")
}

/// Adds the nodes of `ns` to `e`, by state.
pub(super) fn list_nodes(ns: &Namespace, e: &mut Evidence) {
    let cfg = match ns.config() {
        Ok(cfg) => cfg,
        Err(err) => {
            e.list_error = Some(chain(&err));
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
        e.list_error = Some(chain(&err));
    }
}

/// Paths of the Unix sockets that some process holds open (`/proc/net/unix`), bound under
/// one of `places`: a socket file stays on disk after its process dies, its entry here does
/// not.
pub(super) fn open_unix_sockets(places: &[&Path]) -> BTreeSet<PathBuf> {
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
pub(super) fn processes(places: &[&Path]) -> Vec<ProcessInfo> {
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
