//! The real-time tick: the world ticks on the wall clock at a fixed rate and the agents run
//! free. At each tick boundary every robot moves with its newest command, unless that command
//! answers an observation older than the age limit (stale) or none came: then it holds still.
//! Not deterministic, by design: this is the mode that shows what a rate costs.

use std::time::{Duration, Instant};

use anyhow::Result;
use nalgebra::Vector2;
use swarm::config::model::Scenario;
use swarm::ops::clock::now_ns;
use swarm::run::stepper::{Input, Stepper};
use swarm::transport::link::{Flow, WorldLink};
use swarm::wire::messages::vector;
use swarm::wire::refusals::Refusals;

use crate::measure::Measurements;
use crate::state::StatePorts;

/// How long before a tick boundary the world's absolute sleep ends and it watches the clock
/// instead: a sleeping vCPU takes tens of microseconds to run again (36 µs median measured
/// here at 64 agents), which no timer removes. 60 µs of watching per tick, 6 % of a core at
/// 1 kHz, bring the tick start to within ~10 µs of its schedule (BENCHMARKS.md, "Ideas tried", commit 9a1d4f9).
const SPIN_LEAD_NS: u64 = 60_000;

/// The reason a command for a tick the world has not reached is refused under (the report's
/// `refused_input`).
pub const FUTURE_TICK: &str = "command for a tick not yet observed";

