//! Scene errors as a reader wants them: the message with the key, then the offending line of the
//! file with a caret under the place (as the toml crate's own report does), the line number once.

use origami_scene::SceneError;
use std::path::Path;

/// The report of a scene error in `text` (the scene file `path`); `set`: the `--set` override
/// (key, value) that gave the wrong value, shown in place of the file's line.
pub fn scene_report(path: &Path, text: &str, e: &SceneError, set: Option<&(String, String)>) -> String {
    let line = e.line().unwrap_or(0);
    let message = e.to_string();
    let message = message.strip_prefix(&format!("line {line}: ")).unwrap_or(&message);
    let mut head = format!("invalid scene {}", path.display());
    if line > 0 && set.is_none() {
        head += &format!(", line {line}");
    }
    if let Some(key) = e.key() {
        head += &format!(", key `{key}`");
    }
    if let Some((key, value)) = set {
        let source = format!("--set {key}={value}");
        let column = source.len() - value.len();
        return format!(
            "{head}: {message}\n  |\n  | {source}\n  | {}{}",
            " ".repeat(column),
            "^".repeat(value.len().max(1))
        );
    }
    let Some(source) = text.lines().nth(line.wrapping_sub(1)).filter(|_| line > 0) else {
        return format!("{head}: {message}");
    };
    let (column, width) = place(text, source, line, e);
    let gutter = " ".repeat(line.to_string().len());
    let source = source.replace('\t', " ");
    format!(
        "{head}: {message}\n{gutter} |\n{line} | {source}\n{gutter} | {}{}",
        " ".repeat(column),
        "^".repeat(width.max(1))
    )
}

/// Column and width (in characters) of the caret: where the TOML reader stopped for a syntax
/// error; else the key's last name on the line, or the line's text.
fn place(text: &str, source: &str, line: usize, e: &SceneError) -> (usize, usize) {
    if let SceneError::Syntax { .. } = e {
        if let Err(err) = toml::from_str::<toml::Table>(text) {
            if let Some(span) = err.span() {
                let start = text[..span.start.min(text.len())].rfind('\n').map_or(0, |p| p + 1);
                let on_line = text[..start].matches('\n').count() + 1 == line;
                if on_line {
                    let column = text[start..span.start.min(text.len())].chars().count();
                    return (column, text.get(span.clone()).map_or(1, |s| s.chars().count().clamp(1, 40)));
                }
            }
        }
    }
    let leaf = e.key().map(|k| k.rsplit('.').next().unwrap_or(k)).map(|k| k.split('[').next().unwrap_or(k));
    if let Some(at) = leaf.filter(|k| !k.is_empty()).and_then(|k| source.find(k).map(|at| (at, k.len()))) {
        return (source[..at.0].chars().count(), at.1);
    }
    let indent = source.len() - source.trim_start().len();
    (indent, source.trim().chars().count())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_is_shown_once_with_a_caret_under_the_key() {
        let text = "[sheet]\nthickness = \"7 kg\"\n";
        let e = SceneError::WrongUnits { key: "sheet.thickness".into(), line: 2, reason: "not a length".into() };
        let r = scene_report(Path::new("s.toml"), text, &e, None);
        assert_eq!(
            r,
            "invalid scene s.toml, line 2, key `sheet.thickness`: `sheet.thickness` has wrong units: not a length\n  |\n2 | thickness = \"7 kg\"\n  | ^^^^^^^^^"
        );
        assert_eq!(r.matches("line 2").count(), 1);
    }

    #[test]
    fn a_syntax_error_points_where_the_reader_stopped() {
        let text = "[sheet]\nthickness = 1\n[pattern\nkind = \"plate\"\n";
        let e = origami_scene::parse(text).unwrap_err();
        let r = scene_report(Path::new("s.toml"), text, &e, None);
        assert!(r.contains("line 3") && r.contains("3 | [pattern\n"), "{r}");
        let caret = r.lines().last().unwrap();
        assert!(caret.trim_start_matches(['|', ' ']).starts_with('^') && caret.len() > "  | ".len(), "{r}");
        assert_eq!(r.matches("line 3").count(), 1, "{r}");
    }

    #[test]
    fn a_wrong_override_shows_the_set_with_a_caret_under_its_value() {
        let e = SceneError::Invalid {
            key: "integrator.newton".into(),
            line: 9,
            reason: "`ful` is not one of: full".into(),
        };
        let set = ("integrator.newton".to_string(), "ful".to_string());
        let r = scene_report(Path::new("s.toml"), "", &e, Some(&set));
        assert!(!r.contains("line 9"), "the file's line is not the culprit: {r}");
        assert!(r.ends_with("  | --set integrator.newton=ful\n  |                         ^^^"), "{r}");
    }
}
