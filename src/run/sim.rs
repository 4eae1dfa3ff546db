//! The in-process simulation: the world's stepper and the agents' control law in one loop,
//! with no processes and no shared memory.
//!
//! It is the reference the multi-process runtime is tested against (same trajectory to the
//! last bit), and the fast path for sweeps.

use crate::config::model::Scenario;
use crate::config::parameters::paper_law;
use crate::math::control::PaperLaw;
use crate::math::drive::{self, OwnMotion};
use crate::run::stepper::{Input, Stepper};
use crate::run::verdict::{Judge, Measures, Outcome};
use crate::wire::messages::{split_state, Neighbour, RobotState};

/// The whole swarm stepping in one process.
pub struct InProcess {
    controllers: Vec<PaperLaw>,
    stepper: Stepper,
    entries: Vec<Neighbour>,
    commands: Vec<Input>,
    record: Vec<RobotState>,
    dt: f64,
}

impl InProcess {
    /// The swarm of `scn` at tick 0.
    pub fn new(scn: &Scenario) -> Self {
        let n = scn.robots.len();
        Self {
            controllers: (0..n).map(|i| paper_law(scn, i)).collect(),
            stepper: Stepper::new(scn),
            entries: Vec::new(),
            commands: vec![Input::Missed; n],
            record: Vec::with_capacity(n),
            dt: scn.dt,
        }
    }

    /// Runs one tick: every robot observes and commands (the paper's velocity, turned into
    /// its dynamics' command by [`drive::command`]), the world integrates. Returns the
    /// tick's number and record (positions before the step, velocities applied; then the
    /// motion entries of unicycles and double integrators, as in a state sample).
    pub fn step(&mut self) -> (u64, &[RobotState]) {
        for (i, controller) in self.controllers.iter().enumerate() {
            let header = self.stepper.observe(i, &mut self.entries);
            let u = controller.velocity(&header, &self.entries);
            let own = OwnMotion::of(&self.entries);
            self.commands[i] = Input::Command(drive::command(u, own, self.dt));
        }
        let tick = self.stepper.tick();
        self.stepper.advance(&self.commands, &mut self.record);
        (tick, &self.record)
    }

    /// Commands the world saturated so far.
    pub fn saturated(&self) -> u64 {
        self.stepper.saturated()
    }

    /// What the config's `[impairments]` did so far (`None` without the table).
    pub fn impairment_counts(&self) -> Option<crate::run::impair::ImpairmentCounts> {
        self.stepper.impairment_counts()
    }

    /// Non-finite commands the world rejected so far.
    pub fn rejected(&self) -> u64 {
        self.stepper.rejected()
    }
}

/// How an in-process run ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SimResult {
    /// The verdict.
    pub(crate) outcome: Outcome,
    /// Ticks judged (the last judged tick + 1).
    pub(crate) ticks: u64,
    /// The judge's measurements.
    pub(crate) measures: Measures,
    /// The last judged tick's record.
    pub(crate) last: Vec<RobotState>,
}

/// Runs `scn` to its verdict in-process.
pub(crate) fn simulate(scn: &Scenario) -> SimResult {
    let mut swarm = InProcess::new(scn);
    let mut judge = Judge::new(scn);
    loop {
        let (tick, sample) = swarm.step();
        let (record, _) = split_state(sample, scn.robots.len());
        if let Some(outcome) = judge.observe(tick, record) {
            return SimResult {
                outcome,
                ticks: tick + 1,
                measures: judge.measures().clone(),
                last: record.to_vec(),
            };
        }
    }
}
