//! Ground contact: a rigid plane `n·(x − x₀) = 0` (the half-space behind the unit normal `n` is
//! solid) and one connector per point set — for a sheet, one per plate element over its Gauss
//! points — with the normal law, damping and friction of [`crate::law`].
//!
//! A point at `r` with contact radius `ρ` (half the thickness) penetrates by
//! `p = ρ − n·(r − x₀)`, so `∂p/∂r = −n`, and the plane pushes it with
//!
//! ```text
//!     F = A [σ(p, ṗ) n − μ k φ(p) w/√(|w|² + ε²)],     ṗ = −n·v,   w = (I − n nᵀ) v,
//! ```
//!
//! `A` its area, `v` its velocity. The generalized force on slot `k` is `w_k F` (the point's
//! interpolation weight), and the tangents are exact:
//!
//! ```text
//!     −∂F/∂r = A [(k φ' + c φ'' ṗ) n nᵀ − μ k φ' u nᵀ],               u = w/√(|w|² + ε²),
//!     −∂F/∂v = A [c φ' n nᵀ + μ k φ (P/s − w wᵀ/s³)],                  s = √(|w|² + ε²), P = I − n nᵀ,
//! ```
//!
//! with `K_kl = w_k w_l (−∂F/∂r)`, `C_kl = w_k w_l (−∂F/∂v)`. The potential is `Σ A k Ψ(p)`
//! (its force `A k φ n` is the conservative part handed to energy-conserving integration);
//! damping and friction only dissipate.

use crate::law::{Friction, NormalLaw};
use crate::points::PointSet;
use crate::ContactError;
use ancf_assembly::{Connector, ConnectorEnergy, ConnectorError, ConnectorOutput, ConnectorResult, SlotRef};
use ancf_element::Vec3;
use nalgebra::Matrix3;

/// The ground plane: a point on it and its unit normal (pointing out of the solid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub point: Vec3,
    /// Unit normal, out of the solid.
    pub normal: Vec3,
}

impl Plane {
    /// A plane through `point` with normal along `normal` (normalised; must be non-zero).
    pub fn new(point: Vec3, normal: Vec3) -> Result<Self, ContactError> {
        let len = normal.norm();
        if !len.is_finite() || len <= 1e-12 || !point.iter().all(|c| c.is_finite()) {
            return Err(ContactError::InvalidParameter {
                name: "ground normal",
                value: len,
                reason: "must be a finite non-zero vector (and the point finite)",
            });
        }
        Ok(Plane { point, normal: normal / len })
    }

    /// Signed distance of `x` above the plane.
    pub fn height(&self, x: &Vec3) -> f64 {
        self.normal.dot(&(x - self.point))
    }
}

/// Contact of one point set with the ground plane (a [`Connector`] on the set's slots).
pub struct GroundContact {
    points: PointSet,
    plane: Plane,
    law: NormalLaw,
    friction: Friction,
}

/// Force and tangents of one contact point (`k`: `−∂F/∂r`, `c`: `−∂F/∂v`).
struct PointForce {
    force: Vec3,
    k: Matrix3<f64>,
    c: Matrix3<f64>,
    potential: f64,
    dissipated: f64,
}

impl GroundContact {
    /// Ground contact of `points` against `plane`.
    pub fn new(points: PointSet, plane: Plane, law: NormalLaw, friction: Friction) -> Self {
        GroundContact { points, plane, law, friction }
    }

    /// The point set.
    pub fn points(&self) -> &PointSet {
        &self.points
    }

    /// The point force at position `r`, velocity `v`, area `area`; `None` out of contact.
    fn point(&self, r: &Vec3, v: &Vec3, area: f64) -> Option<PointForce> {
        let n = self.plane.normal;
        let p = self.points.radius() - self.plane.height(r);
        if p <= 0.0 {
            return None;
        }
        let (NormalLaw { stiffness: k, damping: c, .. }, mu) = (self.law, self.friction.coefficient);
        let pen = self.law.penalty(p);
        let p_dot = -n.dot(v);
        let elastic = k * pen.value;
        let sigma = elastic + c * pen.slope * p_dot;
        let nn = n * n.transpose();
        let w = v - n * n.dot(v);
        let s = (w.norm_squared() + self.friction.slip_velocity.powi(2)).sqrt();
        let u = w / s;
        let force = area * (sigma * n - mu * elastic * u);
        let k3 = area * ((k * pen.slope + c * pen.curvature * p_dot) * nn - mu * k * pen.slope * u * n.transpose());
        let projector = Matrix3::identity() - nn;
        let c3 = area * (c * pen.slope * nn + mu * elastic * (projector / s - w * w.transpose() / (s * s * s)));
        let dissipated = area * (c * pen.slope * p_dot * p_dot + mu * elastic * w.norm_squared() / s);
        Some(PointForce { force, k: k3, c: c3, potential: area * k * pen.energy, dissipated })
    }
}

