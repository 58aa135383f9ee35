//! Every third-party FOLD file in `../shared/reference/fold/` meshes (flat; the 3D-only
//! `squaretwist.fold` folded, each face on its own plane) at element size diagonal / 20 with the
//! invariants of [`super::check`]. The files are read in place, never copied.

use super::check;
use crate::fold_mesh::{flat_reference, folded_reference, mesh_frame};
use fold_format::Fold;
use std::time::Instant;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold");

#[test]
fn every_reference_file_meshes() {
    let Ok(dir) = std::fs::read_dir(DIR) else {
        eprintln!("no reference files at {DIR}: skipped");
        return;
    };
    let mut names: Vec<String> = dir
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".fold"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 10, "{names:?}");
    for name in names {
        let frame = Fold::from_path(format!("{DIR}/{name}")).unwrap().frame(0).unwrap();
        let folded = name == "squaretwist.fold";
        let start = Instant::now();
        let x = if folded { folded_reference(&frame, &name) } else { flat_reference(&frame, &name) };
        let x = x.unwrap_or_else(|e| panic!("{e}"));
        let h = frame.diagonal() / 20.0;
        let mesh = mesh_frame(&frame, &x, h, &name).unwrap_or_else(|e| panic!("{e}"));
        let time = start.elapsed();
        let r = check(&frame, &x, &mesh, h);
        if name == "crane-cp-bmvfcj-simple.fold" {
            // The cut 3–51–27 runs from a border corner to a tip inside the sheet.
            let copies = |v: usize| mesh.set(&format!("vertex-{v}")).map_or(0, |s| s.len());
            assert_eq!((copies(3), copies(51), copies(27)), (2, 2, 1));
            assert_eq!(frame.edges()[93].assignment, fold_format::Assignment::Cut);
        }
        let max_div = mesh.edges.iter().map(|e| e.divisions).max().unwrap_or(0);
        println!(
            "{name}: {} faces → {} quads, {} nodes, divisions ≤ {max_div}, quad aspect ≤ {:.1}, corners ≥ {:.1}°, {} reference, {:.1} ms",
            frame.faces().len(),
            r.quads,
            r.nodes,
            r.aspect,
            r.min_angle,
            if folded { "folded" } else { "flat" },
            time.as_secs_f64() * 1e3
        );
    }
}
