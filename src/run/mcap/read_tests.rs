//! A recording cut at every kind of place (inside the header, the first chunk, a later
//! chunk, between chunks, in the summary) reads back as the states of its complete chunks:
//! always a prefix of the whole run's, never a half chunk, and refused only before the
//! first chunk (the config) is whole.

use std::path::Path;

use crate::config::model::Scenario;
use crate::run::mcap::{read_recording, McapLog, ReplayError};
use crate::run::recovery_log::RecoveryLog;
use crate::run::sim::InProcess;
use crate::run::verdict::Outcome;
use crate::wire::messages::RobotState;

/// Ticks recorded: several chunks' worth (a chunk holds about 1,800 of Fig. 2's ticks).
const TICKS: u64 = 6_000;

/// Records `TICKS` ticks of Fig. 2 (right) in-process into `path`; returns the states.
fn record(path: &Path) -> Vec<(u64, Vec<RobotState>)> {
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-fig2-d-large.toml");
    let scn = Scenario::load(&config).unwrap();
    let text = std::fs::read_to_string(&config).unwrap();
    let mut log = McapLog::create(path, &scn, &text).unwrap();
    let mut swarm = InProcess::new(&scn);
    let mut states = Vec::new();
    for _ in 0..TICKS {
        let (tick, robots) = swarm.step();
        log.tick(tick, robots, &[]).unwrap();
        states.push((tick, robots.to_vec()));
    }
    let (tick, robots) = states.last().unwrap();
    let last = Some((*tick, robots.as_slice(), &[][..]));
    log.finish(
        last,
        &Outcome::Timeout,
        "timeout",
        &RecoveryLog::default(),
        None,
    )
    .unwrap();
    states
}

#[test]
fn a_recording_cut_anywhere_reads_as_the_states_of_its_complete_chunks() {
    let dir = std::env::temp_dir().join(format!("swarm-cut-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let whole = dir.join("run.mcap");
    let states = record(&whole);
    let bytes = std::fs::read(&whole).unwrap();

    let full = read_recording(&whole).unwrap();
    assert_eq!(full.cut_short, None);
    assert_eq!(full.outcome, Some(Outcome::Timeout));
    assert_eq!(full.states, states);

    let cut = dir.join("cut.mcap");
    let len = bytes.len();
    let mut offsets: Vec<usize> = vec![0, 4, 8, 20, 100, 1_000, len - 1, len - 8, len - 100];
    offsets.extend((1..40).map(|k| len * k / 40));
    offsets.sort_unstable();
    let mut recovered = Vec::new();
    for &at in &offsets {
        std::fs::write(&cut, &bytes[..at]).unwrap();
        match read_recording(&cut) {
            Ok(rec) => {
                let n = rec.states.len();
                assert_eq!(
                    rec.states[..],
                    states[..n],
                    "cut at byte {at}: not a prefix of the run"
                );
                if n < states.len() {
                    assert!(
                        rec.cut_short.is_some(),
                        "cut at byte {at}: not said to be cut"
                    );
                    assert_eq!(
                        rec.outcome, None,
                        "cut at byte {at}: an outcome it cannot hold"
                    );
                }
                recovered.push((at, n));
            }
            Err(ReplayError::Mcap { .. } | ReplayError::NoConfig { .. }) => {
                // Only before the first chunk, the config's, is whole: it closes at once.
                assert!(at < 8_192, "cut at byte {at} of {len}: refused");
                assert!(
                    recovered.is_empty(),
                    "cut at byte {at}: refused after a read one"
                );
            }
            Err(e) => panic!("cut at byte {at}: {e}"),
        }
    }
    // More of the file never gives fewer ticks; some cuts fall between whole and nothing.
    assert!(
        recovered.windows(2).all(|w| w[0].1 <= w[1].1),
        "{recovered:?}"
    );
    let partial = recovered
        .iter()
        .filter(|(_, n)| *n > 0 && *n < states.len())
        .count();
    assert!(
        partial >= 3,
        "cuts inside the run recover part of it: {recovered:?}"
    );
    assert!(recovered.iter().any(|(_, n)| *n == 0), "{recovered:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
