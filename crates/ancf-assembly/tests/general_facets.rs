//! Patch tests of general quad facets (`docs/general-facets.md`, issue 12 items 1 and 3) on
//! distorted meshes built with `QuadSheet`: trapezoids, kites, triangles split into three quads,
//! a crease between two split triangles and a degree-6 vertex. Rigid motions give zero energy and
//! force, a uniform membrane stretch gives the analytic energy, zero force on every interior
//! unknown and zero curvature; edge curves of neighbouring elements coincide; the mass is ρ t A.
mod common;
#[path = "common/quads.rs"]
mod quads;

use ancf_assembly::{CreaseCoefficient, CreaseSpec, GvecKind, Model, SheetMesh, System};
use ancf_element::{PlateSettings, Vec3};
use common::*;
use nalgebra::Matrix3;
use quads::*;
use tsda::Actuation;

const E: f64 = 7090.0;
const NU: f64 = 0.187;
const T: f64 = 0.127;
const RHO: f64 = 1.384e-9;

/// The five meshes, each flat (XY) and tilted into 3D by a rigid placement.
fn meshes() -> Vec<(&'static str, SheetMesh, Matrix3<f64>)> {
    let mut rng = Rng(7);
    let tilt = rng.rotation();
    let mut out = Vec::new();
    for (placed, rotation) in [("flat", Matrix3::identity()), ("tilted", tilt)] {
        let build = |f: &dyn Fn(&mut Quads)| {
            let mut q = Quads::new(rotation, Vec3::new(3.0, -2.0, 5.0));
            f(&mut q);
            q.build()
        };
        let _ = placed;
        out.push(("trapezoids", build(&trapezoids), rotation));
        out.push(("kites", build(&kites), rotation));
        out.push(("split triangle", build(&|q| q.triangle([[0.0, 0.0], [24.0, 3.0], [7.0, 19.0]], 0, 2)), rotation));
        out.push(("creased triangles", build(&|q| creased_triangles(q, 2)), rotation));
        out.push(("degree-6 vertex", build(&|q| degree_six(q, 2)), rotation));
        out.push(("T-junction", build(&|q| t_junction(q, 2)), rotation));
        out.push(("L-shape", build(&|q| l_shape(q, 2)), rotation));
    }
    out
}

fn system(mesh: SheetMesh, creases: bool) -> System {
    let mut model = Model::from_sheet(mesh, pet(), PlateSettings::default()).unwrap();
    if creases {
        let spec = CreaseSpec {
            stiffness: CreaseCoefficient::PerNode(0.5),
            damping: CreaseCoefficient::PerNode(0.0),
            actuator: Actuation::None,
        };
        model.add_crease_tsdas(&spec).unwrap();
    }
    System::new(model).unwrap()
}

/// Full state of the affine motion `x ↦ A x + c` of the reference (gradients ↦ A g).
fn affine(system: &System, a: &Matrix3<f64>, c: Vec3) -> Vec<Vec3> {
    let r = system.model().reference_state();
    rigid(system, &r, a, c)
}

fn energy(system: &System, full: &[Vec3]) -> (f64, f64, Vec<f64>) {
    let q = free_from_full(system, full);
    let mut ws = system.workspace();
    let e = system.energy(&mut ws, &q, &vec![0.0; q.len()], 0.0).unwrap();
    (e.membrane, e.bending + e.connector_potential, force_only(system, &q, &vec![0.0; q.len()], 0.0))
}

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn area(mesh: &SheetMesh) -> f64 {
    // Exact area of the bilinear (planar) quads: half the cross product of the diagonals.
    mesh.elements
        .iter()
        .map(|e| {
            let x = e.nodes.map(|n| mesh.nodes[n].reference);
            0.5 * (x[2] - x[0]).cross(&(x[3] - x[1])).norm()
        })
        .sum()
}

/// In-plane stretch and shear in the sheet's flat frame, placed by `rotation`.
fn stretch(rotation: &Matrix3<f64>) -> (Matrix3<f64>, [f64; 3]) {
    let f = Matrix3::new(1.01, 0.006, 0.0, 0.0, 0.996, 0.0, 0.0, 0.0, 1.0);
    let green = 0.5 * (f.transpose() * f - Matrix3::identity());
    (rotation * f * rotation.transpose(), [green[(0, 0)], green[(1, 1)], green[(0, 1)]])
}

