//! Self-contact between two plates of the sheet: the Gauss points of each against the mid-surface
//! of the other. Each point is a ball of radius t/2 and the surface a slab of half-thickness t/2, so
//! the pair touches when the point's distance to the other mid-surface falls below `t`. The
//! closest point `ξ*` comes from a projected Newton on `(ξ, η) ∈ [0, 1]²` from the best of a 3×3
//! grid; a point whose projection lies on the other plate's boundary is left to that plate's
//! neighbour. Both plates' points are used, each with half its area (two half passes: symmetric,
//! and the pressure of two surfaces in contact is counted once).
//!
//! **Signed gap with side memory.** With `d = x − r_B(ξ*)` and `s = |d|`, the gap is `σ̃ s`,
//! `σ̃ = σ · sign(n_B·d)`, where `σ = ±1` is the side of B's mid-surface the point was on at the
//! last accepted state at which its projection was interior ([`Connector::accept`]; 0 while
//! unknown, then `σ̃ = 1`). The penetration is `p = t − σ̃ s`: a point that crossed B's
//! mid-surface within one step (`σ̃ = −1`) has `p = t + s` and is pushed back, not on through.
//! `σ̃ s` is the signed distance along B's normal, smooth through `s = 0`. The memory only ever
//! changes from unknown to the current side, or back to unknown when the projection is not
//! interior, so it never changes the potential of the accepted state it is updated at.
//!
//! **Crease neighbourhood.** Two plates that share crease nodes (different facets) are a pair too,
//! but their points within an exclusion radius (reference distance) of the shared nodes take no
//! part ([`SelfContact::excluding`]): the crease line itself can close to 180° while its first
//! element rows cannot pass through each other.
//!
//! With `D = ½|d|²` at fixed `ξ` linear in the coordinates and `ξ*` stationary,
//! `∇s = ∇D/s` (envelope theorem) and
//!
//! ```text
//!     ∇²D = D_ee − G H⁻¹ Gᵀ,   H_αβ = r_α·r_β − d·r_αβ,   G_α = ∂(−d·r_α)/∂e,
//!     ∇²s = (∇²D − ∇s ∇sᵀ)/s,  K = ½A k [φ'(p) ∇s ∇sᵀ − σ̃ φ(p) ∇²s],  Q = ½A k σ̃ φ(p) ∇s,
//! ```
//!
//! exact (tested against central differences, on both sides). Self-contact is frictionless and
//! undamped: the penalty potential `½ A k Ψ(p)` per point is all of it.

use crate::law::NormalLaw;
use crate::points::PointSet;
use crate::sheet::PlateSurface;
use crate::ContactError;
use ancf_assembly::{Connector, ConnectorEnergy, ConnectorError, ConnectorOutput, ConnectorResult, SlotRef};
use ancf_element::shape::{ShapeValues, SLOTS};
use ancf_element::{GaussOrder, Vec3};
use nalgebra::{Matrix2, Matrix3, Vector2};
use std::sync::atomic::{AtomicI8, Ordering};

const PAIR: usize = 2 * SLOTS;

/// Self-contact of two plates (local slots: plate A's 12, then plate B's 12).
pub struct SelfContact {
    slots: Vec<SlotRef>,
    points: [PointSet; 2],
    sizes: [(f64, f64); 2],
    /// Stress-free slot values of each plate (for the exclusion radius).
    references: [[Vec3; SLOTS]; 2],
    /// Sheet nodes at each plate's corners.
    nodes: [[usize; 4]; 2],
    thickness: f64,
    law: NormalLaw,
    /// Per side and point: whether it takes part (false within the exclusion radius).
    active: [Vec<bool>; 2],
    /// Per side and point: the remembered side `σ` of the other mid-surface (0: unknown).
    sides: [Vec<AtomicI8>; 2],
}

/// Closest point of a plate surface and the quantities of the tangent.
struct Projection {
    shape: ShapeValues,
    d: Vec3,
    r: [Vec3; 2],
    h_inv: Matrix2<f64>,
}

