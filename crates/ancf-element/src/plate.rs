//! The gradient-deficient ANCF thin plate (seed Eqs. 1–9), in the corrected material-frame form of
//! design note §4.3.
//!
//! Everything that depends only on the stress-free reference `e_o` is computed once per Gauss point
//! in [`ThinPlate::new`]: shape-function derivatives, the map `P = T⁻¹` from straight coordinates to
//! an orthonormal material frame (this *is* `J_o⁻¹` restricted to the tangent plane), the
//! volume weight `w_g · |J_o| · t`, and the reference curvature. Evaluation then needs only dot and
//! cross products of current vectors, so the energy is objective and zero for any reference shape.
//!
//! Where things are: `gauss_point` holds the per-Gauss-point reference data (including the 5×12
//! matrix `A_g` with `u = (r_x, r_y, ρ₁, ρ₂, ρ₃) = (A_g ⊗ I₃) e`) and one point's kinematics;
//! `block` the `A_g` of four points interleaved, for the products `u = (A_g ⊗ I₃) e` and
//! `F = Σ_g (A_g ⊗ I₃)ᵀ g`; `lanes` the kinematics, section law and `∂W/∂u` of four points at once;
//! `hessian` the Hessian `H_g` of the Gauss-point energy density in `u`; `tangent` the assembly
//! `K = Σ_g W_g (A_g ⊗ I₃)ᵀ H_g (A_g ⊗ I₃)`; this file the section law, the element, and the energy
//! and internal force (Eqs. 6, 9).

mod block;
mod gauss_point;
mod hessian;
mod lanes;
mod tangent;

use crate::quadrature::GaussOrder;
use crate::shape::{ShapeValues, SLOTS};
use crate::{ElasticEnergy, Element, ElementError, SlotKind, Vec3};
use block::{sum_lanes, GaussBlock, LANES};
use gauss_point::{dot12, GaussPoint, U_ROWS};
use hessian::density_hessian;
use lanes::{half_dot, lane3, section_law, BlockState};
use nalgebra::Matrix3;
use tangent::TangentAccumulator;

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

/// One ANCF thin-plate element: straight size `a × b`, stress-free reference `e_o`.
#[derive(Clone, Debug)]
pub struct ThinPlate {
    a: f64,
    b: f64,
    section: PlateSection,
    settings: PlateSettings,
    reference: [Vec3; SLOTS],
    gauss: Vec<GaussPoint>,
    /// The `A_g` of `gauss` interleaved by blocks of [`LANES`] points.
    blocks: Vec<GaussBlock>,
    membrane_matrix: Matrix3<f64>,
    bending_matrix: Matrix3<f64>,
    /// Scalar consistent mass `ρ ∫ s_k s_l dV_o` (Eq. 5).
    mass: [[f64; SLOTS]; SLOTS],
    reference_area: f64,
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
        for point in settings.quadrature.square() {
            gauss.push(GaussPoint::new(point, (a, b, t), reference)?);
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
            blocks: GaussBlock::blocks(&gauss),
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

    /// Energy, and optionally its gradient and Hessian, for the given terms. `force` (12 slots) and
    /// `tangent` (36×36 row-major) are overwritten when given. Allocates nothing. On x86-64 CPUs
    /// with AVX the same code runs with 4-wide vectors, chosen at run time.
    pub fn evaluate(
        &self,
        e: &[Vec3],
        terms: PlateTerms,
        force: Option<&mut [Vec3]>,
        tangent: Option<&mut [f64]>,
    ) -> ElasticEnergy {
        debug_assert!(e.len() == SLOTS);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above).
            return unsafe { self.evaluate_avx(e, terms, force, tangent) };
        }
        self.evaluate_any(e, terms, force, tangent)
    }

    /// [`Self::evaluate`] compiled for 4-wide vectors (the same IEEE operations in the same order:
    /// no FMA, no reassociation).
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn evaluate_avx(
        &self,
        e: &[Vec3],
        terms: PlateTerms,
        force: Option<&mut [Vec3]>,
        tangent: Option<&mut [f64]>,
    ) -> ElasticEnergy {
        self.evaluate_any(e, terms, force, tangent)
    }

    /// Energy (Eq. 6), force (Eq. 9) and tangent, block of Gauss points by block: `u` of the block
    /// in one product, kinematics, section law and `∂W/∂u` lane-wise (`plate::lanes`), the force
    /// back-projected in one product.
    #[inline(always)]
    fn evaluate_any(
        &self,
        e: &[Vec3],
        terms: PlateTerms,
        force: Option<&mut [Vec3]>,
        tangent: Option<&mut [f64]>,
    ) -> ElasticEnergy {
        let mut stiffness = tangent.is_some().then(TangentAccumulator::new);
        let mut slot_forces = force.is_some().then_some([[[0.0; LANES]; 3]; SLOTS]);
        let (ee, ek) = (&self.membrane_matrix, &self.bending_matrix);
        let (mut membrane, mut bending) = ([0.0; LANES], [0.0; LANES]);
        let mut u = [[[0.0; LANES]; 3]; U_ROWS];
        for block in &self.blocks {
            block.project(e, &mut u);
            let st = BlockState::new(block, &u, terms.bending);
            let sig = section_law(ee, &st.strain); // 2nd Piola–Kirchhoff stress (per volume)
            let mu = section_law(ek, &st.curvature); // moment per volume
            let (wm, wb) = (half_dot(&st.strain, &sig), half_dot(&st.curvature, &mu));
            for l in 0..LANES {
                membrane[l] += block.weight[l] * wm[l];
                bending[l] += block.weight[l] * wb[l];
            }
            if let Some(fl) = slot_forces.as_mut() {
                block.back_project(&st.gradient(block, &sig, &mu, terms), fl);
            }
            if let Some(acc) = stiffness.as_mut() {
                for l in 0..block.len {
                    let gp = &self.gauss[block.first + l];
                    let (sig, mu) = (lane3(&sig, l), lane3(&mu, l));
                    acc.add(&gp.a, &density_hessian(gp, &st.point(l), (&sig, &mu), (ee, ek), terms));
                }
            }
        }
        if let (Some(fl), Some(f)) = (slot_forces, force) {
            sum_lanes(&fl, f);
        }
        if let (Some(acc), Some(kt)) = (stiffness, tangent) {
            acc.write(kt);
        }
        let sum = |x: [f64; LANES]| x.iter().sum();
        ElasticEnergy {
            membrane: if terms.membrane { sum(membrane) } else { 0.0 },
            bending: if terms.bending { sum(bending) } else { 0.0 },
        }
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
