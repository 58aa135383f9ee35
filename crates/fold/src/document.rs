//! A FOLD document: file metadata and its frames, with `frame_parent` / `frame_inherit`
//! resolution. Frame 0 is the top level; frame `i` is `file_frames[i - 1]`. A frame with
//! `frame_inherit: true` has every key of its (resolved) parent that it does not give itself,
//! recursively; `file_*` keys belong to the file and are never inherited, nor are `frame_parent`
//! and `frame_inherit`. Parents are checked when the file is read: a parent out of range (or the
//! frame itself), a cycle of parents, or `frame_inherit` without `frame_parent` is an error.

use crate::error::{FoldError, Result};
use crate::raw::{self, RawFrame};
use crate::validate::validate;
use crate::Frame;
use std::path::Path;
use std::str::FromStr;

/// The file-level metadata (`file_*` keys, top level only).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileMeta {
    /// `file_spec` as written (`"1.2"`; numbers and strings accepted).
    pub spec: Option<String>,
    /// `file_creator`, e.g. Origami Simulator's URL.
    pub creator: Option<String>,
    /// `file_author`.
    pub author: Option<String>,
    /// `file_title`.
    pub title: Option<String>,
    /// `file_description`.
    pub description: Option<String>,
    /// `file_classes`, e.g. `singleModel`.
    pub classes: Vec<String>,
}

impl FileMeta {
    /// Whether `file_creator` says Origami Simulator wrote the file (its exports are y-up: the
    /// sheet lies in the x–z plane).
    pub fn is_origami_simulator_export(&self) -> bool {
        self.creator.as_deref().is_some_and(|c| c.starts_with("Origami Simulator"))
    }
}

/// A parsed FOLD file: metadata and frames (parsed, parents checked, not yet validated).
#[derive(Clone, Debug)]
pub struct Fold {
    meta: FileMeta,
    /// Frame 0 (top level, frame keys only), then `file_frames` in order.
    frames: Vec<RawFrame>,
}

impl Fold {
    /// Parse FOLD JSON text.
    pub fn parse(text: &str) -> Result<Fold> {
        Fold::from_slice(text.as_bytes())
    }

    /// Parse FOLD JSON bytes (UTF-8).
    pub fn from_slice(bytes: &[u8]) -> Result<Fold> {
        let mut top = raw::parse(bytes)?;
        let meta = FileMeta {
            spec: top.file_spec.take().map(|s| s.0),
            creator: top.file_creator.take(),
            author: top.file_author.take(),
            title: top.file_title.take(),
            description: top.file_description.take(),
            classes: top.file_classes.take().unwrap_or_default(),
        };
        let children = top.file_frames.take().unwrap_or_default();
        let mut frames = Vec::with_capacity(1 + children.len());
        frames.push(top.frame_keys());
        frames.extend(children.into_iter().map(|c| c.0));
        let fold = Fold { meta, frames };
        fold.check_parents()?;
        Ok(fold)
    }

    /// Read and parse a `.fold` file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Fold> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| FoldError::Io { path: path.display().to_string(), source })?;
        Fold::from_slice(&bytes)
    }

    /// The `file_*` metadata.
    pub fn file(&self) -> &FileMeta {
        &self.meta
    }

    /// Number of frames: 1 (the top level) + `file_frames.len()`.
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// `frame_parent` of frame `i` (`None` for frame 0, a frame without one, or `i` out of range).
    pub fn parent(&self, i: usize) -> Option<usize> {
        if i == 0 {
            return None;
        }
        self.frames.get(i)?.frame_parent.map(|p| p.0)
    }

    /// Whether frame `i` inherits from its parent (`frame_inherit: true`).
    pub fn inherits(&self, i: usize) -> bool {
        i > 0 && self.frames.get(i).is_some_and(|f| f.frame_inherit == Some(true))
    }

    /// Frame `i` resolved (inheritance applied) and validated: 0 = the top level, `i` =
    /// `file_frames[i - 1]`.
    pub fn frame(&self, i: usize) -> Result<Frame> {
        validate(&self.resolve(i)?, i)
    }

    /// Every frame, validated, in order (the first error stops).
    pub fn all_frames(&self) -> Result<Vec<Frame>> {
        (0..self.frame_count()).map(|i| self.frame(i)).collect()
    }

    /// Frame `i`'s keys with inheritance applied.
    fn resolve(&self, i: usize) -> Result<RawFrame> {
        if i >= self.frames.len() {
            return Err(FoldError::NoSuchFrame { frame: i, count: self.frames.len() });
        }
        // The chain of inheriting frames from i up to the first one that does not inherit
        // (check_parents has ruled out missing parents and cycles).
        let mut chain = vec![&self.frames[i]];
        let mut at = i;
        while self.inherits(at) {
            at = self.parent(at).unwrap_or(0);
            chain.push(&self.frames[at]);
        }
        Ok(RawFrame::resolve_chain(&chain))
    }

    /// Parents in range, not the frame itself, no cycles, no `frame_inherit` without a parent.
    fn check_parents(&self) -> Result<()> {
        let count = self.frames.len();
        for frame in 1..count {
            match self.parent(frame) {
                Some(parent) if parent >= count || parent == frame => {
                    return Err(FoldError::ParentOutOfRange { frame, parent, count });
                }
                None if self.inherits(frame) => return Err(FoldError::InheritWithoutParent { frame }),
                _ => {}
            }
        }
        // Walk each frame's parents until a frame known to end (at the top or at a frame without
        // frame_parent); meeting a frame of the current walk again is a cycle.
        const UNKNOWN: u8 = 0;
        const ON_WALK: u8 = 1;
        const ENDS: u8 = 2;
        let mut state = vec![UNKNOWN; count];
        state[0] = ENDS;
        for frame in 1..count {
            if state[frame] == ENDS {
                continue;
            }
            let mut chain = vec![frame];
            state[frame] = ON_WALK;
            let mut at = frame;
            while let Some(parent) = self.parent(at) {
                match state[parent] {
                    ENDS => break,
                    ON_WALK => {
                        chain.push(parent);
                        return Err(FoldError::ParentCycle { frame, chain });
                    }
                    _ => {}
                }
                state[parent] = ON_WALK;
                chain.push(parent);
                at = parent;
            }
            for f in chain {
                state[f] = ENDS;
            }
        }
        Ok(())
    }
}

