//! The world's file-descriptor budget. Every iceoryx2 port and every connection between two
//! ports holds descriptors (shared-memory segments, the service's config files), so the
//! world's count grows with the swarm: measured with `supervisor bench --agents 256
//! --transport iceoryx2`, 3,864 descriptors at the peak with every observation in the queue
//! (15.1 a robot) and 5,144 with every robot's observation board (20.1). A machine whose hard
//! limit is 20,000 therefore runs 1,024 robots on queues (15,400) but not all on boards
//! (20,600): a world that ran out of descriptors would fail in the middle of connecting, or
//! (iceoryx2 only logs a failed connection) tick without the supervisor ever seeing a state.
//!
//! So the world raises its soft limit as far as it needs, and gives boards to as many robots
//! as the limit leaves room for; the rest read their observations from the queue, which every
//! agent also listens on (PROTOCOL.md, "Observation boards"). The trajectory is the same
//! either way (tests/observation_boards.rs).

/// Descriptors a robot holds in the world with its observation in the queue (15.1 measured),
/// with room to spare.
pub const PER_ROBOT: u64 = 16;

/// Descriptors a robot's observation board adds (5.0 measured), with room to spare.
pub const PER_BOARD: u64 = 6;

/// Descriptors for everything that is not a robot's: the node, the state service, the
/// tick-sync file, logs and output files.
pub const SPARE: u64 = 64;

/// How many of `robots` robots get an observation board once the open-files limit is raised
/// for them: all of them when the hard limit allows, else as many as fit beside every
/// robot's queue. An error when even the queues do not fit under the hard limit.
pub fn boards_within_limit(robots: usize) -> Result<usize, swarm::ops::rlimit::RlimitError> {
    let n = robots as u64;
    let queues = PER_ROBOT * n + SPARE;
    let limit = swarm::ops::rlimit::raise_open_files(queues, queues + PER_BOARD * n)?;
    Ok(boards_fitting(robots, limit))
}

/// How many boards fit under a soft limit of `limit` descriptors beside `robots` queues.
fn boards_fitting(robots: usize, limit: u64) -> usize {
    let queues = PER_ROBOT * robots as u64 + SPARE;
    (limit.saturating_sub(queues) / PER_BOARD).min(robots as u64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boards_fill_what_the_queues_leave_under_the_limit() {
        // A hard limit of 20,000 (this project's CI machines): 1,024 queues take 16,448,
        // which leaves room for 592 boards.
        assert_eq!(boards_fitting(1024, 20_000), 592);
        assert_eq!(boards_fitting(256, 20_000), 256);
        assert_eq!(boards_fitting(64, 1024), 0);
        assert_eq!(boards_fitting(4, 1024), 4);
    }
}
