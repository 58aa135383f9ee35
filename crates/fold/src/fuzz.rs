//! Robustness drivers shared by the property tests, a cargo-fuzz target and `cargo xtask stress`:
//! [`fuzz_one`] reads any bytes and checks what it gets, [`Pattern::generate`] makes a random
//! valid FOLD document from a seed, and [`mutate`] breaks one (byte flips, truncations, deleted or
//! repeated spans, nasty tokens, and JSON values replaced by out-of-range indices or wrong types).
//! Everything is deterministic in its seed, so a failure is reproduced by its seed alone.

use crate::topology::edges_from_faces;
use crate::{Assignment, Fold, FoldError};
use serde_json::{json, Value};

/// Frames of one input checked by [`fuzz_one`] at most (inheritance can make many frames of one
/// large parent; the first ones exercise the same code).
const MAX_FRAMES_CHECKED: usize = 16;

/// What [`fuzz_one`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outcome {
    /// The bytes were FOLD JSON with a valid frame tree.
    pub parsed: bool,
    /// Frames that validated.
    pub valid_frames: usize,
    /// Frames that were rejected.
    pub invalid_frames: usize,
}

/// Parse and validate `bytes` as FOLD, then exercise every valid frame (summary, topology,
/// planes, writing and reading back). Never panics on any input; a panic here is a bug: an
/// invariant of a validated frame broke, an error had no message, or a written frame did not read
/// back equal.
#[doc(hidden)]
pub fn fuzz_one(bytes: &[u8]) -> Outcome {
    let fold = match Fold::from_slice(bytes) {
        Ok(fold) => fold,
        Err(e) => {
            assert_error_readable(&e);
            return Outcome::default();
        }
    };
    let mut outcome = Outcome { parsed: true, ..Outcome::default() };
    for i in 0..fold.frame_count().min(MAX_FRAMES_CHECKED) {
        match fold.frame(i) {
            Ok(frame) => {
                outcome.valid_frames += 1;
                check_frame(&frame);
            }
            Err(e) => {
                outcome.invalid_frames += 1;
                assert_error_readable(&e);
            }
        }
    }
    outcome
}

fn assert_error_readable(e: &FoldError) {
    let text = e.to_string();
    assert!(!text.is_empty(), "error without a message: {e:?}");
    if let FoldError::Invalid { .. } = e {
        assert!(e.key().is_some_and(|k| text.contains(&k)), "error does not name its key: {text}");
    }
}

fn check_frame(frame: &crate::Frame) {
    let n = frame.vertices().len();
    let t = frame.topology();
    assert!(n >= 3 && !frame.faces().is_empty());
    for (f, face) in frame.faces().iter().enumerate() {
        assert!(face.len() >= 3 && face.iter().all(|&v| v < n));
        assert_eq!(t.face_edges(f).len(), face.len());
    }
    for (e, edge) in frame.edges().iter().enumerate() {
        assert!(edge.vertices[0] < n && edge.vertices[1] < n && edge.vertices[0] != edge.vertices[1]);
        assert!(t.edge_faces(e).iter().all(|s| s.face < frame.faces().len()));
    }
    let degrees: usize = (0..n).map(|v| t.degree(v)).sum();
    assert_eq!(degrees, 2 * frame.edges().len());
    let s = frame.summary();
    assert_eq!(s.faces_by_size.values().sum::<usize>(), s.faces);
    assert_eq!(s.edges_by_assignment.values().sum::<usize>(), s.edges);
    assert!(!s.to_string().is_empty());
    let _ = (frame.sheet_plane(), frame.diagonal(), frame.face_plane(0));
    let back = Fold::parse(&frame.to_fold_string()).and_then(|f| f.frame(0));
    let back = back.unwrap_or_else(|e| panic!("a written frame does not read back: {e}"));
    let same_vertices = back.vertices().len() == n
        && back.vertices().iter().zip(frame.vertices()).all(|(a, b)| (0..3).all(|k| nearly_equal(a[k], b[k])));
    assert!(same_vertices, "vertices changed writing and reading back");
    let same_edges = back.edges().len() == frame.edges().len()
        && back.edges().iter().zip(frame.edges()).all(|(a, b)| {
            a.vertices == b.vertices
                && a.assignment == b.assignment
                && match (a.fold_angle, b.fold_angle) {
                    (Some(x), Some(y)) => nearly_equal(x, y),
                    (x, y) => x.is_none() && y.is_none(),
                }
        });
    assert!(same_edges, "edges changed writing and reading back");
    assert_eq!(back.faces(), frame.faces(), "faces changed writing and reading back");
}

/// Equal to within what serde_json's default float parsing can change (a few ulps).
pub fn nearly_equal(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

/// A small deterministic random number generator (SplitMix64).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// True with probability 1/n.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
}