/// Adds `w_i w_j m` to every 3×3 block `(i, j)` of the row-major `(3n)²` matrix `dst`.
pub(crate) fn add_blocks(dst: &mut [f64], weights: &[f64], m: &Matrix3<f64>) {
    let n = weights.len();
    for (i, wi) in weights.iter().enumerate() {
        if *wi == 0.0 {
            continue;
        }
        for (j, wj) in weights.iter().enumerate() {
            let f = wi * wj;
            for a in 0..3 {
                let row = (3 * i + a) * 3 * n + 3 * j;
                for b in 0..3 {
                    dst[row + b] += f * m[(a, b)];
                }
            }
        }
    }
}

impl Connector for GroundContact {
    fn slots(&self) -> &[SlotRef] {
        self.points.slots()
    }

    fn evaluate(&self, e: &[Vec3], v: &[Vec3], _t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
        let ConnectorOutput { force, mut stiffness, mut damping } = out;
        force.fill(Vec3::zeros());
        if let Some(k) = stiffness.as_deref_mut() {
            k.fill(0.0);
        }
        if let Some(c) = damping.as_deref_mut() {
            c.fill(0.0);
        }
        let mut energy = ConnectorEnergy::default();
        for i in 0..self.points.len() {
            let (r, rv) = (self.points.position(i, e), self.points.position(i, v));
            let Some(pf) = self.point(&r, &rv, self.points.area(i)) else { continue };
            let w = self.points.weights(i);
            for (f, wk) in force.iter_mut().zip(w) {
                *f += *wk * pf.force;
            }
            if let Some(k) = stiffness.as_deref_mut() {
                add_blocks(k, w, &pf.k);
            }
            if let Some(c) = damping.as_deref_mut() {
                add_blocks(c, w, &pf.c);
            }
            energy.potential += pf.potential;
            energy.dissipated_power += pf.dissipated;
        }
        Ok(energy)
    }

    fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        force.fill(Vec3::zeros());
        let mut potential = 0.0;
        for i in 0..self.points.len() {
            let p = self.points.radius() - self.plane.height(&self.points.position(i, e));
            let pen = self.law.penalty(p);
            if pen.value == 0.0 {
                continue;
            }
            let a = self.points.area(i) * self.law.stiffness;
            for (f, wk) in force.iter_mut().zip(self.points.weights(i)) {
                *f += *wk * a * pen.value * self.plane.normal;
            }
            potential += a * pen.energy;
        }
        Ok(Some(potential))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fd::tangent_errors;
    use ancf_element::{GaussOrder, ThinPlate};

    const T: f64 = 1.27e-4;

