//! The rigid body in natural coordinates as an [`Element`]: slots `(p, u₁, u₂, u₃)` — a body
//! point and three body axes — with a constant mass matrix and the rigidity penalty.
//!
//! A material point at body coordinates `X` (from `p`, in the initial global axes) is at
//! `r = p + Σᵢ Xᵢ uᵢ`, so the kinetic energy `½∫ρ|ṙ|²` is exactly quadratic in the slot velocities
//! with the constant scalar mass matrix
//!
//! ```text
//!     m = [ m      m cᵀ ]      c   = centre of mass from p (body coordinates),
//!         [ m c    J_p  ]      J_p = E + m c cᵀ,  E = ½ tr(I) 𝟙 − I  (second moment about the centre).
//! ```
//!
//! Rigidity is the six conditions `g_ij = uᵢ·uⱼ − δᵢⱼ = 0` (i ≤ j), enforced by the penalty
//! `V = ½ k Σ_{i≤j} g_ij²` with `k = ω_p² λ_max(J_p)`: the slowest penalty mode has about the
//! frequency `ω_p`, and a load of characteristic frequency `ω` (rotation rate, pendulum frequency,
//! `√(a/c)` of a joint acceleration `a`) strains the body by `|g| ≈ (ω/ω_p)²`.

use crate::inertia::MassProperties;
use crate::BodyError;
use ancf_element::{ElasticEnergy, Element, SlotKind, Vec3};
use nalgebra::Matrix3;

/// Slots of a body: the point and three axes.
pub const BODY_SLOTS: usize = 4;

/// A rigid body in natural coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    mass: f64,
    /// Centre of mass from the body point, body coordinates.
    offset: Vec3,
    /// Second moment about the body point, `J_p`.
    second_moment: Matrix3<f64>,
    /// Penalty stiffness `k` (J).
    penalty: f64,
    /// Penalty frequency `ω_p` (rad/s).
    penalty_frequency: f64,
}

impl RigidBody {
    /// A body of `props` whose centre of mass lies at `offset` from the body point (body
    /// coordinates are the global axes at the initial pose); the rigidity penalty has the
    /// frequency `penalty_frequency` (rad/s).
    pub fn new(props: &MassProperties, offset: Vec3, penalty_frequency: f64) -> Result<Self, BodyError> {
        if !(penalty_frequency.is_finite() && penalty_frequency > 0.0) {
            return Err(BodyError::Invalid {
                name: "penalty frequency",
                value: penalty_frequency,
                reason: "must be finite and positive",
            });
        }
        if !offset.iter().all(|v| v.is_finite()) {
            return Err(BodyError::Invalid { name: "centre offset", value: offset.norm(), reason: "must be finite" });
        }
        let second_moment = props.second_moment() + offset * offset.transpose() * props.mass;
        let largest = second_moment.symmetric_eigenvalues().max();
        Ok(RigidBody {
            mass: props.mass,
            offset,
            second_moment,
            penalty: penalty_frequency * penalty_frequency * largest,
            penalty_frequency,
        })
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Centre of mass from the body point, body coordinates.
    pub fn offset(&self) -> Vec3 {
        self.offset
    }
    /// Penalty stiffness `k = ω_p² λ_max(J_p)` (J).
    pub fn penalty(&self) -> f64 {
        self.penalty
    }
    /// Penalty frequency `ω_p` (rad/s).
    pub fn penalty_frequency(&self) -> f64 {
        self.penalty_frequency
    }

    /// Current position of the material point at body coordinates `x` (from the body point).
    pub fn point(e: &[Vec3], x: &Vec3) -> Vec3 {
        e[0] + e[1] * x.x + e[2] * x.y + e[3] * x.z
    }

    /// Current velocity of the material point at body coordinates `x`.
    pub fn point_velocity(v: &[Vec3], x: &Vec3) -> Vec3 {
        Self::point(v, x)
    }

    /// Current centre of mass.
    pub fn center(&self, e: &[Vec3]) -> Vec3 {
        Self::point(e, &self.offset)
    }

    /// The rotation from the initial pose: the matrix whose columns are the axes `uᵢ`, made
    /// orthonormal (the polar factor; the axes themselves differ from it by the rigidity error).
    pub fn rotation(e: &[Vec3]) -> Matrix3<f64> {
        let a = Matrix3::from_columns(&[e[1], e[2], e[3]]);
        let svd = a.svd(true, true);
        match (svd.u, svd.v_t) {
            (Some(u), Some(v_t)) => u * v_t,
            _ => a,
        }
    }

    /// The rigidity conditions `G = UᵀU − 𝟙` (`G_ij = uᵢ·uⱼ − δᵢⱼ`).
    pub fn strain(e: &[Vec3]) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| e[1 + i].dot(&e[1 + j]) - if i == j { 1.0 } else { 0.0 })
    }

    /// Rigidity error: the largest relative change of a distance between body points,
    /// `½ ‖G‖₂` to first order (a body of size `L` is out of shape by at most `L ×` this).
    pub fn rigidity_error(e: &[Vec3]) -> f64 {
        let g = Self::strain(e);
        0.5 * g.symmetric_eigenvalues().abs().max()
    }

    /// Kinetic energy `½ vᵀ M v` of slot velocities `v`.
    pub fn kinetic_energy(&self, v: &[Vec3]) -> f64 {
        let mut m = [0.0; BODY_SLOTS * BODY_SLOTS];
        self.mass_matrix(&mut m);
        let mut t = 0.0;
        for a in 0..BODY_SLOTS {
            for b in 0..BODY_SLOTS {
                t += 0.5 * m[a * BODY_SLOTS + b] * v[a].dot(&v[b]);
            }
        }
        t
    }

    /// Angular momentum about the global origin, `∫ρ r × ṙ dV`, from slot values and velocities.
    pub fn angular_momentum(&self, e: &[Vec3], v: &[Vec3]) -> Vec3 {
        let mut m = [0.0; BODY_SLOTS * BODY_SLOTS];
        self.mass_matrix(&mut m);
        let mut l = Vec3::zeros();
        for a in 0..BODY_SLOTS {
            for b in 0..BODY_SLOTS {
                l += m[a * BODY_SLOTS + b] * e[a].cross(&v[b]);
            }
        }
        l
    }
}

