//! Noticing a world that makes no progress: once ticks have begun, a world whose next state
//! is overdue by [`StallLimits::warn`] is reported (a warning naming the tick it is stuck
//! after), and one overdue by [`StallLimits::fail`] ends the run as failed — as hung agents
//! are noticed. A world that was stopped (SIGSTOP), starved of CPU or blocked in a system call
//! is indistinguishable from here, and all of them are worth a word. Before ticks begin, the
//! watch bounds the wait for the first state ([`first_state_deadline`]).

use std::time::{Duration, Instant};

use swarm::run::report::WorldStall;

/// When a world without progress is reported and when it ends the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallLimits {
    /// A state overdue this long is a stall: warned about and reported.
    pub warn: Duration,
    /// A state overdue this long ends the run as failed.
    pub fail: Duration,
}

impl StallLimits {
    /// The defaults for a run whose lockstep deadline is `deadline` and whose ticks are at
    /// least `tick_period` apart (paced or real-time runs; zero otherwise): a warning after
    /// twice the longest a healthy world may take for a tick (a tick waits up to the deadline
    /// for a hung agent), at least 5 s; failure after four times that, at least 60 s.
    pub fn defaults(deadline: Duration, tick_period: Duration) -> Self {
        let warn = (2 * deadline.max(tick_period)).max(Duration::from_secs(5));
        Self {
            warn,
            fail: (4 * warn).max(Duration::from_secs(60)),
        }
    }
}

/// How long after the world's spawn its first state may arrive before the run fails. The
/// world waits up to `connect_timeout` for every agent and ticks at once when they are
/// there; the margin beyond that (the longer of 10 s and the connect timeout, plus 50 ms a
/// robot for spawning the agents) is for a slow machine. A first state later still means
/// the world's states do not reach the supervisor: a world stopped before its first tick,
/// or one whose iceoryx2 connection to the supervisor failed (iceoryx2 logs that and goes
/// on, and the world would tick to its tick limit unseen).
pub fn first_state_deadline(connect_timeout: Duration, robots: usize) -> Duration {
    connect_timeout
        + connect_timeout.max(Duration::from_secs(10))
        + Duration::from_millis(50) * robots as u32
}

/// What [`StallWatch::check`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum StallCheck {
    /// The world is making progress (or a stall was already reported).
    Fine,
    /// The world has made no progress for this long: a new stall, to warn about once.
    Stalled(Duration),
    /// The world has made no progress for longer than the limit: the reason the run fails.
    Failed(String),
}

/// The wait for a run's first state: from the world's spawn, by [`first_state_deadline`].
#[derive(Debug, Clone, Copy)]
struct FirstState {
    spawned: Instant,
    connect_timeout: Duration,
    deadline: Duration,
}

/// Follows the world's progress (one call per state taken) and its stalls.
#[derive(Debug)]
pub struct StallWatch {
    limits: StallLimits,
    /// Before the first state, when it is overdue (none: no limit).
    first: Option<FirstState>,
    last: Option<(Instant, u64)>,
    warned: bool,
    stalls: Vec<WorldStall>,
}

impl StallWatch {
    /// A watch with `limits`; it starts with the first state.
    pub fn new(limits: StallLimits) -> Self {
        Self {
            limits,
            first: None,
            last: None,
            warned: false,
            stalls: Vec::new(),
        }
    }

    /// The same watch, failing the run when no state has come [`first_state_deadline`]
    /// after the world's spawn at `spawned`, for a run of `robots` robots whose world waits
    /// `connect_timeout` for its agents.
    pub fn with_first_state(
        mut self,
        spawned: Instant,
        connect_timeout: Duration,
        robots: usize,
    ) -> Self {
        self.first = Some(FirstState {
            spawned,
            connect_timeout,
            deadline: first_state_deadline(connect_timeout, robots),
        });
        self
    }

    /// The state of `tick` arrived at `now`. Ends a stall that was reported, recording how
    /// long it lasted.
    pub fn progressed(&mut self, now: Instant, tick: u64) {
        if let Some((since, after)) = self.last {
            if self.warned {
                self.stalls.push(WorldStall {
                    after_tick: after,
                    seconds: now.duration_since(since).as_secs_f64(),
                });
                self.warned = false;
            }
        }
        self.last = Some((now, tick));
    }

    /// Whether the world has been without progress too long at `now`, when it still has
    /// ticks to run (`running`: a world past its last tick legitimately waits to be stopped).
    /// Before the first state, whether it is overdue.
    pub fn check(&mut self, now: Instant, running: bool) -> StallCheck {
        let Some((since, after)) = self.last else {
            return match self.first {
                Some(first) if now.duration_since(first.spawned) > first.deadline => {
                    StallCheck::Failed(format!(
                        "no state from the world {:.0} s after it was started (connect \
                         timeout {:.0} s): it was stopped before its first tick, or its \
                         states do not reach the supervisor; logs/world.log says what it did",
                        now.duration_since(first.spawned).as_secs_f64(),
                        first.connect_timeout.as_secs_f64()
                    ))
                }
                _ => StallCheck::Fine,
            };
        };
        let quiet = now.duration_since(since);
        if !running || quiet < self.limits.warn {
            return StallCheck::Fine;
        }
        if quiet >= self.limits.fail {
            return StallCheck::Failed(format!(
                "the world made no progress for {:.1} s after tick {after} (limit {:.1} s, \
                 --world-stall-limit)",
                quiet.as_secs_f64(),
                self.limits.fail.as_secs_f64()
            ));
        }
        if self.warned {
            return StallCheck::Fine;
        }
        self.warned = true;
        StallCheck::Stalled(quiet)
    }