    /// A 20 mm × 10 mm plate tilted about x and sunk so that part of its Gauss points (with the
    /// half thickness) penetrate a tilted ground plane, moving with a slip velocity of both signs.
    fn case(mu: f64) -> (GroundContact, Vec<Vec3>, Vec<Vec3>) {
        let (a, b) = (0.02, 0.01);
        let reference = ThinPlate::flat_reference(a, b);
        let slots = std::array::from_fn(SlotRef::plain);
        let points = PointSet::plate(slots, (a, b), &reference, GaussOrder::G4, 0.5 * T).unwrap();
        let plane = Plane::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.05, -0.02, 1.0)).unwrap();
        // Penetrations up to ~3δ, so both branches of φ are active.
        let law = NormalLaw::new(1e7, 2e3, 0.02 * T).unwrap();
        let con = GroundContact::new(points, plane, law, Friction::new(mu, 1e-3).unwrap());
        let tilt = ThinPlate::affine_reference(
            a,
            b,
            Vec3::new(-0.0005, 0.0, -0.0001),
            Vec3::new(1.0, 0.0, 0.012),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let v: Vec<Vec3> = (0..12)
            .map(|k| Vec3::new(0.01 * (k as f64 - 5.0), 0.003 * (k % 4) as f64, -0.02 + 0.004 * k as f64))
            .collect();
        (con, tilt.to_vec(), v)
    }

    /// K and C against central differences (steps 1e-10 m on positions — 1e-4 of the smoothing
    /// depth, so no point crosses a branch — and 1e-7 m/s on velocities, 1e-4 of ε). Relative
    /// errors are then O(h²/δ²) ≈ 1e-8; the test asks for 1e-6.
    #[test]
    fn tangents_match_finite_differences() {
        for mu in [0.0, 0.4] {
            let (con, e, v) = case(mu);
            let active = (0..con.points.len())
                .filter(|&i| con.points.radius() > con.plane.height(&con.points.position(i, &e)))
                .count();
            assert!(active > 2 && active < con.points.len(), "{active} points in contact: not a partial contact");
            let (ek, ec) = tangent_errors(&con, &e, &v, 1e-10, 1e-7);
            assert!(ek < 1e-6 && ec < 1e-6, "mu = {mu}: K error {ek:e}, C error {ec:e}");
        }
    }

    /// The conservative force is −∂V/∂e of the reported potential (central differences) and
    /// equals the full force at rest.
    #[test]
    fn conservative_part_is_the_potential_gradient() {
        let (con, e, v) = case(0.4);
        let mut fc = vec![Vec3::zeros(); 12];
        let v0 = con.conservative(&e, &mut fc).unwrap().unwrap();
        assert!(v0 > 0.0);
        let h = 1e-10;
        let scale = fc.iter().map(|f| f.amax()).fold(0.0, f64::max);
        for j in 0..36 {
            let (mut ep, mut em) = (e.clone(), e.clone());
            ep[j / 3][j % 3] += h;
            em[j / 3][j % 3] -= h;
            let mut scratch = vec![Vec3::zeros(); 12];
            let vp = con.conservative(&ep, &mut scratch).unwrap().unwrap();
            let vm = con.conservative(&em, &mut scratch).unwrap().unwrap();
            let numeric = -(vp - vm) / (2.0 * h);
            assert!((numeric - fc[j / 3][j % 3]).abs() < 1e-6 * scale, "dof {j}: {numeric} vs {}", fc[j / 3][j % 3]);
        }
        let mut f = vec![Vec3::zeros(); 12];
        let energy = con
            .evaluate(
                &e,
                &vec![Vec3::zeros(); 12],
                0.0,
                ConnectorOutput { force: &mut f, stiffness: None, damping: None },
            )
            .unwrap();
        assert_eq!(energy.potential, v0);
        assert_eq!(energy.dissipated_power, 0.0);
        for (a, b) in f.iter().zip(&fc) {
            assert!((a - b).norm() <= 1e-15 * scale, "{a} vs {b}");
        }
        // Moving, damping and friction only take energy out: −Qᵀv ≥ elastic power.
        let energy =
            con.evaluate(&e, &v, 0.0, ConnectorOutput { force: &mut f, stiffness: None, damping: None }).unwrap();
        let power: f64 = f.iter().zip(&v).map(|(f, v)| f.dot(v)).sum();
        let elastic_power: f64 = fc.iter().zip(&v).map(|(f, v)| f.dot(v)).sum();
        assert!(energy.dissipated_power > 0.0);
        approx::assert_relative_eq!(elastic_power - power, energy.dissipated_power, max_relative = 1e-9);
    }

    /// Out of contact nothing acts.
    #[test]
    fn no_force_above_the_ground() {
        let (con, mut e, v) = case(0.4);
        for k in (0..12).step_by(3) {
            e[k].z += 0.01;
        }
        let mut f = vec![Vec3::zeros(); 12];
        let mut k = vec![1.0; 36 * 36];
        let out = ConnectorOutput { force: &mut f, stiffness: Some(&mut k), damping: None };
        let energy = con.evaluate(&e, &v, 0.0, out).unwrap();
        assert!(f.iter().all(|f| *f == Vec3::zeros()) && k.iter().all(|x| *x == 0.0));
        assert_eq!(energy, ConnectorEnergy::default());
    }
}
