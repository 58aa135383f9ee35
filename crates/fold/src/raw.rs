//! The FOLD JSON as written: serde types for the keys this reader uses, parsed straight from the
//! text so that type errors keep serde_json's line and column (and, through
//! `serde_path_to_error`, the key path). Unknown keys (`faceOrders`, `frame_author`'s custom
//! cousins, `vertices_vertices`, `edges_faces`, `faces_edges`, ...) are skipped: the adjacency this
//! crate needs is recomputed from `faces_vertices` and `edges_vertices`. `null` counts as absent.

use crate::error::{FoldError, Result};
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use std::fmt;

/// One frame dictionary (the top level or an entry of `file_frames`). The `file_*` keys are
/// meaningful only at the top level and ignored inside `file_frames`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(expecting = "a FOLD frame (a JSON object)")]
pub(crate) struct RawFrame {
    pub file_spec: Option<SpecVersion>,
    pub file_creator: Option<String>,
    pub file_author: Option<String>,
    pub file_title: Option<String>,
    pub file_description: Option<String>,
    pub file_classes: Option<Vec<String>>,
    pub file_frames: Option<Vec<Object<RawFrame>>>,

    pub frame_author: Option<String>,
    pub frame_title: Option<String>,
    pub frame_description: Option<String>,
    pub frame_classes: Option<Vec<String>>,
    pub frame_attributes: Option<Vec<String>>,
    pub frame_unit: Option<String>,
    pub frame_parent: Option<Index>,
    pub frame_inherit: Option<bool>,

    pub vertices_coords: Option<Vec<Vec<f64>>>,
    pub edges_vertices: Option<Vec<Vec<Index>>>,
    pub edges_assignment: Option<Vec<String>>,
    /// `edges_foldAngles` is the pre-1.1 spelling.
    #[serde(rename = "edges_foldAngle", alias = "edges_foldAngles")]
    pub edges_fold_angle: Option<Vec<Option<f64>>>,
    pub faces_vertices: Option<Vec<Vec<Index>>>,
}

/// The frame keys a child frame may inherit (every key this reader uses except `file_*`,
/// `frame_parent` and `frame_inherit`), each from the first frame of the chain that has it.
macro_rules! first_in_chain {
    ($chain:expr, $($key:ident),*) => {
        RawFrame { $($key: $chain.iter().find_map(|f| f.$key.clone()),)* ..RawFrame::default() }
    };
}

impl RawFrame {
    /// The frame keys of a chain of frames, child first: each key from the first frame that has
    /// it (FOLD `frame_inherit: true` along the chain). Only the winning value is cloned.
    pub fn resolve_chain(chain: &[&RawFrame]) -> RawFrame {
        first_in_chain!(
            chain,
            frame_author,
            frame_title,
            frame_description,
            frame_classes,
            frame_attributes,
            frame_unit,
            vertices_coords,
            edges_vertices,
            edges_assignment,
            edges_fold_angle,
            faces_vertices
        )
    }

    /// Only the frame keys (drops `file_*`, `frame_parent`, `frame_inherit`).
    pub fn frame_keys(&self) -> RawFrame {
        RawFrame::resolve_chain(&[self])
    }
}

