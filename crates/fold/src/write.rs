//! Writing a validated frame back out as a one-frame FOLD 1.2 document (for generated patterns
//! and round-trip tests). Coordinates are written with as many components as the file had (2 for
//! 2D input), numbers in serde_json's shortest round-trip form, so reading the text back gives the
//! same vertices, edges and faces.

use crate::Frame;
use crate::InputDimension;
use serde_json::{json, Map, Value};

/// `file_creator` of documents written here.
pub const CREATOR: &str = "ancf-origami fold-format";

impl Frame {
    /// This frame as the top level of a FOLD 1.2 document.
    pub fn to_fold_value(&self) -> Value {
        let mut doc = Map::new();
        doc.insert("file_spec".into(), json!(1.2));
        doc.insert("file_creator".into(), json!(CREATOR));
        let meta = self.meta();
        for (key, value) in
            [("frame_title", &meta.title), ("frame_author", &meta.author), ("frame_description", &meta.description)]
        {
            if let Some(text) = value {
                doc.insert(key.into(), json!(text));
            }
        }
        for (key, list) in [("frame_classes", &meta.classes), ("frame_attributes", &meta.attributes)] {
            if !list.is_empty() {
                doc.insert(key.into(), json!(list));
            }
        }
        doc.insert("frame_unit".into(), json!(self.unit().as_str()));
        let two = self.input_dimension() == InputDimension::Two;
        let coords: Vec<Value> =
            self.vertices().iter().map(|p| if two { json!([p[0], p[1]]) } else { json!(p) }).collect();
        doc.insert("vertices_coords".into(), Value::Array(coords));
        let edges = self.edges();
        doc.insert("edges_vertices".into(), json!(edges.iter().map(|e| e.vertices).collect::<Vec<_>>()));
        let letters: Vec<String> = edges.iter().map(|e| e.assignment.letter().to_string()).collect();
        doc.insert("edges_assignment".into(), json!(letters));
        if edges.iter().any(|e| e.fold_angle.is_some()) {
            doc.insert("edges_foldAngle".into(), json!(edges.iter().map(|e| e.fold_angle).collect::<Vec<_>>()));
        }
        doc.insert("faces_vertices".into(), json!(self.faces()));
        Value::Object(doc)
    }

    /// [`Frame::to_fold_value`] as compact JSON text.
    pub fn to_fold_string(&self) -> String {
        self.to_fold_value().to_string()
    }
}

#[cfg(test)]
mod tests {
    use crate::Fold;

    #[test]
    fn written_frame_reads_back_equal() {
        let text = r#"{"frame_title": "t", "frame_classes": ["creasePattern"], "frame_unit": "cm",
            "vertices_coords": [[0,0],[1,0],[1,1],[0.1,1]], "edges_vertices": [[0,1],[1,2],[2,3],[3,0],[0,2]],
            "edges_assignment": ["B","B","B","B","m"], "edges_foldAngle": [null,null,null,null,-45.5],
            "faces_vertices": [[0,1,2],[0,2,3]], "file_frames": [{"frame_parent": 0, "frame_inherit": true,
            "vertices_coords": [[0,0,0],[1,0,0],[1,1,0.5],[0.1,1,0]]}]}"#;
        let fold = Fold::parse(text).unwrap();
        for i in 0..2 {
            let frame = fold.frame(i).unwrap();
            let written = frame.to_fold_string();
            let back = Fold::parse(&written).unwrap();
            assert_eq!(back.file().creator.as_deref(), Some(super::CREATOR));
            let again = back.frame(0).unwrap();
            assert_eq!(again.vertices(), frame.vertices());
            assert_eq!(again.edges(), frame.edges());
            assert_eq!(again.faces(), frame.faces());
            assert_eq!(again.meta(), frame.meta());
            assert_eq!(again.unit(), frame.unit());
            assert_eq!(again.input_dimension(), frame.input_dimension());
        }
        let two = fold.frame(0).unwrap().to_fold_value();
        assert_eq!(two["vertices_coords"][3], serde_json::json!([0.1, 1.0]));
        assert_eq!(two["edges_assignment"][4], "M");
    }
}
