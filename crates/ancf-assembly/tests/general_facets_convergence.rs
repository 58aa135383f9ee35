//! Mesh refinement of cantilever plates meshed with general quads (`docs/general-facets.md` §6):
//! a tapered plate (clamped width 20 mm, free width 10 mm, length 100 mm; every element a
//! trapezoid) and a triangular plate (base 40 mm, apex 100 mm away; a triangle split into three
//! quads), ν = 0, small tip load, linear solve at the reference, against the tapered-beam tip
//! deflection `δ = ∫ P (L − x)² / (E I(x)) dx`.
mod common;
#[path = "common/quads.rs"]
mod quads;

use ancf_assembly::{Model, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use quads::Quads;
use solver::linear::SparseLu;
use std::sync::Arc;

const E: f64 = 7090.0;
const T: f64 = 0.127;
const L: f64 = 100.0;
const P: f64 = 1e-4;

/// Beam tip deflection for width `w(x)` (Simpson, 2000 intervals: far below the mesh errors).
fn beam(width: impl Fn(f64) -> f64) -> f64 {
    let f = |x: f64| P * (L - x).powi(2) / (E * width(x) * T.powi(3) / 12.0);
    let n = 2000;
    let h = L / n as f64;
    (0..=n)
        .map(|i| f(i as f64 * h) * [1.0, if i % 2 == 1 { 4.0 } else { 2.0 }, 1.0][(i > 0) as usize + (i == n) as usize])
        .sum::<f64>()
        * h
        / 3.0
}

/// Linear tip deflection: load split over `tip` nodes (trapezoid weights along the free edge).
fn tip_deflection(q: &Quads, tip: &[(usize, f64)]) -> f64 {
    let mesh = q.build();
    let section = PlateSection::new(E, 0.0, T, 1.384e-9).unwrap();
    let clamped: Vec<usize> = (0..mesh.nodes.len()).filter(|&n| mesh.nodes[n].flat[0].abs() < 1e-9).collect();
    let mut model = Model::from_sheet(mesh, section, PlateSettings::default()).unwrap();
    for &n in &clamped {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    for &(n, w) in tip {
        model.add_point_force(n, Arc::new(move |_t| Vec3::new(0.0, 0.0, -P * w))).unwrap();
    }
    let system = System::new(model).unwrap();
    let q0 = system.reference_free();
    let e = common::evaluate(&system, &q0, &vec![0.0; q0.len()], 0.0);
    let pattern = solver::Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() };
    let mut lu = SparseLu::new(system.dof_free(), pattern).unwrap();
    lu.factorize(&e.stiffness).unwrap();
    let mut dq = e.force.clone(); // K dq = Q(q0): the loads alone (the reference is stress-free)
    lu.solve_in_place(&mut dq).unwrap();
    let w: f64 = tip
        .iter()
        .map(|&(n, wt)| {
            let g = system.model().nodes()[n].position;
            -wt * dq[system.free_index(g, 2).unwrap()]
        })
        .sum();
    w
}

fn observed_order(d: &[f64]) -> f64 {
    let n = d.len();
    ((d[n - 3] - d[n - 2]) / (d[n - 2] - d[n - 1])).abs().log2()
}

#[test]
fn tapered_cantilever_converges_to_the_tapered_beam() {
    let exact = beam(|x| 20.0 - 10.0 * x / L);
    let mut results = Vec::new();
    for k in [1usize, 2, 4, 8] {
        let (n, m) = (4 * k, k);
        let mut q = Quads::flat();
        q.quad([[0.0, -10.0], [L, -5.0], [L, 5.0], [0.0, 10.0]], 0, n, m);
        let tip: Vec<(usize, f64)> = (0..=m)
            .map(|j| {
                let y = -5.0 + 10.0 * j as f64 / m as f64;
                let node = q.node([L, y]);
                (node, if j == 0 || j == m { 0.5 / m as f64 } else { 1.0 / m as f64 })
            })
            .collect();
        let d = tip_deflection(&q, &tip);
        eprintln!("tapered {n}×{m}: tip deflection / beam = {:.6}", d / exact);
        results.push(d);
    }
    let order = observed_order(&results);
    let last = results[results.len() - 1] / exact;
    eprintln!("tapered: observed order {order:.2}, finest / beam = {last:.6}");
    // Already 1e-6 from its limit on the 4 × 1 mesh (the limit is 2.7e-5 above the beam: plate
    // against beam theory): the changes shrink, the order estimate is round-off dominated.
    assert!((last - 1.0).abs() < 1e-4, "finest mesh {last} of the beam value");
    let change = |i: usize| (results[i] - results[i + 1]).abs() / exact;
    assert!(change(0) < 1e-4 && change(1) < change(0) && change(2) < change(1), "not converging: {results:?}");
}

#[test]
fn triangular_cantilever_converges_to_the_triangular_beam() {
    // w(x) = 40 (1 − x/L): δ = 12 P L / (40 E t³) ∫ (L − x) dx = 6 P L³ / (40 E t³).
    let exact = 6.0 * P * L.powi(3) / (40.0 * E * T.powi(3));
    let mut results = Vec::new();
    for n in [1usize, 2, 4, 8] {
        let mut q = Quads::flat();
        q.triangle([[0.0, -20.0], [L, 0.0], [0.0, 20.0]], 0, n);
        let apex = q.node([L, 0.0]);
        let d = tip_deflection(&q, &[(apex, 1.0)]);
        eprintln!("triangle, 3 quads × {n}×{n}: apex deflection / beam = {:.6}", d / exact);
        results.push(d);
    }
    let order = observed_order(&results);
    let last = results[results.len() - 1] / exact;
    eprintln!("triangle: observed order {order:.2}, finest / beam = {last:.6}");
    assert!((last - 1.0).abs() < 2e-2, "finest mesh {last} of the beam value");
    assert!(order > 1.8, "observed order {order}");
}
