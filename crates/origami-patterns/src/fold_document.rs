//! A generated [`Pattern`] written as a FOLD 1.2 document (issue 12: the generators' sheets as
//! FOLD files, to run them through `[pattern] kind = "fold"`).

use crate::Pattern;
use ancf_element::Vec3;
use std::collections::HashMap;

/// A FOLD edge as it is written: ends, assignment letter, fold angle (degrees).
struct FoldEdge {
    ends: [usize; 2],
    letter: &'static str,
    angle: Option<f64>,
}

impl Pattern {
    /// The pattern in its stress-free folded state as FOLD JSON (`frame_unit` `"m"`,
    /// `frame_classes` `["foldedForm"]`): one vertex per distinct facet corner (flat coordinates
    /// within 1e-9 of the largest facet side are one vertex) at its folded position, one face per
    /// facet (counter-clockwise in the flat pattern), an edge per facet side — `B` on one facet,
    /// `M`/`V` on two facets along a crease segment with `edges_foldAngle` measured on the folded
    /// geometry (degrees, valley positive), `J` on two facets elsewhere. The result is meant for
    /// `reference = "folded"`; with `"fold-angles"` it folds back to the same shape up to where
    /// face 0 lies.
    pub fn to_fold(&self, title: &str) -> String {
        let scale = self.facets.iter().map(|f| f.edge_a[0].hypot(f.edge_a[1]).max(f.edge_b[0].hypot(f.edge_b[1])));
        let tol = 1e-9 * scale.fold(0.0, f64::max);
        let (mut flat, mut folded, mut faces) = (Vec::<[f64; 2]>::new(), Vec::<Vec3>::new(), Vec::new());
        for f in &self.facets {
            let [o, a, b] = [f.origin, f.edge_a, f.edge_b];
            let corners =
                [o, [o[0] + a[0], o[1] + a[1]], [o[0] + a[0] + b[0], o[1] + a[1] + b[1]], [o[0] + b[0], o[1] + b[1]]];
            let mut face: Vec<usize> = corners
                .iter()
                .map(|&c| {
                    flat.iter().position(|p| (p[0] - c[0]).hypot(p[1] - c[1]) <= tol).unwrap_or_else(|| {
                        flat.push(c);
                        folded.push(f.placement.point(c));
                        flat.len() - 1
                    })
                })
                .collect();
            if a[0] * b[1] - a[1] * b[0] < 0.0 {
                face.reverse();
            }
            faces.push(face);
        }
        let edges = self.fold_edges(&flat, &folded, &faces, tol);
        let coords: Vec<[f64; 3]> = folded.iter().map(|x| [x.x, x.y, x.z]).collect();
        let list = |items: Vec<String>| items.join(", ");
        format!(
            "{{\"file_spec\": 1.2, \"file_creator\": \"ancf-origami origami-patterns\", \"frame_title\": {title:?},\n \
             \"frame_classes\": [\"foldedForm\"], \"frame_attributes\": [\"3D\"], \"frame_unit\": \"m\",\n \
             \"vertices_coords\": {coords:?},\n \"faces_vertices\": {faces:?},\n \"edges_vertices\": [{}],\n \
             \"edges_assignment\": [{}],\n \"edges_foldAngle\": [{}]}}\n",
            list(edges.iter().map(|e| format!("{:?}", e.ends)).collect()),
            list(edges.iter().map(|e| format!("{:?}", e.letter)).collect()),
            list(edges.iter().map(|e| e.angle.map_or("null".into(), |a| format!("{a:?}"))).collect()),
        )
    }

    /// Every facet side once, in order of first appearance, with its assignment and fold angle.
    fn fold_edges(&self, flat: &[[f64; 2]], folded: &[Vec3], faces: &[Vec<usize>], tol: f64) -> Vec<FoldEdge> {
        let mut sides: Vec<([usize; 2], Vec<usize>)> = Vec::new();
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        for (f, face) in faces.iter().enumerate() {
            for k in 0..face.len() {
                let (p, q) = (face[k], face[(k + 1) % face.len()]);
                let i = *index.entry((p.min(q), p.max(q))).or_insert_with(|| {
                    sides.push(([p, q], Vec::new()));
                    sides.len() - 1
                });
                sides[i].1.push(f);
            }
        }
        let normal = |f: usize| {
            let x: Vec<Vec3> = faces[f].iter().map(|&v| folded[v]).collect();
            (x[1] - x[0]).cross(&(x[x.len() - 1] - x[0])).normalize()
        };
        let traverses = |f: usize, [p, q]: [usize; 2]| {
            (0..faces[f].len()).any(|k| faces[f][k] == p && faces[f][(k + 1) % faces[f].len()] == q)
        };
        sides
            .into_iter()
            .map(|(ends, on)| {
                let [p, q] = ends;
                let crease = self
                    .segments
                    .iter()
                    .any(|s| on_line(flat[p], s.start, s.end, tol) && on_line(flat[q], s.start, s.end, tol));
                match on.as_slice() {
                    [f, g] if crease => {
                        // The face that runs p → q lies on the left of p → q in the flat pattern.
                        let (left, right) = if traverses(*f, ends) { (*f, *g) } else { (*g, *f) };
                        let t = (folded[q] - folded[p]).normalize();
                        let (nr, nl) = (normal(right), normal(left));
                        let angle = t.dot(&nr.cross(&nl)).atan2(nr.dot(&nl)).to_degrees();
                        FoldEdge { ends, letter: if angle < 0.0 { "M" } else { "V" }, angle: Some(angle) }
                    }
                    [_, _] => FoldEdge { ends, letter: "J", angle: Some(0.0) },
                    _ => FoldEdge { ends, letter: "B", angle: None },
                }
            })
            .collect()
    }
}

