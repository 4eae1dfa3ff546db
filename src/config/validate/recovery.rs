//! `[restart]`, `[[faults]]` and `[random_faults]`: each robot's restart policy, the hang
//! threshold, and the faults to inject (random ones drawn here, reproducibly).

use std::time::Duration;

use crate::config::error::{Checker, ConfigError};
use crate::config::model::recovery::{
    Backoff, Fault, Recovery, RestartPolicy, DEFAULT_BAD_TICKS, DEFAULT_HANG_TICKS,
    DEFAULT_MAX_RESTARTS, MAX_FAULTS,
};
use crate::config::model::Robot;
use crate::config::schema::recovery::{FaultKind, FaultSection};
use crate::config::schema::ConfigFile;
use crate::math::keyed_random::splitmix;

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
    if f.kind.is_bad_commands()
        && robots[robot].agent != crate::config::model::agent::AgentProgram::BuiltIn
    {
        return Err(ck.fail(
            format!("{field}.kind"),
            f.kind.name(),
            format!(
                "robot {} runs a program of the config's; only the built-in agent can be made to send bad commands",
                robots[robot].id
            ),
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

/// `count` faults drawn from `seed` (SplitMix64: enough to spread faults reproducibly): robot from `pool`, kind from `kinds`, tick uniform in
/// `[first, last]`.
fn draw_faults(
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
