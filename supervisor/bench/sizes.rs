//! Which agent counts a peer runtime cannot run in the bench, and why (Cyclone DDS above 32
//! agents per core, dora-rs above 64 agents): such a case is not
//! started, and the peer table says so with the reason (a case that is started and fails is
//! a failure instead, named in failed-cases.txt).

use crate::bench::hosts::BenchTransport;

/// Agents per core up to which the bench runs Cyclone DDS: 64 on two cores, the largest
/// count it connected there within the bench's 120 s connect limit.
const DDS_AGENTS_PER_CORE: usize = 32;

/// The most robots the bench runs dora-rs with: `dora run`'s daemon hands each node it
/// spawns its share of the dataflow in the node's environment, which grows with the robot
/// count; with 256 robots (a 276 KB dataflow) every spawn failed with E2BIG, "Argument
/// list too long" (Linux caps one environment string at 128 KiB). 64 robots run.
const DORA_MAX_AGENTS: usize = 64;

/// Why the bench does not run `transport` with `n` agents on a machine of `cores` cores;
/// `None` when it does.
pub fn cannot_run(transport: BenchTransport, n: usize, cores: usize) -> Option<String> {
    match transport {
        BenchTransport::Dds | BenchTransport::DdsLowlatency
            if n > DDS_AGENTS_PER_CORE * cores.max(1) =>
        {
            Some(format!(
                "not run above {} agents on {cores} cores: Cyclone DDS discovers all to all (every participant announces itself and each of its readers and writers to every other, work that grows with the square of the process count), and 65 processes took 90 s of the bench's 120 s connect limit on 2 cores (docs/guides/benchmark-peers.md)",
                DDS_AGENTS_PER_CORE * cores.max(1)
            ))
        }
        BenchTransport::Dora | BenchTransport::DoraShm if n > DORA_MAX_AGENTS => Some(format!(
            "not run above {DORA_MAX_AGENTS} agents: with 256 robots `dora run`'s daemon failed to spawn every node with E2BIG, \"Argument list too long\" (it hands each node its part of the dataflow, 276 KB for 256 robots, in the node's environment, and Linux caps one environment string at 128 KiB)"
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_runs_up_to_32_agents_per_core_and_says_why_not_beyond() {
        for t in [BenchTransport::Dds, BenchTransport::DdsLowlatency] {
            assert_eq!(cannot_run(t, 64, 2), None);
            let why = cannot_run(t, 256, 2).expect("256 on 2 cores");
            assert!(why.contains("above 64 agents on 2 cores"), "{why}");
            assert_eq!(cannot_run(t, 256, 8), None);
        }
        for t in [BenchTransport::Iceoryx2, BenchTransport::ZenohPubsub] {
            assert_eq!(cannot_run(t, 256, 2), None);
        }
    }

    #[test]
    fn dora_runs_up_to_64_agents_and_says_why_not_beyond() {
        for t in [BenchTransport::Dora, BenchTransport::DoraShm] {
            assert_eq!(cannot_run(t, 64, 2), None);
            let why = cannot_run(t, 256, 64).expect("256 on any machine");
            assert!(why.contains("Argument list too long"), "{why}");
        }
    }
}
