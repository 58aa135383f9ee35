//! Test-only references: the Gauss-point state, energy and force as first implemented (seven slot
//! sums per point, the force slot by slot), which the blocked evaluation of `plate::block` must
//! reproduce to round-off; and the tangent as first implemented, design note §4.6 taken literally (per
//! Gauss point, 3×3 blocks for every slot pair from the strain variations `∂ε/∂E_k`, `∂κ/∂E_k` and
//! the bending geometric matrices, which it shares with `plate::hessian`). The per-Gauss-point form
//! `Σ_g W_g (A_g ⊗ I₃)ᵀ H_g (A_g ⊗ I₃)` of `plate::tangent` must reproduce it to round-off.

use super::*;
use crate::plate::gauss_point::PointState;
use crate::plate::hessian::BendingGeometric;
use crate::Vec3;
use nalgebra::Vector3;
use std::array::from_fn;

/// The material-frame derivative rows `d₁ = P₁₁ s_x`, `d₂ = P₁₂ s_x + P₂₂ s_y` (§4.3).
fn d12(gp: &GaussPoint) -> ([f64; SLOTS], [f64; SLOTS]) {
    let [p11, p12, p22] = gp.p;
    (from_fn(|k| p11 * gp.sx()[k]), from_fn(|k| p12 * gp.sx()[k] + p22 * gp.sy()[k]))
}

/// The Gauss-point kinematics (§4.3) as first implemented: seven slot sums `Σ_k c_k e_k`, with
/// `f₁`, `f₂` summed from `d₁`, `d₂`; with the strain and curvature.
pub(super) fn reference_state(gp: &GaussPoint, e: &[Vec3], bending: bool) -> (PointState, Vector3<f64>, Vector3<f64>) {
    let (d1, d2) = d12(gp);
    let (f1, f2) = (dot12(&d1, e), dot12(&d2, e));
    let strain = [0.5 * (f1.dot(&f1) - 1.0), 0.5 * (f2.dot(&f2) - 1.0), f1.dot(&f2)];
    let mut curvature = Vector3::zeros();
    let mut s = PointState {
        f1,
        f2,
        rx: Vec3::zeros(),
        ry: Vec3::zeros(),
        normal_norm: 1.0,
        unit_normal: Vec3::z(),
        rho: [Vec3::zeros(); 3],
    };
    if bending {
        s.rx = dot12(gp.sx(), e);
        s.ry = dot12(gp.sy(), e);
        let n = s.rx.cross(&s.ry);
        s.normal_norm = n.norm();
        s.unit_normal = n / s.normal_norm;
        for i in 0..3 {
            s.rho[i] = dot12(gp.chi(i), e);
            curvature[i] = s.rho[i].dot(&s.unit_normal) - gp.reference_curvature[i];
        }
    }
    (s, Vector3::from(strain), curvature)
}

/// Energy (Eq. 6) and internal force (Eq. 9, §4.5) as first implemented: per Gauss point, the
/// force slot by slot with the membrane part written through `d₁, d₂`. `f` is overwritten.
pub(super) fn reference_force(plate: &ThinPlate, e: &[Vec3], terms: PlateTerms, f: &mut [Vec3]) -> ElasticEnergy {
    f[..SLOTS].fill(Vec3::zeros());
    let mut energy = ElasticEnergy::default();
    for gp in &plate.gauss {
        let (st, eps, kap) = reference_state(gp, e, terms.bending);
        let (sig, mu) = (plate.membrane_matrix * eps, plate.bending_matrix * kap);
        if terms.membrane {
            energy.membrane += 0.5 * gp.weight * eps.dot(&sig);
        }
        if terms.bending {
            energy.bending += 0.5 * gp.weight * kap.dot(&mu);
        }
        let (d1, d2) = d12(gp);
        let nh = st.unit_normal;
        let w_mu = st.tangential(&st.rho_mu(&mu));
        let (ry_w, w_rx) = (st.ry.cross(&w_mu), w_mu.cross(&st.rx));
        for k in 0..SLOTS {
            let mut fk = Vec3::zeros();
            if terms.membrane {
                fk += (sig[0] * d1[k] + sig[2] * d2[k]) * st.f1 + (sig[2] * d1[k] + sig[1] * d2[k]) * st.f2;
            }
            if terms.bending {
                let chi_mu = mu[0] * gp.chi(0)[k] + mu[1] * gp.chi(1)[k] + mu[2] * gp.chi(2)[k];
                fk += chi_mu * nh + gp.sx()[k] * ry_w + gp.sy()[k] * w_rx;
            }
            f[k] += gp.weight * fk;
        }
    }
    energy
}

