//! The medians of `bench --repeat K`: one line per case over its K rounds, with every
//! round's value beside the median, so the spread a noisy machine gives stays in view.

use crate::bench::output::q;
use crate::bench::BenchRow;

/// The median of `values` (the mean of the middle two for an even count); NaN if empty.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => values[n / 2],
        n => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}

/// A case the rounds repeat: scaling or real time, the built-in agent, not recorded (the
/// payload, Python and recording rows run once).
fn repeated(r: &BenchRow) -> bool {
    r.payload_entries == 0 && r.agent == "built-in" && !r.recorded
}

/// What identifies a case across rounds: its label, agent count and rate.
fn key(r: &BenchRow) -> (String, usize, u64) {
    (r.label(), r.agents, r.rate_hz.to_bits())
}

/// Prints the medians table when the rows come from more than one round; nothing otherwise.
pub fn print(rows: &[BenchRow]) {
    let rounds = rows.iter().map(|r| r.repeat).max().unwrap_or(0) + 1;
    if rounds < 2 {
        return;
    }
    let mut keys: Vec<(String, usize, u64)> = Vec::new();
    for r in rows.iter().filter(|r| r.repeat == 0 && repeated(r)) {
        if !keys.contains(&key(r)) {
            keys.push(key(r));
        }
    }
    println!();
    println!("medians over {rounds} rounds (each round's value in brackets, in round order):");
    for key_of in &keys {
        let of: Vec<&BenchRow> = rows
            .iter()
            .filter(|r| repeated(r) && key(r) == *key_of)
            .collect();
        let (label, n, rate) = (&key_of.0, key_of.1, f64::from_bits(key_of.2));
        let values =
            |f: &dyn Fn(&BenchRow) -> f64| -> Vec<f64> { of.iter().map(|r| f(r)).collect() };
        let list = |f: &dyn Fn(&BenchRow) -> f64, digits: usize| -> (f64, String) {
            let mut v = values(f);
            let each = v
                .iter()
                .map(|x| format!("{x:.digits$}"))
                .collect::<Vec<_>>()
                .join(", ");
            (median(&mut v), each)
        };
        if rate > 0.0 {
            let (miss, each) = list(&|r| 100.0 * r.miss_fraction, 3);
            let jitter = median(&mut values(&|r| q(&r.jitter_us, "p50")));
            println!(
                "  {label:<28} {n:>5} agents at {rate:.0} Hz: missed {miss:.3} % [{each}], jitter p50 {jitter:.1} µs"
            );
        } else {
            let (tps, each) = list(&|r| r.ticks_per_second, 0);
            let (floor, floors) = list(&|r| 100.0 * r.floor_fraction.unwrap_or(f64::NAN), 0);
            let floor = if floor.is_nan() {
                "not measured (no `limit` row)".to_string()
            } else {
                format!("{floor:.0} % [{floors}]")
            };
            println!("  {label:<28} {n:>5} agents: {tps:.0} ticks/s [{each}], floor {floor}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_even_and_no_values() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }
}