/// Unknowns of nodes on the sheet boundary (nodes with a boundary ray), by the flat geometry:
/// a node is interior if every edge at it is shared by two elements.
fn interior_dofs(system: &System, mesh: &SheetMesh) -> Vec<usize> {
    let mut count = std::collections::HashMap::new();
    for e in &mesh.elements {
        for k in 0..4 {
            let (a, b) = (e.nodes[k], e.nodes[(k + 1) % 4]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut boundary = vec![false; mesh.nodes.len()];
    for (&(a, b), &c) in &count {
        if c == 1 {
            boundary[a] = true;
            boundary[b] = true;
        }
    }
    let mut dofs = Vec::new();
    for (g, gv) in system.model().gvecs().iter().enumerate() {
        if !boundary[gv.node.unwrap()] {
            dofs.extend((0..3).filter_map(|c| system.free_index(g, c)));
        }
    }
    dofs
}

#[test]
fn reference_is_stress_free_and_rigid_motions_give_zero_energy_and_force() {
    let mut rng = Rng(11);
    for (name, mesh, rotation) in meshes() {
        let sys = system(mesh, true);
        let scale = inf(&energy(&sys, &affine(&sys, &stretch(&rotation).0, Vec3::zeros())).2);
        let (m0, b0, f0) = energy(&sys, &sys.model().reference_state());
        assert!(m0 < 1e-20 && b0 < 1e-20, "{name}: reference energy {m0:e} {b0:e}");
        assert!(inf(&f0) < 1e-11 * scale, "{name}: reference force {:e}", inf(&f0));
        for _ in 0..2 {
            let q = rng.rotation();
            let (m, b, f) = energy(&sys, &affine(&sys, &q, 10.0 * rng.vec()));
            eprintln!("{name}: rigid motion energy {m:.1e} + {b:.1e}, force {:.1e} (1 % stretch {scale:.1e})", inf(&f));
            assert!(m < 1e-18 && b < 1e-18, "{name}: rigid-motion energy {m:e} {b:e}");
            assert!(inf(&f) < 1e-10 * scale, "{name}: rigid-motion force {:e} (1 % stretch: {scale:e})", inf(&f));
        }
    }
}

#[test]
fn uniform_membrane_stretch_is_reproduced_exactly() {
    for (name, mesh, rotation) in meshes() {
        let a_total = area(&mesh);
        let sys = system(mesh.clone(), true);
        let (a, [e11, e22, e12]) = stretch(&rotation);
        let (m, b, f) = energy(&sys, &affine(&sys, &a, Vec3::new(0.3, -0.2, 0.1)));
        let exact = 0.5 * T * a_total * E / (1.0 - NU * NU)
            * (e11 * e11 + e22 * e22 + 2.0 * NU * e11 * e22 + 2.0 * (1.0 - NU) * e12 * e12);
        assert!((m / exact - 1.0).abs() < 1e-11, "{name}: membrane {m} vs analytic {exact}");
        assert!(b < 1e-14 * exact, "{name}: bending + crease energy {b:e} in a flat stretch");
        // Patch test proper: the uniform field is in equilibrium at every interior unknown
        // (facet interiors, crease nodes, the degree-6 vertex).
        let interior = interior_dofs(&sys, &mesh);
        let worst = interior.iter().map(|&i| f[i].abs()).fold(0.0, f64::max);
        eprintln!(
            "{name}: membrane/analytic − 1 = {:.1e}, interior residual {:.1e} of {:.1e} ({} interior DOF)",
            m / exact - 1.0,
            worst,
            inf(&f),
            interior.len()
        );
        assert!(
            !interior.is_empty() && worst < 1e-10 * inf(&f),
            "{name}: interior residual {worst:e} of {:e}",
            inf(&f)
        );
    }
}

#[test]
fn edge_curves_of_neighbouring_elements_coincide() {
    let corners = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut rng = Rng(5);
    for (name, mesh, _) in meshes() {
        let sys = system(mesh.clone(), false);
        let full: Vec<Vec3> = sys.model().reference_state().iter().map(|x| x + 0.3 * rng.vec()).collect();
        let mut edges = std::collections::HashMap::new();
        for (ei, e) in mesh.elements.iter().enumerate() {
            for k in 0..4 {
                edges
                    .entry((e.nodes[k].min(e.nodes[(k + 1) % 4]), e.nodes[k].max(e.nodes[(k + 1) % 4])))
                    .or_insert_with(Vec::new)
                    .push((ei, k));
            }
        }
        let mut checked = 0;
        for (&(p, _), sides) in edges.iter().filter(|(_, s)| s.len() == 2) {
            for u in [0.2, 0.5, 0.85] {
                let at = |(ei, k): (usize, usize)| {
                    let (a, b) = if mesh.elements[ei].nodes[k] == p { (k, (k + 1) % 4) } else { ((k + 1) % 4, k) };
                    let l = [0, 1].map(|c| corners[a][c] + u * (corners[b][c] - corners[a][c]));
                    sys.material_point(&full, ei, l).unwrap()
                };
                let gap = (at(sides[0]) - at(sides[1])).amax();
                assert!(gap < 1e-11 * 30.0, "{name}: edge curves {gap:e} apart");
            }
            checked += 1;
        }
        assert!(checked > 0, "{name}");
    }
}

#[test]
fn mass_is_density_times_thickness_times_area_and_gravity_the_weight() {
    for (name, mesh, _) in meshes() {
        let a_total = area(&mesh);
        let sys = system(mesh.clone(), false);
        let m = dense(&sys, sys.mass());
        let u: Vec<f64> = (0..sys.dof_free()).map(|_| 0.0).collect();
        let mut u = u;
        for (g, gv) in sys.model().gvecs().iter().enumerate() {
            if gv.kind == GvecKind::Position {
                u[sys.free_index(g, 0).unwrap()] = 1.0;
            }
        }
        let mu: f64 = (0..u.len()).map(|i| u[i] * (0..u.len()).map(|j| m[i][j] * u[j]).sum::<f64>()).sum();
        assert!((mu / (RHO * T * a_total) - 1.0).abs() < 1e-12, "{name}: mass {mu:e} vs {:e}", RHO * T * a_total);
        // Gravity's consistent load is the weight: lifting the sheet by d costs m g·d.
        let mut model = Model::from_sheet(mesh.clone(), pet(), PlateSettings::default()).unwrap();
        let g = Vec3::new(1.0, -2.0, -9810.0);
        model.set_gravity(g).unwrap();
        let sys = System::new(model).unwrap();
        let d = Vec3::new(0.3, 0.2, 1.5);
        let full = affine(&sys, &Matrix3::identity(), d);
        let q = free_from_full(&sys, &full);
        let e = sys.energy(&mut sys.workspace(), &q, &vec![0.0; q.len()], 0.0).unwrap();
        let weight = RHO * T * a_total * g.dot(&d);
        assert!(
            (e.gravity_potential / -weight - 1.0).abs() < 1e-12,
            "{name}: gravity {:e} vs {:e}",
            e.gravity_potential,
            -weight
        );
    }
}

#[test]
fn dof_counts_follow_the_node_rules() {
    let per_node = |mesh: &SheetMesh, n: usize| 3 * mesh.gvecs.iter().filter(|g| g.node == Some(n)).count();
    let mut q = Quads::flat();
    degree_six(&mut q, 2);
    let mesh = q.build();
    let vertex = mesh.nodes.iter().position(|n| n.flat == [0.0, 0.0]).unwrap();
    assert_eq!(per_node(&mesh, vertex), 3 + 3 * 6, "degree-6 vertex: r + one tangent per ray");
    assert_eq!(mesh.crease_nodes.len(), 6 * 3, "6 crease segments with 3 nodes each");
    // A straight crease node (mid-ray) carries r, t, y_a, y_b; a ray end on the boundary r + 3 tangents.
    for cn in &mesh.crease_nodes {
        let n = per_node(&mesh, cn.node);
        assert!(cn.node == vertex || n == 12, "crease node {}: {n} DOF", cn.node);
    }
    let mut q = Quads::flat();
    q.triangle([[0.0, 0.0], [24.0, 3.0], [7.0, 19.0]], 0, 1);
    let mesh = q.build();
    assert_eq!(3 * mesh.gvecs.len(), 7 * 9, "split triangle: 7 nodes of r, F (or two tangents)");
    assert!(mesh.elements.iter().flat_map(|e| e.slots).any(|s| s.len() == 2), "combinations are used");
    // Crease between two split triangles: diagonal nodes carry 12 DOF, the rest 9.
    let mut q = Quads::flat();
    creased_triangles(&mut q, 1);
    let mesh = q.build();
    assert_eq!(mesh.crease_nodes.len(), 3);
    assert_eq!(3 * mesh.gvecs.len(), 3 * 12 + 8 * 9);
    // T-junction: r, the shared tangent of the two collinear rays, the third ray's tangent and the
    // straight sector's y.
    let mut q = Quads::flat();
    t_junction(&mut q, 1);
    let mesh = q.build();
    let junction = mesh.nodes.iter().position(|n| n.flat == [10.0, 0.0]).unwrap();
    assert_eq!(per_node(&mesh, junction), 12);
    assert_eq!(mesh.segments.len(), 3, "two collinear rays of different segments, one ending crease");
}
