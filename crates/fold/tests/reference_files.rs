//! Every third-party FOLD file in `../shared/reference/fold/` (read in place, never copied; see
//! its `SOURCES.md`) parses, every frame validates, and a few facts of each hold.
use fold_format::{Assignment, Fold, Frame, InputDimension, Summary};
use std::path::{Path, PathBuf};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold");

fn path(name: &str) -> PathBuf {
    Path::new(DIR).join(name)
}

fn read(name: &str) -> Fold {
    Fold::from_path(path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn frame(name: &str, i: usize) -> Frame {
    read(name).frame(i).unwrap_or_else(|e| panic!("{name} frame {i}: {e}"))
}

/// Frame 0 of a file Origami Simulator wrote (checked from `file_creator`).
fn simulator_export(name: &str) -> Frame {
    let fold = read(name);
    assert!(fold.file().is_origami_simulator_export(), "{name}");
    fold.frame(0).unwrap()
}

/// The distinct fold angles of the edges assigned `a`.
fn fold_angles(f: &Frame, a: Assignment) -> Vec<Option<f64>> {
    let mut angles: Vec<Option<f64>> = f.edges_where(|b| b == a).iter().map(|&e| f.edges()[e].fold_angle).collect();
    angles.sort_by(|x, y| x.partial_cmp(y).unwrap());
    angles.dedup();
    angles
}

fn faces(s: &Summary, n: usize) -> usize {
    s.faces_by_size.get(&n).copied().unwrap_or(0)
}

#[test]
fn every_file_parses_and_every_frame_validates() {
    let mut names: Vec<String> = std::fs::read_dir(DIR)
        .unwrap_or_else(|e| panic!("{DIR}: {e}"))
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".fold"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 10, "{names:?}");
    for name in &names {
        let fold = read(name);
        for i in 0..fold.frame_count() {
            let frame = fold.frame(i).unwrap_or_else(|e| panic!("{name} frame {i}: {e}"));
            for w in frame.warnings() {
                println!("{name} frame {i}: warning: {w}");
            }
            assert!(frame.warnings().is_empty(), "{name} frame {i} has warnings");
            println!("{name}\n{}", frame.summary());
        }
        let outcome = fold_format::fuzz_one(&std::fs::read(path(name)).unwrap());
        assert_eq!((outcome.valid_frames, outcome.invalid_frames), (fold.frame_count(), 0), "{name}");
    }
}

#[test]
fn miura_ori_with_boundary_triangles() {
    let f = frame("074_miuraoripa_Miura-ori.fold", 0);
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces), (81, 152, 72));
    assert_eq!((faces(&s, 4), faces(&s, 3)), (56, 16));
    assert_eq!(s.assignment_letters(), "BMV");
    assert_eq!(s.edges_assigned(Assignment::Boundary), 32);
    assert_eq!(s.boundary_edges, 32);
    assert_eq!(s.edges_with_fold_angle, 0);
    assert_eq!(f.input_dimension(), InputDimension::Two);
    assert_eq!(f.metres_per_unit(), None, "no frame_unit: the scene must give unit = ...");
    assert_eq!(read("074_miuraoripa_Miura-ori.fold").frame_count(), 1);
}

#[test]
fn traditional_crane() {
    let s = frame("004_traditional_Crane.fold", 0).summary();
    assert_eq!((s.vertices, s.edges, s.faces), (58, 129, 72));
    assert_eq!((faces(&s, 4), faces(&s, 3)), (32, 40));
    assert_eq!(s.assignment_letters(), "BMVF");
    assert_eq!(s.max_interior_degree, 8);
}

#[test]
fn crane_with_every_assignment_letter() {
    let f = frame("crane-cp-bmvfcj-simple.fold", 0);
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces), (68, 157, 90));
    assert_eq!((faces(&s, 3), faces(&s, 4), faces(&s, 5)), (62, 26, 2));
    assert_eq!(s.assignment_letters(), "BMVFUCJ");
    assert_eq!(s.max_interior_degree, 10);
    assert_eq!(s.edges_with_fold_angle, 157);
    // The two cuts run between two faces (a slit in the middle of the sheet): not topological
    // boundary, but free edges for the scene's `boundary` set.
    let cuts = f.edges_where(|a| a == Assignment::Cut);
    assert_eq!(cuts.len(), 2);
    assert!(cuts.iter().all(|&e| f.topology().edge_faces(e).len() == 2));
    assert_eq!(f.edges_where(Assignment::is_free_edge).len(), 14 + 2);
    assert_eq!(fold_angles(&f, Assignment::Mountain), vec![Some(-180.0)]);
    assert_eq!(fold_angles(&f, Assignment::Join), vec![Some(0.0)]);
}

