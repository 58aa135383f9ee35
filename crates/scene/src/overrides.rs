//! Scene keys set from outside the file (`origami run SCENE --set sheet.thickness="0.2 mm"`):
//! the TOML text is edited before it is read, so an overridden value is validated exactly like
//! one written in the file, and every other error keeps its line in the file.
//!
//! A key that the file already holds has its value replaced in place (a multi-line value by the
//! new one and blank lines, so no line moves); a new key goes right under its table's `[header]`
//! (a new table at the end of the file). Errors about an overridden value name the `--set` that
//! gave it; the lines of the rest are mapped back to the file's own.

use crate::error::{Result, SceneError};
use crate::spec::{parse_in, Scene};
use std::path::Path;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One segment of a dotted key: a name, and an index into an array of tables (`supports[1]`).
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    name: String,
    index: Option<usize>,
}

/// The scene text with the overrides applied, and where its lines came from.
#[derive(Clone, Debug)]
pub struct Overridden {
    /// The edited TOML text.
    pub text: String,
    /// Per line of `text`: its line in the file (for a new key, its table header's; `None` for a
    /// table added at the end).
    origin: Vec<Option<usize>>,
    /// Per line of `text`: the override that wrote it.
    set_by: Vec<Option<usize>>,
    overrides: Vec<(String, String)>,
}

fn invalid(key: &str, line: usize, reason: String) -> SceneError {
    SceneError::Invalid { key: key.to_string(), line, reason }
}

fn segments(key: &str) -> Result<Vec<Segment>> {
    let bad = |why: &str| invalid(key, 0, format!("`--set {key}=…`: {why}"));
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            None => (part, None),
            Some((name, rest)) => {
                let i = rest.strip_suffix(']').and_then(|i| i.trim().parse::<usize>().ok());
                (name, Some(i.ok_or_else(|| bad("an index is written `name[0]`"))?))
            }
        };
        let name = name.trim();
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad("a key is dotted names (letters, digits, `_`, `-`), e.g. `integrator.time_step`"));
        }
        out.push(Segment { name: name.to_string(), index });
    }
    Ok(out)
}

/// The TOML text of an override value: a TOML value as written in a file (`5`, `true`,
/// `"0.2 mm"`, `[1, 2]`), or else bare text taken as a string (`0.2 mm`).
fn value_text(key: &str, value: &str) -> Result<String> {
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}")).ok().and_then(|mut t| t.remove("v"));
    let v = parsed.unwrap_or_else(|| toml::Value::String(value.trim().to_string()));
    let text = v.to_string();
    if text.contains('\n') {
        return Err(invalid(key, 0, format!("`--set {key}=…`: the value must fit on one line")));
    }
    Ok(text)
}

fn entry<'a, 'i>(table: &'a DeTable<'i>, name: &str) -> Option<&'a Spanned<DeValue<'i>>> {
    table.iter().find(|(k, _)| k.get_ref().as_ref() == name).map(|(_, v)| v)
}

/// Where a dotted key stands in the document.
enum Found {
    /// The value exists at this byte range.
    Value(std::ops::Range<usize>),
    /// Its table exists (the first `depth` segments), the key does not.
    Table { depth: usize },
}

fn find(root: &DeTable<'_>, path: &[Segment]) -> Option<Found> {
    let mut table = root;
    for (depth, seg) in path.iter().enumerate() {
        let Some(v) = entry(table, &seg.name) else { return Some(Found::Table { depth }) };
        let v = match (seg.index, v.get_ref()) {
            (None, _) => v,
            (Some(i), DeValue::Array(a)) => a.get(i)?,
            (Some(_), _) => return None,
        };
        if depth + 1 == path.len() {
            return Some(Found::Value(v.span()));
        }
        match v.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

/// The 0-based line index of the `[header]` (`[[header]]`, the `index`-th) of a table path.
fn header_line(text: &str, path: &[Segment]) -> Option<usize> {
    let last = path.last()?;
    let name: Vec<&str> = path.iter().map(|s| s.name.as_str()).collect();
    let name = name.join(".");
    let mut seen = 0;
    for (i, line) in text.lines().enumerate() {
        let t = line.split('#').next().unwrap_or("").trim();
        let (array, inner) = match t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            Some(inner) => (true, inner),
            None => match t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
                Some(inner) => (false, inner),
                None => continue,
            },
        };
        let inner: String = inner.split('.').map(str::trim).collect::<Vec<_>>().join(".");
        if inner != name || array != last.index.is_some() {
            continue;
        }
        if last.index.map_or(true, |k| k == seen) {
            return Some(i);
        }
        seen += 1;
    }
    None
}

