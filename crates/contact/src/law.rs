//! The contact laws: a smooth penalty normal pressure with damping, and regularised Coulomb
//! friction. Everything is per unit area of the sampled surface (a sample point carries the area
//! it represents), so the response does not depend on the mesh.
//!
//! Normal pressure at penetration `p` (m) and penetration rate `ṗ` (m/s):
//!
//! ```text
//!     σ(p, ṗ) = k φ(p) + c φ'(p) ṗ,      φ(p) = 0                p ≤ 0
//!                                         φ(p) = p² / (2δ)        0 < p < δ
//!                                         φ(p) = p − δ/2          p ≥ δ
//! ```
//!
//! `k` (N/m³) is the penalty stiffness per area, `c` (N·s/m³) the damping per area, `δ` (m) the
//! smoothing depth: φ is C¹, so the pressure and its tangent are continuous and Newton converges
//! through first touch. The damping is switched in by `φ'(p) = min(p/δ, 1)`, so it is
//! continuous too and vanishes out of contact. The stored energy per area is `k Ψ(p)` with
//! `Ψ = ∫φ`.
//!
//! Friction (tangential traction, slip velocity `w`, normal pressure of the spring `k φ(p)`):
//! `τ = −μ k φ(p) w / √(|w|² + ε²)`, regularised Coulomb with slip-velocity scale `ε` (m/s): the
//! full Coulomb traction `μ k φ` once `|w| ≫ ε`, a viscous law below. Only the elastic part of the
//! normal pressure drives friction (so the friction pressure never goes negative when the damper
//! pulls during a rebound). Power dissipated per area: `c φ' ṗ² + μ k φ |w|²/√(|w|² + ε²) ≥ 0`.

use crate::ContactError;

/// Smooth penalty normal law with damping (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalLaw {
    /// Penalty stiffness per area `k` (N/m³).
    pub stiffness: f64,
    /// Damping per area `c` (N·s/m³).
    pub damping: f64,
    /// Smoothing depth `δ` (m).
    pub smoothing: f64,
}

/// Regularised Coulomb friction (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Coefficient `μ` (0: frictionless).
    pub coefficient: f64,
    /// Slip-velocity scale `ε` (m/s).
    pub slip_velocity: f64,
}

/// The shape function `φ` of the normal law at one penetration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penalty {
    /// `Ψ(p) = ∫₀ᵖ φ` (m²).
    pub energy: f64,
    /// `φ(p)` (m).
    pub value: f64,
    /// `φ'(p)` (1).
    pub slope: f64,
    /// `φ''(p)` (1/m).
    pub curvature: f64,
}

impl NormalLaw {
    /// A validated law: `k > 0`, `c ≥ 0`, `δ > 0`, all finite.
    pub fn new(stiffness: f64, damping: f64, smoothing: f64) -> Result<Self, ContactError> {
        check("contact stiffness", stiffness, stiffness > 0.0, "must be finite and positive")?;
        check("contact damping", damping, damping >= 0.0, "must be finite and non-negative")?;
        check("contact smoothing", smoothing, smoothing > 0.0, "must be finite and positive")?;
        Ok(NormalLaw { stiffness, damping, smoothing })
    }

    /// `φ` and its derivatives at penetration `p` (all zero for `p ≤ 0`).
    pub fn penalty(&self, p: f64) -> Penalty {
        let d = self.smoothing;
        if p <= 0.0 {
            Penalty { energy: 0.0, value: 0.0, slope: 0.0, curvature: 0.0 }
        } else if p < d {
            Penalty { energy: p * p * p / (6.0 * d), value: p * p / (2.0 * d), slope: p / d, curvature: 1.0 / d }
        } else {
            Penalty {
                energy: d * d / 6.0 + 0.5 * (p * p - d * d) - 0.5 * d * (p - d),
                value: p - 0.5 * d,
                slope: 1.0,
                curvature: 0.0,
            }
        }
    }
}

impl Friction {
    /// No friction.
    pub const NONE: Friction = Friction { coefficient: 0.0, slip_velocity: 1.0 };

    /// A validated law: `μ ≥ 0`, `ε > 0`, both finite.
    pub fn new(coefficient: f64, slip_velocity: f64) -> Result<Self, ContactError> {
        check("friction coefficient", coefficient, coefficient >= 0.0, "must be finite and non-negative")?;
        check("friction slip velocity", slip_velocity, slip_velocity > 0.0, "must be finite and positive")?;
        Ok(Friction { coefficient, slip_velocity })
    }
}

fn check(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<(), ContactError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ContactError::InvalidParameter { name, value, reason })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// φ = Ψ', φ' and φ'' are the derivatives of φ (central differences, step 1e-7 δ: the
    /// truncation error is O(h²) ≈ 1e-14 δ, far below the 1e-7 tolerance), across both branches and
    /// the switch points.
    #[test]
    fn penalty_derivatives_match_finite_differences() {
        let law = NormalLaw::new(1e6, 0.0, 2e-6).unwrap();
        let h = 1e-7 * law.smoothing;
        for p in [-1e-6, 1e-7, 1e-6, 1.9e-6, 2.5e-6, 1e-5] {
            let (a, m, b) = (law.penalty(p), law.penalty(p - h), law.penalty(p + h));
            approx::assert_relative_eq!(
                a.value,
                (b.energy - m.energy) / (2.0 * h),
                max_relative = 1e-7,
                epsilon = 1e-18
            );
            approx::assert_relative_eq!(a.slope, (b.value - m.value) / (2.0 * h), max_relative = 1e-7, epsilon = 1e-12);
            approx::assert_relative_eq!(
                a.curvature,
                (b.slope - m.slope) / (2.0 * h),
                max_relative = 1e-7,
                epsilon = 1e-6
            );
        }
    }

    /// φ is C¹ at p = δ: both branches give δ/2 and slope 1; the energy is continuous.
    #[test]
    fn penalty_is_continuous_at_the_smoothing_depth() {
        let law = NormalLaw::new(1.0, 0.0, 1e-3).unwrap();
        let (below, above) = (law.penalty(1e-3 * (1.0 - 1e-12)), law.penalty(1e-3));
        approx::assert_relative_eq!(below.value, above.value, max_relative = 1e-9);
        approx::assert_relative_eq!(below.slope, above.slope, max_relative = 1e-9);
        approx::assert_relative_eq!(below.energy, above.energy, max_relative = 1e-9);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let e = NormalLaw::new(-1.0, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("contact stiffness"), "{e}");
        assert!(Friction::new(0.3, 0.0).unwrap_err().to_string().contains("slip velocity"));
    }
}
