//! A float as text, byte for byte what Rust's `{:?}` prints, at a fraction of its cost.
//!
//! `trajectory.csv` prints every position and velocity as the shortest decimal that reads
//! back to the same `f64` (Rust's `{:?}`), and its bytes are what the runtime's determinism
//! is checked against. Formatting them through `core::fmt` cost the supervisor more CPU per
//! tick than an agent's whole tick does. The `ryu` crate finds the same shortest digits
//! (both are exact: the shortest string that round-trips, and of those the closest to the
//! value) several times faster; only its layout differs from Rust's (ryu switches to
//! exponent notation below 1e-5, Rust below 1e-4), so this module writes ryu's text and lays
//! out that one decade as Rust does. Rust's layout:
//!
//! - zero: `0.0` or `-0.0`; not finite: `NaN`, `inf`, `-inf`;
//! - 1e-4 ≤ |x| < 1e16: plain decimal with at least one digit after the point (`1.0`,
//!   `0.00025`, `123.5`);
//! - otherwise: the digits with a point after the first if there are more, `e`, and the
//!   exponent (`1e-7`, `2.5e16`, `-1.25e-300`).
//!
//! The two differ in one more place: a value exactly halfway between two shortest candidates
//! (`-16578756928526.3125`, between `…6.312` and `…6.313`), where ryu rounds to even and
//! Rust rounds up. Such a value has few binary digits after the point, which
//! `may_be_a_tie` tells from its bits; those (0.5, 1.25 and the like: a config's starts,
//! rarely anything integrated), and every value of 2⁵³ or more, are written by `core::fmt`
//! itself.
//!
//! A property test compares it with `format!("{x:?}")` over random bit patterns, values with
//! short binary expansions, and the boundaries of each case.

/// Appends `x` to `out` exactly as `format!("{x:?}")` would write it.
pub fn push_f64(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if x.is_sign_negative() {
        out.push(b'-');
    }
    let abs = x.abs();
    if abs >= TWO_TO_53 || may_be_a_tie(abs) {
        use std::io::Write;
        // Writing into a Vec cannot fail.
        let _ = write!(out, "{abs:?}");
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(abs).as_bytes();
    match text.strip_prefix(b"0.0000") {
        // ryu's plain layout reaches down to 1e-5, Rust's to 1e-4: 0.0000ddd is d.dde-5.
        Some(digits) => {
            out.push(digits[0]);
            if digits.len() > 1 {
                out.push(b'.');
                out.extend_from_slice(&digits[1..]);
            }
            out.extend_from_slice(b"e-5");
        }
        // Everywhere else (0.0 included) the layouts agree.
        None => out.extend_from_slice(text),
    }
}

/// 2⁵³: from here on every double is an integer, and its shortest form may drop digits.
const TWO_TO_53: f64 = 9_007_199_254_740_992.0;

/// Whether `abs` (positive or zero, finite, below 2⁵³) could lie exactly halfway between two
/// shortest candidates. A tie needs an exact decimal expansion of at most 18 significant
/// digits (one past the 17 a double may need). With `abs = m·2⁻ᵏ` (m odd) that expansion is
/// the digits of `m·5ᵏ`, which has more than 19 once k > 27; integers below 2⁵³ are written
/// in full, so they cannot tie either.
fn may_be_a_tie(abs: f64) -> bool {
    let bits = abs.to_bits();
    let biased = (bits >> 52) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (mantissa, exponent) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    if mantissa == 0 {
        return false;
    }
    let exponent = exponent + mantissa.trailing_zeros() as i32;
    (-27..0).contains(&exponent)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn text(x: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, x);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn the_boundaries_of_each_layout_read_as_rust_writes_them() {
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            123.456,
            1e-4,
            1e-5,
            1.5e-5,
            9.999e-5,
            1e15,
            1e16,
            9.999999999999998e15,
            1.2345e16,
            1e21,
            1e22,
            1e-7,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1 + 0.2,
            100.0,
            1000.0,
            1234567.0,
            0.05,
            0.001,
        ];
        for b in [1e-4f64, 1e16] {
            cases.push(f64::from_bits(b.to_bits() - 1));
            cases.push(f64::from_bits(b.to_bits() + 1));
        }
        for x in cases {
            assert_eq!(text(x), format!("{x:?}"), "bits {:#x}", x.to_bits());
            assert_eq!(text(-x), format!("{:?}", -x), "bits {:#x}", (-x).to_bits());
        }
    }

    #[test]
    fn every_power_of_ten_and_its_neighbours_read_as_rust_writes_them() {
        for e in -324..=308 {
            let x: f64 = format!("1e{e}").parse().unwrap();
            for y in [x, f64::from_bits(x.to_bits() + 1), x * 3.7, x * 9.99] {
                if y != 0.0 && y.is_finite() {
                    assert_eq!(text(y), format!("{y:?}"), "bits {:#x}", y.to_bits());
                }
            }
        }
    }

    #[test]
    fn a_value_halfway_between_two_shortest_candidates_rounds_as_rust_does() {
        let x = f64::from_bits(14028193963551759520);
        assert_eq!(text(x), "-16578756928526.313");
        let y = 1.0 + 1.0 / 131072.0;
        assert_eq!(text(y), format!("{y:?}"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200_000))]
        #[test]
        fn values_with_short_binary_expansions_read_as_rust_writes_them(
            m in prop_oneof![1u64..(1 << 20), 1u64..(1 << 53)],
            k in 0i32..80,
            negative in any::<bool>(),
        ) {
            let x = m as f64 / 2f64.powi(k) * if negative { -1.0 } else { 1.0 };
            prop_assert_eq!(text(x), format!("{x:?}"));
        }

        #[test]
        fn any_double_reads_as_rust_writes_it(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(text(x), format!("{x:?}"));
        }

        #[test]
        fn any_position_scale_number_reads_as_rust_writes_it(x in -1e3f64..1e3) {
            prop_assert_eq!(text(x), format!("{x:?}"));
        }
    }
}