/// Is `p` on the segment from `a` to `b` (within `tol`)?
fn on_line(p: [f64; 2], a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    let r = [p[0] - a[0], p[1] - a[1]];
    let u = (r[0] * d[0] + r[1] * d[1]) / len;
    (r[0] * d[1] - r[1] * d[0]).abs() / len <= tol && u >= -tol && u <= len + tol
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::fold_mesh::{fold_angle_reference, folded_reference};
    use crate::{miura_ori, simple_fold, MiuraParameters, SimpleFoldState};
    use fold_format::{Assignment, Fold};

    #[test]
    fn simple_fold_as_fold() {
        let p = simple_fold(0.04, 0.02, SimpleFoldState::FoldAngle(60f64.to_radians()), [8, 4]).unwrap();
        let frame = Fold::parse(&p.to_fold("simple fold")).unwrap().frame(0).unwrap();
        assert!(frame.warnings().is_empty(), "{:?}", frame.warnings());
        assert_eq!((frame.vertices().len(), frame.faces().len(), frame.edges().len()), (6, 2, 7));
        let creases = frame.edges_where(Assignment::is_crease);
        assert_eq!(creases.len(), 1);
        let crease = frame.edges()[creases[0]];
        assert_eq!(crease.assignment, Assignment::Valley);
        assert!((crease.fold_angle.unwrap() - 60.0).abs() < 1e-12, "{crease:?}");
        assert_eq!(frame.metres_per_unit(), Some(1.0));
        // The folded coordinates are the generator's placements (each face planar).
        let x = folded_reference(&frame, "simple.fold").unwrap();
        let facet = &p.facets[1];
        let corner = facet.placement.point([facet.origin[0], facet.origin[1]]);
        assert!(x.iter().any(|v| (v[0] - corner.x).abs() + (v[1] - corner.y).abs() + (v[2] - corner.z).abs() < 1e-15));
    }

    #[test]
    fn miura_2x2_as_fold_closes_by_its_angles() {
        let p = miura_ori(&MiuraParameters::paper_2x2()).unwrap();
        let frame = Fold::parse(&p.to_fold("Miura-ori 2x2")).unwrap().frame(0).unwrap();
        assert!(frame.warnings().is_empty(), "{:?}", frame.warnings());
        assert_eq!((frame.vertices().len(), frame.faces().len()), (25, 16));
        let s = frame.summary();
        assert_eq!(s.edges_assigned(Assignment::Mountain) + s.edges_assigned(Assignment::Valley), 24);
        assert_eq!(s.edges_assigned(Assignment::Boundary), 16);
        assert!(s.edges_assigned(Assignment::Mountain) > 0 && s.edges_assigned(Assignment::Valley) > 0);
        // Its fold angles describe one rigid state: folding its flat pattern by them closes and is
        // congruent to the generator's sheet.
        let folded = folded_reference(&frame, "miura.fold").unwrap();
        let unfolded = flat_pattern_of(&p, &frame);
        let r = fold_angle_reference(&unfolded, "miura.fold").unwrap();
        for i in 0..25 {
            for j in 0..25 {
                let d = |x: &[[f64; 3]]| {
                    ((x[i][0] - x[j][0]).powi(2) + (x[i][1] - x[j][1]).powi(2) + (x[i][2] - x[j][2]).powi(2)).sqrt()
                };
                assert!((d(&r.positions) - d(&folded)).abs() < 1e-12, "vertices {i}, {j}");
            }
        }
    }

    /// The same FOLD edges and faces with the flat coordinates (2D), for `fold_angle_reference`.
    pub(crate) fn flat_pattern_of(p: &crate::Pattern, folded: &fold_format::Frame) -> fold_format::Frame {
        let mut flat = vec![[0.0; 2]; folded.vertices().len()];
        for (f, facet) in p.facets.iter().enumerate() {
            let inverse = facet.placement.rotation.transpose();
            for &v in &folded.faces()[f] {
                let x = folded.vertices()[v];
                let y = inverse * (ancf_element::Vec3::new(x[0], x[1], x[2]) - facet.placement.translation);
                flat[v] = [y.x, y.y];
            }
        }
        let e = folded.edges();
        let json = format!(
            "{{\"vertices_coords\": {flat:?}, \"faces_vertices\": {:?}, \"edges_vertices\": {:?}, \
             \"edges_assignment\": {:?}, \"edges_foldAngle\": {:?}}}",
            folded.faces(),
            e.iter().map(|e| e.vertices).collect::<Vec<_>>(),
            e.iter().map(|e| e.assignment.letter().to_string()).collect::<Vec<_>>(),
            e.iter().map(|e| e.fold_angle.unwrap_or(0.0)).collect::<Vec<_>>(),
        );
        Fold::parse(&json).unwrap().frame(0).unwrap()
    }
}
