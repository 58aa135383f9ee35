//! The gradient-deficient ANCF thin plate (seed Eqs. 1–9), in the corrected material-frame form of
//! design note §4.3.
//!
//! Everything that depends only on the stress-free reference `e_o` is computed once per Gauss point
//! in [`ThinPlate::new`]: shape-function derivatives, the map `P = T⁻¹` from straight coordinates to
//! an orthonormal material frame (this *is* `J_o⁻¹` restricted to the tangent plane), the
//! volume weight `w_g · |J_o| · t`, and the reference curvature. Evaluation then needs only dot and
//! cross products of current vectors, so the energy is objective and zero for any reference shape.

use crate::quadrature::GaussOrder;
use crate::shape::{ShapeValues, SLOTS};
use crate::{ElasticEnergy, Element, ElementError, SlotKind, Vec3};
use nalgebra::Matrix3;

/// Number of scalar DOF of one plate (12 slots × 3).
pub const PLATE_DOF: usize = 3 * SLOTS;

/// Isotropic, linear-elastic plane-stress section (seed Eq. 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSection {
    /// Young's modulus `E` [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio `ν`.
    pub poisson_ratio: f64,
    /// Thickness `t` [m].
    pub thickness: f64,
    /// Mass density `ρ` [kg/m³].
    pub density: f64,
}

impl PlateSection {
    /// Validated section: `E > 0`, `−1 < ν < ½`, `t > 0`, `ρ ≥ 0`, all finite.
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, thickness: f64, density: f64) -> Result<Self, ElementError> {
        let bad = |name, value, reason| Err(ElementError::InvalidParameter { name, value, reason });
        if !(youngs_modulus.is_finite() && youngs_modulus > 0.0) {
            return bad("youngs_modulus", youngs_modulus, "must be finite and positive");
        }
        if !(poisson_ratio.is_finite() && poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return bad("poisson_ratio", poisson_ratio, "must lie in (-1, 0.5)");
        }
        if !(thickness.is_finite() && thickness > 0.0) {
            return bad("thickness", thickness, "must be finite and positive");
        }
        if !(density.is_finite() && density >= 0.0) {
            return bad("density", density, "must be finite and non-negative");
        }
        Ok(PlateSection { youngs_modulus, poisson_ratio, thickness, density })
    }

    /// Plane-stress matrix `E_e` of Eq. 7 acting on Voigt `[ε₁₁, ε₂₂, 2ε₁₂]`.
    pub fn membrane_matrix(&self) -> Matrix3<f64> {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        let c = e / (1.0 - nu * nu);
        Matrix3::new(c, c * nu, 0.0, c * nu, c, 0.0, 0.0, 0.0, c * (1.0 - nu) / 2.0)
    }

    /// Bending matrix `E_κ = t²/12 · E_e` (Eq. 7), per unit volume like `E_e`.
    pub fn bending_matrix(&self) -> Matrix3<f64> {
        self.membrane_matrix() * (self.thickness * self.thickness / 12.0)
    }

    /// Flexural rigidity `D = E t³ / (12 (1 − ν²))`.
    pub fn flexural_rigidity(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * self.thickness.powi(3) / (12.0 * (1.0 - nu * nu))
    }
}

/// Which parts of the elastic energy an element evaluates. A scene may switch one off; a part that
/// is off is never computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlateTerms {
    /// Membrane (Green–Lagrange strain) energy.
    pub membrane: bool,
    /// Bending (curvature) energy.
    pub bending: bool,
}

impl Default for PlateTerms {
    fn default() -> Self {
        PlateTerms { membrane: true, bending: true }
    }
}

