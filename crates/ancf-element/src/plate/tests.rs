//! Element tests. Units: N, mm, s, t (tonne) as in the design note's test plan, PET unless stated.
use super::*;
use crate::finite_difference_tangent;
use approx::assert_relative_eq;
use nalgebra::{DMatrix, Rotation3, Unit};

mod reference;

fn pet() -> PlateSection {
    PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).unwrap()
}

fn settings(n: usize) -> PlateSettings {
    PlateSettings { terms: PlateTerms::default(), quadrature: GaussOrder::new(n).unwrap() }
}

/// Deterministic splitmix64 generator for reproducible "random" states.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 // uniform in [-1, 1)
    }
    fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
    fn rotation(&mut self) -> Matrix3<f64> {
        let axis = Unit::new_normalize(self.vec() + Vec3::new(0.1, 0.0, 0.0));
        *Rotation3::from_axis_angle(&axis, 3.0 * self.next()).matrix()
    }
}

fn map_all(e: &[Vec3; SLOTS], q: &Matrix3<f64>, c: Vec3) -> [Vec3; SLOTS] {
    let mut out = [Vec3::zeros(); SLOTS];
    for k in 0..SLOTS {
        out[k] = q * e[k] + if k % 3 == 0 { c } else { Vec3::zeros() };
    }
    out
}

/// Apply a deformation φ with Jacobian Fφ to an affine reference: r = φ(X), r_α = Fφ X_α.
fn deform(e: &[Vec3; SLOTS], phi: impl Fn(Vec3) -> (Vec3, Matrix3<f64>)) -> [Vec3; SLOTS] {
    let mut out = [Vec3::zeros(); SLOTS];
    for n in 0..4 {
        let (r, f) = phi(e[3 * n]);
        out[3 * n] = r;
        out[3 * n + 1] = f * e[3 * n + 1];
        out[3 * n + 2] = f * e[3 * n + 2];
    }
    out
}

fn parallelogram_axes(gamma_deg: f64) -> (Vec3, Vec3) {
    let g = gamma_deg.to_radians();
    (Vec3::x(), Vec3::new(g.cos(), g.sin(), 0.0))
}

/// A curved, 70°-skewed reference: X = x d1 + y d2 + (0.02 x y + 0.01 x²) e3 (design note T7).
fn curved_skew_reference(a: f64, b: f64) -> [Vec3; SLOTS] {
    let (d1, d2) = parallelogram_axes(70.0);
    let (c, q) = (0.02, 0.01);
    let mut e = [Vec3::zeros(); SLOTS];
    for (n, p) in crate::shape::NODE_LOCAL.iter().enumerate() {
        let (x, y) = (p[0] * a, p[1] * b);
        e[3 * n] = x * d1 + y * d2 + (c * x * y + q * x * x) * Vec3::z();
        e[3 * n + 1] = d1 + (c * y + 2.0 * q * x) * Vec3::z();
        e[3 * n + 2] = d2 + c * x * Vec3::z();
    }
    e
}

fn random_deformed(reference: &[Vec3; SLOTS], rng: &mut Rng, amplitude: f64, size: f64) -> [Vec3; SLOTS] {
    let q = rng.rotation();
    let mut e = map_all(reference, &q, 3.0 * rng.vec());
    for k in 0..SLOTS {
        let s = if k % 3 == 0 { size } else { 1.0 };
        e[k] += amplitude * s * rng.vec();
    }
    e
}

fn max_abs(v: &[Vec3]) -> f64 {
    v.iter().map(|x| x.amax()).fold(0.0, f64::max)
}

/// Force scale of a unit strain: the force of a 1 % stretch divided by 0.01.
fn force_scale(plate: &ThinPlate) -> f64 {
    let e = deform(plate.reference(), |x| (x * 1.01, Matrix3::identity() * 1.01));
    let mut f = [Vec3::zeros(); SLOTS];
    plate.internal_force(&e, &mut f);
    max_abs(&f) / 0.01
}

