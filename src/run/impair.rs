//! The world's impairments applied: what each robot is told (noisy, thinned, late) and which
//! commands never arrive, all from the run's keyed random draws (`math::keyed_random`; the
//! config's `[impairments]` table, docs/guides/world.md, says what each impairment means).
//!
//! The [`crate::run::stepper::Stepper`] applies them, so the world process and the
//! in-process simulation impair alike, and what an agent receives (and records with
//! `--record-observations`) is the impaired observation.

use std::cell::Cell;
use std::collections::VecDeque;

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::config::model::world::Impairments;
use crate::math::keyed_random::{KeyedRandom, Stream};
use crate::wire::messages::{Neighbour, ObservationHeader};

/// What the impairments did so far, all robots together.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ImpairmentCounts {
    /// Entries left out of observations (`dropout`).
    pub dropped_entries: u64,
    /// Observations that showed an older state than the tick's (`delay_ticks`).
    pub delayed_observations: u64,
    /// Commands lost, the last applied velocity held instead (`command_loss`).
    pub lost_commands: u64,
}

impl ImpairmentCounts {
    /// The header of [`Self::csv_row`]'s rows.
    pub const CSV_HEADER: &'static str = "tick,dropped_entries,delayed_observations,lost_commands";

    /// `tick,dropped,delayed,lost`: the counts after `tick`.
    pub fn csv_row(&self, tick: u64) -> String {
        format!(
            "{tick},{},{},{}",
            self.dropped_entries, self.delayed_observations, self.lost_commands
        )
    }

    /// The counts after tick `tick` from a file of [`Self::csv_row`] rows (the world's
    /// `impairments.csv`), or after its last row when it ends earlier; `None` when the text
    /// holds no row.
    pub fn from_csv(text: &str, tick: u64) -> Option<Self> {
        let mut found = None;
        for line in text.lines().skip(1) {
            let f: Vec<u64> = line
                .split(',')
                .map(|v| v.parse().ok())
                .collect::<Option<_>>()?;
            let [at, dropped_entries, delayed_observations, lost_commands] = f[..] else {
                return None;
            };
            found = Some(Self {
                dropped_entries,
                delayed_observations,
                lost_commands,
            });
            if at >= tick {
                break;
            }
        }
        found
    }
}

/// The impairments of one run and the state they need: past positions and motion states
/// (for the delay) and each robot's last applied velocity (for a lost command).
#[derive(Debug, Clone)]
pub(crate) struct Impair {
    params: Impairments,
    random: KeyedRandom,
    /// The positions of the last `delay_ticks + 1` ticks, oldest first (only with a delay).
    history: VecDeque<Vec<Point2<f64>>>,
    /// The motion states (headings or velocities, as motion entries carry them) of the same
    /// ticks (only with a delay, and empty for single integrators).
    motion_history: VecDeque<Vec<[f64; 2]>>,
    last_velocity: Vec<Vector2<f64>>,
    counts: Cell<ImpairmentCounts>,
}

/// The key of an entry's draws: 0 is the robot's own position, then obstacles, then robots
/// by id, so that an entry's draws do not depend on which other entries are present.
fn entry_key(e: &Neighbour) -> u64 {
    if e.is_obstacle() {
        1 + u64::from(e.id)
    } else {
        (1 << 32) + u64::from(e.id)
    }
}

impl Impair {
    /// The impairments `params` over robots starting at `starts` in the motion states
    /// `motion` (empty for single integrators).
    pub(crate) fn new(params: Impairments, starts: &[Point2<f64>], motion: &[[f64; 2]]) -> Self {
        let (mut history, mut motion_history) = (VecDeque::new(), VecDeque::new());
        if params.delay_ticks > 0 {
            history.push_back(starts.to_vec());
            motion_history.push_back(motion.to_vec());
        }
        Self {
            params,
            random: KeyedRandom::new(params.seed),
            history,
            motion_history,
            last_velocity: vec![Vector2::zeros(); starts.len()],
            counts: Cell::new(ImpairmentCounts::default()),
        }
    }

    /// What the impairments did so far.
    pub(crate) fn counts(&self) -> ImpairmentCounts {
        self.counts.get()
    }

    fn count(&self, change: impl FnOnce(&mut ImpairmentCounts)) {
        let mut counts = self.counts.get();
        change(&mut counts);
        self.counts.set(counts);
    }