/// A struct that must be written as a JSON object: serde's derived structs also accept an array
/// (fields by position), which a FOLD frame never is.
#[derive(Clone, Debug, Default)]
pub(crate) struct Object<T>(pub T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Object<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a FOLD frame (a JSON object)")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> std::result::Result<Object<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Object)
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// `file_spec`: a number in the spec (`1.2`), sometimes written as a string; kept as text.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SpecVersion(pub String);

impl<'de> Deserialize<'de> for SpecVersion {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = SpecVersion;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a version number such as 1.2")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<SpecVersion, E> {
                Ok(SpecVersion(v.to_string()))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<SpecVersion, E> {
                Ok(SpecVersion(v.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<SpecVersion, E> {
                Ok(SpecVersion(v.to_string()))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<SpecVersion, E> {
                Ok(SpecVersion(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// An index into another array: a non-negative integer (an integral float such as `3.0`, as some
/// numeric exporters write, is accepted too).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Index(pub usize);

impl<'de> Deserialize<'de> for Index {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Index;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an index (a non-negative integer)")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Index, E> {
                usize::try_from(v).map(Index).map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Index, E> {
                usize::try_from(v).map(Index).map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Index, E> {
                // 2^53: every integer below is exact in f64.
                if v.fract() == 0.0 && (0.0..9_007_199_254_740_992.0).contains(&v) {
                    Ok(Index(v as usize))
                } else {
                    Err(E::invalid_value(de::Unexpected::Float(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// Parse FOLD JSON bytes into the raw top-level frame, trailing characters included in the check.
pub(crate) fn parse(bytes: &[u8]) -> Result<RawFrame> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let Object(raw) = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        json_error(if path == "." { String::new() } else { path }, e.into_inner())
    })?;
    de.end().map_err(|e| json_error(String::new(), e))?;
    Ok(raw)
}

fn json_error(path: String, e: serde_json::Error) -> FoldError {
    let message = e.to_string();
    // serde_json appends " at line L column C"; the error carries them separately.
    let message = match message.rfind(" at line ") {
        Some(at) if e.line() > 0 => message[..at].to_string(),
        _ => message,
    };
    FoldError::Json { path, message, line: e.line(), column: e.column() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> FoldError {
        parse(text.as_bytes()).unwrap_err()
    }

    #[test]
    fn reads_known_keys_and_skips_unknown_ones() {
        let raw = parse(
            br#"{"file_spec": 1.2, "vertices_coords": [[0,0],[1,0,2]], "faceOrders": [[0,1,-1]],
                "edges_vertices": [[0, 1.0]], "edges_foldAngle": [null], "tm:custom": {"a": [1, {"b": null}]}}"#,
        )
        .unwrap();
        assert_eq!(raw.file_spec, Some(SpecVersion("1.2".into())));
        assert_eq!(raw.vertices_coords.unwrap()[1], vec![1.0, 0.0, 2.0]);
        assert_eq!(raw.edges_vertices.unwrap()[0], vec![Index(0), Index(1)]);
        assert_eq!(raw.edges_fold_angle.unwrap(), vec![None]);
        let raw = parse(br#"{"file_spec": "1.1", "edges_foldAngles": [90], "frame_unit": null}"#).unwrap();
        assert_eq!(raw.file_spec, Some(SpecVersion("1.1".into())));
        assert_eq!(raw.edges_fold_angle.unwrap(), vec![Some(90.0)]);
        assert_eq!(raw.frame_unit, None);
    }

    #[test]
    fn type_errors_name_the_path_line_and_column() {
        let e = err("{\n \"vertices_coords\": [[0, 0], [1, \"x\"]]\n}");
        let FoldError::Json { ref path, line, column, ref message } = e else { panic!("{e}") };
        assert_eq!(path, "vertices_coords[1][1]");
        assert_eq!(line, 2);
        assert!(column > 0);
        assert!(message.contains("invalid type"), "{message}");
        let text = e.to_string();
        assert!(text.starts_with("vertices_coords[1][1]: invalid type"), "{text}");
        assert!(text.contains("line 2"), "{text}");
        let e = err(r#"{"file_frames": [{"faces_vertices": [[0, -1, 2]]}]}"#);
        assert!(e.to_string().starts_with("file_frames[0].faces_vertices[0][1]:"), "{e}");
        let e = err(r#"{"edges_vertices": [[0, 1.5]]}"#);
        assert!(e.to_string().contains("index"), "{e}");
    }

    #[test]
    fn syntax_and_shape_errors() {
        for (text, needle) in [
            ("", "EOF"),
            ("[1, 2]", "FOLD frame"),
            ("{\"file_frames\": [[\"1.2\"]]}", "file_frames[0]: invalid type: sequence, expected a FOLD frame"),
            ("{\"vertices_coords\": [[0, 0]]} x", "trailing"),
            ("{\"vertices_coords\": [[1e400, 0]]}", "out of range"),
            ("{\"a\": 1, \"a\": 2}", ""),
            ("{\"frame_unit\": \"mm\", \"frame_unit\": \"cm\"}", "duplicate field `frame_unit`"),
        ] {
            match parse(text.as_bytes()) {
                Ok(_) => assert!(needle.is_empty(), "{text:?} parsed"),
                Err(e) => assert!(e.to_string().contains(needle), "{text:?}: {e}"),
            }
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        // Unknown keys are skipped without recursion, however deep.
        let deep = format!("{{\"x\": {}{}}}", "[".repeat(100_000), "]".repeat(100_000));
        assert!(parse(deep.as_bytes()).is_ok());
        let deep = format!("{{\"vertices_coords\": {}{}}}", "[".repeat(100_000), "]".repeat(100_000));
        assert!(parse(deep.as_bytes()).is_err());
        let mut frames = String::from("{}");
        for _ in 0..1000 {
            frames = format!("{{\"file_frames\": [{frames}]}}");
        }
        assert!(err(&frames).to_string().contains("recursion limit"));
    }

    #[test]
    fn inheritance_takes_child_keys_first() {
        let parent = parse(br#"{"frame_unit": "mm", "vertices_coords": [[0,0]], "file_creator": "x"}"#).unwrap();
        let child = parse(br#"{"vertices_coords": [[1,1]], "frame_parent": 0, "frame_inherit": true}"#).unwrap();
        let merged = RawFrame::resolve_chain(&[&child, &parent]);
        assert_eq!(merged.frame_unit.as_deref(), Some("mm"));
        assert_eq!(merged.vertices_coords.unwrap()[0], vec![1.0, 1.0]);
        assert!(merged.file_creator.is_none() && merged.frame_parent.is_none() && merged.frame_inherit.is_none());
    }
}
