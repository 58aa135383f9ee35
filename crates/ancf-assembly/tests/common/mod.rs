//! Shared helpers of the assembly integration tests (N-mm-s-t units, PET).
#![allow(dead_code)]
use ancf_assembly::{Output, System};
use ancf_element::{PlateSection, Vec3};
use nalgebra::{Matrix3, Rotation3, Unit};

pub fn pet() -> PlateSection {
    PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).unwrap()
}

/// Deterministic splitmix64 in [-1, 1).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    pub fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
    pub fn rotation(&mut self) -> Matrix3<f64> {
        let axis = Unit::new_normalize(self.vec() + Vec3::new(0.1, 0.0, 0.0));
        *Rotation3::from_axis_angle(&axis, 3.0 * self.next()).matrix()
    }
}

/// Free-DOF vector of a full state.
pub fn free_from_full(system: &System, full: &[Vec3]) -> Vec<f64> {
    let mut q = vec![0.0; system.dof_free()];
    for (g, v) in full.iter().enumerate() {
        for c in 0..3 {
            if let Some(i) = system.free_index(g, c) {
                q[i] = v[c];
            }
        }
    }
    q
}

/// Rigid motion of a full state: positions x ↦ Q x + c, gradients g ↦ Q g.
pub fn rigid(system: &System, full: &[Vec3], q: &Matrix3<f64>, c: Vec3) -> Vec<Vec3> {
    full.iter()
        .zip(system.model().gvecs())
        .map(|(v, g)| if g.kind == ancf_assembly::GvecKind::Position { q * v + c } else { q * v })
        .collect()
}

pub struct Evaluated {
    pub force: Vec<f64>,
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
}

pub fn evaluate(system: &System, q: &[f64], v: &[f64], t: f64) -> Evaluated {
    let mut ws = system.workspace();
    let nnz = system.row_idx().len();
    let mut e = Evaluated { force: vec![0.0; system.dof_free()], stiffness: vec![0.0; nnz], damping: vec![0.0; nnz] };
    system
        .evaluate(
            &mut ws,
            q,
            v,
            t,
            Output { force: &mut e.force, stiffness: Some(&mut e.stiffness), damping: Some(&mut e.damping) },
        )
        .unwrap();
    e
}

pub fn force_only(system: &System, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let mut ws = system.workspace();
    let mut f = vec![0.0; system.dof_free()];
    system.evaluate(&mut ws, q, v, t, Output { force: &mut f, stiffness: None, damping: None }).unwrap();
    f
}

/// Dense column-major copy of a CSC matrix on the system's pattern.
pub fn dense(system: &System, values: &[f64]) -> Vec<Vec<f64>> {
    let n = system.dof_free();
    let mut a = vec![vec![0.0; n]; n];
    for j in 0..n {
        for p in system.col_ptr()[j]..system.col_ptr()[j + 1] {
            a[system.row_idx()[p]][j] = values[p];
        }
    }
    a
}

/// max |FD − analytic| / max |analytic| of −∂Q/∂x (x = q or v) against the assembled matrix.
pub fn tangent_error(system: &System, q: &[f64], v: &[f64], t: f64, values: &[f64], wrt_velocity: bool, h: f64) -> f64 {
    let a = dense(system, values);
    let n = system.dof_free();
    let scale = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut err = 0.0_f64;
    for j in 0..n {
        let (mut qp, mut vp) = (q.to_vec(), v.to_vec());
        let (mut qm, mut vm) = (q.to_vec(), v.to_vec());
        if wrt_velocity {
            vp[j] += h;
            vm[j] -= h;
        } else {
            qp[j] += h;
            qm[j] -= h;
        }
        let fp = force_only(system, &qp, &vp, t);
        let fm = force_only(system, &qm, &vm, t);
        for i in 0..n {
            let fd = -(fp[i] - fm[i]) / (2.0 * h);
            err = err.max((fd - a[i][j]).abs());
        }
    }
    err / scale
}

/// Largest |Q_c + ∂V/∂q| by central differences of `System::potential`, relative to max |Q_c|.
pub fn potential_gradient_error(system: &System, q: &[f64]) -> f64 {
    let mut ws = system.workspace();
    let mut qc = vec![0.0; q.len()];
    system.potential(&mut ws, q, &mut qc).unwrap();
    let scale = qc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut scratch = vec![0.0; q.len()];
    let mut worst = 0.0f64;
    for i in 0..q.len() {
        let h = 1e-6 * system.dof_scale(i);
        let mut qp = q.to_vec();
        qp[i] += h;
        let vp = system.potential(&mut ws, &qp, &mut scratch).unwrap();
        qp[i] -= 2.0 * h;
        let vm = system.potential(&mut ws, &qp, &mut scratch).unwrap();
        worst = worst.max((qc[i] + (vp - vm) / (2.0 * h)).abs() / scale);
    }
    worst
}

/// (force, K, C) of one evaluation, serial and parallel (rayon), for bitwise comparison.
pub fn serial_and_parallel(system: &System, q: &[f64], v: &[f64], t: f64) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let nnz = system.row_idx().len();
    let mut results = Vec::new();
    for parallel in [false, true] {
        let mut ws = system.workspace();
        ws.parallel = parallel;
        let (mut f, mut k, mut c) = (vec![0.0; q.len()], vec![0.0; nnz], vec![0.0; nnz]);
        let out = Output { force: &mut f, stiffness: Some(&mut k), damping: Some(&mut c) };
        system.evaluate(&mut ws, q, v, t, out).unwrap();
        results.push((f, k, c));
    }
    results
}

/// The paper's Miura-ori: 2 × 2 cells, a = b = 20 mm, γ = 60°, folded to h = 11.1334 mm.
pub fn miura(elements: usize) -> origami_patterns::MiuraParameters {
    origami_patterns::MiuraParameters {
        cells: [2, 2],
        a: 20.0,
        b: 20.0,
        gamma: 60f64.to_radians(),
        state: origami_patterns::MiuraFoldState::Height(11.1334),
        invert: false,
        elements_per_facet: [elements, elements],
    }
}