fn references() -> Vec<(&'static str, f64, f64, [Vec3; SLOTS])> {
    let (d1, d2) = parallelogram_axes(60.0);
    let tilt = *Rotation3::from_axis_angle(&Vector3Ext::x_axis(), 50f64.to_radians()).matrix();
    let vertical = *Rotation3::from_axis_angle(&Vector3Ext::x_axis(), 90f64.to_radians()).matrix();
    let para = ThinPlate::affine_reference(10.0, 5.0, Vec3::new(1.0, 2.0, 3.0), d1, d2);
    vec![
        ("rectangle", 10.0, 5.0, ThinPlate::flat_reference(10.0, 5.0)),
        ("parallelogram 60°", 10.0, 5.0, para),
        ("parallelogram tilted 50°", 10.0, 5.0, map_all(&para, &tilt, Vec3::zeros())),
        ("parallelogram vertical", 10.0, 5.0, map_all(&para, &vertical, Vec3::zeros())),
        ("curved 70° skew", 10.0, 5.0, curved_skew_reference(10.0, 5.0)),
    ]
}
type Vector3Ext = nalgebra::Vector3<f64>;

#[test]
fn reference_state_has_zero_strain_curvature_energy_and_force() {
    for (name, a, b, r) in references() {
        let plate = ThinPlate::new(a, b, &r, pet(), PlateSettings::default()).unwrap();
        let mut f = [Vec3::zeros(); SLOTS];
        let u = plate.evaluate(&r, PlateTerms::default(), Some(&mut f), None);
        let scale = force_scale(&plate);
        assert!(u.total().abs() < 1e-24, "{name}: U = {u:?}");
        assert!(max_abs(&f) <= 1e-12 * scale, "{name}: |F| = {:e}", max_abs(&f));
    }
}

/// Design note T5: a rigid motion of any reference stores no energy and produces no force.
#[test]
fn rigid_motion_gives_zero_energy_and_force() {
    let mut rng = Rng(7);
    for (name, a, b, r) in references() {
        let plate = ThinPlate::new(a, b, &r, pet(), PlateSettings::default()).unwrap();
        let scale = force_scale(&plate);
        let stretched = deform(&r, |x| (x * 1.05, Matrix3::identity() * 1.05));
        let u_ref = plate.energy(&stretched).total();
        for _ in 0..5 {
            let e = map_all(&r, &rng.rotation(), 100.0 * rng.vec());
            let mut f = [Vec3::zeros(); SLOTS];
            let u = plate.evaluate(&e, PlateTerms::default(), Some(&mut f), None);
            assert!(u.total().abs() <= 1e-20 * u_ref, "{name}: U = {:e} vs {u_ref:e}", u.total());
            assert!(max_abs(&f) <= 1e-10 * scale, "{name}: |F|/scale = {:e}", max_abs(&f) / scale);
        }
    }
}

/// Design note T6: U(Q r + c) = U(r), F(Q r + c) = Q F(r).
#[test]
fn energy_is_objective() {
    let mut rng = Rng(11);
    let r = curved_skew_reference(10.0, 5.0);
    let plate = ThinPlate::new(10.0, 5.0, &r, pet(), PlateSettings::default()).unwrap();
    for _ in 0..5 {
        let e = random_deformed(&r, &mut rng, 0.05, 10.0);
        let (q, c) = (rng.rotation(), 50.0 * rng.vec());
        let eq = map_all(&e, &q, c);
        let (mut f, mut fq) = ([Vec3::zeros(); SLOTS], [Vec3::zeros(); SLOTS]);
        let u = plate.evaluate(&e, PlateTerms::default(), Some(&mut f), None).total();
        let uq = plate.evaluate(&eq, PlateTerms::default(), Some(&mut fq), None).total();
        assert_relative_eq!(u, uq, max_relative = 1e-12);
        let fs = max_abs(&f);
        for k in 0..SLOTS {
            assert!((fq[k] - q * f[k]).amax() <= 1e-11 * fs);
        }
    }
}

