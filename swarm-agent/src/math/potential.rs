//! The paper's potentials: the attractive quadratic and the repulsive function r(β) with its
//! C² quintic join (docs/MATH.md §3), plus the β functions for obstacles and robot pairs (§4).
//!
//! The paper joins `k_r/β` to zero with a quartic it claims is fixed by C² smoothness; no such
//! quartic exists (docs/MATH.md §3.2). We use the unique quintic that is C² at both ends, with the
//! join point `c` a free design parameter in `d/6 < c < d`.

use nalgebra::Point2;
use thiserror::Error;

/// Why a set of repulsive parameters cannot define a C², strictly decreasing r(β).
#[derive(Debug, Error, PartialEq)]
pub enum RepulsiveError {
    /// `k_r` must be a positive finite number: it scales every repulsive force.
    #[error("k_r must be positive and finite, got {0}")]
    Gain(f64),
    /// `d` (the band edge in β units) must be positive and finite.
    #[error("d must be positive and finite, got {0}")]
    Threshold(f64),
    /// The quintic is strictly decreasing only for `0 < (d-c)/c < 5`, i.e. `d/6 < c < d`.
    #[error("c must satisfy d/6 < c < d (here {low} < c < {high}), got {c}")]
    Join {
        /// The value of c given.
        c: f64,
        /// d/6, the lower limit.
        low: f64,
        /// d, the upper limit.
        high: f64,
    },
}

/// The repulsive function r(β): `k_r/β` on (0,c), a C² quintic on [c,d), zero from d on.
///
/// Derivatives are with respect to β. β has units of squared distance, so `d` is not a
/// Euclidean radius: the band around an obstacle of radius `r_o` ends at `sqrt(d + r_o²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsive {
    k_r: f64,
    c: f64,
    d: f64,
    /// Coefficients of σ³, σ⁴, σ⁵ (already multiplied by `k_r/c`), σ = (d−β)/(d−c).
    quintic: [f64; 3],
}

impl Repulsive {
    /// Builds r(β) for gain `k_r`, join point `c` and band edge `d`, refusing parameters for
    /// which the function would not be C² and strictly decreasing on (0, d).
    pub fn new(k_r: f64, c: f64, d: f64) -> Result<Self, RepulsiveError> {
        if !(k_r.is_finite() && k_r > 0.0) {
            return Err(RepulsiveError::Gain(k_r));
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(RepulsiveError::Threshold(d));
        }
        if !(c.is_finite() && c > d / 6.0 && c < d) {
            return Err(RepulsiveError::Join {
                c,
                low: d / 6.0,
                high: d,
            });
        }
        let t = (d - c) / c;
        let scale = k_r / c;
        let u = t * t - 4.0 * t + 10.0;
        let v = -2.0 * t * t + 7.0 * t - 15.0;
        let w = t * t - 3.0 * t + 6.0;
        Ok(Self {
            k_r,
            c,
            d,
            quintic: [scale * u, scale * v, scale * w],
        })
    }

    /// The default join point `c = d/3` (t = 2), within 8 % of the smallest m₁ (docs/MATH.md §3).
    pub fn default_join(d: f64) -> f64 {
        d / 3.0
    }

    /// The repulsive gain k_r.
    pub fn k_r(&self) -> f64 {
        self.k_r
    }

    /// The join point c between `k_r/β` and the quintic.
    pub fn c(&self) -> f64 {
        self.c
    }

    /// The band edge d: r and its derivatives vanish for β ≥ d.
    pub fn d(&self) -> f64 {
        self.d
    }

    /// σ = (d−β)/(d−c) and dσ/dβ, for β in the quintic's interval.
    fn sigma(&self, beta: f64) -> (f64, f64) {
        let span = self.d - self.c;
        ((self.d - beta) / span, -1.0 / span)
    }

    /// r(β); β must be positive (β ≤ 0 means contact, where r is undefined).
    pub fn value(&self, beta: f64) -> f64 {
        if beta < self.c {
            self.k_r / beta
        } else if beta < self.d {
            let (s, _) = self.sigma(beta);
            let [a3, a4, a5] = self.quintic;
            s * s * s * (a3 + s * (a4 + s * a5))
        } else {
            0.0
        }
    }

    /// r'(β), negative on (0, d) and zero beyond.
    pub fn d1(&self, beta: f64) -> f64 {
        if beta < self.c {
            -self.k_r / (beta * beta)
        } else if beta < self.d {
            let (s, ds) = self.sigma(beta);
            let [a3, a4, a5] = self.quintic;
            ds * s * s * (3.0 * a3 + s * (4.0 * a4 + s * 5.0 * a5))
        } else {
            0.0
        }
    }

    /// r''(β); negative on part of [c, d), which is why m₁ and m₂ are positive.
    pub fn d2(&self, beta: f64) -> f64 {
        if beta < self.c {
            2.0 * self.k_r / (beta * beta * beta)
        } else if beta < self.d {
            let (s, ds) = self.sigma(beta);
            let [a3, a4, a5] = self.quintic;
            ds * ds * s * (6.0 * a3 + s * (12.0 * a4 + s * 20.0 * a5))
        } else {
            0.0
        }
    }

    /// The quintic's monomial coefficients a₀..a₅ in β (for comparison with docs/MATH.md §9).
    pub fn monomial_coefficients(&self) -> [f64; 6] {
        // p(β) = Σ_k a_k σ^k with σ = (d − β)/s, s = d − c; expand (d − β)^k binomially.
        let s = self.d - self.c;
        let mut out = [0.0; 6];
        for (k, coefficient) in [
            (3usize, self.quintic[0]),
            (4, self.quintic[1]),
            (5, self.quintic[2]),
        ] {
            let scale = coefficient / s.powi(k as i32);
            for (j, slot) in out.iter_mut().enumerate().take(k + 1) {
                let binom = binomial(k, j) as f64;
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                *slot += scale * binom * sign * self.d.powi((k - j) as i32);
            }
        }
        out
    }
}

fn binomial(n: usize, k: usize) -> u64 {
    (0..k).fold(1u64, |acc, i| acc * (n - i) as u64 / (i as u64 + 1))
}

/// β for a point robot and a circular obstacle: `‖q − q_o‖² − r_o²` (positive in free space).
pub fn beta_obstacle(q: Point2<f64>, center: Point2<f64>, radius: f64) -> f64 {
    (q - center).norm_squared() - radius * radius
}

/// β for two robots of radius `r0`: `‖q_i − q_j‖² − 4 r0²` (positive while bodies are apart).
pub fn beta_pair(qi: Point2<f64>, qj: Point2<f64>, r0: f64) -> f64 {
    (qi - qj).norm_squared() - 4.0 * r0 * r0
}

/// The single robot's attractive potential `k_a ‖q − q*‖²` (Sec. V).
pub fn attractive(k_a: f64, q: Point2<f64>, goal: Point2<f64>) -> f64 {
    k_a * (q - goal).norm_squared()
}
