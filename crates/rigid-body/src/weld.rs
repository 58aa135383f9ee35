//! The weld: a penalty connector that ties a body's axes to the material frame of a sheet node,
//! `V = ½ k Σᵢ |uᵢ − (F F₀ᵀ)ᵢ|²` with `F = (d₁, d₂, d₃)` the node frame from the plate gradients
//! `r_x`, `r_y` — `d₁ = r_x/|r_x|`, `d₃ = r_x × r_y / |r_x × r_y|`, `d₂ = d₃ × d₁` — and `F₀` its
//! initial value (so `U = 𝟙` at the start). The body point shares the node's position, so with the
//! axes held the body moves with the node as one rigid piece.

use ancf_assembly::{Connector, ConnectorEnergy, ConnectorError, ConnectorOutput, ConnectorResult, SlotRef};
use ancf_element::Vec3;
use nalgebra::Matrix3;

/// Local slots: the body axes `u₁, u₂, u₃`, then the node's `r_x`, `r_y`.
pub const WELD_SLOTS: usize = 5;

/// The weld connector (see the module docs).
pub struct Weld {
    slots: [SlotRef; WELD_SLOTS],
    initial_frame: Matrix3<f64>,
    stiffness: f64,
}

/// The node frame `(d₁, d₂, d₃)` from `r_x`, `r_y`, with `|r_x|` and `|r_x × r_y|`.
fn frame(rx: &Vec3, ry: &Vec3) -> Result<(Matrix3<f64>, f64, f64), ConnectorError> {
    let lx = rx.norm();
    let n = rx.cross(ry);
    let ln = n.norm();
    if !(lx > 0.0 && ln > 0.0 && lx.is_finite() && ln.is_finite()) {
        return Err(ConnectorError("weld: the node's gradients r_x, r_y are degenerate".into()));
    }
    let d1 = rx / lx;
    let d3 = n / ln;
    Ok((Matrix3::from_columns(&[d1, d3.cross(&d1), d3]), lx, ln))
}

impl Weld {
    /// A weld of the body axes `axes` (3 slots) to the node gradients `gradients` (`r_x`, `r_y`),
    /// whose initial values are `gradients0`; penalty stiffness `stiffness` (J, per unit axis
    /// mismatch squared — the body's rigidity penalty is the natural choice).
    pub fn new(
        axes: [SlotRef; 3],
        gradients: [SlotRef; 2],
        gradients0: [Vec3; 2],
        stiffness: f64,
    ) -> Result<Self, ConnectorError> {
        let (initial_frame, _, _) = frame(&gradients0[0], &gradients0[1])?;
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(ConnectorError(format!("weld: stiffness {stiffness} must be finite and positive")));
        }
        let slots = [axes[0], axes[1], axes[2], gradients[0], gradients[1]];
        Ok(Weld { slots, initial_frame, stiffness })
    }

    /// `V` and `∂V/∂e` (5 slots).
    pub fn potential(&self, e: &[Vec3], gradient: &mut [Vec3]) -> Result<f64, ConnectorError> {
        let (f, lx, ln) = frame(&e[3], &e[4])?;
        let u = Matrix3::from_columns(&[e[0], e[1], e[2]]);
        let w = u - f * self.initial_frame.transpose();
        let k = self.stiffness;
        for i in 0..3 {
            gradient[i] = w.column(i) * k;
        }
        // ∂V/∂F = −k W F₀; then through d₂ = d₃ × d₁ and the normalisations.
        let g = -w * self.initial_frame * k;
        let (d1, d3) = (f.column(0).into_owned(), f.column(2).into_owned());
        let g2 = g.column(1).into_owned();
        let g_d1 = g.column(0) - d3.cross(&g2);
        let g_d3 = g.column(2) + d1.cross(&g2);
        let g_n = (g_d3 - d3 * d3.dot(&g_d3)) / ln;
        gradient[3] = (g_d1 - d1 * d1.dot(&g_d1)) / lx + e[4].cross(&g_n);
        gradient[4] = g_n.cross(&e[3]);
        Ok(0.5 * k * w.norm_squared())
    }
}

