//! Helpers shared by the scene test files.
#![allow(dead_code)] // each test file uses a part of these

use origami_scene::{build, parse_in, SceneError};
use std::path::Path;

/// The seed's PET sheet as a `[sheet]` table (with a blank line after it).
pub const PET_SHEET: &str = r#"[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
"#;

/// 1-based line of the first occurrence of `needle` in `src`.
pub fn line_of(src: &str, needle: &str) -> usize {
    let pos = src.find(needle).unwrap_or_else(|| panic!("`{needle}` not in the scene"));
    src[..pos].matches('\n').count() + 1
}

/// Parse (relative files from `base`) and build; the error must name `key` and `line` (in the
/// message, too).
pub fn expect_error_in(src: &str, base: &Path, key: &str, line: usize) -> SceneError {
    let err = match parse_in(src, base) {
        Err(e) => e,
        Ok(scene) => match build(&scene) {
            Err(e) => e,
            Ok(_) => panic!("scene accepted, expected an error about `{key}` at line {line}"),
        },
    };
    let msg = err.to_string();
    assert_eq!(err.key(), Some(key), "{msg}");
    assert_eq!(err.line(), Some(line), "{msg}");
    assert!(msg.contains(key) && msg.contains(&format!("line {line}")), "{msg}");
    err
}
