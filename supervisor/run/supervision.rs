//! Watching the agents while a run goes on: injecting the planned faults, detecting dead
//! agents (their exit) and hung ones (missed deadlines in a row), cleaning a dead agent's
//! iceoryx2 ports, and restarting it under its policy, or ending the run `failed`.

use std::time::{Duration, Instant};

use anyhow::Result;
use swarm::config::model::recovery::Fault;
use swarm::config::model::Scenario;
use swarm::config::schema::recovery::FaultKind;
use swarm::run::recovery_log::{FaultRecord, RecoveryLog, RestartRecord};
use swarm::run::restart::Decision;
use swarm::transport::dead_nodes;
use swarm::transport::namespace::Namespace;
use swarm::wire::messages::{
    RobotState, STATUS_APPLIED, STATUS_MISSED, STATUS_REJECTED, STATUS_SATURATED,
};

use crate::run::agents::AgentSpawner;
use swarm::ops::children::RunChild;

/// Where a robot's agent is in its life.
#[derive(Debug, Clone, Copy)]
enum Slot {
    /// Its process runs (or has just died, not yet noticed).
    Running {
        /// When it was spawned.
        since: Instant,
    },
    /// Down; restarted at `until`.
    Backoff { until: Instant },
}

/// One robot's watch.
struct Watch {
    /// Where its agent is in the run's children; `None` when it runs on another host.
    child: Option<usize>,
    slot: Slot,
    generation: u32,
    in_window: u32,
    missed_in_row: u64,
    /// The restart record waiting for this robot's first applied command.
    open_restart: Option<usize>,
    /// A state without an applied command was seen since the agent went down, so the next
    /// applied one is the new agent's.
    seen_down: bool,
    /// Injected faults not yet detected.
    undetected: Vec<usize>,
    /// Detected faults not yet recovered.
    unrecovered: Vec<usize>,
}

/// A planned fault and what became of it.
struct Planned {
    fault: Fault,
    record: FaultRecord,
}

/// Asked before robot `index`'s agent is started, with the run's children so far (the
/// world first): whether it runs here (false: on another host). It may wait, for the world
/// to create the robot's services, and fail when the world cannot.
pub type SpawnGate<'g> = dyn FnMut(usize, &mut [RunChild]) -> Result<bool> + 'g;

/// The agents' supervision for one run.
pub struct Supervision<'a> {
    scn: &'a Scenario,
    ns: &'a Namespace,
    spawner: AgentSpawner,
    started: Instant,
    watches: Vec<Watch>,
    planned: Vec<Planned>,
    next_fault: usize,
    restarts: Vec<RestartRecord>,
    newest_tick: u64,
    hang_ticks: u64,
}

impl<'a> Supervision<'a> {
    /// Spawns the agent of every robot that `gate` accepts (appended to `children`) and
    /// starts watching them; `rate` is the world's tick rate in real-time mode.
    ///
    /// In real-time mode a tick period is no deadline: an agent there is hung when nothing
    /// at all came from it for `hang_ticks` lockstep deadlines' worth of ticks.
    pub fn start(
        scn: &'a Scenario,
        ns: &'a Namespace,
        spawner: AgentSpawner,
        started: Instant,
        rate: Option<f64>,
        gate: &mut SpawnGate<'_>,
        children: &mut Vec<RunChild>,
    ) -> Result<Self> {
        let hang = u64::from(scn.recovery.hang_ticks);
        let hang_ticks = match rate {
            Some(rate) => hang.max((hang as f64 * scn.deadline.as_secs_f64() * rate).ceil() as u64),
            None => hang,
        };
        let now = Instant::now();
        let mut positions = Vec::with_capacity(scn.robots.len());
        for index in 0..scn.robots.len() {
            let local = gate(index, children)?;
            positions.push(local.then_some(children.len()));
            if local {
                children.push(spawner.spawn(index, 0)?);
            }
        }
        let watches = positions
            .into_iter()
            .map(|child| Watch {
                child,
                slot: Slot::Running { since: now },
                generation: 0,
                in_window: 0,
                missed_in_row: 0,
                open_restart: None,
                seen_down: false,
                undetected: Vec::new(),
                unrecovered: Vec::new(),
            })
            .collect();
        let planned = scn
            .faults
            .iter()
            .map(|f| Planned {
                fault: *f,
                record: FaultRecord {
                    fault: f.label(&scn.robots),
                    robot: scn.robots[f.robot].id,
                    kind: f.kind.name().into(),
                    result: "not reached".into(),
                    ..FaultRecord::default()
                },
            })
            .collect();
        Ok(Self {
            scn,
            ns,
            spawner,
            started,
            watches,
            planned,
            next_fault: 0,
            restarts: Vec::new(),
            newest_tick: 0,
            hang_ticks,
        })
    }

