//! `[pattern] kind = "fold"`: a FOLD file read, validated, put in its stress-free reference,
//! converted to metres and meshed while the scene is read, so every problem names its key and line.
//! This file holds the validated type; its reader is `spec/pattern/fold.rs`.

use fold_format::{Assignment, Frame, InputDimension, Summary};
use origami_patterns::fold_mesh::{FoldMesh, Placement, RigidFoldDriver};
use std::path::PathBuf;

/// Which geometry of the FOLD frame is stress-free (`pattern.reference`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FoldReference {
    /// `"flat"`: the pattern as drawn, projected onto its best-fit plane; every crease rests at 0.
    Flat,
    /// `"folded"`: the frame's 3D coordinates, each face projected onto its own plane; rest angles
    /// from that geometry.
    Folded,
    /// `"fold-angles"`: the flat pattern folded rigidly by `edges_foldAngle`
    /// ([`origami_patterns::fold_mesh::fold_angle_reference`]: face 0 in place); rest angles from that geometry.
    FoldAngles,
}

impl FoldReference {
    /// The scene spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            FoldReference::Flat => "flat",
            FoldReference::Folded => "folded",
            FoldReference::FoldAngles => "fold-angles",
        }
    }
}

/// A FOLD pattern as the scene read it: the validated frame and its mesh (positions in metres).
#[derive(Clone, Debug, PartialEq)]
pub struct FoldPattern {
    /// The FOLD file, resolved against the scene file's folder.
    pub file: PathBuf,
    /// Frame index (0 = the top level, i = `file_frames[i - 1]`).
    pub frame_index: usize,
    /// The stress-free reference.
    pub reference: FoldReference,
    /// `pattern.rigid_fold`: the crease (frame edge) and angle that drove the kinematics solve
    /// giving a `fold-angles` reference its fold angles; `None`: the file's `edges_foldAngle`.
    pub rigid_fold: Option<RigidFoldDriver>,
    /// Largest element side along a FOLD edge (m).
    pub element_size: f64,
    /// Length of one file unit (m): `pattern.unit`, else the frame's `frame_unit`.
    pub metres_per_unit: f64,
    /// The validated frame (file units).
    pub frame: Frame,
    /// The mesh of the reference geometry, in metres (node indices are the model's).
    pub mesh: FoldMesh,
    /// For `reference = "fold-angles"`: every face's rigid placement, flat sheet → reference
    /// (translation in metres); `None` otherwise.
    pub placements: Option<Vec<Placement>>,
}

impl FoldPattern {
    /// The frame's counts (faces by size, edges by assignment, vertex degrees).
    pub fn summary(&self) -> Summary {
        self.frame.summary()
    }