impl Projection {
    /// `sign(n·d)`, `n ∝ r_ξ × r_η` the surface normal at the closest point.
    fn side(&self) -> i8 {
        if self.d.dot(&self.r[0].cross(&self.r[1])) >= 0.0 {
            1
        } else {
            -1
        }
    }
}

/// Reference distance of `x` to the shared corners: the point, or the segment between two.
fn distance_to(shared: &[Vec3], x: &Vec3) -> f64 {
    match shared {
        [] => f64::INFINITY,
        [p] => (x - p).norm(),
        [p, q, ..] => {
            let pq = q - p;
            let u = ((x - p).dot(&pq) / pq.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            (x - (p + u * pq)).norm()
        }
    }
}

impl SelfContact {
    /// Self-contact of plates `a` and `b` (Gauss rule `order` on each) for a sheet of thickness
    /// `thickness`; every point takes part (see [`SelfContact::excluding`]).
    pub fn new(
        a: &PlateSurface,
        b: &PlateSurface,
        order: GaussOrder,
        thickness: f64,
        law: NormalLaw,
    ) -> Result<Self, ContactError> {
        let pa = PointSet::plate(a.slots, a.size, &a.reference, order, 0.5 * thickness)?;
        let pb = PointSet::plate(b.slots, b.size, &b.reference, order, 0.5 * thickness)?;
        let slots = a.slots.iter().chain(&b.slots).copied().collect();
        let active = [vec![true; pa.len()], vec![true; pb.len()]];
        let sides = [pa.len(), pb.len()].map(|n| (0..n).map(|_| AtomicI8::new(0)).collect());
        Ok(SelfContact {
            slots,
            points: [pa, pb],
            sizes: [a.size, b.size],
            references: [a.reference, b.reference],
            nodes: [a.nodes, b.nodes],
            thickness,
            law,
            active,
            sides,
        })
    }

    /// Leaves out the points of either plate whose reference distance to the sheet nodes the two
    /// plates share (the segment between two shared corners, or the one shared corner) is below
    /// `radius`: the crease neighbourhood of two plates on either side of a crease.
    pub fn excluding(mut self, radius: f64) -> Self {
        for side in 0..2 {
            let shared: Vec<Vec3> = (0..4)
                .filter(|&k| self.nodes[1 - side].contains(&self.nodes[side][k]))
                .map(|k| self.references[side][3 * k])
                .collect();
            let set = &self.points[side];
            for i in 0..set.len() {
                if distance_to(&shared, &set.position(i, &self.references[side])) < radius {
                    self.active[side][i] = false;
                }
            }
        }
        self
    }

    /// Points of each plate that take part.
    pub fn active_points(&self) -> [usize; 2] {
        self.active.each_ref().map(|a| a.iter().filter(|x| **x).count())
    }

    /// Closest point on surface `side` of `x`, if it lies strictly inside the plate.
    fn project(&self, side: usize, e: &[Vec3], x: &Vec3) -> Option<Projection> {
        let (a, b) = self.sizes[side];
        let es = &e[side * SLOTS..(side + 1) * SLOTS];
        let dot = |w: &[f64; SLOTS]| -> Vec3 { w.iter().zip(es).map(|(w, v)| *w * v).sum() };
        let mut xi = Vector2::new(0.5, 0.5);
        let mut best = f64::INFINITY;
        for i in 0..3 {
            for j in 0..3 {
                let c = Vector2::new((2 * i + 1) as f64 / 6.0, (2 * j + 1) as f64 / 6.0);
                let dist = (x - dot(&ShapeValues::at(c.x, c.y, a, b).s)).norm_squared();
                if dist < best {
                    (best, xi) = (dist, c);
                }
            }
        }
        for _ in 0..30 {
            let sv = ShapeValues::at(xi.x, xi.y, a, b);
            let d = x - dot(&sv.s);
            let r = [a * dot(&sv.sx), b * dot(&sv.sy)];
            let rr = [a * a * dot(&sv.sxx), a * b * dot(&sv.sxy), b * b * dot(&sv.syy)];
            let g = Vector2::new(-d.dot(&r[0]), -d.dot(&r[1]));
            let h = Matrix2::new(
                r[0].dot(&r[0]) - d.dot(&rr[0]),
                r[0].dot(&r[1]) - d.dot(&rr[1]),
                r[0].dot(&r[1]) - d.dot(&rr[1]),
                r[1].dot(&r[1]) - d.dot(&rr[2]),
            );
            let h_inv = h.try_inverse().filter(|_| h.determinant() > 0.0 && h[(0, 0)] > 0.0)?;
            let step = -h_inv * g;
            let next = Vector2::new(xi.x + step.x, xi.y + step.y).map(|c| c.clamp(0.0, 1.0));
            let moved = (next - xi).norm();
            xi = next;
            if moved < 1e-13 {
                let inside = xi.iter().all(|c| *c > 1e-9 && *c < 1.0 - 1e-9);
                return inside.then_some(Projection { shape: sv, d, r, h_inv });
            }
        }
        None
    }

    /// Point `i` of plate `side` against the other plate: its projection and `σ̃ = σ sign(n·d)`
    /// (`σ̃ = 1` while the side is unknown), if the point takes part and projects inside.
    fn touch(&self, side: usize, i: usize, e: &[Vec3]) -> Option<(Projection, f64)> {
        if !self.active[side][i] {
            return None;
        }
        let x = self.points[side].position(i, &e[side * SLOTS..(side + 1) * SLOTS]);
        let pr = self.project(1 - side, e, &x)?;
        let sigma = self.sides[side][i].load(Ordering::Relaxed);
        let sign = if sigma == 0 { 1.0 } else { f64::from(sigma * pr.side()) };
        Some((pr, sign))
    }

    /// Adds the contact of every point of plate `side` with the other plate.
    fn side(&self, side: usize, e: &[Vec3], force: &mut [Vec3], mut k: Option<&mut [f64]>) -> f64 {
        let other = 1 - side;
        let (a, b) = self.sizes[other];
        let mut potential = 0.0;
        let points = &self.points[side];
        for i in 0..points.len() {
            let Some((pr, sign)) = self.touch(side, i, e) else { continue };
            let s = pr.d.norm();
            let p = self.thickness - sign * s;
            if p <= 0.0 || s == 0.0 {
                continue;
            }
            let pen = self.law.penalty(p);
            // Two half passes: each side's points carry half their area, so a pair of surfaces in
            // contact feels the pressure k φ(p) once.
            let area_k = 0.5 * points.area(i) * self.law.stiffness;
            let n = pr.d / s;
            // c_k: weight of slot k in d = Σ c_k E_k; dα_k: weight of slot k in ∂r_B/∂ξ_α.
            let mut c = [0.0; PAIR];
            let mut da = [[0.0; PAIR]; 2];
            for (kk, w) in points.weights(i).iter().enumerate() {
                c[side * SLOTS + kk] = *w;
            }
            for kk in 0..SLOTS {
                c[other * SLOTS + kk] = -pr.shape.s[kk];
                da[0][other * SLOTS + kk] = a * pr.shape.sx[kk];
                da[1][other * SLOTS + kk] = b * pr.shape.sy[kk];
            }
            for (f, ck) in force.iter_mut().zip(&c) {
                *f += area_k * pen.value * sign * *ck * n;
            }
            potential += area_k * pen.energy;
            let Some(k) = k.as_deref_mut() else { continue };
            // G_α block of slot k: −c_k r_α − dα_k d.
            let g = |alpha: usize, kk: usize| -c[kk] * pr.r[alpha] - da[alpha][kk] * pr.d;
            let nn = n * n.transpose();
            for kk in 0..PAIR {
                for l in 0..PAIR {
                    let mut d2 = Matrix3::identity() * (c[kk] * c[l]);
                    for al in 0..2 {
                        for be in 0..2 {
                            d2 -= pr.h_inv[(al, be)] * g(al, kk) * g(be, l).transpose();
                        }
                    }
                    let ss = c[kk] * c[l] * nn;
                    let block = area_k * (pen.slope * ss - sign * pen.value / s * (d2 - ss));
                    for r in 0..3 {
                        for q in 0..3 {
                            k[(3 * kk + r) * 3 * PAIR + 3 * l + q] += block[(r, q)];
                        }
                    }
                }
            }
        }
        potential
    }

    /// Whether the two plates' nodal boxes, grown by the thickness and a quarter of the larger
    /// element's diagonal (the cubic surface bulges past its nodes), are apart.
    fn apart(&self, e: &[Vec3]) -> bool {
        let bound = |side: usize| {
            let mut lo = Vec3::repeat(f64::INFINITY);
            let mut hi = Vec3::repeat(f64::NEG_INFINITY);
            for node in 0..4 {
                let x = e[side * SLOTS + 3 * node];
                lo = lo.inf(&x);
                hi = hi.sup(&x);
            }
            (lo, hi)
        };
        let margin = self.thickness + 0.25 * self.sizes.iter().map(|(a, b)| a.hypot(*b)).fold(0.0, f64::max);
        let ((la, ha), (lb, hb)) = (bound(0), bound(1));
        (0..3).any(|c| la[c] - margin > hb[c] || lb[c] - margin > ha[c])
    }

    /// The smallest signed gap `σ̃ s − t` between the two surfaces over the points that take
    /// part and project inside the other plate (negative: penetration; `None`: no such point, or
    /// the plates are apart).
    pub fn min_gap(&self, e: &[Vec3]) -> Option<f64> {
        if self.apart(e) {
            return None;
        }
        (0..2)
            .flat_map(|side| (0..self.points[side].len()).map(move |i| (side, i)))
            .filter_map(|(side, i)| self.touch(side, i, e).map(|(pr, sign)| sign * pr.d.norm() - self.thickness))
            .reduce(f64::min)
    }
}

impl Connector for SelfContact {
    fn slots(&self) -> &[SlotRef] {
        &self.slots
    }

    fn evaluate(&self, e: &[Vec3], _v: &[Vec3], _t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
        let ConnectorOutput { force, mut stiffness, damping } = out;
        force.fill(Vec3::zeros());
        if let Some(k) = stiffness.as_deref_mut() {
            k.fill(0.0);
        }
        if let Some(c) = damping {
            c.fill(0.0);
        }
        if self.apart(e) {
            return Ok(ConnectorEnergy::default());
        }
        let mut potential = self.side(0, e, force, stiffness.as_deref_mut());
        potential += self.side(1, e, force, stiffness);
        Ok(ConnectorEnergy { potential, ..Default::default() })
    }

    /// Side memory: a point whose side is unknown and that projects inside the other plate takes
    /// its current side; one that does not project inside (or plates apart) forgets it. Neither
    /// changes the potential of this state (`σ̃ = 1` both before and after).
    fn accept(&self, e: &[Vec3]) {
        let apart = self.apart(e);
        for side in 0..2 {
            for (i, sigma) in self.sides[side].iter().enumerate() {
                let current = if apart || !self.active[side][i] {
                    None
                } else {
                    let x = self.points[side].position(i, &e[side * SLOTS..(side + 1) * SLOTS]);
                    self.project(1 - side, e, &x).map(|pr| pr.side())
                };
                match current {
                    None => sigma.store(0, Ordering::Relaxed),
                    Some(s) if sigma.load(Ordering::Relaxed) == 0 => sigma.store(s, Ordering::Relaxed),
                    Some(_) => {}
                }
            }
        }
    }

    fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        force.fill(Vec3::zeros());
        if self.apart(e) {
            return Ok(Some(0.0));
        }
        Ok(Some(self.side(0, e, force, None) + self.side(1, e, force, None)))
    }

    fn contact_gap(&self, e: &[Vec3]) -> Option<f64> {
        self.min_gap(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fd::tangent_errors;
    use ancf_element::ThinPlate;

    const T: f64 = 1.27e-4;

    fn plate(origin: Vec3, gx: Vec3, gy: Vec3, first_gvec: usize) -> PlateSurface {
        let (a, b) = (0.01, 0.01);
        let reference = ThinPlate::affine_reference(a, b, origin, gx, gy);
        PlateSurface {
            slots: std::array::from_fn(|k| SlotRef::plain(first_gvec + k)),
            size: (a, b),
            reference,
            nodes: std::array::from_fn(|k| first_gvec + k),
            facet: first_gvec,
        }
    }

    /// Two 10 mm plates, the upper one shifted by half a plate, slightly tilted and bent, so that
    /// part of the points of each side are within a thickness of the other surface.
    fn case() -> (SelfContact, Vec<Vec3>) {
        let lower = plate(Vec3::zeros(), Vec3::x(), Vec3::y(), 0);
        let upper =
            plate(Vec3::new(0.004, 0.002, 0.8 * T), Vec3::new(1.0, 0.0, 0.004), Vec3::new(0.0, 1.0, -0.003), 12);
        let law = NormalLaw::new(1e9, 0.0, 0.05 * T).unwrap();
        let con = SelfContact::new(&lower, &upper, GaussOrder::G4, T, law).unwrap();
        let mut e: Vec<Vec3> = lower.reference.iter().chain(&upper.reference).copied().collect();
        e[12 + 7].z += 0.002; // bend the upper plate a little (a gradient at node 3)
        (con, e)
    }

    /// The connector's energy terms at rest at `e`.
    fn energy_at(con: &SelfContact, e: &[Vec3]) -> ConnectorEnergy {
        let mut f = vec![Vec3::zeros(); PAIR];
        let out = ConnectorOutput { force: &mut f, stiffness: None, damping: None };
        con.evaluate(e, &vec![Vec3::zeros(); PAIR], 0.0, out).unwrap()
    }

    /// K against central differences of Q (step 1e-11 m, 1e-3 of the smoothing depth).
    #[test]
    fn tangent_matches_finite_differences() {
        let (con, e) = case();
        let energy = energy_at(&con, &e);
        assert!(energy.potential > 0.0, "the case must be in contact");
        let (ek, _) = tangent_errors(&con, &e, &vec![Vec3::zeros(); PAIR], 1e-11, 1e-6);
        assert!(ek < 1e-5, "K error {ek:e}");
    }

    /// The force is −∂V/∂e (central differences of the potential) and pushes the plates apart.
    #[test]
    fn force_is_the_potential_gradient_and_repels() {
        let (con, e) = case();
        let mut f = vec![Vec3::zeros(); PAIR];
        con.conservative(&e, &mut f).unwrap();
        let scale = f.iter().map(|v| v.amax()).fold(0.0, f64::max);
        let h = 1e-11;
        for j in 0..3 * PAIR {
            let (mut ep, mut em) = (e.clone(), e.clone());
            ep[j / 3][j % 3] += h;
            em[j / 3][j % 3] -= h;
            let mut s = vec![Vec3::zeros(); PAIR];
            let vp = con.conservative(&ep, &mut s).unwrap().unwrap();
            let vm = con.conservative(&em, &mut s).unwrap().unwrap();
            let numeric = -(vp - vm) / (2.0 * h);
            assert!((numeric - f[j / 3][j % 3]).abs() < 1e-5 * scale, "dof {j}: {numeric:e} vs {:e}", f[j / 3][j % 3]);
        }
        let lower: f64 = (0..4).map(|n| f[3 * n].z).sum();
        let upper: f64 = (0..4).map(|n| f[12 + 3 * n].z).sum();
        assert!(lower < 0.0 && upper > 0.0, "lower {lower:e}, upper {upper:e}");
    }

    /// Far apart, the box test answers and nothing acts.
    #[test]
    fn apart_plates_do_not_interact() {
        let (con, mut e) = case();
        for x in &mut e[12..].iter_mut().step_by(3) {
            x.z += 0.01;
        }
        assert!(con.apart(&e));
        let energy = energy_at(&con, &e);
        assert_eq!(energy, ConnectorEnergy::default());
    }

    /// Accepting a state remembers sides but leaves its potential as it was.
    #[test]
    fn accepting_a_state_leaves_its_potential_unchanged() {
        let (con, e) = case();
        let before = energy_at(&con, &e);
        con.accept(&e);
        assert!(con.sides[1].iter().any(|s| s.load(Ordering::Relaxed) == 1), "upper points above the lower plate");
        assert_eq!(energy_at(&con, &e), before);
    }

    /// The upper plate moved through the lower one within one step (0.8 t above → 0.8 t below):
    /// with the side remembered at the accepted state above, the contact pushes it back up (the
    /// unsigned gap of a fresh connector pushes it on down), and the tangent of the crossed state
    /// is exact.
    #[test]
    fn a_point_that_crossed_is_pushed_back_and_the_tangent_is_exact() {
        let (con, e) = case();
        con.accept(&e);
        let mut crossed = e.clone();
        for x in crossed[12..].iter_mut().step_by(3) {
            x.z -= 1.6 * T;
        }
        let upper_lift = |con: &SelfContact| {
            let mut f = vec![Vec3::zeros(); PAIR];
            con.conservative(&crossed, &mut f).unwrap();
            (0..4).map(|n| f[12 + 3 * n].z).sum::<f64>()
        };
        assert!(upper_lift(&con) > 0.0, "remembered side: pushed back up");
        let (fresh, _) = case();
        assert!(upper_lift(&fresh) < 0.0, "no memory: pushed on through");
        assert!(con.min_gap(&crossed).unwrap() < -T, "a crossed point's gap is below −t");
        // Step 1e-10 m = 1.6e-5 δ (truncation ~ 1e-10); the crossed state's force is ~10× that of
        // `case`, so a smaller step is roundoff-bound (1e-11: 9e-5).
        let (ek, _) = tangent_errors(&con, &crossed, &vec![Vec3::zeros(); PAIR], 1e-10, 1e-6);
        assert!(ek < 1e-5, "K error {ek:e}");
    }

    /// Two plates across a crease (sharing an edge) closed to 4.4° short of flat: without the
    /// exclusion the points by the crease penetrate; with the default radius (half the 10 mm edge
    /// ≥ 10 t: 10 t = 1.27 mm, one Gauss row of each plate, 0.69 mm from the crease) they are left
    /// out and the first row that takes part (3.3 mm) is 2 t clear.
    #[test]
    fn the_crease_neighbourhood_is_excluded() {
        let a = plate(Vec3::zeros(), Vec3::x(), Vec3::y(), 0);
        let mut b = plate(Vec3::zeros(), -Vec3::x(), Vec3::y(), 12);
        b.nodes = [0, 20, 21, 3];
        let eps = 2.0 * T / 0.0033;
        let law = NormalLaw::new(1e9, 0.0, 0.05 * T).unwrap();
        let folded =
            ThinPlate::affine_reference(0.01, 0.01, Vec3::zeros(), Vec3::new(eps.cos(), 0.0, eps.sin()), Vec3::y());
        let e: Vec<Vec3> = a.reference.iter().chain(&folded).copied().collect();
        let all = SelfContact::new(&a, &b, GaussOrder::G4, T, law).unwrap();
        assert!(energy_at(&all, &e).potential > 0.0);
        let radius = crate::sheet::default_exclusion_radius(T, a.size, b.size);
        approx::assert_relative_eq!(radius, 10.0 * T, max_relative = 1e-12);
        let excluded = SelfContact::new(&a, &b, GaussOrder::G4, T, law).unwrap().excluding(radius);
        assert_eq!(excluded.active_points(), [12, 12]);
        assert_eq!(energy_at(&excluded, &e).potential, 0.0);
        let gap = excluded.min_gap(&e).unwrap();
        assert!(gap > 0.9 * T && gap < 1.1 * T, "gap {:.3} t", gap / T);
    }
}
