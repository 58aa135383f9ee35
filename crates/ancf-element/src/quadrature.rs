//! Tensor-product Gauss–Legendre rules on the unit square.
//!
//! An `n`-point rule integrates polynomials of degree `2n − 1` in each variable exactly. For this
//! element (design note §3.2, §4.7): `s_i s_j` (mass) has degree ≤ 6 per direction → 4 points; the
//! linearised membrane integrand also ≤ 6 → 4 points; the linearised bending integrand ≤ 4 → 3 points.
//! 2×2 leaves 9 spurious zero-energy modes and is refused for the plate.

use crate::ElementError;

/// Number of Gauss points per direction of a tensor-product rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GaussOrder(u8);

impl GaussOrder {
    /// 3×3: exact linear bending, 3.3e-3 error in linear membrane stiffness. Cheapest usable rule.
    pub const G3: GaussOrder = GaussOrder(3);
    /// 4×4 (default): exact mass, exact linear membrane and bending stiffness.
    pub const G4: GaussOrder = GaussOrder(4);
    /// 5×5: for strongly nonlinear states (nonlinear energy error 7e-6 vs 1.3e-3 for 4×4).
    pub const G5: GaussOrder = GaussOrder(5);

    /// A rule with `n` points per direction, `2 ≤ n ≤ 6`.
    pub fn new(n: usize) -> Result<Self, ElementError> {
        if (2..=6).contains(&n) {
            Ok(GaussOrder(n as u8))
        } else {
            Err(ElementError::InvalidParameter {
                name: "gauss order",
                value: n as f64,
                reason: "must be between 2 and 6",
            })
        }
    }

    /// Points per direction.
    pub fn points(self) -> usize {
        self.0 as usize
    }

    /// Abscissae on `[0, 1]` and weights summing to 1.
    pub fn rule_1d(self) -> (&'static [f64], &'static [f64]) {
        let i = self.points() - 2;
        (POINTS[i], WEIGHTS[i])
    }

    /// All `(ξ, η, weight)` of the tensor-product rule on the unit square (weights sum to 1).
    pub fn square(self) -> impl Iterator<Item = (f64, f64, f64)> {
        let (p, w) = self.rule_1d();
        (0..p.len()).flat_map(move |i| (0..p.len()).map(move |j| (p[i], p[j], w[i] * w[j])))
    }
}

impl Default for GaussOrder {
    fn default() -> Self {
        GaussOrder::G4
    }
}

// Gauss–Legendre nodes x_i on [−1, 1] mapped to (1 + x_i)/2, weights w_i/2.
macro_rules! half {
    ($($x:expr),*) => { &[$((1.0 + $x) / 2.0),*] };
}
macro_rules! halfw {
    ($($x:expr),*) => { &[$($x / 2.0),*] };
}
const G2: f64 = 0.577_350_269_189_625_8;
const G3: f64 = 0.774_596_669_241_483_4;
const G4A: f64 = 0.339_981_043_584_856_3;
const G4B: f64 = 0.861_136_311_594_052_6;
const W4A: f64 = 0.652_145_154_862_546_1;
const W4B: f64 = 0.347_854_845_137_453_9;
const G5A: f64 = 0.538_469_310_105_683_1;
const G5B: f64 = 0.906_179_845_938_664;
const W5O: f64 = 0.568_888_888_888_888_9;
const W5A: f64 = 0.478_628_670_499_366_5;
const W5B: f64 = 0.236_926_885_056_189_1;
const G6A: f64 = 0.238_619_186_083_196_9;
const G6B: f64 = 0.661_209_386_466_264_5;
const G6C: f64 = 0.932_469_514_203_152;
const W6A: f64 = 0.467_913_934_572_691;
const W6B: f64 = 0.360_761_573_048_138_6;
const W6C: f64 = 0.171_324_492_379_170_3;

const POINTS: [&[f64]; 5] = [
    half!(-G2, G2),
    half!(-G3, 0.0, G3),
    half!(-G4B, -G4A, G4A, G4B),
    half!(-G5B, -G5A, 0.0, G5A, G5B),
    half!(-G6C, -G6B, -G6A, G6A, G6B, G6C),
];
const WEIGHTS: [&[f64]; 5] = [
    halfw!(1.0, 1.0),
    halfw!(5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0),
    halfw!(W4B, W4A, W4A, W4B),
    halfw!(W5B, W5A, W5O, W5A, W5B),
    halfw!(W6C, W6B, W6A, W6A, W6B, W6C),
];

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rules_are_exact_to_degree_2n_minus_1_and_not_beyond() {
        for n in 2..=6 {
            let (p, w) = GaussOrder::new(n).unwrap().rule_1d();
            for deg in 0..=(2 * n - 1) {
                let q: f64 = p.iter().zip(w).map(|(x, wi)| wi * x.powi(deg as i32)).sum();
                assert_relative_eq!(q, 1.0 / (deg as f64 + 1.0), epsilon = 1e-15);
            }
            let deg = 2 * n;
            let q: f64 = p.iter().zip(w).map(|(x, wi)| wi * x.powi(deg as i32)).sum();
            assert!((q - 1.0 / (deg as f64 + 1.0)).abs() > 1e-8, "n = {n} exact beyond 2n-1?");
        }
        assert!(GaussOrder::new(1).is_err());
        assert!(GaussOrder::new(7).is_err());
    }
}
