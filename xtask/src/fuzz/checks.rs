//! What one fuzz input must satisfy. A scene: `origami_scene::parse_in` gives a scene or an error
//! with a message (naming its key, on a line of the text); a small scene then builds, or fails
//! with a message. A FOLD file: `fold_format::fuzz_one` (parse, validate, and its own invariants
//! of every valid frame), then, for a small valid frame, a reference (flat, folded or rigidly
//! folded by its angles) and the mesher at a random element size: a mesh whose indices are in
//! range and whose edges have at least `ceil(length / size)` divisions, or an error naming
//! `pattern.file`. A broken rule is an `Err` (a failure that is not an error); a panic is caught
//! by the driver.

use fold_format::fuzz::Rng;
use fold_format::{Fold, Frame};
use origami_patterns::fold_mesh::{self, FoldMesh};
use origami_scene::SceneError;
use std::path::Path;

/// Scenes with at most this many plate elements are also built.
pub const BUILD_LIMIT: u64 = 48;
/// FOLD frames with at most this many faces are also meshed.
pub const MESH_FACE_LIMIT: usize = 200;
/// The name the mesher is given for the file (its errors must carry it).
const FILE: &str = "fuzz-input.fold";

/// What a passing input did, for the counts of the report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Scene: parsed into a scene. FOLD: read as JSON with a valid frame tree.
    pub parsed: bool,
    /// Scene: built into a model.
    pub built: bool,
    /// Scene: small enough to build (built or refused with an error).
    pub build_tried: bool,
    /// FOLD: frames that validated.
    pub valid_frames: usize,
    /// FOLD: frames rejected with an error.
    pub invalid_frames: usize,
    /// FOLD: a mesh was attempted.
    pub mesh_tried: bool,
    /// FOLD: the mesh was made.
    pub meshed: bool,
}

fn scene_error_ok(e: &SceneError, text: &str) -> Result<(), String> {
    let message = e.to_string();
    if message.trim().is_empty() {
        return Err(format!("scene error without a message: {e:?}"));
    }
    if let Some(key) = e.key() {
        if key.is_empty() || !message.contains(key) {
            return Err(format!("scene error does not name its key `{key}`: {message}"));
        }
    }
    if let Some(line) = e.line() {
        let lines = text.lines().count().max(1);
        if line == 0 || line > lines + 1 {
            return Err(format!("scene error on line {line} of a {lines}-line text: {message}"));
        }
    }
    Ok(())
}

/// Read `text` as a scene whose file is in `base`, and build it when small.
pub fn check_scene(text: &str, base: &Path) -> Result<Tally, String> {
    let mut tally = Tally::default();
    let scene = match origami_scene::parse_in(text, base) {
        Ok(scene) => scene,
        Err(e) => {
            scene_error_ok(&e, text)?;
            return Ok(tally);
        }
    };
    tally.parsed = true;
    if scene.pattern.element_count() > BUILD_LIMIT {
        return Ok(tally);
    }
    tally.build_tried = true;
    match origami_scene::build(&scene) {
        Ok(built) => {
            let s = &built.system;
            // Every element is a plate of the pattern or one of the rigid bodies.
            let plates = s.model().elements().len() - built.bodies.len();
            if s.dof_free() > s.dof_total() || plates as u64 != scene.pattern.element_count() {
                return Err(format!(
                    "built scene inconsistent: {} free of {} DOF, {} plate elements for {} expected",
                    s.dof_free(),
                    s.dof_total(),
                    plates,
                    scene.pattern.element_count()
                ));
            }
            tally.built = true;
        }
        Err(e) => scene_error_ok(&e, text)?,
    }
    Ok(tally)
}

/// Read `bytes` as FOLD; mesh a small valid frame with choices drawn from `choice`.
pub fn check_fold(bytes: &[u8], choice: u64) -> Result<Tally, String> {
    let outcome = fold_format::fuzz_one(bytes);
    let mut tally = Tally {
        parsed: outcome.parsed,
        valid_frames: outcome.valid_frames,
        invalid_frames: outcome.invalid_frames,
        ..Tally::default()
    };
    if outcome.valid_frames == 0 {
        return Ok(tally);
    }
    let fold = Fold::from_slice(bytes).map_err(|e| format!("parsed once, not twice: {e}"))?;
    let mut r = Rng::new(choice);
    let index = r.below(fold.frame_count().min(4));
    let Ok(frame) = fold.frame(index) else { return Ok(tally) };
    if frame.faces().len() > MESH_FACE_LIMIT {
        return Ok(tally);
    }
    tally.mesh_tried = true;
    let positions = match r.below(3) {
        0 => fold_mesh::flat_reference(&frame, FILE),
        1 => fold_mesh::folded_reference(&frame, FILE),
        _ => fold_mesh::fold_angle_reference(&frame, FILE).map(|f| f.positions),
    };
    let positions = match positions {
        Ok(p) => p,
        Err(e) => return mesh_error_ok(&e).map(|()| tally),
    };
    let size = frame.diagonal() / [1.0, 2.0, 3.0, 5.0, 8.0, 20.0][r.below(6)];
    match fold_mesh::mesh_frame(&frame, &positions, size, FILE) {
        Ok(mesh) => {
            mesh_ok(&frame, &positions, &mesh, size)?;
            tally.meshed = true;
        }
        Err(e) => mesh_error_ok(&e)?,
    }
    Ok(tally)
}