    /// Facet of every FOLD face: faces joined by J edges are one facet (numbered in face order).
    pub fn facets(&self) -> Vec<usize> {
        let n = self.frame.faces().len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for edge in self.mesh.edges.iter().filter(|e| e.assignment == Assignment::Join) {
            if let [a, b] = edge.sides.as_slice() {
                let (ra, rb) = (root(&mut parent, a.face), root(&mut parent, b.face));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
        let mut id = vec![usize::MAX; n];
        let mut facets = Vec::with_capacity(n);
        let mut next = 0;
        for f in 0..n {
            let r = root(&mut parent, f);
            if id[r] == usize::MAX {
                id[r] = next;
                next += 1;
            }
            facets.push(id[r]);
        }
        facets
    }

    /// What the FOLD reader accepted but noticed ([`Frame::warnings`]: merged duplicate edges,
    /// fold angles whose sign disagrees with M/V/F, loose edges, inconsistent face orientation,
    /// ...), one line each, naming the scene key, the file and the FOLD key with its index:
    /// `pattern.file: x.fold: edges_foldAngle[4]: fold angle -90° has the wrong sign for assignment V`.
    pub fn warnings(&self) -> Vec<String> {
        let file = self.file.display();
        self.frame.warnings().iter().map(|w| format!("pattern.file: {file}: {w}")).collect()
    }

    /// The `origami check` lines of the pattern: file, faces by polygon size, creases by
    /// assignment, vertex degrees, mesh size.
    pub fn report(&self) -> String {
        let s = self.summary();
        let polygon = |n: usize| match n {
            3 => "triangles".to_string(),
            4 => "quads".to_string(),
            5 => "pentagons".to_string(),
            6 => "hexagons".to_string(),
            n => format!("{n}-gons"),
        };
        let sizes: Vec<String> = s.faces_by_size.iter().map(|(n, c)| format!("{c} {}", polygon(*n))).collect();
        let count = |a: Assignment| s.edges_assigned(a);
        let creases = [Assignment::Mountain, Assignment::Valley, Assignment::Flat, Assignment::Unassigned];
        let crease_total: usize = creases.iter().map(|&a| count(a)).sum();
        let crease_text: Vec<String> = creases.iter().map(|&a| format!("{} {}", count(a), a.letter())).collect();
        let rigid = self
            .rigid_fold
            .map_or(String::new(), |d| format!(" (rigid fold: edge {} at {}°)", d.edge, short(d.angle.to_degrees())));
        let mut text = format!(
            "pattern: FOLD {}, frame {}, reference {}{rigid}, 1 file unit = {} m, element size {} m\n",
            self.file.display(),
            self.frame_index,
            self.reference.as_str(),
            short(self.metres_per_unit),
            short(self.element_size)
        );
        text += &format!("faces: {} ({}); {} facets\n", s.faces, sizes.join(", "), distinct(&self.facets()));
        text += &format!(
            "creases: {crease_total} ({}); boundary {} B, cuts {} C, joins {} J\n",
            crease_text.join(", "),
            count(Assignment::Boundary),
            count(Assignment::Cut),
            count(Assignment::Join)
        );
        text += &format!(
            "vertex degree: max {} (interior max {}); {} vertices, {} FOLD warning(s)\n",
            s.max_vertex_degree, s.max_interior_degree, s.vertices, s.warnings
        );
        text += &format!("mesh: {} plate elements, {} nodes\n", self.mesh.quads.len(), self.mesh.nodes.len());
        text
    }
}

/// Six significant digits, without float noise (`7e-5`, `0.001`).
fn short(x: f64) -> String {
    format!("{x:.5e}").parse::<f64>().map_or_else(|_| x.to_string(), |v| v.to_string())
}

fn distinct(ids: &[usize]) -> usize {
    ids.iter().max().map_or(0, |m| m + 1)
}

/// Flat-pattern labels of the mesh nodes (output and `near` lookups; not used by the sharing
/// rules): x, y of 2D files; the sheet plane's in-plane coordinates of a flat 3D reference; x, y
/// of a folded reference. A `fold-angles` reference is unfolded first (each node by the placement
/// of a face it belongs to), so its labels are the flat pattern's.
pub(crate) fn flat_labels(p: &FoldPattern) -> Vec<[f64; 2]> {
    let flat_3d = p.reference != FoldReference::Folded && p.frame.input_dimension() != InputDimension::Two;
    let plane = flat_3d.then(|| p.frame.sheet_plane()).flatten();
    let mut face_of = vec![None; p.mesh.nodes.len()];
    for q in &p.mesh.quads {
        for &n in &q.nodes {
            face_of[n].get_or_insert(q.face);
        }
    }
    p.mesh
        .nodes
        .iter()
        .zip(face_of)
        .map(|(n, face)| {
            let x = match (&p.placements, face) {
                (Some(placements), Some(f)) => placements[f].flat_of(n.position),
                _ => n.position,
            };
            match &plane {
                Some(plane) => plane.in_plane(x),
                None => [x[0], x[1]],
            }
        })
        .collect()
}