/// Construction settings of a [`ThinPlate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PlateSettings {
    /// Energy parts evaluated.
    pub terms: PlateTerms,
    /// Gauss rule for membrane and bending (one set of Gauss-point kinematics serves both).
    /// Default 4×4: it integrates the linearised membrane (degree 6 per direction) and bending
    /// (degree 4) stiffness exactly and has exactly the 6 rigid-body zero-energy modes; 3×3 is
    /// ~1.8× cheaper but under-integrates the membrane; 5×5 (1.6× the cost) cuts the quadrature
    /// error of strongly nonlinear states from 1e-3 to 1e-5. 2×2 has 9 spurious modes: never use it
    /// for dynamics (it is accepted only so that tests can show the defect).
    pub quadrature: GaussOrder,
}

/// Reference data of one Gauss point (design note §4.3, Appendix B).
#[derive(Clone, Debug)]
struct GaussPoint {
    /// `w_g · a · b · |J_o| · t`: reference volume represented by the point.
    weight: f64,
    sx: [f64; SLOTS],
    sy: [f64; SLOTS],
    /// Material-frame first derivatives `d₁ = P₁₁ s_x`, `d₂ = P₁₂ s_x + P₂₂ s_y`.
    d1: [f64; SLOTS],
    d2: [f64; SLOTS],
    /// Material-frame curvature operators (Voigt rows K₁₁, K₂₂, 2K₁₂ of `Pᵀ b P`).
    chi: [[f64; SLOTS]; 3],
    /// Reference curvature `κ_o` (zero for flat facets).
    reference_curvature: [f64; 3],
}

/// One ANCF thin-plate element: straight size `a × b`, stress-free reference `e_o`.
#[derive(Clone, Debug)]
pub struct ThinPlate {
    a: f64,
    b: f64,
    section: PlateSection,
    settings: PlateSettings,
    reference: [Vec3; SLOTS],
    gauss: Vec<GaussPoint>,
    membrane_matrix: Matrix3<f64>,
    bending_matrix: Matrix3<f64>,
    /// Scalar consistent mass `ρ ∫ s_k s_l dV_o` (Eq. 5).
    mass: [[f64; SLOTS]; SLOTS],
    reference_area: f64,
}

/// Per-Gauss-point current kinematics shared by energy, force and tangent.
struct PointState {
    f1: Vec3,
    f2: Vec3,
    strain: [f64; 3],
    rx: Vec3,
    ry: Vec3,
    normal_norm: f64,
    unit_normal: Vec3,
    rho: [Vec3; 3],
    curvature: [f64; 3],
}

fn dot12(c: &[f64; SLOTS], e: &[Vec3]) -> Vec3 {
    let mut v = Vec3::zeros();
    for k in 0..SLOTS {
        v += c[k] * e[k];
    }
    v
}