impl Overridden {
    fn new(src: &str) -> Self {
        let n = src.lines().count().max(1);
        Overridden {
            text: src.to_string(),
            origin: (1..=n).map(Some).collect(),
            set_by: vec![None; n],
            overrides: Vec::new(),
        }
    }

    fn line_index(&self, offset: usize) -> usize {
        self.text.as_bytes()[..offset.min(self.text.len())].iter().filter(|&&b| b == b'\n').count()
    }

    /// Replace the value at `range`, padding with newlines so that no line moves.
    fn replace(&mut self, range: std::ops::Range<usize>, value: &str, which: usize) {
        let (first, last) = (self.line_index(range.start), self.line_index(range.end));
        let pad = "\n".repeat(last - first);
        self.text.replace_range(range, &format!("{value}{pad}"));
        for l in first..=last.min(self.set_by.len() - 1) {
            self.set_by[l] = Some(which);
        }
    }

    /// Insert `line` as the line after 0-based line index `after` (`None`: before the first).
    fn insert_line(&mut self, after: Option<usize>, line: &str, which: usize) {
        let at = after.map_or(0, |a| a + 1);
        let offset = match at.checked_sub(1).map(|k| self.text.match_indices('\n').nth(k)) {
            None => 0,
            Some(Some((i, _))) => i + 1,
            Some(None) => {
                if !self.text.is_empty() && !self.text.ends_with('\n') {
                    self.text.push('\n');
                }
                self.text.len()
            }
        };
        self.text.insert_str(offset, &format!("{line}\n"));
        let origin = after.and_then(|a| self.origin.get(a).copied().flatten()).or(Some(1));
        self.origin.insert(at.min(self.origin.len()), origin);
        self.set_by.insert(at.min(self.set_by.len()), Some(which));
    }

    /// Append a new table holding one key at the end of the text.
    fn append_table(&mut self, table: &[Segment], key_line: &str, which: usize) {
        if !self.text.is_empty() && !self.text.ends_with('\n') {
            self.text.push('\n');
        }
        let name: Vec<&str> = table.iter().map(|s| s.name.as_str()).collect();
        self.text += &format!("[{}]\n{key_line}\n", name.join("."));
        self.origin.extend([None, None]);
        self.set_by.extend([Some(which), Some(which)]);
    }

    /// Apply one override (`key`, `value`).
    fn apply(&mut self, key: &str, value: &str) -> Result<()> {
        let which = self.overrides.len();
        self.overrides.push((key.to_string(), value.to_string()));
        let path = segments(key)?;
        let value = value_text(key, value)?;
        let Ok(doc) = DeTable::parse(&self.text) else {
            // The file's own syntax error is reported when it is read.
            return Ok(());
        };
        let unreachable = || invalid(key, 0, format!("`--set {key}=…`: no such table or array entry in the scene"));
        match find(doc.get_ref(), &path).ok_or_else(unreachable)? {
            Found::Value(range) => self.replace(range, &value, which),
            Found::Table { depth } if depth + 1 == path.len() => {
                let leaf = &path[depth];
                if leaf.index.is_some() {
                    return Err(unreachable());
                }
                let line = format!("{} = {value}", leaf.name);
                if depth == 0 {
                    self.insert_line(None, &line, which);
                } else {
                    let header = header_line(&self.text, &path[..depth]).ok_or_else(|| {
                        invalid(key, 0, format!("`--set {key}=…`: its table is not written with a `[header]`"))
                    })?;
                    self.insert_line(Some(header), &line, which);
                }
            }
            Found::Table { depth } => {
                if path[depth..].iter().any(|s| s.index.is_some()) || depth > 0 && path[depth - 1].index.is_some() {
                    return Err(unreachable());
                }
                let (leaf, table) = path.split_last().ok_or_else(unreachable)?;
                self.append_table(table, &format!("{} = {value}", leaf.name), which);
            }
        }
        Ok(())
    }

    /// The override (key, value) that wrote the line an error about the edited text is at.
    pub fn set_by(&self, e: &SceneError) -> Option<&(String, String)> {
        let i = e.line()?.checked_sub(1)?;
        self.set_by.get(i).copied().flatten().and_then(|k| self.overrides.get(k))
    }

    /// An error about the edited text, with lines of the file, and the `--set` named when an
    /// override wrote the line.
    pub fn locate(&self, e: SceneError) -> SceneError {
        let Some(line) = e.line() else { return e };
        let i = line.saturating_sub(1);
        let origin = self.origin.get(i).copied().flatten().unwrap_or(0);
        let note = match self.set_by.get(i).copied().flatten().and_then(|k| self.overrides.get(k)) {
            Some((k, v)) => format!(" (set by `--set {k}={v}`)"),
            None => String::new(),
        };
        relocated(e, origin, &note)
    }
}

