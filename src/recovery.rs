//! What a config's fault handling means once checked: each robot's restart policy, the hang
//! threshold, and the list of faults to inject (random ones drawn here, reproducibly).

use std::time::Duration;

use crate::config::{ConfigFile, FaultKind, FaultSection, RestartMode};
use crate::scenario::{ConfigError, Robot};
use crate::validate::Checker;

/// Default restart limit within the window.
pub const DEFAULT_MAX_RESTARTS: u32 = 3;
/// Default consecutive missed deadlines that make an agent hung.
pub const DEFAULT_HANG_TICKS: u32 = 5;
/// Default length of a bad-commands fault, in ticks.
pub const DEFAULT_BAD_TICKS: u64 = 50;
/// Most faults one run may inject.
pub const MAX_FAULTS: usize = 10_000;

/// Delay before the n-th restart within a window: `min(initial·factor^(n−1), cap)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backoff {
    /// Delay before the first restart.
    pub initial: Duration,
    /// Growth per further restart (≥ 1).
    pub factor: f64,
    /// Longest delay.
    pub cap: Duration,
}

impl Backoff {
    /// The delay before restart number `n` (1-based) of the current window.
    pub fn delay(&self, n: u32) -> Duration {
        let grown = self.initial.as_secs_f64() * self.factor.powi(n.saturating_sub(1) as i32);
        Duration::from_secs_f64(grown.min(self.cap.as_secs_f64()))
    }
}

/// One robot's restart policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestartPolicy {
    /// When to restart.
    pub mode: RestartMode,
    /// Restarts allowed within the window; one more ends the run `failed`.
    pub max_restarts: u32,
    /// Delay before each restart.
    pub backoff: Backoff,
    /// Running this long without a failure resets the restart count.
    pub reset_after: Duration,
}

impl RestartPolicy {
    /// Whether an agent that ended this way is restarted (a hang counts as a failure).
    pub fn restarts(&self, failure: bool) -> bool {
        match self.mode {
            RestartMode::Never => false,
            RestartMode::OnFailure => failure,
            RestartMode::Always => true,
        }
    }
}

/// What becomes of an agent that went down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// Restart it after `delay`; this is restart `number` of the current window.
    Restart {
        /// 1-based count within the window.
        number: u32,
        /// The backoff to wait first.
        delay: Duration,
    },
    /// The policy does not restart an agent that ended this way.
    PolicyRefuses,
    /// The window's restarts are used up.
    LimitReached {
        /// Restarts already made in the window.
        restarts: u32,
    },
}

impl RestartPolicy {
    /// Decides for an agent that went down after running `ran_for` since its last start,
    /// with `in_window` restarts already in the current window; `failure` is false only for
    /// an exit with status 0.
    pub fn decide(&self, in_window: u32, ran_for: Duration, failure: bool) -> Decision {
        if !self.restarts(failure) {
            return Decision::PolicyRefuses;
        }
        let in_window = if ran_for >= self.reset_after {
            0
        } else {
            in_window
        };
        if in_window >= self.max_restarts {
            return Decision::LimitReached {
                restarts: in_window,
            };
        }
        Decision::Restart {
            number: in_window + 1,
            delay: self.backoff.delay(in_window + 1),
        }
    }
}

/// The run's fault handling: a policy per robot (robot order) and the hang threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// Restart policy of each robot, in robot order.
    pub policies: Vec<RestartPolicy>,
    /// Consecutive missed deadlines after which an agent counts as hung.
    pub hang_ticks: u32,
}

/// One fault to inject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// Index of the robot whose agent suffers it.
    pub robot: usize,
    /// Tick at which it happens.
    pub at_tick: u64,
    /// What happens.
    pub kind: FaultKind,
    /// Bad commands only: for how many ticks.
    pub ticks: u64,
}

impl Fault {
    /// `kind:robot@tick` or `kind:robot@tick+ticks`, as the `--fault` flag takes it.
    pub fn label(&self, robots: &[Robot]) -> String {
        let id = robots[self.robot].id;
        let base = format!("{}:{id}@{}", self.kind.name(), self.at_tick);
        if self.kind.is_bad_commands() {
            format!("{base}+{}", self.ticks)
        } else {
            base
        }
    }
}

