//! Corotation of modified Newton's held factorization (`solver::corotation`) on a spinning stiff
//! triangle: three unit masses joined by stiff springs, turning about Z at 20 rad/s. Its
//! stiffness turns with it, so the held factorization goes stale by rotation alone; corotated,
//! it stays exact. Same answer, far fewer factorizations.

use solver::corotation::Corotation;
use solver::integrator::{GeneralizedAlpha, GeneralizedAlphaForm, Integrator, NewtonOptions, NewtonStrategy};
use solver::{Evaluation, Pattern, Request, SecondOrderSystem};

const EDGES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

struct Triangle {
    k: f64,
    rest: [f64; 3],
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    mass: Vec<f64>,
}

impl Triangle {
    fn new(k: f64, p: &[f64; 9]) -> Self {
        let length = |(a, b): (usize, usize)| (0..3).map(|c| (p[3 * b + c] - p[3 * a + c]).powi(2)).sum::<f64>().sqrt();
        let col_ptr = (0..=9).map(|j| 9 * j).collect();
        let row_idx = (0..81).map(|p| p % 9).collect();
        let mass = (0..81).map(|p| if p % 9 == p / 9 { 1.0 } else { 0.0 }).collect();
        Triangle { k, rest: EDGES.map(length), col_ptr, row_idx, mass }
    }
}

impl SecondOrderSystem for Triangle {
    fn dof(&self) -> usize {
        9
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: &self.col_ptr, row_idx: &self.row_idx }
    }
    fn mass(&self) -> &[f64] {
        &self.mass
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        _v: &[f64],
        _t: f64,
        _r: Request,
        out: &mut Evaluation,
    ) -> Result<(), solver::SystemError> {
        out.force.fill(0.0);
        out.stiffness.fill(0.0);
        out.damping.fill(0.0);
        for (e, &(a, b)) in EDGES.iter().enumerate() {
            let d: Vec<f64> = (0..3).map(|c| q[3 * b + c] - q[3 * a + c]).collect();
            let r = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let n: Vec<f64> = d.iter().map(|x| x / r).collect();
            let s = self.k * (r - self.rest[e]);
            for c in 0..3 {
                out.force[3 * a + c] += s * n[c];
                out.force[3 * b + c] -= s * n[c];
            }
            // K_bb = k n nᵀ + (s / r)(I − n nᵀ); K_aa = K_bb, K_ab = K_ba = −K_bb.
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    let kij = self.k * n[i] * n[j] + s / r * (delta - n[i] * n[j]);
                    for (u, v, sign) in [(a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)] {
                        out.stiffness[9 * (3 * v + j) + 3 * u + i] += sign * kij;
                    }
                }
            }
        }
        Ok(())
    }
    fn corotation(&self) -> Option<Corotation> {
        // Frame: p1 − p0 and p2 − p0; all three positions turn with it.
        let triple = |m: usize| [3 * m, 3 * m + 1, 3 * m + 2];
        Some(Corotation {
            groups: 1,
            frame: vec![(0, triple(0), [-1.0, -1.0]), (0, triple(1), [1.0, 0.0]), (0, triple(2), [0.0, 1.0])],
            vectors: (0..3).map(|m| (triple(m), vec![0])).collect(),
        })
    }
}

#[test]
fn corotation_keeps_the_held_factorization_of_a_spinning_body() {
    let p = [1.0, 0.0, 0.0, -0.5, 0.9, 0.0, -0.5, -0.8, 0.1];
    let omega = 20.0;
    // Rigid spin about Z: v = ω ẑ × p.
    let v: Vec<f64> = (0..3).flat_map(|m| [-omega * p[3 * m + 1], omega * p[3 * m], 0.0]).collect();
    let mut runs = vec![];
    for corotate in [false, true] {
        let mut sys = Triangle::new(1e6, &p);
        let tol = 1e-9;
        let opts = NewtonOptions {
            strategy: NewtonStrategy::MODIFIED,
            corotate,
            increment_tolerance: tol,
            residual_tolerance: tol,
            ..Default::default()
        };
        let mut int = GeneralizedAlpha::new(&sys, 0.9, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
        int.initialize(&mut sys, 0.0, &p, &v).unwrap();
        for _ in 0..400 {
            int.step(&mut sys, 1e-3).unwrap();
        }
        let counters = int.counters();
        println!(
            "corotate {corotate}: factorizations {}, iterations {}",
            counters.factorizations, counters.newton_iterations
        );
        runs.push((int.position().to_vec(), counters.factorizations));
    }
    let ((plain, plain_f), (corotated, corotated_f)) = (&runs[0], &runs[1]);
    // 400 steps converged to 1e-9 each (positions of order 1): the histories agree to the
    // accumulated tolerance, far below the unit size; the body has turned 8 rad.
    for (a, b) in plain.iter().zip(corotated) {
        assert!((a - b).abs() < 1e-6, "{plain:?} vs {corotated:?}");
    }
    assert!(corotated_f * 10 < *plain_f, "{corotated_f} vs {plain_f}");
}