/// Both terms, membrane only, bending only.
const ALL_TERMS: [PlateTerms; 3] = [
    PlateTerms { membrane: true, bending: true },
    PlateTerms { membrane: true, bending: false },
    PlateTerms { membrane: false, bending: true },
];

/// Strain variations `∂ε_i/∂E_k` (rows 0..3) and `∂κ_i/∂E_k` (rows 3..6) per slot (§4.5), and
/// `D ∂(ε, κ)/∂E_k` with `D = diag(E_e, E_κ)`.
type Variations = [[Vec3; 6]; SLOTS];

fn strain_variations(plate: &ThinPlate, gp: &GaussPoint, st: &PointState, terms: PlateTerms) -> [Variations; 2] {
    let (ee, ek) = (&plate.membrane_matrix, &plate.bending_matrix);
    let mut bvec = [[Vec3::zeros(); 6]; SLOTS];
    let mut dbvec = [[Vec3::zeros(); 6]; SLOTS];
    let nh = st.unit_normal;
    let w_i = [st.tangential(&st.rho[0]), st.tangential(&st.rho[1]), st.tangential(&st.rho[2])];
    let p_i = [st.ry.cross(&w_i[0]), st.ry.cross(&w_i[1]), st.ry.cross(&w_i[2])];
    let q_i = [w_i[0].cross(&st.rx), w_i[1].cross(&st.rx), w_i[2].cross(&st.rx)];
    let (d1, d2) = d12(gp);
    for k in 0..SLOTS {
        let bk = &mut bvec[k];
        if terms.membrane {
            bk[0] = d1[k] * st.f1;
            bk[1] = d2[k] * st.f2;
            bk[2] = d1[k] * st.f2 + d2[k] * st.f1;
        }
        if terms.bending {
            for i in 0..3 {
                bk[3 + i] = gp.chi(i)[k] * nh + gp.sx()[k] * p_i[i] + gp.sy()[k] * q_i[i];
            }
        }
        for i in 0..3 {
            dbvec[k][i] = ee[(i, 0)] * bk[0] + ee[(i, 1)] * bk[1] + ee[(i, 2)] * bk[2];
            dbvec[k][3 + i] = ek[(i, 0)] * bk[3] + ek[(i, 1)] * bk[4] + ek[(i, 2)] * bk[5];
        }
    }
    [bvec, dbvec]
}

/// Block `(k, l)`, `l ≥ k`, of one Gauss point's tangent (without the weight), §4.6.
fn block(
    gp: &GaussPoint,
    v: &[Variations; 2],
    sig: &Vector3<f64>,
    g: Option<(&BendingGeometric, [f64; SLOTS])>,
    terms: PlateTerms,
    (k, l): (usize, usize),
) -> Matrix3<f64> {
    let mut blk = Matrix3::zeros();
    let rows = if terms.membrane { 0 } else { 3 }..if terms.bending { 6 } else { 3 };
    for i in rows {
        blk += v[0][k][i] * v[1][l][i].transpose();
    }
    if terms.membrane {
        let (d1, d2) = d12(gp);
        let g = sig[0] * d1[k] * d1[l] + sig[1] * d2[k] * d2[l] + sig[2] * (d1[k] * d2[l] + d2[k] * d1[l]);
        blk += Matrix3::identity() * g;
    }
    if let Some((g, chi_mu)) = g {
        let (sxk, syk, sxl, syl) = (gp.sx()[k], gp.sy()[k], gp.sx()[l], gp.sy()[l]);
        let (nk, nl) = (sxk * g.nx + syk * g.ny, sxl * g.nx + syl * g.ny);
        blk += chi_mu[k] * nl + chi_mu[l] * nk.transpose();
        blk += (sxk * sxl) * g.hxx + (sxk * syl) * g.hxy + (syk * sxl) * g.hxy.transpose() + (syk * syl) * g.hyy;
        blk -= (sxk * syl - syk * sxl) * g.skew_w;
    }
    blk
}