/// `e` at line `at`, its explanation followed by `note`.
fn relocated(e: SceneError, at: usize, note: &str) -> SceneError {
    match e {
        SceneError::Syntax { message, .. } => SceneError::Syntax { line: at, message: message + note },
        SceneError::UnknownKey { key, hint, .. } => SceneError::UnknownKey { key, line: at, hint: hint + note },
        SceneError::Missing { key, reason, .. } => SceneError::Missing { key, line: at, reason: reason + note },
        SceneError::WrongUnits { key, reason, .. } => SceneError::WrongUnits { key, line: at, reason: reason + note },
        SceneError::Invalid { key, reason, .. } => SceneError::Invalid { key, line: at, reason: reason + note },
        other => other,
    }
}

/// Apply `overrides` (dotted key, value) to the scene text `src`, in order.
pub fn apply_overrides(src: &str, overrides: &[(String, String)]) -> Result<Overridden> {
    let mut o = Overridden::new(src);
    for (key, value) in overrides {
        o.apply(key, value)?;
    }
    Ok(o)
}

/// [`parse_in`] of `src` with `overrides` applied: every value checked as if written in the file,
/// errors at the file's lines.
pub fn parse_with_overrides(src: &str, base: &Path, overrides: &[(String, String)]) -> Result<Scene> {
    if overrides.is_empty() {
        return parse_in(src, base);
    }
    let o = apply_overrides(src, overrides)?;
    parse_in(&o.text, base).map_err(|e| o.locate(e))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "title = \"t\"\n[sheet]\nthickness = \"0.127 mm\" # seed\nsize = [\n  1,\n  2,\n]\n\
                       [[supports]]\nnodes = \"a\"\n[[supports]]\nnodes = \"b\"\n[integrator]\nkind = \"static\"\n";

    fn set(key: &str, value: &str) -> Overridden {
        apply_overrides(SRC, &[(key.to_string(), value.to_string())]).unwrap()
    }

    #[test]
    fn an_existing_value_is_replaced_in_place() {
        let o = set("sheet.thickness", "0.2 mm");
        assert_eq!(o.text, SRC.replace("\"0.127 mm\"", "\"0.2 mm\""));
        let o = set("sheet.size", "[3, 4]");
        assert_eq!(o.text.lines().count(), SRC.lines().count(), "no line moves");
        assert!(o.text.contains("size = [3, 4]\n\n\n\n[[supports]]"), "{}", o.text);
        let o = set("supports[1].nodes", "c");
        assert!(o.text.contains("nodes = \"a\"\n[[supports]]\nnodes = \"c\""), "{}", o.text);
        assert!(set("integrator.kind", "\"newmark\"").text.contains("kind = \"newmark\""));
    }

    #[test]
    fn a_new_key_goes_under_its_header_and_errors_map_back() {
        let o = set("integrator.load_steps", "4");
        assert!(o.text.contains("[integrator]\nload_steps = 4\nkind"), "{}", o.text);
        let e = SceneError::Invalid { key: "integrator.load_steps".into(), line: 13, reason: "bad".into() };
        let e = o.locate(e);
        assert_eq!(e.line(), Some(12), "the header's line in the file");
        assert!(e.to_string().contains("set by `--set integrator.load_steps=4`"), "{e}");
        let at = |line| SceneError::Invalid { key: "k".into(), line, reason: "r".into() };
        assert_eq!(o.set_by(&at(13)).map(|(k, _)| k.as_str()), Some("integrator.load_steps"));
        assert_eq!(o.set_by(&at(14)), None);
        let later = o.locate(SceneError::Invalid { key: "k".into(), line: 14, reason: "r".into() });
        assert_eq!(later.line(), Some(13), "a line below the insertion is the file's own");
        let o = set("output.vtk", "false");
        assert!(o.text.ends_with("[output]\nvtk = false\n"), "{}", o.text);
        assert!(set("title", "u").text.starts_with("title = \"u\""));
        assert!(set("seed", "1").text.starts_with("seed = 1\ntitle"));
    }

    #[test]
    fn impossible_keys_are_errors() {
        for key in ["supports[5].nodes", "", "sheet..x", "supports[x].nodes", "sheet.thickness.value"] {
            assert!(apply_overrides(SRC, &[(key.to_string(), "1".to_string())]).is_err(), "{key}");
        }
    }
}