impl ThinPlate {
    /// Build an element from its straight size `a × b` and its stress-free reference nodal
    /// coordinates `e_o` (12 slots: `r¹, r¹_x, r¹_y, r², …`). The reference may be tilted, skewed or
    /// curved; it must have non-zero area at every Gauss point.
    pub fn new(
        a: f64,
        b: f64,
        reference: &[Vec3; SLOTS],
        section: PlateSection,
        settings: PlateSettings,
    ) -> Result<Self, ElementError> {
        for (name, v) in [("a", a), ("b", b)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ElementError::InvalidParameter {
                    name,
                    value: v,
                    reason: "element size must be finite and positive",
                });
            }
        }
        if reference.iter().any(|v| !v.iter().all(|c| c.is_finite())) {
            return Err(ElementError::DegenerateReference("non-finite reference coordinate".into()));
        }
        let section =
            PlateSection::new(section.youngs_modulus, section.poisson_ratio, section.thickness, section.density)?;
        let t = section.thickness;
        let mut gauss = Vec::with_capacity(settings.quadrature.points().pow(2));
        for (xi, eta, w) in settings.quadrature.square() {
            let sv = ShapeValues::at(xi, eta, a, b);
            // J_o columns: reference gradients X_x, X_y; |J_o| = |X_x × X_y|.
            let xx = dot12(&sv.sx, reference);
            let xy = dot12(&sv.sy, reference);
            let n = xx.cross(&xy);
            let j0 = n.norm();
            let scale = xx.norm() * xy.norm();
            if !(j0 > 1e-10 * scale && scale > 0.0 && j0.is_finite()) {
                return Err(ElementError::DegenerateReference(format!(
                    "zero reference area at local point ({xi:.3}, {eta:.3}): |X_x × X_y| = {j0:e}"
                )));
            }
            let nh = n / j0;
            // Orthonormal material frame: a1 along X_x, a2 = N̂ × a1; [X_x X_y] = [a1 a2] T.
            let a1 = xx / xx.norm();
            let a2 = nh.cross(&a1);
            let (t11, t12, t22) = (a1.dot(&xx), a1.dot(&xy), a2.dot(&xy));
            // P = T⁻¹ (upper triangular): the seed's J_o⁻¹ (Eq. 4, corrected) in the local basis.
            let (p11, p12, p22) = (1.0 / t11, -t12 / (t11 * t22), 1.0 / t22);
            let mut gp = GaussPoint {
                weight: w * a * b * j0 * t,
                sx: sv.sx,
                sy: sv.sy,
                d1: [0.0; SLOTS],
                d2: [0.0; SLOTS],
                chi: [[0.0; SLOTS]; 3],
                reference_curvature: [0.0; 3],
            };
            for k in 0..SLOTS {
                gp.d1[k] = p11 * sv.sx[k];
                gp.d2[k] = p12 * sv.sx[k] + p22 * sv.sy[k];
                // κ_loc = Pᵀ b P in Voigt form (corrected Eq. 8).
                gp.chi[0][k] = p11 * p11 * sv.sxx[k];
                gp.chi[1][k] = p12 * p12 * sv.sxx[k] + 2.0 * p12 * p22 * sv.sxy[k] + p22 * p22 * sv.syy[k];
                gp.chi[2][k] = 2.0 * p11 * p12 * sv.sxx[k] + 2.0 * p11 * p22 * sv.sxy[k];
            }
            for i in 0..3 {
                gp.reference_curvature[i] = dot12(&gp.chi[i], reference).dot(&nh);
            }
            gauss.push(gp);
        }
        // Mass (Eq. 5): s_k s_l has degree ≤ 6 per direction, so 4×4 Gauss is exact for any
        // parallelogram reference (constant |J_o|); a finer element rule is used if requested.
        let mass_rule = if settings.quadrature.points() >= 4 { settings.quadrature } else { GaussOrder::G4 };
        let mut mass = [[0.0; SLOTS]; SLOTS];
        let mut reference_area = 0.0;
        for (xi, eta, w) in mass_rule.square() {
            let sv = ShapeValues::at(xi, eta, a, b);
            let j0 = dot12(&sv.sx, reference).cross(&dot12(&sv.sy, reference)).norm();
            let dv = w * a * b * j0;
            reference_area += dv;
            for k in 0..SLOTS {
                for l in 0..SLOTS {
                    mass[k][l] += section.density * t * dv * sv.s[k] * sv.s[l];
                }
            }
        }
        Ok(ThinPlate {
            a,
            b,
            section,
            settings,
            reference: *reference,
            gauss,
            membrane_matrix: section.membrane_matrix(),
            bending_matrix: section.bending_matrix(),
            mass,
            reference_area,
        })
    }

    /// Reference coordinates of a flat `a × b` rectangle in the XY plane with node 1 at the origin,
    /// `X_x = e₁`, `X_y = e₂` (reference = straight configuration).
    pub fn flat_reference(a: f64, b: f64) -> [Vec3; SLOTS] {
        Self::affine_reference(a, b, Vec3::zeros(), Vec3::x(), Vec3::y())
    }

    /// Reference coordinates of the affine map `X(x, y) = origin + x·x_gradient + y·y_gradient`
    /// (a rectangle or parallelogram, anywhere and in any orientation in space).
    pub fn affine_reference(a: f64, b: f64, origin: Vec3, x_gradient: Vec3, y_gradient: Vec3) -> [Vec3; SLOTS] {
        let corners =
            [origin, origin + a * x_gradient, origin + a * x_gradient + b * y_gradient, origin + b * y_gradient];
        let mut e = [Vec3::zeros(); SLOTS];
        for (n, c) in corners.iter().enumerate() {
            e[3 * n] = *c;
            e[3 * n + 1] = x_gradient;
            e[3 * n + 2] = y_gradient;
        }
        e
    }

    /// Straight size `a`.
    pub fn a(&self) -> f64 {
        self.a
    }
    /// Straight size `b`.
    pub fn b(&self) -> f64 {
        self.b
    }
    /// Section law.
    pub fn section(&self) -> &PlateSection {
        &self.section
    }
    /// Construction settings.
    pub fn settings(&self) -> &PlateSettings {
        &self.settings
    }
    /// Stress-free reference coordinates `e_o`.
    pub fn reference(&self) -> &[Vec3; SLOTS] {
        &self.reference
    }
    /// Area of the reference mid-surface.
    pub fn reference_area(&self) -> f64 {
        self.reference_area
    }
    /// Number of Gauss points used for energy, force and tangent.
    pub fn gauss_point_count(&self) -> usize {
        self.gauss.len()
    }

    fn point_state(gp: &GaussPoint, e: &[Vec3], bending: bool) -> PointState {
        let f1 = dot12(&gp.d1, e);
        let f2 = dot12(&gp.d2, e);
        // Green–Lagrange strain in the material frame (Eq. 4, corrected): ε = ½(FᵀF − I), F = [r_x r_y] P.
        let strain = [0.5 * (f1.dot(&f1) - 1.0), 0.5 * (f2.dot(&f2) - 1.0), f1.dot(&f2)];
        let mut s = PointState {
            f1,
            f2,
            strain,
            rx: Vec3::zeros(),
            ry: Vec3::zeros(),
            normal_norm: 1.0,
            unit_normal: Vec3::z(),
            rho: [Vec3::zeros(); 3],
            curvature: [0.0; 3],
        };
        if bending {
            s.rx = dot12(&gp.sx, e);
            s.ry = dot12(&gp.sy, e);
            let n = s.rx.cross(&s.ry);
            s.normal_norm = n.norm();
            s.unit_normal = n / s.normal_norm;
            for i in 0..3 {
                s.rho[i] = dot12(&gp.chi[i], e);
                // κ = change of the second fundamental form in the material frame (Eq. 8, corrected).
                s.curvature[i] = s.rho[i].dot(&s.unit_normal) - gp.reference_curvature[i];
            }
        }
        s
    }

    /// Energy, and optionally its gradient and Hessian, for the given terms. `force` (12 slots) and
    /// `tangent` (36×36 row-major) are overwritten when given. Allocates nothing.
    pub fn evaluate(
        &self,
        e: &[Vec3],
        terms: PlateTerms,
        mut force: Option<&mut [Vec3]>,
        mut tangent: Option<&mut [f64]>,
    ) -> ElasticEnergy {
        debug_assert!(e.len() == SLOTS);
        if let Some(f) = force.as_deref_mut() {
            f[..SLOTS].iter_mut().for_each(|v| *v = Vec3::zeros());
        }
        if let Some(k) = tangent.as_deref_mut() {
            k[..PLATE_DOF * PLATE_DOF].iter_mut().for_each(|v| *v = 0.0);
        }
        let (ee, ek) = (&self.membrane_matrix, &self.bending_matrix);
        let mut energy = ElasticEnergy::default();
        for gp in &self.gauss {
            let w = gp.weight;
            let st = Self::point_state(gp, e, terms.bending);
            let eps = nalgebra::Vector3::from(st.strain);
            let sig = ee * eps; // 2nd Piola–Kirchhoff stress (per volume)
            let kap = nalgebra::Vector3::from(st.curvature);
            let mu = ek * kap; // moment per volume
                               // Eq. 6 in material-frame Voigt form.
            if terms.membrane {
                energy.membrane += 0.5 * w * eps.dot(&sig);
            }
            if terms.bending {
                energy.bending += 0.5 * w * kap.dot(&mu);
            }
            if force.is_none() && tangent.is_none() {
                continue;
            }
            let nh = st.unit_normal;
            let inv_nn = 1.0 / st.normal_norm;
            // w_i = (I − n̂n̂ᵀ) ρ_i / |n| (design note §4.5)
            let wv = |v: &Vec3| (v - nh * v.dot(&nh)) * inv_nn;
            let rho_mu = st.rho[0] * mu[0] + st.rho[1] * mu[1] + st.rho[2] * mu[2];
            let w_mu = wv(&rho_mu);
            let chi_mu = |k: usize| mu[0] * gp.chi[0][k] + mu[1] * gp.chi[1][k] + mu[2] * gp.chi[2][k];
            if let Some(f) = force.as_deref_mut() {
                let ry_w = st.ry.cross(&w_mu);
                let w_rx = w_mu.cross(&st.rx);
                for k in 0..SLOTS {
                    let mut fk = Vec3::zeros();
                    if terms.membrane {
                        fk += (sig[0] * gp.d1[k] + sig[2] * gp.d2[k]) * st.f1
                            + (sig[2] * gp.d1[k] + sig[1] * gp.d2[k]) * st.f2;
                    }
                    if terms.bending {
                        fk += chi_mu(k) * nh + gp.sx[k] * ry_w + gp.sy[k] * w_rx;
                    }
                    f[k] += w * fk;
                }
            }
            let Some(kt) = tangent.as_deref_mut() else { continue };
            // Strain variations ∂ε_i/∂E_k (rows 0..3) and ∂κ_i/∂E_k (rows 3..6), and D·B.
            let mut bvec = [[Vec3::zeros(); 6]; SLOTS];
            let mut dbvec = [[Vec3::zeros(); 6]; SLOTS];
            let w_i = [wv(&st.rho[0]), wv(&st.rho[1]), wv(&st.rho[2])];
            let p_i = [st.ry.cross(&w_i[0]), st.ry.cross(&w_i[1]), st.ry.cross(&w_i[2])];
            let q_i = [w_i[0].cross(&st.rx), w_i[1].cross(&st.rx), w_i[2].cross(&st.rx)];
            for k in 0..SLOTS {
                let bk = &mut bvec[k];
                if terms.membrane {
                    bk[0] = gp.d1[k] * st.f1;
                    bk[1] = gp.d2[k] * st.f2;
                    bk[2] = gp.d1[k] * st.f2 + gp.d2[k] * st.f1;
                }
                if terms.bending {
                    for i in 0..3 {
                        bk[3 + i] = gp.chi[i][k] * nh + gp.sx[k] * p_i[i] + gp.sy[k] * q_i[i];
                    }
                }
                for i in 0..3 {
                    dbvec[k][i] = ee[(i, 0)] * bk[0] + ee[(i, 1)] * bk[1] + ee[(i, 2)] * bk[2];
                    dbvec[k][3 + i] = ek[(i, 0)] * bk[3] + ek[(i, 1)] * bk[4] + ek[(i, 2)] * bk[5];
                }
            }
            // Geometric-stiffness ingredients (bending part contracted with the moments).
            let mut hxx = Matrix3::zeros();
            let mut hxy = Matrix3::zeros();
            let mut hyy = Matrix3::zeros();
            let mut nx = Matrix3::zeros();
            let mut ny = Matrix3::zeros();
            let mut skew_w = Matrix3::zeros();
            if terms.bending {
                let pi = (Matrix3::identity() - nh * nh.transpose()) * inv_nn;
                let ax = -st.ry.cross_matrix(); // ∂n/∂r_x
                let ay = st.rx.cross_matrix(); // ∂n/∂r_y
                nx = pi * ax;
                ny = pi * ay;
                let rn = rho_mu.dot(&nh);
                let hn = (-rho_mu * nh.transpose()
                    - nh * rho_mu.transpose()
                    - rn * (Matrix3::identity() - 3.0 * nh * nh.transpose()))
                    * (inv_nn * inv_nn);
                hxx = ax.transpose() * hn * ax;
                hxy = ax.transpose() * hn * ay;
                hyy = ay.transpose() * hn * ay;
                skew_w = w_mu.cross_matrix();
            }
            for k in 0..SLOTS {
                let ck = chi_mu(k);
                let nk = gp.sx[k] * nx + gp.sy[k] * ny;
                for l in k..SLOTS {
                    let mut blk = Matrix3::zeros();
                    let rows = if terms.membrane { 0 } else { 3 }..if terms.bending { 6 } else { 3 };
                    for i in rows {
                        blk += bvec[k][i] * dbvec[l][i].transpose();
                    }
                    if terms.membrane {
                        let g = sig[0] * gp.d1[k] * gp.d1[l]
                            + sig[1] * gp.d2[k] * gp.d2[l]
                            + sig[2] * (gp.d1[k] * gp.d2[l] + gp.d2[k] * gp.d1[l]);
                        blk[(0, 0)] += g;
                        blk[(1, 1)] += g;
                        blk[(2, 2)] += g;
                    }
                    if terms.bending {
                        let cl = chi_mu(l);
                        let nl = gp.sx[l] * nx + gp.sy[l] * ny;
                        let (sxk, syk, sxl, syl) = (gp.sx[k], gp.sy[k], gp.sx[l], gp.sy[l]);
                        blk += ck * nl + cl * nk.transpose();
                        blk +=
                            (sxk * sxl) * hxx + (sxk * syl) * hxy + (syk * sxl) * hxy.transpose() + (syk * syl) * hyy;
                        blk -= (sxk * syl - syk * sxl) * skew_w;
                    }
                    for c in 0..3 {
                        for d in 0..3 {
                            kt[(3 * k + c) * PLATE_DOF + 3 * l + d] += w * blk[(c, d)];
                        }
                    }
                }
            }
        }
        if let Some(kt) = tangent {
            // Mirror the upper block triangle: block (l, k) = block (k, l)ᵀ.
            for k in 0..SLOTS {
                for l in (k + 1)..SLOTS {
                    for c in 0..3 {
                        for d in 0..3 {
                            kt[(3 * l + d) * PLATE_DOF + 3 * k + c] = kt[(3 * k + c) * PLATE_DOF + 3 * l + d];
                        }
                    }
                }
            }
        }
        energy
    }
}

