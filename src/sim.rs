//! The in-process simulation: the world's stepper, the agents' control law and the
//! supervisor's judge in one loop, with no processes and no shared memory.
//!
//! It is the reference the multi-process runtime is tested against (same trajectory to the
//! last bit), and the fast path for sweeps.

use nalgebra::Vector2;

use crate::control::Controller;
use crate::scenario::Scenario;
use crate::stepper::Stepper;
use crate::verdict::{Judge, Measures, Outcome};
use crate::wire::RobotState;

/// How an in-process run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// The verdict.
    pub outcome: Outcome,
    /// Ticks judged (the last judged tick + 1).
    pub ticks: u64,
    /// The judge's measurements.
    pub measures: Measures,
}

/// Runs `scn` to its verdict, handing every tick's record to `on_tick`.
pub fn simulate(scn: &Scenario, mut on_tick: impl FnMut(u64, &[RobotState])) -> SimResult {
    let controllers: Vec<Controller> = (0..scn.robots.len())
        .map(|i| Controller::for_robot(scn, i))
        .collect();
    let mut stepper = Stepper::new(scn);
    let mut judge = Judge::new(scn);
    let mut entries = Vec::new();
    let mut commands: Vec<Option<Vector2<f64>>> = vec![None; controllers.len()];
    let mut record = Vec::with_capacity(controllers.len());
    loop {
        for (i, controller) in controllers.iter().enumerate() {
            let header = stepper.observe(i, &mut entries);
            commands[i] = Some(controller.velocity(&header, &entries));
        }
        let tick = stepper.tick();
        stepper.advance(&commands, &mut record);
        on_tick(tick, &record);
        if let Some(outcome) = judge.observe(tick, &record) {
            return SimResult {
                outcome,
                ticks: tick + 1,
                measures: judge.measures().clone(),
            };
        }
    }
}
