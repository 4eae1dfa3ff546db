//! The world's lockstep loop: the steps of [`swarm::transport::protocol`] over any
//! [`WorldLink`], then integrate and publish the state.

use std::time::{Duration, Instant};

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::ops::clock::now_ns;
use swarm::run::stepper::{Input, Stepper};
use swarm::transport::link::{Flow, WorldLink};
use swarm::transport::protocol::{Slot, TickLedger, PRESENCE_POLL};
use swarm::wire::messages::{vector, ObservationHeader};

use crate::measure::Measurements;
use crate::state::StatePorts;

/// Runs ticks until `max_ticks` or a termination request; then idles until asked to stop.
pub fn lockstep(
    scn: &Scenario,
    link: &mut dyn WorldLink<Error = anyhow::Error>,
    state: &StatePorts,
    stop: &dyn Fn() -> bool,
    measure: &mut Measurements,
    pace: Option<f64>,
) -> Result<()> {
    let n = scn.robots.len();
    let mut stepper = Stepper::new(scn);
    let mut entries = Vec::with_capacity(swarm::run::motion_entries::max_entries(scn));
    let mut ledger = TickLedger::new(n);
    let mut inputs = vec![Input::Missed; n];
    let mut sent_at = vec![0u64; n];
    let mut record = Vec::with_capacity(n);
    let first = now_ns();
    let paced_from = Instant::now();
    while stepper.tick() < scn.max_ticks {
        let tick = stepper.tick();
        if let Some(pace) = pace {
            let due = paced_from + Duration::from_secs_f64(tick as f64 * scn.dt / pace);
            while Instant::now() < due {
                if stop() {
                    measure.run_ns = now_ns() - first;
                    return Ok(());
                }
                std::thread::sleep((due - Instant::now()).min(Duration::from_millis(20)));
            }
        }
        let start = now_ns();
        ledger.begin(tick, |i| link.present(i));
        link.expect(tick, ledger.pending());
        for (i, sent) in sent_at.iter_mut().enumerate() {
            let header = stepper.observe(i, &mut entries);
            // One clock read per observation, for its header and for the hop measured when
            // its command comes back.
            *sent = now_ns();
            let header = ObservationHeader {
                sent_ns: *sent,
                ..header
            };
            link.send_observation(i, &header, &entries)?;
        }
        link.observations_sent();
        // Look once per tick (a flag the signal handler sets, no system call): when every
        // agent answers at once, or none is to be waited for, no wait below would see the
        // request.
        if stop() {
            measure.run_ns = now_ns() - first;
            return Ok(());
        }
        let deadline = Instant::now() + scn.deadline;
        while ledger.pending() > 0 {
            let until = deadline.min(Instant::now() + PRESENCE_POLL);
            let flow = link.receive_commands(until, stop, &mut |i, command, taken_ns| {
                if ledger.accept(i, command) {
                    measure.command(
                        i,
                        sent_at[i],
                        command.observation_received_ns,
                        command.sent_ns,
                        taken_ns,
                    );
                }
                ledger.pending() == 0
            })?;
            match flow {
                Flow::Terminate => {
                    measure.run_ns = now_ns() - first;
                    return Ok(());
                }
                Flow::Done => {}
                Flow::TimedOut if Instant::now() >= deadline => {
                    tracing::warn!(
                        tick,
                        missing = ledger.pending(),
                        "commands missed the deadline; those robots hold still"
                    );
                    measure.misses += ledger.pending() as u64;
                    break;
                }
                // Agents that vanished while we waited are not waited for any longer.
                Flow::TimedOut => {
                    let gone = ledger.drop_vanished(|i| link.present(i));
                    link.forget(tick, gone);
                }
            }
        }
        for (input, slot) in inputs.iter_mut().zip(ledger.slots()) {
            *input = match slot {
                Slot::Waiting => Input::Missed,
                Slot::Absent => Input::Absent,
                Slot::Answered(v) => Input::Command(vector(*v)),
            };
        }
        measure.tick(now_ns() - start);
        stepper.advance(&inputs, &mut record);
        state.publish(&stepper, tick, scn.dt, &record)?;
    }
    measure.run_ns = now_ns() - first;
    tracing::info!(
        ticks = stepper.tick(),
        "tick limit reached; waiting to be stopped"
    );
    while !stop() {
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}
