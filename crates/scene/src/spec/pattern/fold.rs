//! `[pattern] kind = "fold"`: a FOLD file read, validated, put in its stress-free reference,
//! converted to metres and meshed while the scene is read, so every problem names its key and line
//! (the result: [`FoldPattern`]).

use super::PatternTable;
use crate::error::{Result, SceneError};
use crate::spec::cursor::Cx;
use crate::spec::{FoldPattern, FoldReference, PatternSpec, MAX_ELEMENTS};
use crate::units::Dimension;
use fold_format::{Fold, FoldError, Frame};
use origami_patterns::fold_mesh::{self, FoldMesh, FoldMeshError, Placement, RigidFoldDriver};
use std::sync::Arc;

/// The keys of a FOLD pattern besides `kind`.
pub(crate) const KEYS: &[&str] = &["file", "frame", "reference", "element_size", "unit", "rigid_fold"];

/// The quads of the mesh.
pub(crate) fn element_count(spec: &PatternSpec) -> u64 {
    match spec {
        PatternSpec::Fold(f) => f.mesh.quads.len() as u64,
        _ => 0,
    }
}

/// Read the `fold` keys of `[pattern]` (at `line`) and build the pattern.
pub(crate) fn read(cx: &Cx, t: &PatternTable) -> Result<PatternSpec> {
    let line = t.line;
    let file_v = t.need(cx, "file")?;
    let file_line = cx.line(file_v);
    let given = cx.string("pattern.file", file_v)?;
    if given.is_empty() {
        return Err(cx.invalid("pattern.file", file_line, "must name a FOLD file"));
    }
    let file = cx.base.join(given);
    let shown = file.display().to_string();
    let bad_file = |e: &dyn std::fmt::Display| cx.invalid("pattern.file", file_line, format!("{shown}: {e}"));
    let fold = Fold::from_path(&file).map_err(|e| bad_file(&e))?;

    let (frame_index, frame_line) = match t.get("frame") {
        None => (0, line),
        Some(v) => (cx.integer("pattern.frame", cx.line(v), v.get_ref(), 0, 1_000_000)?, cx.line(v)),
    };
    let frame = fold.frame(frame_index).map_err(|e| match e {
        FoldError::NoSuchFrame { .. } => cx.invalid("pattern.frame", frame_line, format!("{shown}: {e}")),
        e => bad_file(&e),
    })?;

    let reference = match t.get("reference") {
        None => FoldReference::Flat,
        Some(v) => match cx.choice("pattern.reference", v, &["flat", "folded", "fold-angles"])? {
            "flat" => FoldReference::Flat,
            "folded" => FoldReference::Folded,
            _ => FoldReference::FoldAngles,
        },
    };

    let rigid_fold = super::fold_rigid::read(cx, t, &frame, reference)?;

    let metres_per_unit = match (t.get("unit"), frame.metres_per_unit()) {
        (Some(v), _) => cx.positive("pattern.unit", v, Dimension::LENGTH)?,
        (None, Some(m)) => m,
        (None, None) => {
            return Err(SceneError::Missing {
                key: "pattern.unit".into(),
                line,
                reason: format!(
                "{shown} has frame_unit \"{}\", which is no length: say what one file unit is, e.g. unit = \"1 mm\"",
                frame.unit().as_str()
            ),
            })
        }
    };

    let size_v = t.need(cx, "element_size")?;
    let element_size = cx.positive("pattern.element_size", size_v, Dimension::LENGTH)?;
    let size_line = cx.line(size_v);

    let (positions, placements) =
        reference_geometry(cx, t, &frame, (reference, rigid_fold), metres_per_unit, &shown, &bad_file)?;
    let mesh = mesh(cx, &frame, &positions, (element_size, size_line), &shown, &bad_file)?;
    Ok(PatternSpec::Fold(Arc::new(FoldPattern {
        file,
        frame_index,
        reference,
        rigid_fold,
        element_size,
        metres_per_unit,
        frame,
        mesh,
        placements,
    })))
}

/// An error about `pattern.file` (the file named, then what is wrong with it).
type BadFile<'a> = dyn Fn(&dyn std::fmt::Display) -> SceneError + 'a;