impl FromStr for Fold {
    type Err = FoldError;
    fn from_str(text: &str) -> Result<Fold> {
        Fold::parse(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#""vertices_coords": [[0,0],[1,0],[1,1],[0,1]],
        "edges_vertices": [[0,1],[1,2],[2,3],[3,0],[0,2]],
        "edges_assignment": ["B","B","B","B","V"],
        "faces_vertices": [[0,1,2],[0,2,3]]"#;

    fn doc(frames: &str) -> String {
        format!(r#"{{"file_creator": "test", "frame_unit": "mm", {BASE}, "file_frames": [{frames}]}}"#)
    }

    #[test]
    fn top_level_is_frame_zero_and_file_meta_is_separate() {
        let fold = Fold::parse(&doc("")).unwrap();
        assert_eq!(fold.frame_count(), 1);
        assert_eq!(fold.file().creator.as_deref(), Some("test"));
        assert!(!fold.file().is_origami_simulator_export());
        let f = fold.frame(0).unwrap();
        assert_eq!(f.index(), 0);
        assert_eq!(f.metres_per_unit(), Some(1e-3));
        assert!(matches!(fold.frame(1), Err(FoldError::NoSuchFrame { frame: 1, count: 1 })));
    }

    #[test]
    fn inheritance_is_recursive_and_stops_at_a_non_inheriting_frame() {
        let fold = Fold::parse(&doc(
            r#"{"frame_parent": 0, "frame_inherit": true, "vertices_coords": [[0,0,1],[1,0,1],[1,1,1],[0,1,1]]},
               {"frame_parent": 1, "frame_inherit": true, "frame_title": "grandchild"},
               {"frame_parent": 0, "frame_title": "own data", "vertices_coords": [[0,0],[2,0],[0,2]],
                "faces_vertices": [[0,1,2]]},
               {"frame_parent": 3, "frame_inherit": true, "frame_unit": "in"}"#,
        ))
        .unwrap();
        assert_eq!(fold.frame_count(), 5);
        assert_eq!((fold.parent(2), fold.inherits(2), fold.inherits(3)), (Some(1), true, false));
        let child = fold.frame(1).unwrap();
        assert_eq!(child.vertices()[0], [0.0, 0.0, 1.0]);
        assert_eq!(child.edges().len(), 5);
        assert_eq!(child.metres_per_unit(), Some(1e-3), "frame_unit inherited from the top level");
        let grandchild = fold.frame(2).unwrap();
        assert_eq!(grandchild.vertices()[0], [0.0, 0.0, 1.0], "coords inherited through frame 1");
        assert_eq!(grandchild.meta().title.as_deref(), Some("grandchild"));
        let own = fold.frame(3).unwrap();
        assert!(own.edges_derived(), "no inheritance: no edges_vertices");
        assert_eq!(own.metres_per_unit(), None, "no inheritance: no frame_unit");
        assert_eq!(fold.frame(4).unwrap().metres_per_unit(), Some(0.0254));
        assert_eq!(fold.all_frames().unwrap().len(), 5);
    }

    #[test]
    fn bad_parents_are_errors() {
        let cases = [
            (r#"{"frame_parent": 5, "frame_inherit": true}"#, "no such frame"),
            (r#"{"frame_parent": 1}"#, "own parent"),
            (r#"{"frame_inherit": true}"#, "no frame_parent"),
            (r#"{"frame_parent": 2, "frame_inherit": true}, {"frame_parent": 1}"#, "cycle (1 → 2 → 1)"),
            (r#"{"frame_parent": 0}, {"frame_parent": 3}, {"frame_parent": 4}, {"frame_parent": 2}"#, "cycle"),
        ];
        for (frames, needle) in cases {
            let e = Fold::parse(&doc(frames)).unwrap_err();
            assert!(e.to_string().contains(needle), "{frames}: {e}");
        }
        // frame_parent without frame_inherit is only a relation: the frame has its own keys only.
        let fold = Fold::parse(&doc(r#"{"frame_parent": 0}"#)).unwrap();
        assert!(fold.frame(1).unwrap_err().to_string().starts_with("frame 1, vertices_coords: missing"));
    }

    #[test]
    fn reads_from_path_and_from_str() {
        let e = Fold::from_path("/nonexistent/x.fold").unwrap_err();
        assert!(e.to_string().starts_with("cannot read /nonexistent/x.fold"), "{e}");
        let fold: Fold = doc("").parse().unwrap();
        assert_eq!(fold.frame_count(), 1);
    }
}
