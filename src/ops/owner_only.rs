//! Nothing of a run readable or writable by another user. Every process of a run creates
//! files with umask 077 ([`set_umask`]), and since iceoryx2 gives some of its files explicit
//! modes (its per-prefix `…global_mgmt` file 0666, its directories 0750), the supervisor
//! also takes the group and other bits off every file and directory of the run's namespace
//! ([`restrict`]) as soon as they exist and again while the run goes.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::time::{Duration, Instant};

use crate::transport::namespace::Namespace;

/// Makes every file this process (and its children) creates from now on owner-only.
pub fn set_umask() {
    // SAFETY: umask only sets the process's file-creation mask; it cannot fail.
    unsafe {
        libc::umask(0o077);
    }
}

/// Takes the group and other permission bits off every file of `ns` in `/dev/shm` and
/// every file and directory under its root; returns how many it changed. Files that vanish
/// meanwhile are skipped.
pub fn restrict(ns: &Namespace) -> usize {
    let mut changed = 0;
    for file in ns.shm_files() {
        changed += usize::from(owner_only(&file));
    }
    changed + restrict_tree(&ns.root)
}

fn restrict_tree(dir: &Path) -> usize {
    let mut changed = usize::from(owner_only(dir));
    let Ok(entries) = std::fs::read_dir(dir) else {
        return changed;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            changed += restrict_tree(&path);
        } else {
            changed += usize::from(owner_only(&path));
        }
    }
    changed
}

/// Clears `path`'s group and other bits if it has any; true if it changed.
fn owner_only(path: &Path) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return false;
    };
    let mode = meta.permissions().mode();
    if mode & 0o077 == 0 || meta.file_type().is_symlink() {
        return false;
    }
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode & 0o700)).is_ok()
}

/// When the supervisor walks a run's files again with [`restrict`] while the run goes.
///
/// A walk costs one `statx` per file of the namespace: at 1,024 agents about 8,000 system
/// calls, and walking every 500 ms was about 16,000 a second, on vCPUs the world and the
/// agents need. New files come from (re)started processes; the processes create them
/// owner-only (umask 077) except where iceoryx2 sets a mode of its own (its directories,
/// its per-prefix management file). So walks come every [`RestrictPacing::FIRST`] while a
/// walk finds something to change, or an agent was started since, and the period doubles,
/// up to [`RestrictPacing::LONGEST`], once [`RestrictPacing::QUIET_WALKS`] walks in a row
/// found nothing.
#[derive(Debug, Clone)]
pub struct RestrictPacing {
    every: Duration,
    last: Option<Instant>,
    quiet: u32,
    spawns: u64,
}

impl Default for RestrictPacing {
    fn default() -> Self {
        Self {
            every: Self::FIRST,
            last: None,
            quiet: 0,
            spawns: 0,
        }
    }
}

impl RestrictPacing {
    /// The period while files may still be appearing.
    pub const FIRST: Duration = Duration::from_millis(500);
    /// The longest period between two walks.
    pub const LONGEST: Duration = Duration::from_secs(4);
    /// Walks in a row that changed nothing before the period starts to grow.
    pub const QUIET_WALKS: u32 = 4;

    /// Whether a walk is due at `now`, with `spawns` agents (re)started so far in the run.
    pub fn due(&mut self, now: Instant, spawns: u64) -> bool {
        if spawns != self.spawns {
            self.spawns = spawns;
            self.every = Self::FIRST;
            self.quiet = 0;
        }
        self.last
            .is_none_or(|last| now.duration_since(last) >= self.every)
    }

    /// A walk ended at `now`, having changed `changed` files.
    pub fn walked(&mut self, now: Instant, changed: usize) {
        self.last = Some(now);
        if changed > 0 {
            self.every = Self::FIRST;
            self.quiet = 0;
            return;
        }
        self.quiet += 1;
        if self.quiet >= Self::QUIET_WALKS {
            self.every = (self.every * 2).min(Self::LONGEST);
        }
    }

    /// The period between walks now.
    pub fn period(&self) -> Duration {
        self.every
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Walks `pacing` from `t` over `steps` of 100 ms, each walk changing what `changes`
    /// says; returns the times (ms after `t`) of the walks.
    fn walks(
        pacing: &mut RestrictPacing,
        t: Instant,
        steps: u64,
        spawns: impl Fn(u64) -> u64,
        changes: impl Fn(u64) -> usize,
    ) -> Vec<u64> {
        let mut at = Vec::new();
        for k in 0..steps {
            let now = t + Duration::from_millis(100 * k);
            if pacing.due(now, spawns(k)) {
                pacing.walked(now, changes(k));
                at.push(100 * k);
            }
        }
        at
    }

    #[test]
    fn quiet_walks_grow_the_period_and_changes_or_spawns_reset_it() {
        let t = Instant::now();
        let mut pacing = RestrictPacing::default();
        // Four quiet walks 500 ms apart, then 1, 2 and 4 s, and 4 s from then on.
        let quiet = walks(&mut pacing, t, 200, |_| 0, |_| 0);
        assert_eq!(quiet, [0, 500, 1000, 1500, 2500, 4500, 8500, 12500, 16500]);
        assert_eq!(pacing.period(), RestrictPacing::LONGEST);

        // A restart (one more spawn) brings back the short period at once.
        let later = t + Duration::from_millis(17_100);
        assert!(!pacing.due(later, 0));
        assert!(pacing.due(later + Duration::from_millis(400), 1));
        assert_eq!(pacing.period(), RestrictPacing::FIRST);

        // A walk that changed a file keeps the period short however many came before.
        let mut changing = RestrictPacing::default();
        let at = walks(&mut changing, t, 60, |_| 0, |k| usize::from(k % 10 == 0));
        assert_eq!(
            at,
            [0, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500]
        );
    }
}