fn relative_max_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Design note T7: force = ∂U/∂e and tangent = ∂F/∂e by central differences at large random
/// deformations with large rotations, on a curved skewed reference, for every term combination.
#[test]
fn force_and_tangent_match_finite_differences() {
    let mut rng = Rng(3);
    let r = curved_skew_reference(10.0, 5.0);
    let all_terms = [
        PlateTerms::default(),
        PlateTerms { membrane: true, bending: false },
        PlateTerms { membrane: false, bending: true },
    ];
    for &n in &[4, 5] {
        let plate = ThinPlate::new(10.0, 5.0, &r, pet(), settings(n)).unwrap();
        for terms in all_terms {
            for _ in 0..3 {
                let e = random_deformed(&r, &mut rng, 0.1, 10.0);
                let mut f = [Vec3::zeros(); SLOTS];
                let mut k = vec![0.0; PLATE_DOF * PLATE_DOF];
                plate.evaluate(&e, terms, Some(&mut f), Some(&mut k));
                // FD of the energy. The step (1e-5 of the coordinate scale) balances truncation
                // (∝ h²) and round-off (∝ ε·U/h) for the force; 1e-6 for the tangent.
                let mut ep = e;
                let mut fd_force = vec![0.0; PLATE_DOF];
                let mut fd_tangent = vec![0.0; PLATE_DOF * PLATE_DOF];
                for j in 0..PLATE_DOF {
                    let (s, c) = (j / 3, j % 3);
                    let h = if s % 3 == 0 { 1e-5 } else { 1e-6 };
                    let orig = ep[s][c];
                    ep[s][c] = orig + h;
                    let up = plate.evaluate(&ep, terms, None, None).total();
                    let mut fp = [Vec3::zeros(); SLOTS];
                    plate.evaluate(&ep, terms, Some(&mut fp), None);
                    ep[s][c] = orig - h;
                    let um = plate.evaluate(&ep, terms, None, None).total();
                    let mut fm = [Vec3::zeros(); SLOTS];
                    plate.evaluate(&ep, terms, Some(&mut fm), None);
                    ep[s][c] = orig;
                    fd_force[j] = (up - um) / (2.0 * h);
                    for i in 0..PLATE_DOF {
                        fd_tangent[i * PLATE_DOF + j] = (fp[i / 3][i % 3] - fm[i / 3][i % 3]) / (2.0 * h);
                    }
                }
                let f_flat: Vec<f64> = f.iter().flat_map(|v| v.iter().copied()).collect();
                let ef = relative_max_error(&fd_force, &f_flat);
                let ek = relative_max_error(&fd_tangent, &k);
                assert!(ef <= 1e-6, "n={n} {terms:?}: force vs FD {ef:e}");
                assert!(ek <= 1e-6, "n={n} {terms:?}: tangent vs FD {ek:e}");
                let kmax = k.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                for i in 0..PLATE_DOF {
                    for j in 0..PLATE_DOF {
                        assert!((k[i * PLATE_DOF + j] - k[j * PLATE_DOF + i]).abs() <= 1e-14 * kmax);
                    }
                }
            }
        }
    }
}

#[test]
fn default_trait_tangent_agrees_with_the_analytic_one() {
    let mut rng = Rng(5);
    let r = curved_skew_reference(10.0, 5.0);
    let plate = ThinPlate::new(10.0, 5.0, &r, pet(), PlateSettings::default()).unwrap();
    let e = random_deformed(&r, &mut rng, 0.05, 10.0);
    let (mut f, mut k, mut kfd) = ([Vec3::zeros(); SLOTS], vec![0.0; 1296], vec![0.0; 1296]);
    plate.internal_force_and_tangent(&e, &mut f, &mut k);
    finite_difference_tangent(&plate, &e, &mut f, &mut kfd);
    assert!(relative_max_error(&kfd, &k) < 1e-6);
}