    fn seconds(&self, at: Instant) -> f64 {
        at.duration_since(self.started).as_secs_f64()
    }

    /// Takes in tick `tick`'s state: injects the faults now due, follows bad-command faults
    /// and recoveries, and kills agents found hung. Returns a reason when the run must end.
    pub fn on_state(
        &mut self,
        tick: u64,
        robots: &[RobotState],
        children: &mut [RunChild],
    ) -> Result<Option<String>> {
        self.newest_tick = tick;
        let now = Instant::now();
        self.inject_due(tick, now, children);
        for (i, r) in robots.iter().enumerate() {
            self.follow_bad_commands(i, tick, r.status, now);
            let watch = &mut self.watches[i];
            let restarted = matches!(watch.slot, Slot::Running { .. });
            if r.status != STATUS_APPLIED {
                watch.seen_down = true;
            } else if watch.seen_down && restarted {
                if let Some(k) = watch.open_restart.take() {
                    self.restarts[k].recovered_s =
                        Some(now.duration_since(self.started).as_secs_f64());
                    self.restarts[k].recovered_at_tick = Some(tick);
                }
            }
            if r.status == STATUS_APPLIED && watch.open_restart.is_none() {
                for k in std::mem::take(&mut watch.unrecovered) {
                    let p = &mut self.planned[k];
                    if p.fault.kind.is_bad_commands() && tick < p.fault.at_tick + p.fault.ticks {
                        watch.unrecovered.push(k);
                        continue;
                    }
                    p.record
                        .recovered(now.duration_since(self.started).as_secs_f64());
                }
            }
            watch.missed_in_row = if r.status == STATUS_MISSED {
                watch.missed_in_row + 1
            } else {
                0
            };
            let Some(c) = watch.child else {
                continue; // another host's bridge watches it
            };
            let hung = watch.missed_in_row >= self.hang_ticks
                && matches!(watch.slot, Slot::Running { .. })
                && children[c].exited().is_none();
            if hung {
                let cause = format!("hung ({} deadlines missed in a row)", watch.missed_in_row);
                watch.missed_in_row = 0;
                children[c].kill_and_reap();
                if let Some(reason) = self.down(i, cause, "missed deadlines", true, now)? {
                    return Ok(Some(reason));
                }
            }
        }
        Ok(None)
    }

    /// Notices agents that exited (looked for when `exits` says a child did, or when another
    /// check, such as the hang check, already reaped it: `exits` misses those) and restarts
    /// those whose backoff is over. Returns a reason when the run must end.
    pub fn poll(&mut self, children: &mut [RunChild], exits: bool) -> Result<Option<String>> {
        let now = Instant::now();
        for i in 0..self.watches.len() {
            let Some(c) = self.watches[i].child else {
                continue;
            };
            let agent = &mut children[c];
            match self.watches[i].slot {
                Slot::Running { .. } if exits || agent.reaped() => {
                    if let Some(status) = agent.exited() {
                        let cause = agent.exit_cause(status);
                        if let Some(reason) = self.down(i, cause, "exit", !status.success(), now)? {
                            return Ok(Some(reason));
                        }
                    }
                }
                Slot::Backoff { until } if now >= until => {
                    let restarted_s = self.seconds(Instant::now());
                    let watch = &mut self.watches[i];
                    watch.generation += 1;
                    *agent = self.spawner.spawn(i, watch.generation)?;
                    watch.slot = Slot::Running {
                        since: Instant::now(),
                    };
                    if let Some(k) = watch.open_restart {
                        self.restarts[k].restarted_s = Some(restarted_s);
                    }
                    tracing::info!(
                        robot = self.scn.robots[i].id,
                        generation = watch.generation,
                        "agent restarted"
                    );
                }
                Slot::Running { .. } | Slot::Backoff { .. } => {}
            }
        }
        Ok(None)
    }