impl Element for RigidBody {
    fn slot_count(&self) -> usize {
        BODY_SLOTS
    }

    /// Slot 0 is the body point (a position); slots 1–3 are the axes, reported as the gradients
    /// `∂r/∂Xᵢ` along body direction `i − 1` (2 for the third axis).
    fn slot_kind(&self, slot: usize) -> SlotKind {
        match slot {
            0 => SlotKind::Position { node: 0 },
            s => SlotKind::Gradient { node: 0, direction: s - 1 },
        }
    }

    fn mass_matrix(&self, m: &mut [f64]) {
        m[0] = self.mass;
        for i in 0..3 {
            m[1 + i] = self.mass * self.offset[i];
            m[(1 + i) * BODY_SLOTS] = self.mass * self.offset[i];
            for j in 0..3 {
                m[(1 + i) * BODY_SLOTS + 1 + j] = self.second_moment[(i, j)];
            }
        }
    }

    /// The rigidity penalty, reported as membrane energy (it is the body's stretching).
    fn energy(&self, e: &[Vec3]) -> ElasticEnergy {
        let g = Self::strain(e);
        let mut v = 0.0;
        for i in 0..3 {
            for j in i..3 {
                v += g[(i, j)] * g[(i, j)];
            }
        }
        ElasticEnergy { membrane: 0.5 * self.penalty * v, bending: 0.0 }
    }

    /// `∂V/∂uₐ = k (2 g_aa uₐ + Σ_{b≠a} g_ab u_b)`; nothing on the point.
    fn internal_force(&self, e: &[Vec3], force: &mut [Vec3]) {
        let g = Self::strain(e);
        force[0] = Vec3::zeros();
        for a in 0..3 {
            let mut f = e[1 + a] * (2.0 * g[(a, a)]);
            for b in (0..3).filter(|&b| b != a) {
                f += e[1 + b] * g[(a, b)];
            }
            force[1 + a] = f * self.penalty;
        }
    }

    /// `H_aa = k (2 g_aa 𝟙 + 4 uₐuₐᵀ + Σ_{b≠a} u_b u_bᵀ)`, `H_ab = k (g_ab 𝟙 + u_b uₐᵀ)`.
    fn internal_force_and_tangent(&self, e: &[Vec3], force: &mut [Vec3], tangent: &mut [f64]) {
        self.internal_force(e, force);
        let n = 3 * BODY_SLOTS;
        tangent.fill(0.0);
        let g = Self::strain(e);
        for a in 0..3 {
            for b in 0..3 {
                let block = if a == b {
                    let mut h = Matrix3::identity() * (2.0 * g[(a, a)]) + e[1 + a] * e[1 + a].transpose() * 4.0;
                    for c in (0..3).filter(|&c| c != a) {
                        h += e[1 + c] * e[1 + c].transpose();
                    }
                    h
                } else {
                    Matrix3::identity() * g[(a, b)] + e[1 + b] * e[1 + a].transpose()
                };
                for r in 0..3 {
                    for c in 0..3 {
                        tangent[(3 + 3 * a + r) * n + 3 + 3 * b + c] = self.penalty * block[(r, c)];
                    }
                }
            }
        }
    }