/// The reference tangent `∂²U/∂e²` (36×36 row-major, overwritten).
pub(super) fn reference_tangent(plate: &ThinPlate, e: &[Vec3], terms: PlateTerms, kt: &mut [f64]) {
    kt[..PLATE_DOF * PLATE_DOF].fill(0.0);
    for gp in &plate.gauss {
        let (st, eps, kap) = reference_state(gp, e, terms.bending);
        let (sig, mu) = (plate.membrane_matrix * eps, plate.bending_matrix * kap);
        let v = strain_variations(plate, gp, &st, terms);
        let geo = terms.bending.then(|| BendingGeometric::new(&st, &mu));
        let chi_mu: [f64; SLOTS] = std::array::from_fn(|k| (0..3).map(|i| mu[i] * gp.chi(i)[k]).sum());
        for k in 0..SLOTS {
            for l in k..SLOTS {
                let blk = block(gp, &v, &sig, geo.as_ref().map(|g| (g, chi_mu)), terms, (k, l));
                for c in 0..3 {
                    for d in 0..3 {
                        kt[(3 * k + c) * PLATE_DOF + 3 * l + d] += gp.weight * blk[(c, d)];
                    }
                }
            }
        }
    }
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

/// The per-Gauss-point tangent (A_g ⊗ I₃)ᵀ H_g (A_g ⊗ I₃) equals the §4.6 block form to round-off
/// (≤ 1e-12 of the largest entry) on every reference, Gauss order and term combination, at the
/// reference state and at small and large deformations with large rotations; it is exactly symmetric.
#[test]
fn tangent_equals_the_block_form_of_section_4_6() {
    let mut rng = Rng(17);
    let mut worst = 0.0_f64;
    for (name, a, b, r) in references() {
        for n in 2..=6 {
            let plate = ThinPlate::new(a, b, &r, pet(), settings(n)).unwrap();
            for terms in ALL_TERMS {
                for amplitude in [0.0, 1e-3, 0.1] {
                    let e = if amplitude == 0.0 { r } else { random_deformed(&r, &mut rng, amplitude, 10.0) };
                    let (mut k, mut k_ref) = (vec![0.0; PLATE_DOF * PLATE_DOF], vec![0.0; PLATE_DOF * PLATE_DOF]);
                    plate.evaluate(&e, terms, None, Some(&mut k));
                    reference_tangent(&plate, &e, terms, &mut k_ref);
                    let err = relative_max_error(&k, &k_ref);
                    assert!(err <= 1e-12, "{name}, {n}×{n}, {terms:?}, amplitude {amplitude}: {err:e}");
                    worst = worst.max(err);
                    for i in 0..PLATE_DOF {
                        for j in 0..i {
                            assert_eq!(k[i * PLATE_DOF + j], k[j * PLATE_DOF + i]);
                        }
                    }
                }
            }
        }
    }
    println!("largest tangent difference to the block form: {worst:e} of the largest entry");
}

/// The blocked force and energy equal the first implementation (seven slot sums per Gauss point,
/// the force slot by slot; `reference::reference_force`) to round-off: ≤ 1e-13 of the force's
/// largest entry and of the energy, on every reference, Gauss order and term combination, at
/// random large deformations with large rotations. Bitwise the same with the tangent requested and
/// in the portable build (without AVX).
#[test]
fn force_and_energy_equal_the_first_implementation() {
    let mut rng = Rng(23);
    let (mut worst_f, mut worst_u) = (0.0_f64, 0.0_f64);
    for (name, a, b, r) in references() {
        for n in 2..=6 {
            let plate = ThinPlate::new(a, b, &r, pet(), settings(n)).unwrap();
            for terms in ALL_TERMS {
                for amplitude in [0.01, 0.05, 0.1, 0.3] {
                    let e = random_deformed(&r, &mut rng, amplitude, 10.0);
                    let (mut f, mut f_ref, mut f_kt) =
                        ([Vec3::zeros(); SLOTS], [Vec3::zeros(); SLOTS], [Vec3::zeros(); SLOTS]);
                    let mut kt = vec![0.0; PLATE_DOF * PLATE_DOF];
                    let u = plate.evaluate(&e, terms, Some(&mut f), None);
                    let u_ref = reference_force(&plate, &e, terms, &mut f_ref);
                    let u_kt = plate.evaluate(&e, terms, Some(&mut f_kt), Some(&mut kt));
                    let flat = |v: &[Vec3]| v.iter().flat_map(|x| x.iter().copied()).collect::<Vec<_>>();
                    let ef = relative_max_error(&flat(&f), &flat(&f_ref));
                    let eu = (u.total() - u_ref.total()).abs() / u_ref.total().abs();
                    let case = format!("{name}, {n}×{n}, {terms:?}, amplitude {amplitude}");
                    assert!(ef <= 1e-13, "{case}: force {ef:e}");
                    assert!(eu <= 1e-13, "{case}: energy {eu:e}");
                    assert_eq!((f, u), (f_kt, u_kt), "{case}: with the tangent");
                    let mut f_any = [Vec3::zeros(); SLOTS];
                    let u_any = plate.evaluate_any(&e, terms, Some(&mut f_any), None);
                    assert_eq!((f, u), (f_any, u_any), "{case}: the portable build");
                    assert_eq!(plate.energy(&e).total(), plate.evaluate(&e, plate.settings.terms, None, None).total());
                    (worst_f, worst_u) = (worst_f.max(ef), worst_u.max(eu));
                }
            }
        }
    }
    println!("largest difference to the first implementation: force {worst_f:e}, energy {worst_u:e}");
}