/// Ticks at `rate` Hz until `max_ticks` or a termination request. A command counts if the
/// observation it answers was sent at most `max_age` before the tick boundary; a command for
/// a tick the world has not yet observed answers nothing and is counted in `refused`, against
/// its robot, and dropped.
pub fn realtime(
    scn: &Scenario,
    link: &mut dyn WorldLink<Error = anyhow::Error>,
    state: &StatePorts,
    stop: &dyn Fn() -> bool,
    (measure, refused): (&mut Measurements, &mut Refusals),
    (rate, max_age): (f64, Duration),
) -> Result<()> {
    let n = scn.robots.len();
    // Tick boundaries are timed waits: without this they end up to 50 µs late.
    if !swarm::ops::timer_slack::minimise() {
        tracing::warn!("could not lower the timer slack; tick starts may be up to 50 µs late");
    }
    let period = Duration::from_secs_f64(1.0 / rate);
    let mut stepper = Stepper::new(scn);
    let mut entries = Vec::with_capacity(swarm::run::motion_entries::max_entries(scn));
    // Newest command per robot: (tick it answers, velocity).
    let mut newest: Vec<Option<(u64, Vector2<f64>)>> = vec![None; n];
    let mut sent_ns: Vec<u64> = Vec::with_capacity(scn.max_ticks.min(1 << 20) as usize);
    let mut commands = vec![Input::Missed; n];
    // Whether any command came from robot i's agent during the current tick.
    let mut arrived = vec![false; n];
    let mut record = Vec::with_capacity(n);
    let first = now_ns();
    let period_ns = period.as_nanos() as u64;
    while stepper.tick() < scn.max_ticks {
        // With every robot answering early no wait below blocks long enough to see a
        // termination request: look once per tick.
        if stop() {
            measure.run_ns = now_ns() - first;
            return Ok(());
        }
        let tick = stepper.tick();
        let scheduled_ns = first + tick * period_ns;
        let late = now_ns().saturating_sub(scheduled_ns);
        measure.jitter(late);
        let overrun = late > period_ns;
        if overrun {
            // The world itself could not keep the rate: a tick that starts a whole period
            // late is counted as missed for every robot.
            measure.overruns += 1;
        }
        let tick_start = now_ns();
        sent_ns.push(tick_start);
        let expected = (0..n).filter(|&i| link.present(i)).count();
        link.expect(tick, expected);
        for i in 0..n {
            let header = swarm::wire::messages::ObservationHeader {
                sent_ns: now_ns(),
                ..stepper.observe(i, &mut entries)
            };
            link.send_observation(i, &header, &entries)?;
        }
        link.observations_sent();
        let boundary_ns = scheduled_ns + period_ns;
        arrived.fill(false);
        let mut answered = 0;
        let mut take = |i: usize, command: &swarm::wire::messages::Command, taken_ns: u64| {
            if command.tick > tick {
                // No observation of that tick exists yet: it answers nothing (a forged
                // datagram, or an agent that counts ticks itself). The robot's newest real
                // command, if any, still stands.
                refused.record_for(scn.robots[i].id, FUTURE_TICK, || {
                    format!(
                        "robot {}: command for tick {} while the world was at tick {tick}",
                        scn.robots[i].id, command.tick
                    )
                });
                return answered >= expected;
            }
            arrived[i] = true;
            if let Some(&sent) = sent_ns.get(command.tick as usize) {
                measure.command(
                    i,
                    sent,
                    command.observation_received_ns,
                    command.sent_ns,
                    taken_ns,
                );
            }
            if command.tick == tick && newest[i].is_none_or(|(t, _)| t < tick) {
                answered += 1;
            }
            if newest[i].is_none_or(|(t, _)| command.tick >= t) {
                newest[i] = Some((command.tick, vector(command.velocity)));
            }
            answered >= expected
        };
        // Wait for this tick's answers until just before the boundary, on the link's own
        // high-resolution waits (the countdown futex, or ppoll on the socket): the last
        // answer ends the wait, so a tick whose robots all answer costs one wake-up.
        let wait_end = boundary_ns.saturating_sub(SPIN_LEAD_NS);
        let mut flow = Flow::TimedOut;
        if expected > 0 && now_ns() < wait_end {
            flow =
                link.receive_commands(swarm::ops::clock::instant_at(wait_end), stop, &mut take)?;
        }
        // iceoryx2 clears a termination request once it has been read: a Terminate seen
        // here must end the run, or the world would miss its SIGTERM for good.
        if flow == Flow::Terminate || !sleep_until_boundary(boundary_ns, SPIN_LEAD_NS, stop) {
            measure.run_ns = now_ns() - first;
            return Ok(());
        }
        // Whatever came after the wait ended still counts for this boundary.
        if flow != Flow::Done
            && link.receive_commands(Instant::now(), stop, &mut take)? == Flow::Terminate
        {
            measure.run_ns = now_ns() - first;
            return Ok(());
        }
        // Ages are taken at the scheduled boundary, not when this code gets to run, so that
        // a command answering this tick's observation is never stale by our own lateness.
        for (i, (slot, latest)) in commands.iter_mut().zip(&newest).enumerate() {
            let fresh = latest.and_then(|(t, u)| {
                let age = boundary_ns.saturating_sub(sent_ns[t as usize]);
                (age <= max_age.as_nanos() as u64).then_some(u)
            });
            *slot = match fresh {
                Some(u) => Input::Command(u),
                None if arrived[i] => Input::Stale,
                None if link.present(i) => Input::Missed,
                None => Input::Absent,
            };
        }
        let stale = commands
            .iter()
            .filter(|c| matches!(c, Input::Missed | Input::Stale))
            .count();
        measure.misses += if overrun { n } else { stale } as u64;
        measure.tick(now_ns() - tick_start);
        stepper.advance(&commands, &mut record);
        state.publish(&stepper, tick, scn.dt, &record)?;
    }
    measure.run_ns = now_ns() - first;
    while !stop() {
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

/// Sleeps until `lead` before `boundary_ns` on an absolute deadline, then watches the clock
/// until the boundary itself. False if a stop request came meanwhile.
fn sleep_until_boundary(boundary_ns: u64, lead: u64, stop: &dyn Fn() -> bool) -> bool {
    let wake = boundary_ns.saturating_sub(lead);
    while now_ns() < wake {
        if !swarm::ops::clock::sleep_until_ns(wake) && stop() {
            return false;
        }
    }
    while now_ns() < boundary_ns {
        std::hint::spin_loop();
    }
    true
}