/// A random valid pattern: a jittered grid of quads, some split into triangles, with every
/// assignment letter on interior edges, and what reading its document must give.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// Vertex positions as read (z = 0 when written in 2D).
    pub vertices: Vec<[f64; 3]>,
    /// Whether the document writes `[x, y]`.
    pub two_d: bool,
    /// Edges as read: ends, assignment, fold angle.
    pub edges: Vec<([usize; 2], Assignment, Option<f64>)>,
    /// Faces, counter-clockwise.
    pub faces: Vec<Vec<usize>>,
    /// The document's `frame_unit` (`None`: key left out).
    pub unit: Option<&'static str>,
    /// Whether the document leaves out `edges_vertices` (edges then come from the faces).
    pub omit_edges: bool,
    /// Whether the document leaves out `edges_assignment` (all U).
    pub omit_assignment: bool,
    /// Whether the document leaves out `edges_foldAngle`.
    pub omit_angles: bool,
    /// Coordinates of a child frame (inheriting everything else), if any.
    pub child: Option<Vec<[f64; 3]>>,
}

const UNITS: [Option<&str>; 6] = [None, Some("unit"), Some("mm"), Some("cm"), Some("in"), Some("m")];

impl Pattern {
    /// The pattern for `seed`.
    pub fn generate(seed: u64) -> Pattern {
        let mut r = Rng::new(seed);
        let (nx, ny) = (1 + r.below(5), 1 + r.below(5));
        let two_d = r.one_in(2);
        let size = 0.1 + 10.0 * r.unit();
        let mut vertices = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let jitter = |r: &mut Rng| 0.2 * (r.unit() - 0.5) * size;
                let z = if two_d { 0.0 } else { 0.05 * size * (r.unit() - 0.5) };
                vertices.push([i as f64 * size + jitter(&mut r), j as f64 * size + jitter(&mut r), z]);
            }
        }
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut faces = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                match r.below(3) {
                    0 => faces.push(vec![a, b, c, d]),
                    1 => faces.extend([vec![a, b, c], vec![a, c, d]]),
                    _ => faces.extend([vec![a, b, d], vec![b, c, d]]),
                }
            }
        }
        let omit_edges = r.one_in(8);
        let omit_assignment = !omit_edges && r.one_in(8);
        let omit_angles = omit_edges || r.one_in(4);
        let mut edges: Vec<([usize; 2], Assignment, Option<f64>)> = edges_from_faces(&faces)
            .into_iter()
            .map(|(ends, count)| {
                if omit_edges {
                    let a = if count == 1 { Assignment::Boundary } else { Assignment::Unassigned };
                    return (ends, a, None);
                }
                let a = if omit_assignment {
                    Assignment::Unassigned
                } else if count == 1 {
                    Assignment::Boundary
                } else {
                    // M V F U C J: every letter but B.
                    Assignment::ALL[1 + r.below(6)]
                };
                let magnitude = (180.0 * r.unit() * 4.0).round() / 4.0;
                let angle = match a {
                    _ if omit_angles || r.one_in(5) => None,
                    Assignment::Mountain => Some(-magnitude),
                    Assignment::Valley => Some(magnitude),
                    _ => Some(0.0),
                };
                let ends = if r.one_in(2) { [ends[1], ends[0]] } else { ends };
                (ends, a, angle)
            })
            .collect();
        if !omit_edges {
            for i in (1..edges.len()).rev() {
                edges.swap(i, r.below(i + 1));
            }
        }
        let unit = UNITS[r.below(UNITS.len())];
        let child = r.one_in(3).then(|| vertices.iter().map(|p| [p[0], p[1], p[0] * 0.1 * r.unit()]).collect());
        Pattern { vertices, two_d, edges, faces, unit, omit_edges, omit_assignment, omit_angles, child }
    }

    /// The FOLD document.
    pub fn to_json(&self) -> Value {
        let coords: Vec<Value> =
            self.vertices.iter().map(|p| if self.two_d { json!([p[0], p[1]]) } else { json!(p) }).collect();
        let mut doc = json!({ "file_spec": 1.2, "file_creator": "fold-format fuzz",
            "vertices_coords": coords, "faces_vertices": self.faces });
        if let Some(unit) = self.unit {
            doc["frame_unit"] = json!(unit);
        }
        if !self.omit_edges {
            doc["edges_vertices"] = json!(self.edges.iter().map(|e| e.0).collect::<Vec<_>>());
            if !self.omit_assignment {
                doc["edges_assignment"] =
                    json!(self.edges.iter().map(|e| e.1.letter().to_string()).collect::<Vec<_>>());
            }
            if !self.omit_angles {
                doc["edges_foldAngle"] = json!(self.edges.iter().map(|e| e.2).collect::<Vec<_>>());
            }
        }
        if let Some(child) = &self.child {
            doc["file_frames"] = json!([{ "frame_parent": 0, "frame_inherit": true,
                "frame_classes": ["foldedForm"], "vertices_coords": child }]);
        }
        doc
    }
}