impl Element for ThinPlate {
    fn slot_count(&self) -> usize {
        SLOTS
    }

    fn slot_kind(&self, slot: usize) -> SlotKind {
        let node = slot / 3;
        match slot % 3 {
            0 => SlotKind::Position { node },
            d => SlotKind::Gradient { node, direction: d - 1 },
        }
    }

    fn mass_matrix(&self, m: &mut [f64]) {
        for k in 0..SLOTS {
            m[k * SLOTS..(k + 1) * SLOTS].copy_from_slice(&self.mass[k]);
        }
    }

    fn energy(&self, e: &[Vec3]) -> ElasticEnergy {
        self.evaluate(e, self.settings.terms, None, None)
    }

    fn internal_force(&self, e: &[Vec3], force: &mut [Vec3]) {
        self.evaluate(e, self.settings.terms, Some(force), None);
    }

    fn internal_force_and_tangent(&self, e: &[Vec3], force: &mut [Vec3], tangent: &mut [f64]) {
        self.evaluate(e, self.settings.terms, Some(force), Some(tangent));
    }

    fn position(&self, e: &[Vec3], local: [f64; 2]) -> Vec3 {
        dot12(&ShapeValues::at(local[0], local[1], self.a, self.b).s, e)
    }

    fn body_force_weights(&self, weights: &mut [f64]) {
        for k in 0..SLOTS {
            weights[k] = (0..4).map(|n| self.mass[k][3 * n]).sum();
        }
    }
}

#[cfg(test)]
mod tests;
