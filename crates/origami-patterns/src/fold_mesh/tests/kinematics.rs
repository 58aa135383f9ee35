//! `rigid_fold`: the closure Jacobian against finite differences, a flat-foldable degree-4 vertex
//! on both of its branches against the closed form, the generator's Miura-ori angles, the ORIPA
//! Miura-ori, a waterbomb base, and the errors (driver, not rigidly foldable, wrong-sign branch).

use super::frame;
use crate::fold_mesh::kinematics::{closure, vertex_loops};
use crate::fold_mesh::rigid_fold::sheet_top;
use crate::fold_mesh::{
    flat_reference, fold_by_angles, rigid_fold_angles, rigid_fold_reference, FoldMeshError, RigidFoldDriver,
};
use crate::{miura_ori, MiuraFoldState, MiuraParameters};
use fold_format::{Assignment, Fold, Frame};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold");

fn read(name: &str) -> Frame {
    Fold::from_path(format!("{DIR}/{name}")).unwrap().frame(0).unwrap()
}

/// One interior vertex at the origin with creases along `rays` (radians, increasing), each of
/// length 10, assigned `letters`; triangles between neighbouring rays, B edges outside.
fn vertex(rays: &[f64], letters: &[&str]) -> Frame {
    let mut coords = vec![[0.0, 0.0]];
    coords.extend(rays.iter().map(|a| [10.0 * a.cos(), 10.0 * a.sin()]));
    let d = rays.len();
    let mut edges: Vec<[usize; 2]> = (1..=d).map(|k| [0, k]).collect();
    edges.extend((1..=d).map(|k| [k, k % d + 1]));
    let mut assignment: Vec<String> = letters.iter().map(|l| format!("{l:?}")).collect();
    assignment.extend((0..d).map(|_| "\"B\"".to_string()));
    let faces: Vec<[usize; 3]> = (1..=d).map(|k| [0, k, k % d + 1]).collect();
    frame(&format!(
        r#"{{"vertices_coords": {coords:?}, "edges_vertices": {edges:?}, "edges_assignment": [{}],
        "faces_vertices": {faces:?}}}"#,
        assignment.join(", ")
    ))
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

#[test]
fn closure_jacobian_matches_finite_differences() {
    for (rays, letters) in [
        (vec![0.0, deg(50.0), deg(120.0), deg(250.0)], vec!["V", "M", "V", "V"]),
        (vec![0.0, deg(60.0), deg(120.0), deg(180.0), deg(240.0), deg(300.0)], vec!["M", "V", "M", "V", "M", "V"]),
    ] {
        let f = vertex(&rays, &letters);
        let flat = flat_reference(&f, "v.fold").unwrap();
        let loops = vertex_loops(&f, &flat, &sheet_top(&f, "v.fold").unwrap());
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].vertex, 0);
        // Any angles, far from closure: the Jacobian is exact everywhere.
        let angles: Vec<f64> =
            (0..f.edges().len()).map(|e| 0.3 + 0.17 * e as f64 * if e % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let mut jac = Vec::new();
        let r = closure(&loops[0], &angles, &mut jac);
        assert!(r.norm() > 0.1, "not a closed state: {r:?}");
        let mut scratch = Vec::new();
        for (h, analytic) in loops[0].hinges.iter().zip(&jac) {
            let mut plus = angles.clone();
            let mut minus = angles.clone();
            let step = 1e-6;
            plus[h.edge] += step;
            minus[h.edge] -= step;
            let fd =
                (closure(&loops[0], &plus, &mut scratch) - closure(&loops[0], &minus, &mut scratch)) / (2.0 * step);
            // Central differences: error ~ step² × third derivative (≤ 1) ≈ 1e-12, plus round-off 1e-16 / 1e-6.
            assert!((fd - analytic).norm() < 1e-9, "edge {}: fd {fd:?} analytic {analytic:?}", h.edge);
        }
    }
}