/// Values that break documents: out-of-range or negative indices, huge and fractional numbers,
/// wrong types.
const NASTY_VALUES: [&str; 16] = [
    "-1",
    "1e400",
    "1e308",
    "18446744073709551616",
    "4294967296",
    "0.5",
    "null",
    "true",
    "\"x\"",
    "\"\"",
    "[]",
    "[[]]",
    "{}",
    "[null]",
    "[0,0]",
    "999999",
];

/// Tokens inserted as bytes anywhere.
const NASTY_TOKENS: [&str; 10] = ["[", "]", "{", "}", ",", ":", "\"", "-", "e9", "\\u0000"];

/// `bytes` broken by random mutations chosen by `seed`. When `bytes` are JSON, two times in three
/// one value inside is replaced by a nasty one (index out of range, wrong type), and that is all
/// two times in three; otherwise one to four byte-level mutations follow.
pub fn mutate(bytes: &[u8], seed: u64) -> Vec<u8> {
    let mut r = Rng::new(seed);
    let mut out = bytes.to_vec();
    if !r.one_in(3) {
        if let Ok(mut value) = serde_json::from_slice::<Value>(bytes) {
            replace_random_value(&mut value, &mut r);
            out = value.to_string().into_bytes();
            if !r.one_in(3) {
                return out;
            }
        }
    }
    for _ in 0..1 + r.below(4) {
        let len = out.len();
        match r.below(6) {
            0 if len > 0 => {
                let at = r.below(len);
                out[at] ^= 1 << r.below(8);
            }
            1 => out.truncate(r.below(len + 1)),
            2 if len > 0 => {
                let at = r.below(len);
                let n = (1 + r.below(16)).min(len - at);
                out.drain(at..at + n);
            }
            3 if len > 0 => {
                let at = r.below(len);
                let n = (1 + r.below(64)).min(len - at);
                let span: Vec<u8> = out[at..at + n].to_vec();
                out.splice(at..at, span);
            }
            4 => {
                let token = NASTY_VALUES[r.below(NASTY_VALUES.len())];
                let at = r.below(len + 1);
                let end = (at + r.below(8)).min(len);
                out.splice(at..end, token.bytes());
            }
            _ => {
                let token = NASTY_TOKENS[r.below(NASTY_TOKENS.len())];
                let at = r.below(len + 1);
                out.splice(at..at, token.bytes());
            }
        }
    }
    out
}

/// Walk from the root to a random value (a random entry at each level, stopping at random) and
/// replace it by a nasty value.
fn replace_random_value(root: &mut Value, r: &mut Rng) {
    // Choose the path on a shared walk, then take it mutably.
    let mut path = Vec::new();
    let mut at: &Value = root;
    loop {
        let len = match at {
            Value::Object(map) => map.len(),
            Value::Array(list) => list.len(),
            _ => 0,
        };
        if len == 0 || r.one_in(4) {
            break;
        }
        let k = r.below(len);
        path.push(k);
        at = match at {
            Value::Object(map) => map.values().nth(k),
            Value::Array(list) => list.get(k),
            _ => None,
        }
        .unwrap_or(&Value::Null);
    }
    let mut at = root;
    for k in path {
        let next = match at {
            Value::Object(map) => map.values_mut().nth(k),
            Value::Array(list) => list.get_mut(k),
            _ => None,
        };
        match next {
            Some(v) => at = v,
            None => return,
        }
    }
    let text = NASTY_VALUES[r.below(NASTY_VALUES.len())];
    *at = serde_json::from_str(text).unwrap_or(Value::Null);
}

/// Input number `seed` of a stress run: a generated pattern, mutated three times out of four.
pub fn stress_input(seed: u64) -> Vec<u8> {
    let text = Pattern::generate(seed).to_json().to_string().into_bytes();
    if seed % 4 == 0 {
        text
    } else {
        mutate(&text, seed.rotate_left(17) ^ 0x5EED)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_patterns_are_valid_and_mutations_never_panic() {
        for seed in 0..200 {
            let text = Pattern::generate(seed).to_json().to_string();
            let outcome = fuzz_one(text.as_bytes());
            assert!(outcome.parsed && outcome.invalid_frames == 0, "seed {seed}: {outcome:?}");
            for m in 0..5 {
                fuzz_one(&mutate(text.as_bytes(), seed * 31 + m));
            }
            fuzz_one(&stress_input(seed));
        }
    }

    #[test]
    fn rng_is_deterministic() {
        assert_eq!(Rng::new(7).next_u64(), Rng::new(7).next_u64());
        assert_eq!(mutate(b"{\"a\": [1, 2, 3]}", 3), mutate(b"{\"a\": [1, 2, 3]}", 3));
        assert_eq!(Rng::new(1).below(0), 0);
    }
}
