//! Progress of a long run on stderr: while the agents connect, a line a second saying so;
//! then a line a second with the tick, the speed and how fast it ticks.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use swarm::config::model::Scenario;
use swarm::wire::messages::{vector, RobotState};

/// Prints progress at most once a second while a run goes on.
pub struct Progress {
    max_ticks: u64,
    robots: usize,
    last: Instant,
    /// When the run started (the world's spawn).
    started: Instant,
    /// When the first state arrived: ticks/s count from there.
    ticking_since: Option<Instant>,
    terminal: bool,
    printed: bool,
}

impl Progress {
    /// Progress for a run of `scn` that started at `started`.
    pub fn new(scn: &Scenario, started: Instant) -> Self {
        Self {
            max_ticks: scn.max_ticks,
            robots: scn.robots.len(),
            last: Instant::now(),
            started,
            ticking_since: None,
            terminal: std::io::stderr().is_terminal(),
            printed: false,
        }
    }

    /// Notes that robot `index`'s agent is about to start; prints when a second has passed
    /// since the last line (a thousand agents take seconds to start).
    pub fn starting(&mut self, index: usize) {
        if self.due() {
            self.waiting(&format!("started {index} of {} agents", self.robots));
        }
    }

    /// Notes that no state has come yet; prints when a second has passed since the last
    /// line.
    pub fn connecting(&mut self) {
        if self.ticking_since.is_none() && self.due() {
            self.waiting(&format!("{} agents started, connecting", self.robots));
        }
    }

    /// Whether a second has passed since the last line; if so, a line is printed now.
    fn due(&mut self) -> bool {
        if self.last.elapsed() < Duration::from_secs(1) {
            return false;
        }
        self.last = Instant::now();
        true
    }

    /// Prints `what` with the time since the start.
    fn waiting(&mut self, what: &str) {
        let line = format!("{what} ({:.0} s)", self.started.elapsed().as_secs_f64());
        self.print(&line);
    }

    /// Notes tick `tick`; prints when a second has passed since the last line, and says
    /// how long connecting took when it took a second or more.
    pub fn tick(&mut self, tick: u64, robots: &[RobotState]) {
        let since = match self.ticking_since {
            Some(since) => since,
            None => {
                let took = self.started.elapsed();
                if took >= Duration::from_secs(1) {
                    self.done();
                    eprintln!(
                        "{} agents connected after {:.1} s; ticking",
                        self.robots,
                        took.as_secs_f64()
                    );
                }
                let now = Instant::now();
                self.ticking_since = Some(now);
                now
            }
        };
        if !self.due() {
            return;
        }
        let speed = robots
            .iter()
            .map(|r| vector(r.velocity).norm())
            .fold(0.0, f64::max);
        let rate = tick as f64 / since.elapsed().as_secs_f64();
        let line = format!(
            "tick {tick}/{} ({:.0}%), {rate:.0} ticks/s, max speed {speed:.3e}",
            self.max_ticks,
            100.0 * tick as f64 / self.max_ticks as f64
        );
        self.print(&line);
    }

    /// Prints `line`, over the last one on a terminal.
    fn print(&mut self, line: &str) {
        let mut err = std::io::stderr();
        if self.terminal {
            let _ = write!(err, "\r{line}\x1b[K");
        } else {
            let _ = writeln!(err, "{line}");
        }
        self.printed = true;
    }

    /// Ends the progress line.
    pub fn done(&mut self) {
        if self.printed && self.terminal {
            let _ = writeln!(std::io::stderr());
        }
        self.printed = false;
    }
}
