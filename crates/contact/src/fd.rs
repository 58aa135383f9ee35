//! Finite-difference checks of a connector's tangents (tests only).

use ancf_assembly::{Connector, ConnectorOutput};
use ancf_element::Vec3;

/// `Q` of `con` at `(e, v)`.
fn force(con: &dyn Connector, e: &[Vec3], v: &[Vec3]) -> Vec<Vec3> {
    let mut f = vec![Vec3::zeros(); e.len()];
    con.evaluate(e, v, 0.0, ConnectorOutput { force: &mut f, stiffness: None, damping: None }).unwrap();
    f
}

/// Checks `K = −∂Q/∂e` and `C = −∂Q/∂ė` of `con` against central differences with steps `he`,
/// `hv`; returns the largest error relative to the largest entry of each matrix: `(K, C)`.
pub(crate) fn tangent_errors(con: &dyn Connector, e: &[Vec3], v: &[Vec3], he: f64, hv: f64) -> (f64, f64) {
    let n = e.len();
    let d = 3 * n;
    let (mut k, mut c) = (vec![0.0; d * d], vec![0.0; d * d]);
    let mut f = vec![Vec3::zeros(); n];
    con.evaluate(e, v, 0.0, ConnectorOutput { force: &mut f, stiffness: Some(&mut k), damping: Some(&mut c) }).unwrap();
    assert_eq!(f, force(con, e, v), "the force must not depend on whether tangents are asked for");
    let mut worst = [0.0_f64; 2];
    for (which, (analytic, h)) in [(&k, he), (&c, hv)].into_iter().enumerate() {
        let scale = analytic.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
        for j in 0..d {
            let (mut ep, mut em, mut vp, mut vm) = (e.to_vec(), e.to_vec(), v.to_vec(), v.to_vec());
            if which == 0 {
                ep[j / 3][j % 3] += h;
                em[j / 3][j % 3] -= h;
            } else {
                vp[j / 3][j % 3] += h;
                vm[j / 3][j % 3] -= h;
            }
            let (fp, fm) = (force(con, &ep, &vp), force(con, &em, &vm));
            for i in 0..d {
                let numeric = -(fp[i / 3][i % 3] - fm[i / 3][i % 3]) / (2.0 * h);
                worst[which] = worst[which].max((numeric - analytic[i * d + j]).abs() / scale);
            }
        }
    }
    (worst[0], worst[1])
}