/// A flat-foldable degree-4 vertex (sector angles α, β, π − α, π − β; crease 1 between the π − β
/// and α sectors): on the branch where creases 1 and 3 fold alike, ρ₃ = ρ₁, ρ₄ = −ρ₂ and
/// tan(ρ₂/2) = −cos((α+β)/2) / cos((α−β)/2) · tan(ρ₁/2); on the other, ρ₃ = −ρ₁, ρ₄ = ρ₂ and
/// tan(ρ₂/2) = sin((α+β)/2) / sin((α−β)/2) · tan(ρ₁/2) (Huffman; Tachi 2009, Evans et al. 2015).
#[test]
fn flat_foldable_degree_4_vertex_follows_the_closed_form() {
    let (alpha, beta) = (deg(50.0), deg(70.0));
    let rays = [0.0, alpha, alpha + beta, alpha + beta + std::f64::consts::PI - alpha];
    for rho1 in [deg(10.0), deg(40.0), deg(100.0), deg(170.0)] {
        let half = (rho1 / 2.0).tan();
        let same = 2.0 * (-((alpha + beta) / 2.0).cos() / ((alpha - beta) / 2.0).cos() * half).atan();
        let opposite = 2.0 * (((alpha + beta) / 2.0).sin() / ((alpha - beta) / 2.0).sin() * half).atan();
        for (letters, expected) in [
            (["V", "M", "V", "V"], [rho1, same, rho1, -same]),
            (["V", "M", "M", "M"], [rho1, opposite, -rho1, opposite]),
        ] {
            let f = vertex(&rays, &letters);
            let angles = rigid_fold_angles(&f, "v.fold", RigidFoldDriver { edge: 0, angle: rho1 }).unwrap();
            for k in 0..4 {
                // Closure to 1e-11 rad; the angles follow to a few times that (well-conditioned vertex).
                assert!(
                    (angles[k] - expected[k]).abs() < 1e-9,
                    "{letters:?} at {}°: crease {k} {}° expected {}°",
                    rho1.to_degrees(),
                    angles[k].to_degrees(),
                    expected[k].to_degrees()
                );
            }
            assert!(angles[4..].iter().all(|&a| a == 0.0), "boundary edges fold 0");
            fold_by_angles(&f, "v.fold", angles).unwrap();
        }
    }
}

/// The generator's Miura-ori (its flat pattern, assignments only) driven by one zigzag crease at the
/// generator's zigzag angle gives every crease the generator's measured fold angle.
#[test]
fn generator_miura_angles_from_one_crease() {
    for (gamma, zigzag) in [(60.0, 80.0), (45.0, 30.0), (70.0, 150.0)] {
        let p = MiuraParameters {
            cells: [2, 3],
            gamma: deg(gamma),
            state: MiuraFoldState::ZigzagFoldAngle(deg(zigzag)),
            ..MiuraParameters::paper_2x2()
        };
        let pattern = miura_ori(&p).unwrap();
        let folded = Fold::parse(&pattern.to_fold("Miura")).unwrap().frame(0).unwrap();
        let flat = crate::fold_document::tests::flat_pattern_of(&pattern, &folded);
        let expected: Vec<f64> = flat.edges().iter().map(|e| e.fold_angle.unwrap_or(0.0).to_radians()).collect();
        // A zigzag crease: the M/V edge whose angle has the zigzag magnitude.
        let driver =
            (0..expected.len()).find(|&e| (expected[e].abs() - deg(zigzag)).abs() < 1e-9).expect("a zigzag crease");
        let angles =
            rigid_fold_angles(&flat, "miura.fold", RigidFoldDriver { edge: driver, angle: expected[driver] }).unwrap();
        for e in 0..expected.len() {
            assert!(
                (angles[e] - expected[e]).abs() < 1e-9,
                "γ {gamma}°: edge {e} {}° expected {}°",
                angles[e].to_degrees(),
                expected[e].to_degrees()
            );
        }
    }
}

/// The ORIPA Miura-ori (45° parallelograms, boundary triangles, no `edges_foldAngle`): driven by a
/// zigzag (diagonal) crease, every diagonal folds like it and every straight crease like the
/// generator's straight creases of the same geometry; the boundary triangles' creases (in no loop)
/// take the driver's magnitude.
#[test]
fn oripa_miura_folds_like_the_generator() {
    let f = read("074_miuraoripa_Miura-ori.fold");
    let angle = deg(80.0);
    let driver = 18; // [16, 26], V, a diagonal
    assert_eq!(f.edges()[driver].assignment, Assignment::Valley);
    let r = rigid_fold_reference(&f, "oripa.fold", RigidFoldDriver { edge: driver, angle }).unwrap();
    let p = MiuraParameters {
        a: 0.125,
        b: 0.125 * 2f64.sqrt(),
        gamma: deg(45.0),
        state: MiuraFoldState::ZigzagFoldAngle(angle),
        ..MiuraParameters::paper_2x2()
    };
    let generator = Fold::parse(&miura_ori(&p).unwrap().to_fold("Miura")).unwrap().frame(0).unwrap();
    let straight = generator
        .edges()
        .iter()
        .filter_map(|e| e.fold_angle.filter(|a| (a.abs() - 80.0).abs() > 1e-6 && *a != 0.0))
        .map(f64::abs)
        .next()
        .unwrap()
        .to_radians();
    let mut counts = [0; 2];
    for (e, edge) in f.edges().iter().enumerate() {
        let sign = match edge.assignment {
            Assignment::Mountain => -1.0,
            Assignment::Valley => 1.0,
            _ => {
                assert_eq!(r.fold_angles[e], 0.0);
                continue;
            }
        };
        let [a, b] = edge.vertices;
        let diagonal = (f.vertices()[a][0] - f.vertices()[b][0]).abs() > 1e-9
            && (f.vertices()[a][1] - f.vertices()[b][1]).abs() > 1e-9;
        let expected = sign * if diagonal { angle } else { straight };
        assert!(
            (r.fold_angles[e] - expected).abs() < 1e-9,
            "edge {e}: {}° expected {}°",
            r.fold_angles[e].to_degrees(),
            expected.to_degrees()
        );
        counts[usize::from(diagonal)] += 1;
    }
    assert_eq!(counts, [56, 64]);
}