fn zero_modes(plate: &ThinPlate) -> usize {
    let mut f = [Vec3::zeros(); SLOTS];
    let mut k = vec![0.0; PLATE_DOF * PLATE_DOF];
    plate.evaluate(plate.reference(), PlateTerms::default(), Some(&mut f), Some(&mut k));
    let eig = DMatrix::from_row_slice(PLATE_DOF, PLATE_DOF, &k).symmetric_eigen().eigenvalues;
    let max = eig.amax();
    eig.iter().filter(|l| l.abs() < 1e-9 * max).count()
}

/// Design note T5/§4.7: exactly the 6 rigid-body modes with 3×3–5×5 Gauss; 2×2 has 9 spurious ones.
#[test]
fn free_element_has_exactly_six_zero_energy_modes() {
    // Unit-modulus, unit-size plate so that bending and membrane eigenvalues are comparable.
    let section = PlateSection::new(1.0, 0.3, 0.1, 1.0).unwrap();
    let (d1, d2) = parallelogram_axes(60.0);
    for r in [ThinPlate::flat_reference(1.0, 1.0), ThinPlate::affine_reference(1.0, 1.0, Vec3::zeros(), d1, d2)] {
        for n in 3..=5 {
            let plate = ThinPlate::new(1.0, 1.0, &r, section, settings(n)).unwrap();
            assert_eq!(zero_modes(&plate), 6, "{n}x{n} Gauss");
        }
        let under = ThinPlate::new(1.0, 1.0, &r, section, settings(2)).unwrap();
        assert_eq!(zero_modes(&under), 15, "2x2 Gauss must show its 9 spurious modes");
    }
}

/// Design note T3: consistent mass — total mass exact, closed-form entries, 4×4 exact, 3×3 not.
#[test]
fn mass_matrix_is_exact() {
    let (rho, t) = (1.384e-9, 0.127);
    let (a, b) = (10.0, 5.0);
    let (d1, d2) = parallelogram_axes(60.0);
    for (r, area) in [
        (ThinPlate::flat_reference(a, b), a * b),
        (ThinPlate::affine_reference(a, b, Vec3::new(3.0, -1.0, 2.0), d1, d2), a * b * 60f64.to_radians().sin()),
    ] {
        let plate = ThinPlate::new(a, b, &r, pet(), PlateSettings::default()).unwrap();
        let mut m = vec![0.0; 144];
        plate.mass_matrix(&mut m);
        // eᵀ M e for a unit translation (positions 1, gradients 0).
        let total: f64 =
            (0..12).step_by(3).flat_map(|k| (0..12).step_by(3).map(move |l| (k, l))).map(|(k, l)| m[k * 12 + l]).sum();
        assert_relative_eq!(total, rho * t * area, max_relative = 1e-14);
        assert_relative_eq!(plate.reference_area(), area, max_relative = 1e-14);
        let mut w = [0.0; 12];
        plate.body_force_weights(&mut w);
        assert_relative_eq!(w[0] + w[3] + w[6] + w[9], rho * t * area, max_relative = 1e-14);
    }
    let plate = ThinPlate::new(a, b, &ThinPlate::flat_reference(a, b), pet(), PlateSettings::default()).unwrap();
    let mut m = vec![0.0; 144];
    plate.mass_matrix(&mut m);
    assert_relative_eq!(m[0] / (rho * t * a * b), 1727.0 / 12600.0, max_relative = 1e-13);
    assert_relative_eq!(m[13] / (rho * t * a.powi(3) * b), 1.0 / 315.0, max_relative = 1e-13);
    // Body-force weights of the gradient slots: ±ρ t a²b/24, ±ρ t a b²/24 (design note §3.3).
    let mut w = [0.0; 12];
    plate.body_force_weights(&mut w);
    assert_relative_eq!(w[1], rho * t * a * a * b / 24.0, max_relative = 1e-13);
    assert_relative_eq!(w[4], -rho * t * a * a * b / 24.0, max_relative = 1e-13);
    assert_relative_eq!(w[11], -rho * t * a * b * b / 24.0, max_relative = 1e-13);
    // Negative control: a 3×3 rule cannot integrate s_k s_l (degree 6) exactly.
    let m1: f64 = GaussOrder::G3
        .square()
        .map(|(x, y, wq)| {
            let s = crate::shape::ShapeValues::at(x, y, a, b).s;
            wq * a * b * s[0] * s[0]
        })
        .sum();
    assert!((m1 / (a * b) - 1727.0 / 12600.0).abs() > 1e-4);
}

