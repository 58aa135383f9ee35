//! Property tests of the FOLD reader: generated valid documents read back as generated, and no
//! mutation of a document (bytes flipped, cut, repeated; indices out of range; wrong types) makes
//! the reader panic: it gives an error that names the place, or a valid frame.
//!
//! 256 cases per property by default; `PROPTEST_CASES=1000000 cargo test -p fold-format --release
//! --test properties` runs a stress run (`fold_format::fuzz::stress_input` drives the same checks
//! without proptest).
use fold_format::fuzz::{fuzz_one, mutate, nearly_equal, Pattern};
use fold_format::{Fold, FoldError};
use proptest::prelude::*;
use serde_json::{json, Value};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

fn same_points(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (0..3).all(|k| nearly_equal(p[k], q[k])))
}

fn doc(seed: u64) -> (Pattern, Value) {
    let p = Pattern::generate(seed);
    let v = p.to_json();
    (p, v)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn generated_documents_read_back_as_generated(seed in any::<u64>()) {
        let (p, v) = doc(seed);
        let fold = Fold::parse(&v.to_string()).unwrap();
        let f = fold.frame(0).unwrap();
        prop_assert!(same_points(f.vertices(), &p.vertices), "vertices differ");
        prop_assert_eq!(f.faces(), &p.faces[..]);
        let edges: Vec<_> = f.edges().iter().map(|e| (e.vertices, e.assignment, e.fold_angle)).collect();
        prop_assert_eq!(edges, p.edges.clone());
        prop_assert_eq!(f.edges_derived(), p.omit_edges);
        prop_assert_eq!(f.unit().as_str(), p.unit.unwrap_or("unit"));
        prop_assert!(f.warnings().iter().all(|w| w.key == "edges_vertices" && p.omit_edges || p.omit_assignment),
            "warnings {:?}", f.warnings());
        let back = Fold::parse(&f.to_fold_string()).unwrap().frame(0).unwrap();
        prop_assert!(same_points(back.vertices(), f.vertices()), "vertices differ after writing");
        prop_assert_eq!(back.edges(), f.edges());
        prop_assert_eq!(back.input_dimension(), f.input_dimension());
        prop_assert_eq!(fold.frame_count(), 1 + p.child.is_some() as usize);
        if let Some(child) = &p.child {
            let c = fold.frame(1).unwrap();
            prop_assert!(same_points(c.vertices(), child), "child vertices differ");
            prop_assert_eq!(c.edges(), f.edges());
            prop_assert!(c.has_class("foldedForm"));
        }
    }

    #[test]
    fn mutated_documents_never_panic(seed in any::<u64>(), mutation in any::<u64>()) {
        let text = doc(seed).1.to_string();
        fuzz_one(&mutate(text.as_bytes(), mutation));
    }

    #[test]
    fn stress_inputs_never_panic(seed in any::<u64>()) {
        fuzz_one(&fold_format::fuzz::stress_input(seed));
    }

    #[test]
    fn truncated_documents_are_errors(seed in any::<u64>(), cut in 0.0f64..1.0) {
        let text = doc(seed).1.to_string();
        let at = (cut * text.len() as f64) as usize;
        let e = Fold::parse(&text[..at]).unwrap_err();
        prop_assert!(matches!(e, FoldError::Json { .. }), "{}", e);
        prop_assert!(e.to_string().contains("line 1"), "{}", e);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        fuzz_one(&bytes);
    }

    #[test]
    fn json_shaped_noise_never_panics(
        tokens in prop::collection::vec(prop::sample::select(vec![
            "{", "}", "[", "]", ",", ":", "\"vertices_coords\"", "\"faces_vertices\"", "\"edges_vertices\"",
            "\"edges_assignment\"", "\"edges_foldAngle\"", "\"file_frames\"", "\"frame_parent\"",
            "\"frame_inherit\"", "\"frame_unit\"", "0", "1", "2", "-1", "1e400", "0.5", "null", "true",
            "\"M\"", "\"x\"", "[0,0]", "[0,1,2]",
        ]), 0..80)
    ) {
        fuzz_one(tokens.concat().as_bytes());
    }

    #[test]
    fn out_of_range_indices_are_named(seed in any::<u64>(), which in any::<prop::sample::Index>(),
                                      slot in 0usize..2, extra in 0usize..1_000_000, faces in any::<bool>()) {
        let (p, mut v) = doc(seed);
        let n = p.vertices.len();
        let (key, count) = if faces || p.omit_edges {
            ("faces_vertices", p.faces.len())
        } else {
            ("edges_vertices", p.edges.len())
        };
        let i = which.index(count);
        v[key][i][slot] = json!(n + extra);
        let e = Fold::parse(&v.to_string()).unwrap().frame(0).unwrap_err();
        let expected = format!("{key}[{i}]: index {} is out of range ({n} vertices)", n + extra);
        prop_assert_eq!(e.to_string(), expected);
    }

    #[test]
    fn wrong_types_name_the_path(seed in any::<u64>(),
                                 key in prop::sample::select(vec!["vertices_coords", "faces_vertices", "edges_vertices",
                                     "edges_assignment", "frame_unit", "file_frames"]),
                                 value in prop::sample::select(vec![json!("text"), json!(7), json!({"a": 1}),
                                     json!([["x"]]), json!([[[0]]]), json!(true)])) {
        prop_assume!(!(key == "frame_unit" && value.is_string()), "any string is a (custom) unit");
        let (_, mut v) = doc(seed);
        v[key] = value.clone();
        match Fold::parse(&v.to_string()).and_then(|f| f.frame(0)) {
            Err(e) => prop_assert!(e.to_string().starts_with(key), "{} = {}: {}", key, value, e),
            Ok(_) => prop_assert!(false, "{} = {} accepted", key, value),
        }
    }
}