#[test]
fn waterbomb_base_folds_rigidly_with_its_assignments() {
    // Degree 8 at the centre: several freedoms; the driver fixes one valley, the solve finds a
    // folding nearest the symmetric start in which every crease folds its assignment's way.
    let f = read("waterbombBase.fold");
    let driver = (0..f.edges().len()).find(|&e| f.edges()[e].assignment == Assignment::Valley).unwrap();
    let r = rigid_fold_reference(&f, "waterbomb.fold", RigidFoldDriver { edge: driver, angle: deg(60.0) }).unwrap();
    assert!((r.fold_angles[driver] - deg(60.0)).abs() < 1e-15);
    for (e, edge) in f.edges().iter().enumerate() {
        let a = r.fold_angles[e];
        match edge.assignment {
            Assignment::Valley => assert!(a > deg(1.0), "valley {e}: {}°", a.to_degrees()),
            Assignment::Mountain => assert!(a < -deg(1.0), "mountain {e}: {}°", a.to_degrees()),
            _ => assert_eq!(a, 0.0),
        }
    }
}

#[test]
fn driver_errors_name_the_edge() {
    let f = vertex(&[0.0, deg(50.0), deg(120.0), deg(250.0)], &["V", "M", "V", "V"]);
    let cases = [
        (RigidFoldDriver { edge: 99, angle: 0.5 }, "no such edge"),
        (RigidFoldDriver { edge: 5, angle: 0.5 }, "is B"),
        (RigidFoldDriver { edge: 1, angle: 0.5 }, "is a mountain"),
        (RigidFoldDriver { edge: 0, angle: -0.5 }, "is a valley"),
        (RigidFoldDriver { edge: 0, angle: 4.0 }, "within (-180°, 180°)"),
        (RigidFoldDriver { edge: 0, angle: f64::NAN }, "must be finite"),
    ];
    for (driver, text) in cases {
        let e = rigid_fold_angles(&f, "v.fold", driver).unwrap_err();
        assert!(matches!(e, FoldMeshError::RigidFoldDriver { .. }), "{e}");
        let message = e.to_string();
        assert!(message.contains(&format!("edge {}", driver.edge)) && message.contains(text), "{message}");
    }
}

#[test]
fn what_does_not_fold_rigidly_names_the_vertex() {
    // A degree-4 vertex whose sector angles are not flat-foldable and whose creases all valley:
    // its only rigid foldings need a mountain.
    let all_valleys = vertex(&[0.0, deg(80.0), deg(170.0), deg(260.0)], &["V", "V", "V", "V"]);
    let e = rigid_fold_angles(&all_valleys, "v.fold", RigidFoldDriver { edge: 0, angle: deg(30.0) }).unwrap_err();
    match &e {
        FoldMeshError::RigidFoldSign { edge, .. } => assert!(*edge < 4, "{e}"),
        FoldMeshError::NotRigidlyFoldable { vertex, .. } => assert_eq!(*vertex, 0, "{e}"),
        _ => panic!("{e}"),
    }
    // Degree 3: one crease more than a face can turn about without bending: only flat closes.
    let three = vertex(&[0.0, deg(120.0), deg(240.0)], &["V", "M", "M"]);
    let e = rigid_fold_angles(&three, "v.fold", RigidFoldDriver { edge: 0, angle: deg(20.0) }).unwrap_err();
    assert!(matches!(e, FoldMeshError::NotRigidlyFoldable { vertex: 0, .. }), "{e}");
    assert!(e.to_string().contains("vertex 0") && e.to_string().contains("not rigidly foldable"), "{e}");
    // The square twist with its twist assignment: its rigid folding needs another assignment
    // (some of its creases would fold against theirs), refused naming the crease and its vertices.
    let twist = read("square-twist.fold");
    let e = rigid_fold_angles(&twist, "square-twist.fold", RigidFoldDriver { edge: 9, angle: deg(30.0) }).unwrap_err();
    let FoldMeshError::RigidFoldSign { edge, vertices, .. } = &e else { panic!("{e}") };
    assert_eq!(*vertices, twist.edges()[*edge].vertices);
    let text = e.to_string();
    assert!(
        text.contains("not rigidly foldable with these assignments")
            && text.contains(&format!("vertices {}–{}", vertices[0], vertices[1])),
        "{text}"
    );
}
