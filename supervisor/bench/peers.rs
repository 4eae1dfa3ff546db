//! The bench's peer runtimes: what a user would run a swarm over instead of iceoryx2
//! (Zenoh pub/sub, dora-rs, Cyclone DDS), each carrying the same lockstep workload. This
//! module says which of them this build can run (and how to get the others), what each row
//! names (peer, version, setting), and prints the peer table: medians over the rounds,
//! iceoryx2's ratio to each peer, and a warning when the floor itself moved between rounds.

use swarm::transport::link::WaitMode;

use crate::bench::hosts::BenchTransport;
use crate::bench::medians::median;
use crate::bench::output::q;
use crate::bench::BenchRow;

/// Rounds of `--repeat` when a peer is asked for and the user gave no count: a peer
/// comparison on a shared machine needs medians.
pub const PEER_ROUNDS: u32 = 3;

/// How far the floor may move between rounds (largest over smallest, minus one) before the
/// ratios of that agent count are flagged as not to be trusted.
const FLOOR_SPREAD_LIMIT: f64 = 0.30;

/// Whether `transport` is a peer runtime (not one of the project's own transports).
pub fn is_peer(transport: BenchTransport) -> bool {
    matches!(
        transport,
        BenchTransport::ZenohPubsub
            | BenchTransport::ZenohPubsubExpress
            | BenchTransport::ZenohPubsubShm
            | BenchTransport::Dora
            | BenchTransport::DoraShm
            | BenchTransport::Dds
            | BenchTransport::DdsLowlatency
    )
}

/// Why this build cannot measure `transport`, and what would enable it; `None` when it can.
pub fn missing(transport: BenchTransport) -> Option<String> {
    match transport {
        BenchTransport::ZenohPubsub
        | BenchTransport::ZenohPubsubExpress
        | BenchTransport::ZenohPubsubShm
        | BenchTransport::Dds
        | BenchTransport::DdsLowlatency => transport.local().missing(),
        BenchTransport::Dora | BenchTransport::DoraShm => crate::run::dora_flow::missing(),
        _ => None,
    }
}

/// Splits `asked` into what this build can measure and, for the rest, a line each saying
/// why not and how to enable it.
pub fn available(asked: &[BenchTransport]) -> (Vec<BenchTransport>, Vec<String>) {
    let mut runnable = Vec::new();
    let mut notes = Vec::new();
    for &t in asked {
        match missing(t) {
            Some(why) => notes.push(format!("{}: {why}", t.label())),
            None => runnable.push(t),
        }
    }
    (runnable, notes)
}

/// The median ticks/s, tick p50 and p99 (µs) and floor share of the lockstep event-wait
/// rows of `transport` at `n` agents, with each round's ticks/s; `None` without such rows.
fn medians(rows: &[BenchRow], transport: BenchTransport, n: usize) -> Option<Medians> {
    let of: Vec<&BenchRow> = rows
        .iter()
        .filter(|r| {
            r.transport == transport
                && r.agents == n
                && r.wait == WaitMode::Event
                && r.rate_hz == 0.0
                && r.payload_entries == 0
                && r.agent == "built-in"
                && !r.recorded
        })
        .collect();
    if of.is_empty() {
        return None;
    }
    let each: Vec<f64> = of.iter().map(|r| r.ticks_per_second).collect();
    let med =
        |f: &dyn Fn(&BenchRow) -> f64| median(&mut of.iter().map(|r| f(r)).collect::<Vec<_>>());
    Some(Medians {
        ticks_per_second: median(&mut each.clone()),
        p50: med(&|r| q(&r.tick_us, "p50")),
        p99: med(&|r| q(&r.tick_us, "p99")),
        floor: med(&|r| r.floor_fraction.unwrap_or(f64::NAN)),
        each,
    })
}

/// One case's medians over the rounds.
struct Medians {
    ticks_per_second: f64,
    p50: f64,
    p99: f64,
    floor: f64,
    each: Vec<f64>,
}