    /// The material point at body coordinates `(local₀, local₁, 0)` (a body has no 2-D
    /// parametrisation; [`RigidBody::point`] takes any body point).
    fn position(&self, e: &[Vec3], local: [f64; 2]) -> Vec3 {
        Self::point(e, &Vec3::new(local[0], local[1], 0.0))
    }

    /// `w = (m, m c)`: gravity acts at the centre of mass.
    fn body_force_weights(&self, weights: &mut [f64]) {
        weights[0] = self.mass;
        for i in 0..3 {
            weights[1 + i] = self.mass * self.offset[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inertia::Shape;
    use ancf_element::finite_difference_tangent;
    use approx::assert_relative_eq;

    fn body() -> RigidBody {
        let props = MassProperties::of_shape(&Shape::Box { size: [0.3, 0.2, 0.1] }, 2.0).unwrap();
        RigidBody::new(&props, Vec3::new(0.05, -0.02, 0.1), 50.0).unwrap()
    }

    /// A strained, rotated state (axes off orthonormal by a few per cent).
    fn strained() -> [Vec3; 4] {
        [
            Vec3::new(0.1, 0.2, -0.3),
            Vec3::new(0.98, 0.15, -0.05),
            Vec3::new(-0.12, 1.03, 0.08),
            Vec3::new(0.07, -0.04, 0.97),
        ]
    }

    /// Force = ∂V/∂e by central differences of the energy; step 1e-6 on O(1) coordinates leaves
    /// a truncation of ~1e-12 k, far below the 1e-7 relative tolerance.
    #[test]
    fn force_is_the_gradient_of_the_penalty() {
        let b = body();
        let e = strained();
        let mut f = [Vec3::zeros(); 4];
        b.internal_force(&e, &mut f);
        let h = 1e-6;
        for s in 0..4 {
            for c in 0..3 {
                let (mut ep, mut em) = (e, e);
                ep[s][c] += h;
                em[s][c] -= h;
                let fd = (b.energy(&ep).membrane - b.energy(&em).membrane) / (2.0 * h);
                assert_relative_eq!(f[s][c], fd, epsilon = 1e-7 * b.penalty(), max_relative = 1e-7);
            }
        }
    }

    #[test]
    fn tangent_is_the_jacobian_of_the_force() {
        let b = body();
        let e = strained();
        let (mut f, mut k) = ([Vec3::zeros(); 4], vec![0.0; 144]);
        b.internal_force_and_tangent(&e, &mut f, &mut k);
        let (mut f2, mut k_fd) = ([Vec3::zeros(); 4], vec![0.0; 144]);
        finite_difference_tangent(&b, &e, &mut f2, &mut k_fd);
        for (a, fd) in k.iter().zip(&k_fd) {
            assert_relative_eq!(*a, *fd, epsilon = 1e-6 * b.penalty());
        }
    }

    /// The kinetic energy of a rigid motion from the mass matrix equals `½ m |v_c|² + ½ ωᵀ I ω`.
    #[test]
    fn mass_matrix_gives_the_rigid_kinetic_energy() {
        let props =
            MassProperties::of_shape(&Shape::Cylinder { radius: 0.01, length: 0.05, axis: Vec3::z() }, 0.3).unwrap();
        let c = Vec3::new(0.0, 0.0, -0.03);
        let b = RigidBody::new(&props, c, 100.0).unwrap();
        let (vp, w) = (Vec3::new(0.2, -0.1, 0.4), Vec3::new(3.0, -1.0, 2.0));
        let e = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()];
        let v = [vp, w.cross(&e[1]), w.cross(&e[2]), w.cross(&e[3])];
        let vc = vp + w.cross(&c);
        let expected = 0.5 * 0.3 * vc.norm_squared() + 0.5 * w.dot(&(props.inertia * w));
        assert_relative_eq!(b.kinetic_energy(&v), expected, max_relative = 1e-12);
        // Angular momentum about the origin: m c × v_c + I ω.
        let l = 0.3 * c.cross(&vc) + props.inertia * w;
        assert!((b.angular_momentum(&e, &v) - l).norm() < 1e-12 * l.norm());
        let mut weights = [0.0; 4];
        b.body_force_weights(&mut weights);
        assert_eq!(weights, [0.3, 0.0, 0.0, 0.3 * -0.03]);
    }

    #[test]
    fn an_orthonormal_frame_has_no_penalty_and_no_rigidity_error() {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        let e = [Vec3::new(1.0, 2.0, 3.0), r.column(0).into(), r.column(1).into(), r.column(2).into()];
        assert!(body().energy(&e).membrane < 1e-25);
        assert!(RigidBody::rigidity_error(&e) < 1e-15);
        assert!((RigidBody::rotation(&e) - r).abs().max() < 1e-14);
    }
}