    /// Robot `i`'s agent is down (reaped): clean its iceoryx2 node, then restart it later or
    /// end the run.
    fn down(
        &mut self,
        i: usize,
        cause: String,
        detected_by: &str,
        failure: bool,
        now: Instant,
    ) -> Result<Option<String>> {
        let id = self.scn.robots[i].id;
        let cleanup = dead_nodes::remove_dead_node(self.ns, &swarm::wire::names::node::agent(id))?;
        let policy = self.scn.recovery.policies[i];
        let watch = &mut self.watches[i];
        let ran_for = match watch.slot {
            Slot::Running { since } => now.duration_since(since),
            Slot::Backoff { .. } => Duration::ZERO,
        };
        let decision = policy.decide(watch.in_window, ran_for, failure);
        let mut record = RestartRecord {
            robot: id,
            cause: cause.clone(),
            detected_by: detected_by.into(),
            iceoryx2_dead_node: cleanup.found_dead,
            stale_resources_removed: cleanup.removed,
            detected_at_tick: self.newest_tick,
            detected_s: now.duration_since(self.started).as_secs_f64(),
            ..RestartRecord::default()
        };
        let k = self.restarts.len();
        for f in std::mem::take(&mut watch.undetected) {
            let p = &mut self.planned[f];
            p.record.detected(record.detected_s);
            p.record.restart = Some(k);
            watch.unrecovered.push(f);
        }
        tracing::warn!(robot = id, %cause, "agent down");
        let end = match decision {
            Decision::PolicyRefuses => Some(format!(
                "robot {id}: agent {cause} (detected by {detected_by}); restart policy {} does not restart it",
                policy.mode.name()
            )),
            Decision::LimitReached { restarts } => Some(format!(
                "robot {id}: agent {cause} (detected by {detected_by}) after {restarts} restarts, max_restarts = {}",
                policy.max_restarts
            )),
            Decision::Restart { number, delay } => {
                watch.in_window = number;
                record.restart_number = number;
                record.backoff_ms = delay.as_secs_f64() * 1e3;
                watch.slot = Slot::Backoff { until: now + delay };
                watch.open_restart = Some(k);
            // Only an applied command after a tick without one is the new agent's: the
            // world cannot apply the dead agent's command for the tick it died in.
                watch.seen_down = false;
                None
            }
        };
        self.restarts.push(record);
        Ok(end)
    }

    /// Injects every fault whose tick has come.
    fn inject_due(&mut self, tick: u64, now: Instant, children: &mut [RunChild]) {
        while let Some(p) = self.planned.get_mut(self.next_fault) {
            if p.fault.at_tick > tick {
                break;
            }
            self.next_fault += 1;
            let i = p.fault.robot;
            let Some(c) = self.watches[i].child else {
                p.record.result = "skipped: the agent runs on another host".into();
                continue;
            };
            let running = matches!(self.watches[i].slot, Slot::Running { .. })
                && children[c].exited().is_none();
            if !running && !p.fault.kind.is_bad_commands() {
                p.record.result = "skipped: the agent was not running".into();
                continue;
            }
            match p.fault.kind {
                FaultKind::Kill => children[c].signal(libc::SIGKILL),
                FaultKind::Stop => children[c].signal(libc::SIGSTOP),
                FaultKind::Nan | FaultKind::Inf | FaultKind::Fast => {}
            }
            p.record.injected_at_tick = Some(tick);
            p.record.injected_s = Some(now.duration_since(self.started).as_secs_f64());
            p.record.result = "not detected before the run ended".into();
            self.watches[i].undetected.push(self.next_fault - 1);
            tracing::info!(fault = %p.record.fault, tick, "fault injected");
        }
    }

    /// A bad-commands fault is detected when the world rejects or saturates its commands.
    fn follow_bad_commands(&mut self, i: usize, tick: u64, status: u32, now: Instant) {
        if status != STATUS_REJECTED && status != STATUS_SATURATED {
            return;
        }
        let started = self.started;
        let watch = &mut self.watches[i];
        let planned = &mut self.planned;
        watch.undetected.retain(|&k| {
            let p = &mut planned[k];
            if !p.fault.kind.is_bad_commands() || tick < p.fault.at_tick {
                return true;
            }
            p.record.detected(now.duration_since(started).as_secs_f64());
            watch.unrecovered.push(k);
            false
        });
    }

    /// Where each robot's agent is in the run's children (robot order; `None`: remote).
    pub fn agent_positions(&self) -> Vec<Option<usize>> {
        self.watches.iter().map(|w| w.child).collect()
    }

    /// Restarts per robot so far, in robot order.
    pub fn restart_counts(&self) -> Vec<u32> {
        self.watches.iter().map(|w| w.generation).collect()
    }

    /// The faults planned (in order) and the restarts so far, as they stand now.
    pub fn records(&self) -> (impl Iterator<Item = &FaultRecord>, &[RestartRecord]) {
        (self.planned.iter().map(|p| &p.record), &self.restarts)
    }

    /// The run's record of restarts and faults.
    pub fn finish(self) -> RecoveryLog {
        RecoveryLog {
            restarts: self.restarts,
            faults: self.planned.into_iter().map(|p| p.record).collect(),
        }
    }
}
