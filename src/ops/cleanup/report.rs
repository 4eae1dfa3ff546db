//! What a clean-up did with each namespace, for the log and for `supervisor clean`.

use std::fmt;
use std::path::PathBuf;

use super::evidence::NodeInfo;
use super::names::SHM_DIR;

/// What `clean` did (or, in a dry run, would do) with one namespace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Action {
    /// Dead; its files were removed.
    Removed,
    /// Dead; a dry run, so nothing was removed.
    WouldRemove,
    /// Left as it is, and why.
    Left(String),
    /// Dead, but its removal could not be finished (iceoryx2's clean-up got stuck): what
    /// happened and what is left.
    Unfinished(String),
}

/// One namespace found on the machine and what happened to it.
#[derive(Debug, Clone)]
pub struct NamespaceReport {
    /// Its iceoryx2 prefix.
    pub prefix: String,
    /// Its root directories found when `clean` started (usually one, or none).
    pub(crate) roots: Vec<PathBuf>,
    /// Its files found in `/dev/shm` when `clean` started.
    pub(crate) shm_files: usize,
    /// Its dead nodes as iceoryx2 listed them.
    pub(crate) dead_nodes: Vec<NodeInfo>,
    /// The decision and what came of it.
    pub(crate) action: Action,
    /// Files removed first because iceoryx2 never finished creating them (write-only).
    pub(crate) half_created: Vec<PathBuf>,
    /// Paths removed: `/dev/shm` files (after iceoryx2's own clean-up of the dead nodes)
    /// and the root directories.
    pub(crate) removed: Vec<PathBuf>,
    /// What iceoryx2's own clean-up of the dead nodes reported, if it failed (not an error:
    /// the files are removed afterwards in any case; e.g. another process was cleaning them).
    pub(crate) notes: Vec<String>,
    /// Files that could not be removed (the namespace may be partly removed).
    pub errors: Vec<String>,
}

/// The result of one [`clean_dead_runs`](super::clean_dead_runs).
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Whether this was a dry run (nothing removed).
    pub(crate) dry_run: bool,
    /// Every namespace found, in prefix order.
    pub namespaces: Vec<NamespaceReport>,
    /// `/dev/shm` names and temp-dir entries that look like a swarm namespace but are not
    /// iceoryx2 files of one, and were left alone.
    pub(crate) strangers: Vec<PathBuf>,
}

impl Report {
    /// Whether every removal that was attempted succeeded.
    pub fn ok(&self) -> bool {
        self.namespaces.iter().all(|n| n.errors.is_empty())
    }

    /// The namespaces that were removed (or, in a dry run, would be).
    fn cleaned(&self) -> impl Iterator<Item = &NamespaceReport> {
        self.namespaces
            .iter()
            .filter(|n| matches!(n.action, Action::Removed | Action::WouldRemove))
    }

    /// Logs removals (info), namespaces left (debug) and errors (warn) through `tracing`:
    /// what a `supervisor run` wants before it starts, silent when nothing was dead.
    pub fn log(&self) {
        for n in &self.namespaces {
            match &n.action {
                Action::Left(why) => tracing::debug!(prefix = %n.prefix, "left: {why}"),
                Action::Unfinished(_) => {}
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
    fn line(&self) -> String {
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
            Action::Unfinished(why) => format!(
                "could not finish removing {} ({found}): dead, {nodes}; {}{why}",
                self.prefix,
                self.half_created_text("; ")
            ),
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
                    "removed {} ({found}): dead, {nodes}; {}iceoryx2 removed the dead nodes' \
                     resources, then {files} remaining files{root}{errors}",
                    self.prefix,
                    self.half_created_text(", then ")
                )
            }
        }
    }

    /// What was said of the files removed first for being half-created, followed by `then`
    /// (nothing if there were none).
    fn half_created_text(&self, then: &str) -> String {
        let Some(first) = self.half_created.first() else {
            return String::new();
        };
        format!(
            "first {} half-created file(s) (write-only: their creator died before finishing \
             them; e.g. {}){then}",
            self.half_created.len(),
            first.display()
        )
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
        let unfinished = self
            .namespaces
            .iter()
            .filter(|n| matches!(n.action, Action::Unfinished(_)))
            .count();
        let verb = if self.dry_run {
            "would remove"
        } else {
            "removed"
        };
        write!(
            f,
            "{verb} {cleaned} dead namespace(s), left {}",
            self.namespaces.len() - cleaned - unfinished
        )?;
        if unfinished > 0 {
            write!(f, ", could not finish {unfinished}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(prefix: &str, action: Action) -> NamespaceReport {
        NamespaceReport {
            prefix: prefix.into(),
            roots: vec![PathBuf::from(format!(
                "/dev/shm/{}",
                prefix.trim_end_matches('_')
            ))],
            shm_files: 3,
            dead_nodes: Vec::new(),
            action,
            half_created: vec![PathBuf::from(format!("/dev/shm/{prefix}x.connection"))],
            removed: Vec::new(),
            notes: Vec::new(),
            errors: Vec::new(),
        }
    }

    #[test]
    fn an_unfinished_namespace_is_neither_removed_nor_left_alone() {
        let report = Report {
            dry_run: false,
            namespaces: vec![
                entry("sw_1_", Action::Removed),
                entry("sw_2_", Action::Unfinished("stuck; left: 2 files".into())),
                entry("sw_3_", Action::Left("alive".into())),
            ],
            strangers: Vec::new(),
        };
        let text = report.to_string();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("removed sw_1_ "), "{text}");
        assert!(lines[0].contains("first 1 half-created file(s)"), "{text}");
        assert!(
            lines[1].starts_with("could not finish removing sw_2_ (3 files in /dev/shm, root /dev/shm/sw_2): dead, no node; first 1 half-created"),
            "{text}"
        );
        assert!(lines[1].ends_with("; stuck; left: 2 files"), "{text}");
        assert_eq!(
            lines[3],
            "removed 1 dead namespace(s), left 1, could not finish 1"
        );
    }
}