/// Checks `[restart]`, `[[faults]]` and `[random_faults]` of `cfg` for `robots`.
pub(crate) fn resolve(
    ck: &Checker,
    cfg: &ConfigFile,
    robots: &[Robot],
    max_ticks: u64,
) -> Result<(Recovery, Vec<Fault>), ConfigError> {
    let recovery = restart_policies(ck, cfg, robots)?;
    let mut faults = Vec::new();
    for (k, f) in cfg.faults.iter().enumerate() {
        faults.push(fault(ck, &format!("faults[{k}]"), f, robots, max_ticks)?);
    }
    if let Some(random) = &cfg.random_faults {
        let field = |name: &str| format!("random_faults.{name}");
        if random.count == 0 || random.count as usize > MAX_FAULTS {
            return Err(ck.fail(
                field("count"),
                random.count,
                format!("must be between 1 and {MAX_FAULTS}"),
            ));
        }
        let [first, last] = random.ticks;
        if first > last || last >= max_ticks {
            return Err(ck.fail(
                field("ticks"),
                random.ticks,
                format!("must be [first, last] with first ≤ last < run.max_ticks = {max_ticks}"),
            ));
        }
        let mut pool = Vec::new();
        for (k, id) in random.robots.iter().enumerate() {
            pool.push(robot_index(
                ck,
                &format!("random_faults.robots[{k}]"),
                *id,
                robots,
            )?);
        }
        if pool.is_empty() {
            pool = (0..robots.len()).collect();
        }
        let kinds = if random.kinds.is_empty() {
            vec![FaultKind::Kill, FaultKind::Stop]
        } else {
            random.kinds.clone()
        };
        faults.extend(draw_faults(
            random.seed,
            random.count,
            &kinds,
            &pool,
            first,
            last,
        ));
    }
    if faults.len() > MAX_FAULTS {
        return Err(ck.fail(
            "faults",
            faults.len(),
            format!("at most {MAX_FAULTS} faults"),
        ));
    }
    faults.sort_by_key(|f| (f.at_tick, f.robot));
    Ok((recovery, faults))
}

fn restart_policies(
    ck: &Checker,
    cfg: &ConfigFile,
    robots: &[Robot],
) -> Result<Recovery, ConfigError> {
    let section = cfg.restart.clone().unwrap_or_default();
    let backoff = section.backoff.clone();
    let initial_ms = match backoff.as_ref().and_then(|b| b.initial_ms) {
        Some(v) => ck.positive("restart.backoff.initial_ms", v)?,
        None => 50.0,
    };
    let factor = backoff.as_ref().and_then(|b| b.factor).unwrap_or(2.0);
    if !(factor.is_finite() && factor >= 1.0) {
        return Err(ck.fail(
            "restart.backoff.factor",
            factor,
            "must be a finite number ≥ 1",
        ));
    }
    let cap_ms = match backoff.as_ref().and_then(|b| b.cap_ms) {
        Some(v) => ck.positive("restart.backoff.cap_ms", v)?,
        None => 2000.0_f64.max(initial_ms),
    };
    if cap_ms < initial_ms {
        return Err(ck.fail(
            "restart.backoff.cap_ms",
            cap_ms,
            format!("must be at least restart.backoff.initial_ms = {initial_ms}"),
        ));
    }
    let reset_after = match section.reset_after_s {
        Some(v) => ck.positive("restart.reset_after_s", v)?,
        None => 10.0,
    };
    let hang_ticks = section.hang_ticks.unwrap_or(DEFAULT_HANG_TICKS);
    if hang_ticks == 0 {
        return Err(ck.fail("restart.hang_ticks", 0, "must be at least 1"));
    }
    let swarm = RestartPolicy {
        mode: section.policy,
        max_restarts: section.max_restarts.unwrap_or(DEFAULT_MAX_RESTARTS),
        backoff: Backoff {
            initial: Duration::from_secs_f64(initial_ms * 1e-3),
            factor,
            cap: Duration::from_secs_f64(cap_ms * 1e-3),
        },
        reset_after: Duration::from_secs_f64(reset_after),
    };
    let mut policies = vec![swarm; robots.len()];
    let mut seen = vec![false; robots.len()];
    for (k, o) in section.robots.iter().enumerate() {
        let field = format!("restart.robots[{k}].id");
        let i = robot_index(ck, &field, o.id, robots)?;
        if std::mem::replace(&mut seen[i], true) {
            return Err(ck.fail(field, o.id, "this robot already has an override"));
        }
        policies[i].mode = o.policy.unwrap_or(swarm.mode);
        policies[i].max_restarts = o.max_restarts.unwrap_or(swarm.max_restarts);
    }
    Ok(Recovery {
        policies,
        hang_ticks,
    })
}

fn robot_index(ck: &Checker, field: &str, id: u32, robots: &[Robot]) -> Result<usize, ConfigError> {
    robots.iter().position(|r| r.id == id).ok_or_else(|| {
        let ids: Vec<u32> = robots.iter().map(|r| r.id).collect();
        ck.fail(field, id, format!("no robot has this id (ids: {ids:?})"))
    })
}