    /// The positions the robots are shown at tick `tick` (`current` without a delay), and
    /// whether they are older than the tick's.
    pub(crate) fn shown<'a>(
        &'a self,
        tick: u64,
        current: &'a [Point2<f64>],
    ) -> (&'a [Point2<f64>], bool) {
        match self.history.front() {
            Some(oldest) if tick > 0 => (oldest, true),
            _ => (current, false),
        }
    }

    /// The motion states the robots are shown at tick `tick` (`current` without a delay): of
    /// the same tick as [`Self::shown`]'s positions.
    pub(crate) fn shown_motion<'a>(&'a self, tick: u64, current: &'a [[f64; 2]]) -> &'a [[f64; 2]] {
        match self.motion_history.front() {
            Some(oldest) if tick > 0 => oldest,
            _ => current,
        }
    }

    /// Impairs robot index `i`'s observation for `tick` in place: drops entries, adds noise,
    /// and counts a delayed observation when `delayed`.
    pub(crate) fn observation(
        &self,
        tick: u64,
        i: usize,
        delayed: bool,
        header: &mut ObservationHeader,
        out: &mut Vec<Neighbour>,
    ) {
        let robot = i as u64;
        if delayed {
            self.count(|c| c.delayed_observations += 1);
        }
        if self.params.dropout > 0.0 {
            let before = out.len();
            out.retain(|e| {
                self.random
                    .uniform(Stream::Dropout, tick, robot, entry_key(e))
                    >= self.params.dropout
            });
            let dropped = (before - out.len()) as u64;
            self.count(|c| c.dropped_entries += dropped);
        }
        if self.params.noisy() {
            let own = header.position;
            let noise = |key: u64, std: f64| {
                [
                    std * self.random.gaussian(Stream::NoiseX, tick, robot, key),
                    std * self.random.gaussian(Stream::NoiseY, tick, robot, key),
                ]
            };
            let [dx, dy] = noise(0, self.params.position_noise_std);
            header.position = [own[0] + dx, own[1] + dy];
            for e in out.iter_mut() {
                let range = (e.position[0] - own[0]).hypot(e.position[1] - own[1]);
                let std =
                    self.params.position_noise_std + self.params.position_noise_growth * range;
                let [dx, dy] = noise(entry_key(e), std);
                e.position = [e.position[0] + dx, e.position[1] + dy];
            }
        }
        header.entries = out.len() as u32;
    }

    /// Whether robot index `i`'s command for `tick` is lost; if so, the velocity to apply
    /// instead (the last one applied), counted.
    pub(crate) fn lost_command(&self, tick: u64, i: usize) -> Option<Vector2<f64>> {
        let lost = self.params.command_loss > 0.0
            && self.random.uniform(Stream::CommandLoss, tick, i as u64, 0)
                < self.params.command_loss;
        lost.then(|| {
            self.count(|c| c.lost_commands += 1);
            self.last_velocity[i]
        })
    }

    /// Remembers the velocity applied to robot index `i` (held if a later command is lost).
    pub(crate) fn applied(&mut self, i: usize, velocity: Vector2<f64>) {
        self.last_velocity[i] = velocity;
    }

    /// Keeps the tick's new positions and motion states for the delay.
    pub(crate) fn advanced(&mut self, positions: &[Point2<f64>], motion: &[[f64; 2]]) {
        if self.params.delay_ticks == 0 {
            return;
        }
        keep(&mut self.history, positions, self.params.delay_ticks);
        keep(&mut self.motion_history, motion, self.params.delay_ticks);
    }
}

/// Appends `now` to `history`, which holds at most `delay + 1` ticks (the oldest's storage
/// is reused).
fn keep<T: Copy>(history: &mut VecDeque<Vec<T>>, now: &[T], delay: u64) {
    if history.len() as u64 > delay {
        let mut reuse = history.pop_front().expect("the history is not empty");
        reuse.clear();
        reuse.extend_from_slice(now);
        history.push_back(reuse);
    } else {
        history.push_back(now.to_vec());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delay_shows_the_state_of_k_ticks_ago() {
        let params = Impairments {
            delay_ticks: 2,
            ..Impairments::none(1)
        };
        let at = |x: f64| vec![Point2::new(x, 0.0)];
        let heading = |x: f64| vec![[x, -x]];
        let mut imp = Impair::new(params, &at(0.0), &heading(0.0));
        assert_eq!(imp.shown(0, &at(0.0)), (&at(0.0)[..], false));
        for tick in 1..6u64 {
            let now = at(tick as f64);
            imp.advanced(&now, &heading(tick as f64));
            let (shown, delayed) = imp.shown(tick, &now);
            assert!(delayed);
            let then = tick.saturating_sub(2) as f64;
            assert_eq!(shown[0].x, then, "tick {tick}");
            assert_eq!(imp.shown_motion(tick, &heading(9.0)), &heading(then)[..]);
        }
    }

    #[test]
    fn the_counts_are_read_back_at_a_tick() {
        let rows = [0, 1, 2].map(|t| {
            ImpairmentCounts {
                dropped_entries: t,
                delayed_observations: 2 * t,
                lost_commands: 3 * t,
            }
            .csv_row(t)
        });
        let text = format!("{}\n{}\n", ImpairmentCounts::CSV_HEADER, rows.join("\n"));
        let at = ImpairmentCounts::from_csv(&text, 1).unwrap();
        assert_eq!((at.dropped_entries, at.lost_commands), (1, 3));
        assert_eq!(
            ImpairmentCounts::from_csv(&text, 9)
                .unwrap()
                .dropped_entries,
            2
        );
        assert_eq!(
            ImpairmentCounts::from_csv(ImpairmentCounts::CSV_HEADER, 0),
            None
        );
    }
}