impl Connector for Weld {
    fn slots(&self) -> &[SlotRef] {
        &self.slots
    }

    /// `Q = −∂V/∂e`; `K` by central differences of the analytic gradient (15 DOF), `C = 0`.
    fn evaluate(&self, e: &[Vec3], _v: &[Vec3], _t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
        let mut grad = [Vec3::zeros(); WELD_SLOTS];
        let potential = self.potential(e, &mut grad)?;
        for (f, g) in out.force.iter_mut().zip(&grad) {
            *f = -g;
        }
        if let Some(k) = out.stiffness {
            let n = 3 * WELD_SLOTS;
            let mut ep = [e[0], e[1], e[2], e[3], e[4]];
            let (mut gp, mut gm) = ([Vec3::zeros(); WELD_SLOTS], [Vec3::zeros(); WELD_SLOTS]);
            for j in 0..n {
                let orig = ep[j / 3][j % 3];
                let h = 1e-6 * ep[j / 3].norm().max(1e-3);
                ep[j / 3][j % 3] = orig + h;
                self.potential(&ep, &mut gp)?;
                ep[j / 3][j % 3] = orig - h;
                self.potential(&ep, &mut gm)?;
                ep[j / 3][j % 3] = orig;
                for i in 0..n {
                    k[i * n + j] = (gp[i / 3][i % 3] - gm[i / 3][i % 3]) / (2.0 * h);
                }
            }
        }
        if let Some(c) = out.damping {
            c.fill(0.0);
        }
        Ok(ConnectorEnergy { potential, dissipated_power: 0.0, actuator_power: 0.0 })
    }

    fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        let mut grad = [Vec3::zeros(); WELD_SLOTS];
        let potential = self.potential(e, &mut grad)?;
        for (f, g) in force.iter_mut().zip(&grad) {
            *f = -g;
        }
        Ok(Some(potential))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn weld() -> Weld {
        let slots = [0, 1, 2].map(SlotRef::plain);
        let grads = [3, 4].map(SlotRef::plain);
        Weld::new(slots, grads, [Vec3::new(1.0, 0.1, 0.0), Vec3::new(-0.2, 0.9, 0.1)], 7.0).unwrap()
    }

    fn state() -> [Vec3; 5] {
        [
            Vec3::new(0.9, 0.2, -0.1),
            Vec3::new(-0.1, 1.1, 0.3),
            Vec3::new(0.2, -0.3, 0.95),
            Vec3::new(0.8, 0.4, 0.3),
            Vec3::new(-0.5, 1.2, -0.2),
        ]
    }

    /// ∂V/∂e against central differences of V (step 1e-6 on O(1) values: error ~1e-11).
    #[test]
    fn gradient_is_the_derivative_of_the_potential() {
        let w = weld();
        let e = state();
        let mut g = [Vec3::zeros(); 5];
        w.potential(&e, &mut g).unwrap();
        let mut scratch = [Vec3::zeros(); 5];
        for s in 0..5 {
            for c in 0..3 {
                let (mut ep, mut em) = (e, e);
                ep[s][c] += 1e-6;
                em[s][c] -= 1e-6;
                let fd = (w.potential(&ep, &mut scratch).unwrap() - w.potential(&em, &mut scratch).unwrap()) / 2e-6;
                assert_relative_eq!(g[s][c], fd, epsilon = 1e-8);
            }
        }
    }

    /// The body axes equal to the rotated node frame cost nothing: V = 0 for any rotation of
    /// the node's gradients (and any stretch of them: the frame is normalised).
    #[test]
    fn a_body_turning_with_the_node_frame_is_free() {
        let w = weld();
        let r = nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.3).into_inner();
        let (rx0, ry0) = (Vec3::new(1.0, 0.1, 0.0), Vec3::new(-0.2, 0.9, 0.1));
        let e = [r.column(0).into(), r.column(1).into(), r.column(2).into(), r * rx0 * 1.02, r * ry0 * 0.97];
        let mut g = [Vec3::zeros(); 5];
        let v = w.potential(&e, &mut g).unwrap();
        assert!(v < 1e-28, "V = {v}");
        assert!(g.iter().all(|x| x.norm() < 1e-13));
    }
}