fn fault(
    ck: &Checker,
    field: &str,
    f: &FaultSection,
    robots: &[Robot],
    max_ticks: u64,
) -> Result<Fault, ConfigError> {
    let robot = robot_index(ck, &format!("{field}.robot"), f.robot, robots)?;
    if f.at_tick >= max_ticks {
        return Err(ck.fail(
            format!("{field}.at_tick"),
            f.at_tick,
            format!("must be below run.max_ticks = {max_ticks}"),
        ));
    }
    let ticks = match (f.kind.is_bad_commands(), f.ticks) {
        (true, None) => DEFAULT_BAD_TICKS,
        (true, Some(0)) => return Err(ck.fail(format!("{field}.ticks"), 0, "must be at least 1")),
        (true, Some(t)) => t,
        (false, None) => 0,
        (false, Some(t)) => {
            return Err(ck.fail(
                format!("{field}.ticks"),
                t,
                format!(
                    "only bad-command faults (nan, inf, fast) last ticks; {} is instantaneous",
                    f.kind.name()
                ),
            ))
        }
    };
    Ok(Fault {
        robot,
        at_tick: f.at_tick,
        kind: f.kind,
        ticks,
    })
}

/// SplitMix64: a tiny, well-known generator; enough to spread faults reproducibly.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// `count` faults drawn from `seed`: robot from `pool`, kind from `kinds`, tick uniform in
/// `[first, last]`.
pub fn draw_faults(
    seed: u64,
    count: u32,
    kinds: &[FaultKind],
    pool: &[usize],
    first: u64,
    last: u64,
) -> Vec<Fault> {
    let mut state = seed;
    (0..count)
        .map(|_| {
            let robot = pool[(splitmix(&mut state) % pool.len() as u64) as usize];
            let kind = kinds[(splitmix(&mut state) % kinds.len() as u64) as usize];
            let at_tick = first + splitmix(&mut state) % (last - first + 1);
            Fault {
                robot,
                at_tick,
                kind,
                ticks: if kind.is_bad_commands() {
                    DEFAULT_BAD_TICKS
                } else {
                    0
                },
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_grows_to_its_cap() {
        let b = Backoff {
            initial: Duration::from_millis(50),
            factor: 2.0,
            cap: Duration::from_millis(300),
        };
        let ms: Vec<u128> = (1..=5).map(|n| b.delay(n).as_millis()).collect();
        assert_eq!(ms, [50, 100, 200, 300, 300]);
    }

    #[test]
    fn restarts_follow_policy_limit_and_window() {
        let policy = |mode| RestartPolicy {
            mode,
            max_restarts: 2,
            backoff: Backoff {
                initial: Duration::from_millis(10),
                factor: 3.0,
                cap: Duration::from_secs(1),
            },
            reset_after: Duration::from_secs(5),
        };
        let short = Duration::from_millis(100);
        let on_failure = policy(RestartMode::OnFailure);
        assert_eq!(
            on_failure.decide(0, short, true),
            Decision::Restart {
                number: 1,
                delay: Duration::from_millis(10)
            }
        );
        assert_eq!(
            on_failure.decide(1, short, true),
            Decision::Restart {
                number: 2,
                delay: Duration::from_millis(30)
            }
        );
        assert_eq!(
            on_failure.decide(2, short, true),
            Decision::LimitReached { restarts: 2 }
        );
        // Five quiet seconds reset the window.
        assert!(matches!(
            on_failure.decide(2, Duration::from_secs(5), true),
            Decision::Restart { number: 1, .. }
        ));
        assert_eq!(on_failure.decide(0, short, false), Decision::PolicyRefuses);
        assert!(matches!(
            policy(RestartMode::Always).decide(0, short, false),
            Decision::Restart { .. }
        ));
        assert_eq!(
            policy(RestartMode::Never).decide(0, short, true),
            Decision::PolicyRefuses
        );
    }

    #[test]
    fn random_faults_are_reproducible_and_in_range() {
        let kinds = [FaultKind::Kill, FaultKind::Stop];
        let a = draw_faults(7, 50, &kinds, &[0, 2, 3], 100, 200);
        assert_eq!(a, draw_faults(7, 50, &kinds, &[0, 2, 3], 100, 200));
        assert_ne!(a, draw_faults(8, 50, &kinds, &[0, 2, 3], 100, 200));
        assert!(a
            .iter()
            .all(|f| (100..=200).contains(&f.at_tick) && f.robot != 1));
        assert!(a.iter().any(|f| f.kind == FaultKind::Kill));
        assert!(a.iter().any(|f| f.kind == FaultKind::Stop));
    }
}