/// How far `values` spread: largest over smallest, minus one (0 for one value).
pub fn spread(values: &[f64]) -> f64 {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if values.is_empty() || lo <= 0.0 {
        return f64::NAN;
    }
    hi / lo - 1.0
}

/// Prints the peer table when `rows` hold a peer's rows: per agent count, each of the
/// floor, iceoryx2, uds and the peers with its median ticks/s (every round's value and the
/// spread beside it), tick p50/p99, share of the floor, and iceoryx2's ratio to it; then a
/// warning per agent count whose floor moved more than 30 % between rounds, and `notes`
/// (the peers this build could not measure).
pub fn print(rows: &[BenchRow], notes: &[String]) {
    if !rows.iter().any(|r| is_peer(r.transport)) && notes.is_empty() {
        return;
    }
    let mut counts: Vec<usize> = rows.iter().map(|r| r.agents).collect();
    counts.sort_unstable();
    counts.dedup();
    let mut shown: Vec<BenchTransport> = Vec::new();
    for r in rows {
        if !shown.contains(&r.transport) {
            shown.push(r.transport);
        }
    }
    println!();
    println!("peer runtimes (lockstep, event waits; medians over the rounds, each round's ticks/s in brackets):");
    println!(
        "{:<22} {:>6} {:>10} {:>7} {:>9} {:>9} {:>6} {:>9}  rounds",
        "transport", "agents", "ticks/s", "spread", "tick p50", "tick p99", "floor", "iox2 ×"
    );
    let mut unsteady = Vec::new();
    for &n in &counts {
        let iceoryx2 = medians(rows, BenchTransport::Iceoryx2, n);
        for &t in &shown {
            let Some(m) = medians(rows, t, n) else {
                continue;
            };
            let ratio = match (&iceoryx2, is_peer(t)) {
                (Some(i), true) => format!("{:.2}", i.ticks_per_second / m.ticks_per_second),
                _ => "".into(),
            };
            let each: Vec<String> = m.each.iter().map(|v| format!("{v:.0}")).collect();
            println!(
                "{:<22} {:>6} {:>10.0} {:>6.0}% {:>9.1} {:>9.1} {:>5.0}% {:>9}  [{}]",
                t.label(),
                n,
                m.ticks_per_second,
                100.0 * spread(&m.each),
                m.p50,
                m.p99,
                100.0 * m.floor,
                ratio,
                each.join(", ")
            );
            if t == BenchTransport::Limit && spread(&m.each) > FLOOR_SPREAD_LIMIT {
                unsteady.push((n, spread(&m.each)));
            }
        }
    }
    for (n, s) in unsteady {
        println!(
            "warning: the floor at {n} agents moved {:.0} % between rounds (over {:.0} %): the machine was busy, the ratios at {n} agents are not to be trusted",
            100.0 * s,
            100.0 * FLOOR_SPREAD_LIMIT
        );
    }
    for note in notes {
        println!("not measured: {note}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_the_largest_over_the_smallest() {
        assert!((spread(&[100.0, 131.0, 120.0]) - 0.31).abs() < 1e-12);
        assert_eq!(spread(&[5.0]), 0.0);
        assert!(spread(&[]).is_nan());
    }

    #[test]
    fn the_peers_this_build_lacks_are_named_with_how_to_enable_them() {
        let (runnable, notes) = available(&[
            BenchTransport::Iceoryx2,
            BenchTransport::Dora,
            BenchTransport::Dds,
            BenchTransport::ZenohPubsub,
        ]);
        assert!(runnable.contains(&BenchTransport::Iceoryx2));
        assert_eq!(
            notes
                .iter()
                .any(|n| n.starts_with("dora: ") && n.contains("dora-rs-cli==1.1.0")),
            crate::run::dora_flow::missing().is_some(),
            "{notes:?}"
        );
        assert_eq!(
            notes
                .iter()
                .any(|n| n.starts_with("dds: ") && n.contains("cyclonedds-dev")),
            !cfg!(feature = "dds"),
            "{notes:?}"
        );
        assert_eq!(
            runnable.contains(&BenchTransport::ZenohPubsub),
            cfg!(feature = "zenoh"),
            "{notes:?}"
        );
    }
}
