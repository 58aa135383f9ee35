//! Test-only reference: the tangent as first implemented, design note §4.6 taken literally (per
//! Gauss point, 3×3 blocks for every slot pair from the strain variations `∂ε/∂E_k`, `∂κ/∂E_k` and
//! the bending geometric matrices, which it shares with `plate::hessian`). The per-Gauss-point form
//! `Σ_g W_g (A_g ⊗ I₃)ᵀ H_g (A_g ⊗ I₃)` of `plate::tangent` must reproduce it to round-off.

use super::*;
use crate::plate::hessian::BendingGeometric;
use crate::Vec3;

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
    for k in 0..SLOTS {
        let bk = &mut bvec[k];
        if terms.membrane {
            bk[0] = gp.d1[k] * st.f1;
            bk[1] = gp.d2[k] * st.f2;
            bk[2] = gp.d1[k] * st.f2 + gp.d2[k] * st.f1;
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
        let g = sig[0] * gp.d1[k] * gp.d1[l]
            + sig[1] * gp.d2[k] * gp.d2[l]
            + sig[2] * (gp.d1[k] * gp.d2[l] + gp.d2[k] * gp.d1[l]);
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
        let st = gp.state(e, terms.bending);
        let sig = plate.membrane_matrix * Vector3::from(st.strain);
        let mu = plate.bending_matrix * Vector3::from(st.curvature);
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
    let all_terms = [
        PlateTerms::default(),
        PlateTerms { membrane: true, bending: false },
        PlateTerms { membrane: false, bending: true },
    ];
    for (name, a, b, r) in references() {
        for n in 2..=6 {
            let plate = ThinPlate::new(a, b, &r, pet(), settings(n)).unwrap();
            for terms in all_terms {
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