fn mesh_error_ok(e: &fold_mesh::FoldMeshError) -> Result<(), String> {
    let message = e.to_string();
    if message.starts_with(&format!("pattern.file = {FILE:?}")) {
        Ok(())
    } else {
        Err(format!("mesh error does not name pattern.file: {message}"))
    }
}

/// The mesh's indices are in range, its faces and edges are the frame's, and every FOLD edge has
/// at least `ceil(length / size)` divisions.
fn mesh_ok(frame: &Frame, positions: &[[f64; 3]], mesh: &FoldMesh, size: f64) -> Result<(), String> {
    let n = mesh.nodes.len();
    if let Some(q) = mesh.quads.iter().find(|q| q.nodes.iter().any(|&v| v >= n) || q.face >= frame.faces().len()) {
        return Err(format!("quad {q:?} out of range ({n} nodes)"));
    }
    if let Some(i) = mesh.nodes.iter().position(|p| !p.position.iter().all(|x| x.is_finite())) {
        return Err(format!("node {i} is not finite: {:?}", mesh.nodes[i]));
    }
    if mesh.faces.len() != frame.faces().len() || mesh.edges.len() != frame.edges().len() {
        return Err(format!("{} faces, {} edges meshed for {:?}", mesh.faces.len(), mesh.edges.len(), frame.summary()));
    }
    let mut next = 0;
    for (f, face) in mesh.faces.iter().enumerate() {
        if face.quads.start != next
            || face.quads.end < next
            || mesh.quads[face.quads.clone()].iter().any(|q| q.face != f)
        {
            return Err(format!("face {f}: quads {:?} do not follow {next}", face.quads));
        }
        next = face.quads.end;
    }
    if next != mesh.quads.len() {
        return Err(format!("faces hold {next} of {} quads", mesh.quads.len()));
    }
    for (e, edge) in mesh.edges.iter().enumerate() {
        let [a, b] = frame.edges()[e].vertices;
        let length = (0..3).map(|k| (positions[a][k] - positions[b][k]).powi(2)).sum::<f64>().sqrt();
        let wanted = (length / size).ceil().max(1.0);
        if !edge.sides.is_empty() && (edge.divisions as f64) < wanted * (1.0 - 1e-9) {
            return Err(format!("edge {e}: {} divisions for length {length} at size {size}", edge.divisions));
        }
        if let Some(s) =
            edge.sides.iter().find(|s| s.nodes.len() != edge.divisions + 1 || s.nodes.iter().any(|&v| v >= n))
        {
            return Err(format!(
                "edge {e}: side of face {} has {} nodes for {} divisions",
                s.face,
                s.nodes.len(),
                edge.divisions
            ));
        }
    }
    if let Some((name, _)) = mesh.sets.iter().find(|(_, nodes)| nodes.iter().any(|&v| v >= n)) {
        return Err(format!("set {name} holds a node out of range"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_valid_pattern_meshes_and_an_invalid_one_is_an_error() {
        // Seed 1 is a 2D pattern: flat, and folded by its angles or not, depending on the choice.
        let text = fold_format::fuzz::Pattern::generate(1).to_json().to_string();
        let meshed = (0..24).filter(|&c| check_fold(text.as_bytes(), c).unwrap().meshed).count();
        assert!(meshed > 0, "no choice meshed a generated pattern");
        let t = check_fold(br#"{"vertices_coords": [[0,0],[1,0]], "faces_vertices": [[0,1,2]]}"#, 0).unwrap();
        assert_eq!((t.valid_frames, t.invalid_frames, t.meshed), (0, 1, false));
    }

    #[test]
    fn scene_errors_must_name_their_key_and_line() {
        let e = SceneError::Invalid { key: "sheet.thickness".into(), line: 9, reason: "negative".into() };
        assert!(scene_error_ok(&e, "a\nb\nc").is_err(), "line 9 of a 3-line text");
        assert!(scene_error_ok(&e, &"x\n".repeat(9)).is_ok());
        let t = check_scene("[sheet]\nthickness = -1\n", Path::new("")).unwrap();
        assert!(!t.parsed);
    }
}
