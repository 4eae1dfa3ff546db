//! The world's seeded random numbers, drawn by key rather than in sequence.
//!
//! Each draw is a pure function of `(seed, stream, tick, robot, entry)`: the SplitMix64
//! finaliser applied to each key part in turn. Nothing is carried from one draw to the next,
//! so the value a robot's observation gets cannot depend on the order in which the world
//! (or the in-process simulation, or a real-time loop) happens to ask for draws: two runs of
//! one config with one seed draw the same numbers, bit for bit. This is a hash for
//! simulation, not a cryptographic generator.

/// SplitMix64's increment (2⁶⁴ divided by the golden ratio).
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's output function: a bijection of `u64` that mixes every input bit into every
/// output bit.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One step of the SplitMix64 sequence: advances `state` and returns the next value.
pub(crate) fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(GAMMA);
    mix(*state)
}

/// What a draw is for; each has numbers of its own, so adding one kind of impairment does
/// not change the draws of another.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// Whether an entry is left out of an observation.
    Dropout = 1,
    /// The noise on a sensed position's x coordinate.
    NoiseX = 2,
    /// The noise on a sensed position's y coordinate.
    NoiseY = 3,
    /// Whether a robot's command is lost.
    CommandLoss = 4,
}

/// The keyed generator of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct KeyedRandom {
    seed: u64,
}

impl KeyedRandom {
    /// The generator of `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// 64 random bits for the key.
    fn bits(&self, stream: u64, tick: u64, robot: u64, entry: u64) -> u64 {
        let mut h = mix(self.seed.wrapping_add(GAMMA));
        for part in [stream, tick, robot, entry] {
            h = mix(h ^ part.wrapping_mul(GAMMA).wrapping_add(GAMMA));
        }
        h
    }

    /// A number uniform in [0, 1), from the top 53 bits of the key's draw.
    pub(crate) fn uniform(&self, stream: Stream, tick: u64, robot: u64, entry: u64) -> f64 {
        (self.bits(stream as u64, tick, robot, entry) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number (Box–Muller on two uniform draws of the key).
    pub(crate) fn gaussian(&self, stream: Stream, tick: u64, robot: u64, entry: u64) -> f64 {
        // u1 in (0, 1]: ln(u1) is finite.
        let u1 = 1.0 - self.uniform(stream, tick, robot, entry);
        let u2 = self.bits(stream as u64 | 0x100, tick, robot, entry) >> 11;
        let u2 = u2 as f64 * (1.0 / (1u64 << 53) as f64);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_draw_depends_on_its_key_only() {
        let g = KeyedRandom::new(7);
        let a = g.uniform(Stream::Dropout, 10, 3, 2);
        // Other draws in between change nothing.
        let _ = g.gaussian(Stream::NoiseX, 11, 1, 1);
        assert_eq!(a.to_bits(), g.uniform(Stream::Dropout, 10, 3, 2).to_bits());
        assert_ne!(a, g.uniform(Stream::Dropout, 10, 3, 3));
        assert_ne!(a, g.uniform(Stream::CommandLoss, 10, 3, 2));
        assert_ne!(a, KeyedRandom::new(8).uniform(Stream::Dropout, 10, 3, 2));
    }

    #[test]
    fn uniform_and_gaussian_have_their_moments() {
        let g = KeyedRandom::new(1);
        let n = 200_000u64;
        let (mut below, mut sum, mut squares) = (0u64, 0.0, 0.0);
        for k in 0..n {
            let u = g.uniform(Stream::Dropout, k, 0, 0);
            assert!((0.0..1.0).contains(&u));
            below += u64::from(u < 0.25);
            let z = g.gaussian(Stream::NoiseX, k, 0, 0);
            sum += z;
            squares += z * z;
        }
        let nf = n as f64;
        assert!((below as f64 / nf - 0.25).abs() < 0.01, "{below}");
        assert!((sum / nf).abs() < 0.01, "mean {}", sum / nf);
        assert!(
            (squares / nf - 1.0).abs() < 0.02,
            "variance {}",
            squares / nf
        );
    }
}
