//! `[pattern] rigid_fold = { edge = <i>, angle = "80 deg" }` (with `reference = "fold-angles"`):
//! the reference's fold angles from a rigid-folding kinematics solve driven by FOLD edge `i`
//! (`origami_patterns::fold_mesh::rigid_fold_angles`) instead of the file's `edges_foldAngle`.

use super::PatternTable;
use crate::error::{Result, SceneError};
use crate::spec::cursor::{describe, Cx};
use crate::spec::FoldReference;
use crate::units::Dimension;
use fold_format::Frame;
use origami_patterns::fold_mesh::{FoldMeshError, RigidFoldDriver};

const KEY: &str = "pattern.rigid_fold";

/// The driver of `pattern.rigid_fold`, if given (`None` without the key).
pub(crate) fn read(
    cx: &Cx,
    t: &PatternTable,
    frame: &Frame,
    reference: FoldReference,
) -> Result<Option<RigidFoldDriver>> {
    let Some(v) = t.get("rigid_fold") else { return Ok(None) };
    let line = cx.line(v);
    if reference != FoldReference::FoldAngles {
        return Err(cx.invalid(
            KEY,
            line,
            format!(
                "gives reference = \"fold-angles\" its fold angles; it does nothing with reference = \"{}\"",
                reference.as_str()
            ),
        ));
    }
    let Some(table) = v.get_ref().as_table() else {
        return Err(cx.invalid(
            KEY,
            line,
            format!(
                "expected a table {{ edge = <FOLD edge index>, angle = \"80 deg\" }}, got {}",
                describe(v.get_ref())
            ),
        ));
    };
    if let Some(k) = table.keys().find(|k| !matches!(k.as_str(), "edge" | "angle")) {
        return Err(cx.invalid(&format!("{KEY}.{k}"), line, "unknown key (expected edge and angle)"));
    }
    let need = |k: &str| {
        table.get(k).ok_or_else(|| SceneError::Missing {
            key: format!("{KEY}.{k}"),
            line,
            reason: "rigid_fold needs edge (a FOLD edge index, M or V) and angle (its fold angle, e.g. \"80 deg\")"
                .into(),
        })
    };
    let file_edges = frame.file_edge_count();
    let index = cx.integer(&format!("{KEY}.edge"), line, need("edge")?, 0, file_edges.saturating_sub(1) as u64)?;
    let edge = frame
        .edge_of_file_index(index)
        .ok_or_else(|| cx.invalid(&format!("{KEY}.edge"), line, format!("edges_vertices has no edge {index}")))?;
    let angle = cx.value_num(&format!("{KEY}.angle"), line, need("angle")?, Dimension::ANGLE)?;
    Ok(Some(RigidFoldDriver { edge, angle }))
}

/// A kinematics error as an error of `pattern.rigid_fold` (at `line`), or `None` if it is not one.
pub(crate) fn error(cx: &Cx, line: usize, e: &FoldMeshError) -> Option<SceneError> {
    match e {
        FoldMeshError::RigidFoldDriver { .. }
        | FoldMeshError::RigidFoldTooLarge { .. }
        | FoldMeshError::NotRigidlyFoldable { .. }
        | FoldMeshError::RigidFoldSign { .. } => Some(cx.invalid(KEY, line, e.to_string())),
        _ => None,
    }
}