/// Vertex positions (m) of the stress-free reference, and for `"fold-angles"` every face's placement.
type Reference = (Vec<[f64; 3]>, Option<Vec<Placement>>);

/// The stress-free vertex positions in metres (and, for `"fold-angles"`, every face's placement:
/// folded by `edges_foldAngle`, or by the kinematics solve of `rigid_fold` when it is given).
fn reference_geometry(
    cx: &Cx,
    t: &PatternTable,
    frame: &Frame,
    (reference, rigid_fold): (FoldReference, Option<RigidFoldDriver>),
    metres_per_unit: f64,
    shown: &str,
    bad_file: &BadFile,
) -> Result<Reference> {
    let line = t.line;
    let (positions, placements) = match reference {
        FoldReference::Flat => (fold_mesh::flat_reference(frame, shown), None),
        FoldReference::Folded => (fold_mesh::folded_reference(frame, shown), None),
        FoldReference::FoldAngles => match rigid_fold.map_or_else(
            || fold_mesh::fold_angle_reference(frame, shown),
            |driver| fold_mesh::rigid_fold_reference(frame, shown, driver),
        ) {
            Ok(folding) => (Ok(folding.positions), Some(folding.placements)),
            Err(e) => (Err(e), None),
        },
    };
    let reference_line = t.get("reference").as_ref().map_or(line, |v| cx.line(v));
    let rigid_line = t.get("rigid_fold").as_ref().map_or(line, |v| cx.line(v));
    let positions = positions.map_err(|e| {
        if let Some(rigid) = super::fold_rigid::error(cx, rigid_line, &e) {
            return rigid;
        }
        match e {
            FoldMeshError::NotFlat { .. } => cx.invalid(
                "pattern.reference",
                reference_line,
                match reference {
                    FoldReference::FoldAngles => format!("{e} (\"fold-angles\" folds a flat crease pattern)"),
                    _ => format!("{e} (a folded form needs reference = \"folded\")"),
                },
            ),
            FoldMeshError::FoldAnglesOpen { .. } => cx.invalid("pattern.reference", reference_line, e.to_string()),
            e => bad_file(&e),
        }
    })?;
    let positions: Vec<[f64; 3]> = positions.iter().map(|p| p.map(|x| x * metres_per_unit)).collect();
    let placements = placements.map(|list| list.iter().map(|p| p.scaled(metres_per_unit)).collect());
    if let Some(v) = positions.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(cx.invalid("pattern.unit", line, format!("vertex {v} is not finite in metres")));
    }

    Ok((positions, placements))
}

/// The mesh of the reference geometry, refused before meshing when it cannot fit
/// [`MAX_ELEMENTS`] elements of `element_size` (at line `size_line`).
fn mesh(
    cx: &Cx,
    frame: &Frame,
    positions: &[[f64; 3]],
    (element_size, size_line): (f64, usize),
    shown: &str,
    bad_file: &BadFile,
) -> Result<FoldMesh> {
    // Every element side along a FOLD edge, spoke or diagonal is at most element_size, so a face of
    // area A needs at least A / element_size² elements: refuse before meshing what cannot fit.
    let area: f64 = (0..frame.faces().len()).map(|f| polygon_area(&frame.faces()[f], positions)).sum();
    let lower = area / (element_size * element_size);
    if lower.is_nan() || lower > MAX_ELEMENTS as f64 {
        return Err(cx.invalid(
            "pattern.element_size",
            size_line,
            format!(
                "the sheet's area {area:.4e} m² needs at least {lower:.0} elements of this size; at most {} \
                 are allowed",
                MAX_ELEMENTS
            ),
        ));
    }
    fold_mesh::mesh_frame(frame, positions, element_size, shown).map_err(|e| match e {
        FoldMeshError::ElementSize { .. } | FoldMeshError::TooManyNodes { .. } => {
            cx.invalid("pattern.element_size", size_line, e.to_string())
        }
        e => bad_file(&e),
    })
}

/// Area of a planar polygon (Newell's vector).
fn polygon_area(face: &[usize], x: &[[f64; 3]]) -> f64 {
    let mut n = [0.0; 3];
    for (k, &a) in face.iter().enumerate() {
        let (p, q) = (x[a], x[face[(k + 1) % face.len()]]);
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}