/// Uniform stretch and uniform in-plane shear give exactly the membrane energy of Eq. 6.
#[test]
fn uniform_stretch_and_shear_give_the_exact_membrane_energy() {
    let (a, b) = (10.0, 5.0);
    let s = pet();
    let ee = s.membrane_matrix();
    let r = ThinPlate::flat_reference(a, b);
    let plate = ThinPlate::new(a, b, &r, s, PlateSettings::default()).unwrap();
    let exact = |eps: nalgebra::Vector3<f64>| 0.5 * s.thickness * a * b * eps.dot(&(ee * eps));
    let (lx, ly) = (1.03, 0.98);
    let f = Matrix3::new(lx, 0.0, 0.0, 0.0, ly, 0.0, 0.0, 0.0, 1.0);
    let u = plate.energy(&deform(&r, |x| (f * x, f)));
    let eps = nalgebra::Vector3::new(0.5 * (lx * lx - 1.0), 0.5 * (ly * ly - 1.0), 0.0);
    assert_relative_eq!(u.membrane, exact(eps), max_relative = 1e-12);
    assert!(u.bending.abs() < 1e-20);
    let g = 0.04;
    let f = Matrix3::new(1.0, g, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let u = plate.energy(&deform(&r, |x| (f * x, f)));
    let eps = nalgebra::Vector3::new(0.0, 0.5 * g * g, g);
    assert_relative_eq!(u.membrane, exact(eps), max_relative = 1e-12);
}

/// Design note T9 (regression): uniaxial St. Venant–Kirchhoff stretch of a 10×5 element.
#[test]
fn uniaxial_stretch_regression() {
    let r = ThinPlate::flat_reference(10.0, 5.0);
    let plate = ThinPlate::new(10.0, 5.0, &r, pet(), PlateSettings::default()).unwrap();
    let f = Matrix3::new(1.01, 0.0, 0.0, 0.0, 0.998_118_88, 0.0, 0.0, 0.0, 1.0);
    assert_relative_eq!(plate.energy(&deform(&r, |x| (f * x, f))).membrane, 2.273642, max_relative = 1e-6);
}

/// Literal reading of the seed's Eq. 4: the 11, 22, 12 entries of the 3×3 tensor in *global*
/// components (with the J_o⁻¹ typo fixed). Negative control only.
fn literal_eq4_membrane_energy(a: f64, b: f64, r: &[Vec3; SLOTS], e: &[Vec3; SLOTS], s: &PlateSection) -> f64 {
    let ee = s.membrane_matrix();
    GaussOrder::G4
        .square()
        .map(|(x, y, w)| {
            let sv = crate::shape::ShapeValues::at(x, y, a, b);
            let (xx, xy) = (dot12(&sv.sx, r), dot12(&sv.sy, r));
            let (rx, ry) = (dot12(&sv.sx, e), dot12(&sv.sy, e));
            let jo = Matrix3::from_columns(&[xx, xy, xx.cross(&xy).normalize()]);
            let je = Matrix3::from_columns(&[rx, ry, rx.cross(&ry).normalize()]);
            let ji = jo.try_inverse().unwrap();
            let em = 0.5 * (ji.transpose() * je.transpose() * je * ji - Matrix3::identity());
            let eps = nalgebra::Vector3::new(em[(0, 0)], em[(1, 1)], 2.0 * em[(0, 1)]);
            0.5 * w * a * b * xx.cross(&xy).norm() * s.thickness * eps.dot(&(ee * eps))
        })
        .sum()
}

/// Literal reading of the seed's Eq. 8: κ_αβ = r_αβ·n/|n|³ in straight coordinates, no reference
/// curvature. Negative control only.
fn literal_eq8_bending_energy(a: f64, b: f64, r: &[Vec3; SLOTS], e: &[Vec3; SLOTS], s: &PlateSection) -> f64 {
    let ek = s.bending_matrix();
    GaussOrder::G4
        .square()
        .map(|(x, y, w)| {
            let sv = crate::shape::ShapeValues::at(x, y, a, b);
            let j0 = dot12(&sv.sx, r).cross(&dot12(&sv.sy, r)).norm();
            let n = dot12(&sv.sx, e).cross(&dot12(&sv.sy, e));
            let c = 1.0 / n.norm().powi(3);
            let k = nalgebra::Vector3::new(
                dot12(&sv.sxx, e).dot(&n) * c,
                dot12(&sv.syy, e).dot(&n) * c,
                2.0 * dot12(&sv.sxy, e).dot(&n) * c,
            );
            0.5 * w * a * b * j0 * s.thickness * k.dot(&(ek * k))
        })
        .sum()
}

/// Design note T8: a 1 % stretch along d₁ or along the in-plane normal a₂ of a 60° parallelogram gives
/// U = ½ t A E/(1−ν²) ε² whatever the placement in space; the global-component reading of Eq. 4
/// gives ×0.1707 (tilted 50°) and 0 (vertical).
#[test]
fn stretch_energy_is_independent_of_reference_placement_and_skew() {
    let s = pet();
    let (a, b) = (10.0, 5.0);
    let (d1, d2) = parallelogram_axes(60.0);
    let flat = ThinPlate::affine_reference(a, b, Vec3::zeros(), d1, d2);
    let area = a * b * 60f64.to_radians().sin();
    let eps = 0.5 * (1.01f64 * 1.01 - 1.0);
    let exact = 0.5 * s.thickness * area * s.youngs_modulus / (1.0 - s.poisson_ratio.powi(2)) * eps * eps;
    assert_relative_eq!(exact, 2.040381868, max_relative = 1e-9);
    let a2 = Vec3::y();
    let placements = [(0.0, 1.0), (50.0, 50f64.to_radians().cos().powi(4)), (90.0, 0.0)];
    for (deg, literal_ratio) in placements {
        let q = *Rotation3::from_axis_angle(&Vector3Ext::x_axis(), f64::to_radians(deg)).matrix();
        for dir in [d1, a2] {
            let f = Matrix3::identity() + 0.01 * dir * dir.transpose();
            let cur = deform(&flat, |x| (f * x, f));
            let (r, e) = (map_all(&flat, &q, Vec3::zeros()), map_all(&cur, &q, Vec3::zeros()));
            let plate = ThinPlate::new(a, b, &r, s, PlateSettings::default()).unwrap();
            let u = plate.energy(&e);
            assert_relative_eq!(u.membrane, exact, max_relative = 1e-12);
            if dir == a2 {
                let ratio = literal_eq4_membrane_energy(a, b, &r, &e, &s) / exact;
                assert!((ratio - literal_ratio).abs() < 1e-6, "literal Eq. 4 at {deg}°: ratio {ratio}");
            }
        }
    }
}

/// Bending about a cylinder: r = (R sin(u/R)) c + v h + R(1 − cos(u/R)) e₃ for a flat reference
/// point X = u c + v h in the XY plane (h = cylinder axis, c = h rotated −90° in-plane).
fn cylinder(axis: Vec3, radius: f64) -> impl Fn(Vec3) -> (Vec3, Matrix3<f64>) {
    let c = axis.cross(&Vec3::z());
    move |x: Vec3| {
        let (u, v) = (x.dot(&c), x.dot(&axis));
        let th = u / radius;
        let r = radius * th.sin() * c + v * axis + radius * (1.0 - th.cos()) * Vec3::z();
        let f = axis * axis.transpose() + (th.cos() * c + th.sin() * Vec3::z()) * c.transpose();
        (r, f)
    }
}

/// Design note T10: strip 40 × 20 mm bent onto a half cylinder (R = 40/π): bending energy ½ D A/R²
/// within 1 % once elements are no longer than R/4, parasitic membrane energy vanishing with
/// refinement; ratios match the Python oracle to 1e-6.
#[test]
fn pure_bending_to_a_cylinder() {
    let s = pet();
    let (l, w) = (40.0, 20.0);
    let radius = l / std::f64::consts::PI;
    let exact = 0.5 * s.flexural_rigidity() * l * w / (radius * radius);
    assert_relative_eq!(exact, 3.094387, max_relative = 1e-6);
    let oracle = [(4, 0.999_455_9, 3.25e-2), (8, 0.999_966_7, 1.32e-4), (16, 0.999_997_9, 5.2e-7)];
    let mut previous_membrane = f64::INFINITY;
    for (nx, bend_ratio, memb_ratio) in oracle {
        let (a, b) = (l / nx as f64, w / 2.0);
        let (mut ub, mut um) = (0.0, 0.0);
        for i in 0..nx {
            for j in 0..2 {
                let r =
                    ThinPlate::affine_reference(a, b, Vec3::new(i as f64 * a, j as f64 * b, 0.0), Vec3::x(), Vec3::y());
                let plate = ThinPlate::new(a, b, &r, s, PlateSettings::default()).unwrap();
                let u = plate.energy(&deform(&r, cylinder(Vec3::y(), radius)));
                ub += u.bending;
                um += u.membrane;
            }
        }
        assert!((ub / exact - bend_ratio).abs() < 2e-7, "{nx}x2: bending ratio {}", ub / exact);
        assert_relative_eq!(um / exact, memb_ratio, max_relative = 0.02); // oracle printed to 3 digits
        assert!(um < previous_membrane);
        previous_membrane = um;
        if a <= radius / 4.0 {
            assert!((ub / exact - 1.0).abs() < 0.01);
        }
    }
}

/// Design note T11: a 60° parallelogram element bent onto a cylinder R = 100 mm about d₁ or about
/// a₂: the material-frame curvature gives the exact energy; Eq. 8 taken literally gives ×2.777.
#[test]
fn parallelogram_bending_in_the_material_frame() {
    let s = pet();
    let (a, b) = (10.0, 5.0);
    let (d1, d2) = parallelogram_axes(60.0);
    let r = ThinPlate::affine_reference(a, b, Vec3::zeros(), d1, d2);
    let area = a * b * 60f64.to_radians().sin();
    let radius = 100.0;
    let exact = 0.5 * s.flexural_rigidity() * area / (radius * radius);
    assert_relative_eq!(exact, 2.715223e-3, max_relative = 1e-6);
    let plate = ThinPlate::new(a, b, &r, s, PlateSettings::default()).unwrap();
    let tilt = *Rotation3::from_axis_angle(&Vector3Ext::x_axis(), 50f64.to_radians()).matrix();
    let a2 = Vec3::y();
    // (cylinder axis, material-frame ratio (oracle), literal Eq. 8 ratio (oracle))
    for (axis, ratio, literal) in [(d1, 1.0, 1.0), (a2, 0.99979, 2.77726)] {
        let e = deform(&r, cylinder(axis, radius));
        let u = plate.energy(&e);
        assert!((u.bending / exact - ratio).abs() < 1e-5, "axis {axis:?}: {}", u.bending / exact);
        let lit = literal_eq8_bending_energy(a, b, &r, &e, &s) / exact;
        assert!((lit - literal).abs() < 1e-5, "literal Eq. 8: {lit}");
        // Same bend of the same facet tilted 50° in space: same energy.
        let tilted = ThinPlate::new(a, b, &map_all(&r, &tilt, Vec3::zeros()), s, PlateSettings::default()).unwrap();
        let ut = tilted.energy(&map_all(&e, &tilt, Vec3::zeros()));
        assert_relative_eq!(ut.bending, u.bending, max_relative = 1e-12);
        assert_relative_eq!(ut.membrane, u.membrane, max_relative = 1e-9, epsilon = 1e-12 * exact);
    }
}

/// Same bend on flat, tilted and vertical rectangles gives the same bending energy.
#[test]
fn bending_energy_is_independent_of_reference_placement() {
    let s = pet();
    let r = ThinPlate::flat_reference(10.0, 5.0);
    let e = deform(&r, cylinder(Vec3::y(), 30.0));
    let base = ThinPlate::new(10.0, 5.0, &r, s, PlateSettings::default()).unwrap().energy(&e);
    for deg in [50.0, 90.0] {
        let q = *Rotation3::from_axis_angle(&Vector3Ext::x_axis(), f64::to_radians(deg)).matrix();
        let plate = ThinPlate::new(10.0, 5.0, &map_all(&r, &q, Vec3::zeros()), s, PlateSettings::default()).unwrap();
        let u = plate.energy(&map_all(&e, &q, Vec3::zeros()));
        assert_relative_eq!(u.bending, base.bending, max_relative = 1e-12);
        assert_relative_eq!(u.membrane, base.membrane, max_relative = 1e-9);
    }
}

#[test]
fn switched_off_terms_are_not_evaluated_into_the_energy() {
    let r = curved_skew_reference(10.0, 5.0);
    let e = random_deformed(&r, &mut Rng(9), 0.05, 10.0);
    let full = ThinPlate::new(10.0, 5.0, &r, pet(), PlateSettings::default()).unwrap().energy(&e);
    let memb = PlateSettings { terms: PlateTerms { membrane: true, bending: false }, ..Default::default() };
    let only = ThinPlate::new(10.0, 5.0, &r, pet(), memb).unwrap().energy(&e);
    assert_eq!(only.membrane, full.membrane);
    assert_eq!(only.bending, 0.0);
}

#[test]
fn bad_input_is_rejected_with_an_error() {
    let r = ThinPlate::flat_reference(1.0, 1.0);
    let s = pet();
    assert!(ThinPlate::new(-1.0, 1.0, &r, s, PlateSettings::default()).is_err());
    assert!(ThinPlate::new(1.0, f64::NAN, &r, s, PlateSettings::default()).is_err());
    let collapsed = ThinPlate::affine_reference(1.0, 1.0, Vec3::zeros(), Vec3::x(), Vec3::x());
    assert!(matches!(
        ThinPlate::new(1.0, 1.0, &collapsed, s, PlateSettings::default()),
        Err(ElementError::DegenerateReference(_))
    ));
    let mut nan = r;
    nan[4].y = f64::NAN;
    assert!(ThinPlate::new(1.0, 1.0, &nan, s, PlateSettings::default()).is_err());
    assert!(PlateSection::new(1.0, 0.5, 1.0, 1.0).is_err());
    assert!(PlateSection::new(1.0, 0.3, -1.0, 1.0).is_err());
    assert!(PlateSection::new(0.0, 0.3, 1.0, 1.0).is_err());
}

#[test]
fn material_point_position_interpolates_the_nodes() {
    let r = curved_skew_reference(10.0, 5.0);
    let plate = ThinPlate::new(10.0, 5.0, &r, pet(), PlateSettings::default()).unwrap();
    for (n, p) in crate::shape::NODE_LOCAL.iter().enumerate() {
        assert!((plate.position(&r, *p) - r[3 * n]).norm() < 1e-12);
    }
    // The curved reference X = x d1 + y d2 + (0.02 x y + 0.01 x²) e3 lies in the element's span.
    let (d1, d2) = parallelogram_axes(70.0);
    let (x, y) = (3.0, 1.5);
    let want = x * d1 + y * d2 + (0.02 * x * y + 0.01 * x * x) * Vec3::z();
    assert!((plate.position(&r, [0.3, 0.3]) - want).norm() < 1e-12);
}
