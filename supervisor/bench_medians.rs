//! The medians of `bench --repeat K`: one line per case over its K rounds, with every
//! round's value beside the median, so the spread a noisy machine gives stays in view.

use crate::bench::BenchRow;
use crate::bench_output::q;

/// The median of `values` (the mean of the middle two for an even count); NaN if empty.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => values[n / 2],
        n => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}

/// The rows of the rounds' case with `label`, `agents` and `rate_hz`, in round order.
fn rounds_of<'a>(rows: &'a [BenchRow], key: &(String, usize, u64)) -> Vec<&'a BenchRow> {
    rows.iter()
        .filter(|r| r.payload_entries == 0 && r.agent == "built-in" && !r.recorded)
        .filter(|r| (r.label(), r.agents, r.rate_hz.to_bits()) == *key)
        .collect()
}

/// Prints the medians table when the rows come from more than one round; nothing otherwise.
pub fn print(rows: &[BenchRow]) {
    let rounds = rows.iter().map(|r| r.repeat).max().unwrap_or(0) + 1;
    if rounds < 2 {
        return;
    }
    let mut keys: Vec<(String, usize, u64)> = Vec::new();
    for r in rows
        .iter()
        .filter(|r| r.repeat == 0 && r.payload_entries == 0)
    {
        let key = (r.label(), r.agents, r.rate_hz.to_bits());
        if r.agent == "built-in" && !r.recorded && !keys.contains(&key) {
            keys.push(key);
        }
    }
    println!();
    println!("medians over {rounds} rounds (each round's value in brackets, in round order):");
    for key in &keys {
        let of = rounds_of(rows, key);
        let (label, n, rate) = (&key.0, key.1, f64::from_bits(key.2));
        let list = |f: &dyn Fn(&BenchRow) -> f64, digits: usize| -> (f64, String) {
            let mut v: Vec<f64> = of.iter().map(|r| f(r)).collect();
            let each = v
                .iter()
                .map(|x| format!("{x:.digits$}"))
                .collect::<Vec<_>>()
                .join(", ");
            (median(&mut v), each)
        };
        if rate > 0.0 {
            let (miss, each) = list(&|r| 100.0 * r.miss_fraction, 3);
            let (jitter, _) = list(&|r| q(&r.jitter_us, "p50"), 1);
            println!(
                "  {label:<28} {n:>5} agents at {rate:.0} Hz: missed {miss:.3} % [{each}], jitter p50 {jitter:.1} µs"
            );
        } else {
            let (tps, each) = list(&|r| r.ticks_per_second, 0);
            let (floor, floors) = list(&|r| 100.0 * r.floor_fraction.unwrap_or(f64::NAN), 0);
            println!(
                "  {label:<28} {n:>5} agents: {tps:.0} ticks/s [{each}], floor {floor:.0} % [{floors}]"
            );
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