    /// The stalls that ended, and the one still going at `now` if it was reported.
    pub fn finish(mut self, now: Instant) -> Vec<WorldStall> {
        if let (true, Some((since, after))) = (self.warned, self.last) {
            self.stalls.push(WorldStall {
                after_tick: after,
                seconds: now.duration_since(since).as_secs_f64(),
            });
        }
        self.stalls
    }
}

#[cfg(test)]
mod tests {

    use super::*;

    const LIMITS: StallLimits = StallLimits {
        warn: Duration::from_secs(5),
        fail: Duration::from_secs(60),
    };

    #[test]
    fn the_first_state_may_take_the_connect_timeout_twice_and_the_spawning() {
        let secs = |s| Duration::from_secs(s);
        assert_eq!(
            first_state_deadline(secs(30), 16),
            secs(60) + Duration::from_millis(800)
        );
        assert_eq!(
            first_state_deadline(secs(3), 16),
            secs(13) + Duration::from_millis(800)
        );
        assert_eq!(
            first_state_deadline(secs(30), 1024),
            Duration::from_millis(111_200)
        );
    }

    #[test]
    fn a_first_state_overdue_fails_the_run_and_one_in_time_starts_the_watch() {
        let t = Instant::now();
        let s = |secs: u64| t + Duration::from_secs(secs);
        // Connect timeout 3 s, 16 robots: overdue 13.8 s after the spawn.
        let mut watch = StallWatch::new(LIMITS).with_first_state(t, Duration::from_secs(3), 16);
        assert_eq!(watch.check(s(13), true), StallCheck::Fine);
        match watch.check(s(14), true) {
            StallCheck::Failed(reason) => assert!(
                reason.contains("no state from the world 14 s")
                    && reason.contains("logs/world.log"),
                "{reason}"
            ),
            other => panic!("{other:?}"),
        }
        // A first state in time: from then on only stalls count.
        let mut watch = StallWatch::new(LIMITS).with_first_state(t, Duration::from_secs(3), 16);
        watch.progressed(s(1), 0);
        assert_eq!(watch.check(s(30), false), StallCheck::Fine);
        // Without a first-state limit the wait is not bounded.
        assert_eq!(
            StallWatch::new(LIMITS).check(s(3600), true),
            StallCheck::Fine
        );
    }

    #[test]
    fn defaults_cover_a_tick_waiting_for_a_hung_agent() {
        let d = StallLimits::defaults(Duration::from_secs(2), Duration::ZERO);
        assert_eq!(d.warn, Duration::from_secs(5));
        assert_eq!(d.fail, Duration::from_secs(60));
        let slow = StallLimits::defaults(Duration::from_secs(10), Duration::from_secs(1));
        assert_eq!(slow.warn, Duration::from_secs(20));
        assert_eq!(slow.fail, Duration::from_secs(80));
        let paced = StallLimits::defaults(Duration::from_secs(2), Duration::from_secs(4));
        assert_eq!(paced.warn, Duration::from_secs(8));
    }

    #[test]
    fn a_stall_is_warned_once_recorded_when_it_ends_and_fails_past_the_limit() {
        let t = Instant::now();
        let s = |secs: u64| t + Duration::from_secs(secs);
        let mut watch = StallWatch::new(LIMITS);
        assert_eq!(
            watch.check(s(100), true),
            StallCheck::Fine,
            "before any tick"
        );
        watch.progressed(s(0), 0);
        watch.progressed(s(1), 1);
        assert_eq!(watch.check(s(5), true), StallCheck::Fine);
        assert_eq!(
            watch.check(s(7), true),
            StallCheck::Stalled(Duration::from_secs(6))
        );
        assert_eq!(watch.check(s(8), true), StallCheck::Fine, "warned once");
        watch.progressed(s(21), 2);
        assert_eq!(watch.check(s(22), true), StallCheck::Fine);
        // Past the last tick the world waits to be stopped: no stall.
        assert_eq!(watch.check(s(200), false), StallCheck::Fine);
        let StallCheck::Stalled(_) = watch.check(s(30), true) else {
            panic!("a second stall is warned about too");
        };
        let StallCheck::Failed(reason) = watch.check(s(81), true) else {
            panic!("60 s without progress fails the run");
        };
        assert!(reason.contains("after tick 2"), "{reason}");
        let stalls = watch.finish(s(81));
        assert_eq!(
            stalls,
            [
                WorldStall {
                    after_tick: 1,
                    seconds: 20.0
                },
                WorldStall {
                    after_tick: 2,
                    seconds: 60.0
                }
            ]
        );
    }
}