#[test]
fn huffman_waterbomb_is_an_origami_simulator_export_in_the_xz_plane() {
    let f = simulator_export("huffmanWaterbomb.fold");
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces), (440, 1237, 798));
    assert_eq!(faces(&s, 3), 798);
    assert_eq!(s.assignment_letters(), "BMVF");
    assert_eq!(f.input_dimension(), InputDimension::Three);
    assert!(f.has_class("foldedForm"));
    assert_eq!(f.unit().as_str(), "unit");
    // Nearly flat, nearly in the x–z plane: the best-fit plane is tilted 1.5° from it and the
    // farthest vertex is 1.1e-5 of the sheet diagonal off that plane (issue 12's figure).
    let plane = f.sheet_plane().unwrap();
    assert!(plane.normal[1].abs() > 0.999, "normal {:?}", plane.normal);
    let off = plane.max_distance / f.diagonal();
    assert!((1.0e-5..1.2e-5).contains(&off), "{off:e}");
    assert_eq!(fold_angles(&f, Assignment::Boundary), vec![None], "B edges carry null");
    assert_eq!(fold_angles(&f, Assignment::Mountain), vec![Some(-90.0)]);
    assert_eq!(fold_angles(&f, Assignment::Valley), vec![Some(180.0)]);
}

#[test]
fn waterbomb_base() {
    let f = simulator_export("waterbombBase.fold");
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces, faces(&s, 3)), (9, 16, 8, 8));
    assert_eq!((s.max_vertex_degree, s.max_interior_degree), (8, 8));
    let plane = f.sheet_plane().unwrap();
    assert!(plane.normal[1].abs() > 0.999_999, "x–z plane: {:?}", plane.normal);
    let off = plane.max_distance / f.diagonal();
    assert!(off < 1e-9, "flat to float noise (y ≈ -8e-6 everywhere): {off:e}");
    assert_eq!(fold_angles(&f, Assignment::Boundary), vec![None]);
    assert_eq!(fold_angles(&f, Assignment::Mountain), vec![Some(-180.0)]);
    assert_eq!(fold_angles(&f, Assignment::Valley), vec![Some(90.0)]);
}

#[test]
fn rigidly_folded_square_twist_is_3d_only() {
    let f = frame("squaretwist.fold", 0);
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces, faces(&s, 4)), (16, 24, 9, 9));
    assert_eq!(s.assignment_letters(), "BMV");
    assert!(f.has_class("foldedForm"));
    assert_eq!(f.input_dimension(), InputDimension::Three);
    let plane = f.sheet_plane().unwrap();
    assert!(plane.max_distance / f.diagonal() > 1e-2, "folded, not flat");
    for i in 0..f.faces().len() {
        let p = f.face_plane(i).unwrap();
        assert!(p.max_distance / f.diagonal() < 1e-4, "face {i} is planar");
    }
}

#[test]
fn square_twist_with_a_folded_child_frame() {
    let fold = read("square-twist.fold");
    assert_eq!(fold.frame_count(), 2);
    assert_eq!((fold.parent(1), fold.inherits(1)), (Some(0), true));
    let (cp, folded) = (fold.frame(0).unwrap(), fold.frame(1).unwrap());
    assert!(cp.has_class("creasePattern") && folded.has_class("foldedForm"));
    assert_eq!(folded.edges(), cp.edges(), "edges inherited");
    assert_eq!(folded.faces(), cp.faces(), "faces inherited");
    assert_ne!(folded.vertices(), cp.vertices(), "own coordinates");
    assert_eq!(folded.input_dimension(), InputDimension::Two, "flat-folded form in 2D");
    assert_eq!(cp.summary().assignment_letters(), "BMV");
}

#[test]
fn panels_with_partial_targets() {
    let fold = read("panels-6x2-90deg.fold");
    assert_eq!(fold.frame_count(), 2);
    let f = fold.frame(0).unwrap();
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces, faces(&s, 4)), (21, 32, 12, 12));
    let mut targets: Vec<i64> = f.edges().iter().filter_map(|e| e.fold_angle).map(|a| a as i64).collect();
    targets.sort();
    targets.dedup();
    assert_eq!(targets, vec![-180, -90, 0, 90, 180]);
    let child = fold.frame(1).unwrap();
    assert_eq!(child.input_dimension(), InputDimension::Three);
    assert_eq!(child.edges(), f.edges());
}

#[test]
fn strip_weave_with_a_non_convex_hexagon() {
    let fold = read("strip-weave-concave.fold");
    assert_eq!(fold.frame_count(), 2);
    let s = fold.frame(0).unwrap().summary();
    assert_eq!((s.vertices, s.edges, s.faces), (18, 24, 7));
    assert_eq!((faces(&s, 4), faces(&s, 6)), (6, 1));
    assert_eq!(s.assignment_letters(), "BV");
    assert!(fold.frame(1).is_ok());
}

#[test]
fn box_pleat_is_large_and_exactly_flat_in_xz() {
    let f = simulator_export("BoxPleatInOutWave.fold");
    let s = f.summary();
    assert_eq!((s.vertices, s.edges, s.faces, faces(&s, 4)), (2601, 5100, 2500, 2500));
    assert_eq!(s.assignment_letters(), "BMVF");
    assert_eq!(s.max_vertex_degree, 4);
    let plane = f.sheet_plane().unwrap();
    assert_eq!(plane.normal[1].abs(), 1.0, "y = 0 exactly: the normal is exactly ±y");
    assert_eq!(plane.max_distance, 0.0);
}
