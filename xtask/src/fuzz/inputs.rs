//! The fuzz inputs: seeds and how input number i is made from them.
//!
//! * **Scene seeds**: the scenes of `validation/scenes/` and `validation/stress/`, the CLI's
//!   templates, and FOLD scenes (`origami new fold` of the small reference files and of generated
//!   patterns written into the work folder, at a coarse element size; each also with
//!   `reference = "fold-angles"` and a `fold-to` actuator).
//! * **FOLD seeds**: the ten files of `../shared/reference/fold/` (read in place) and patterns
//!   generated afresh per input ([`fold_format::fuzz::Pattern`]).
//!
//! Input i is a function of (seed, i) only. Scenes: a seed mutated structurally (values replaced
//! by nasty ones or by another key's, keys deleted, renamed or added, array entries repeated), a
//! scene generated from random sections of several seeds, or either followed by text mutations
//! ([`super::mutate`]). FOLD: a generated pattern as is, or a seed broken by
//! [`fold_format::fuzz::mutate`] (nasty JSON values, indices out of range) or by the text
//! mutations.

use super::mutate::mutate_text;
use fold_format::fuzz::{Pattern, Rng};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The CLI's `origami new fold` skeleton.
const FOLD_SKELETON: &str = include_str!("../../../crates/origami-cli/templates/fold.toml");
/// The CLI's templates.
const TEMPLATES: [&str; 4] = [
    include_str!("../../../crates/origami-cli/templates/plate.toml"),
    include_str!("../../../crates/origami-cli/templates/simple-fold.toml"),
    include_str!("../../../crates/origami-cli/templates/miura-ori.toml"),
    include_str!("../../../crates/origami-cli/templates/pendulum.toml"),
];
/// Generated FOLD patterns written for the scene seeds.
const GENERATED_FOLD_FILES: u64 = 6;
/// Reference files larger than this are chosen rarely (they take milliseconds to parse).
const LARGE_FILE: usize = 100_000;

/// TOML values that break scenes.
const NASTY_TOML: [&str; 40] = [
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "5e-324",
    "0",
    "-0.0",
    "-1",
    "0.5",
    "9223372036854775807",
    "-9223372036854775808",
    "true",
    "\"\"",
    "\"nan mm\"",
    "\"inf s\"",
    "\"-0 mm\"",
    "\"1e400 mm\"",
    "\"0 mm\"",
    "\"-3 mm\"",
    "\"7 kg\"",
    "\"1e-30 m\"",
    "\"1 parsec\"",
    "\"-90 deg\"",
    "\"1e9 deg\"",
    "\"vertex-999999\"",
    "\"face-99999\"",
    "\"edge-0\"",
    "\"é\"",
    "\"💥 mm\"",
    "\"1 mm\u{202e}\"",
    "[]",
    "[[]]",
    "{}",
    "[\"1 mm\"]",
    "[1, 2, 3]",
    "[\"nan mm\", \"1 mm\"]",
    "[99999, 99999]",
    "{ kind = \"fold-to\", fraction = 1e9 }",
];

/// A named seed.
pub struct Seed {
    /// Where it came from.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// Everything the inputs are made from.
pub struct Corpus {
    /// Scene seeds (text).
    pub scenes: Vec<Seed>,
    /// The same, parsed.
    tables: Vec<Table>,
    /// Every key of every table of the scene seeds, and every value.
    keys: Vec<String>,
    values: Vec<Value>,
    nasty: Vec<Value>,
    /// FOLD seeds (the reference files).
    pub folds: Vec<Seed>,
    /// Indices of the small FOLD seeds.
    small_folds: Vec<usize>,
    /// The folder the scene inputs are read in (holds the generated FOLD files).
    pub base: PathBuf,
    /// The reference folder, if found.
    pub reference_dir: Option<PathBuf>,
}

/// `../shared/reference/fold/` beside the workspace, or `$ORIGAMI_REFERENCE_FOLD` (for checkouts,
/// such as git worktrees, that are not beside `shared/`).
pub fn reference_dir() -> Option<PathBuf> {
    let beside = crate::runner::root().join("..").join("shared").join("reference").join("fold");
    let env = std::env::var_os("ORIGAMI_REFERENCE_FOLD").map(PathBuf::from);
    [Some(beside), env].into_iter().flatten().find(|d| d.join("waterbombBase.fold").is_file())
}

fn read_dir_sorted(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == ext)).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn seed(name: String, bytes: Vec<u8>) -> Seed {
    Seed { name, bytes }
}

/// A FOLD scene for `file` (the CLI's template, coarsened to about four elements per sheet
/// diagonal), and for a flat one whose fold angles close the same with `reference =
/// "fold-angles"` and a static `fold-to` run.
fn fold_scenes(file: &Path) -> Vec<Seed> {
    let Ok(text) = origami_scene::fold_template(FOLD_SKELETON, file) else { return Vec::new() };
    let Ok(mut table) = toml::from_str::<Table>(&text) else { return Vec::new() };
    let frame = fold_format::Fold::from_path(file).and_then(|f| f.frame(0));
    let Ok(frame) = frame else { return Vec::new() };
    // The length of one file unit: the file's own, else the one the template chose.
    let template_unit = table.get("pattern").and_then(|p| p.get("unit")).and_then(Value::as_str);
    let template_unit = template_unit.and_then(|u| origami_scene::units::parse_quantity(u).ok()).map(|q| q.value);
    let unit = frame.metres_per_unit().or(template_unit).unwrap_or(1e-3);
    let size = frame.diagonal() * unit / 4.0;
    let name = file.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let pattern = table.get_mut("pattern").and_then(Value::as_table_mut);
    if let Some(p) = pattern {
        p.insert("element_size".into(), format!("{size} m").into());
    }
    let coarse = toml::to_string(&table).unwrap_or_default();
    let flat = table.get("pattern").and_then(|p| p.get("reference")).and_then(Value::as_str) == Some("flat");
    if !flat {
        return vec![seed(format!("new fold {name}"), coarse.into_bytes())];
    }
    let mut folding = table.clone();
    if let Some(p) = folding.get_mut("pattern").and_then(Value::as_table_mut) {
        p.insert("reference".into(), "fold-angles".into());
    }
    let actuator: Table =
        toml::from_str("kind = \"fold-to\"\nfraction = 0.9\nstart_time = \"0 s\"\nend_time = \"1 s\"")
            .unwrap_or_default();
    if let Some(c) = folding.get_mut("creases").and_then(Value::as_table_mut) {
        c.insert("actuator".into(), Value::Table(actuator));
    }
    let integrator: Table = toml::from_str("kind = \"static\"\nload_steps = 4").unwrap_or_default();
    folding.insert("integrator".into(), Value::Table(integrator));
    let folding = toml::to_string(&folding).unwrap_or_default();
    // Generated fold angles rarely close: keep the fold-angles scene only when it is valid.
    if origami_scene::parse_in(&folding, Path::new("")).is_err() {
        return vec![seed(format!("new fold {name}"), coarse.into_bytes())];
    }
    vec![seed(format!("new fold {name}"), coarse.into_bytes()), seed(format!("fold-to {name}"), folding.into_bytes())]
}

/// A generated pattern; a 3D one (its z jittered, so its faces are not planar) is put in the
/// z = 0 plane one time in four and in the x–z plane (as Origami Simulator exports) one in four.
fn generated_pattern(r: &mut Rng) -> Pattern {
    let mut p = Pattern::generate(r.next_u64());
    if !p.two_d {
        match r.below(4) {
            0 => p.vertices.iter_mut().for_each(|v| v[2] = 0.0),
            1 => p.vertices.iter_mut().for_each(|v| *v = [v[0], 0.0, v[1]]),
            _ => {}
        }
    }
    p
}

/// A scene seed is read in the fuzz's own folder: its `pattern.file`, when relative, is written as
/// the absolute path beside the scene (the text otherwise unchanged). `None` when that file does not
/// exist (the third-party FOLD files beside a checkout without `../shared`).
fn anchor_pattern_file(text: Vec<u8>, scene_dir: &Path) -> Option<Vec<u8>> {
    let Ok(s) = std::str::from_utf8(&text) else { return Some(text) };
    let table: Table = toml::from_str(s).ok()?;
    let Some(file) = table.get("pattern").and_then(|p| p.get("file")).and_then(Value::as_str) else {
        return Some(text);
    };
    let path = scene_dir.join(file);
    if !path.is_file() {
        return None;
    }
    if Path::new(file).is_absolute() {
        return Some(text);
    }
    let quoted = Value::String(path.display().to_string()).to_string();
    Some(s.replacen(&format!("\"{file}\""), &quoted, 1).into_bytes())
}

fn collect(v: &Value, keys: &mut Vec<String>, values: &mut Vec<Value>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                keys.push(k.clone());
                collect(v, keys, values);
            }
        }
        Value::Array(a) => a.iter().for_each(|v| collect(v, keys, values)),
        leaf => values.push(leaf.clone()),
    }
}

impl Corpus {
    /// Read the seeds; generated FOLD files go into `base`.
    pub fn load(base: &Path) -> Result<Corpus, String> {
        std::fs::create_dir_all(base).map_err(|e| format!("{}: {e}", base.display()))?;
        let root = crate::runner::root();
        let mut scenes = Vec::new();
        for dir in ["scenes", "stress"] {
            for p in read_dir_sorted(&root.join("validation").join(dir), "toml") {
                let text = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                let name = format!("validation/{dir}/{}", p.file_name().unwrap_or_default().to_string_lossy());
                match anchor_pattern_file(text, p.parent().unwrap_or(&root)) {
                    Some(text) => scenes.push(seed(name, text)),
                    None => eprintln!("fuzz: seed {name} left out: its pattern.file is not on this machine"),
                }
            }
        }
        for (i, t) in TEMPLATES.iter().enumerate() {
            scenes.push(seed(format!("template {i}"), t.as_bytes().to_vec()));
        }
        for k in 0..GENERATED_FOLD_FILES {
            let path = base.join(format!("generated-{k}.fold"));
            let text = Pattern::generate(1000 + k).to_json().to_string();
            std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
            scenes.extend(fold_scenes(&path));
        }
        let reference_dir = reference_dir();
        let mut folds = Vec::new();
        if let Some(dir) = &reference_dir {
            for p in read_dir_sorted(dir, "fold") {
                let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                if bytes.len() < LARGE_FILE {
                    scenes.extend(fold_scenes(&p));
                }
                folds.push(seed(p.file_name().unwrap_or_default().to_string_lossy().into_owned(), bytes));
            }
        }
        let tables: Vec<Table> = scenes
            .iter()
            .filter_map(|s| std::str::from_utf8(&s.bytes).ok().and_then(|t| toml::from_str(t).ok()))
            .collect();
        if tables.len() != scenes.len() {
            return Err(format!("{} of {} scene seeds are not TOML", scenes.len() - tables.len(), scenes.len()));
        }
        let (mut keys, mut values) = (Vec::new(), Vec::new());
        for t in &tables {
            collect(&Value::Table(t.clone()), &mut keys, &mut values);
        }
        keys.sort();
        keys.dedup();
        let nasty = NASTY_TOML
            .iter()
            .filter_map(|s| toml::from_str::<Table>(&format!("v = {s}")).ok().and_then(|mut t| t.remove("v")))
            .collect();
        let small_folds = (0..folds.len()).filter(|&i| folds[i].bytes.len() < LARGE_FILE).collect();
        Ok(Corpus { scenes, tables, keys, values, nasty, folds, small_folds, base: base.to_path_buf(), reference_dir })
    }

    /// Scene input made by `r`.
    pub fn scene_input(&self, r: &mut Rng) -> Vec<u8> {
        let k = r.below(self.tables.len());
        let structured = match r.below(8) {
            0 => Some(self.mixed_scene(r)),
            1..=4 => {
                let mut t = self.tables[k].clone();
                for _ in 0..1 + r.below(3) {
                    self.mutate_table(&mut t, r);
                }
                Some(t)
            }
            _ => None,
        };
        let text_only = structured.is_none();
        let text = match structured {
            Some(t) => toml::to_string(&t).map(String::into_bytes).unwrap_or_else(|_| self.scenes[k].bytes.clone()),
            None => self.scenes[k].bytes.clone(),
        };
        if text_only || r.one_in(3) {
            mutate_text(&text, r, 4)
        } else {
            text
        }
    }

    /// A scene of random top-level sections of random seeds.
    fn mixed_scene(&self, r: &mut Rng) -> Table {
        let mut out = Table::new();
        let mut names: Vec<&String> = self.tables.iter().flat_map(|t| t.keys()).collect();
        names.sort();
        names.dedup();
        for name in names {
            if r.one_in(7) {
                continue;
            }
            let having: Vec<&Table> = self.tables.iter().filter(|t| t.contains_key(name)).collect();
            let t = having[r.below(having.len())];
            out.insert(name.clone(), t[name].clone());
        }
        out
    }

    fn random_value(&self, r: &mut Rng) -> Value {
        if r.one_in(2) {
            self.nasty[r.below(self.nasty.len())].clone()
        } else {
            self.values[r.below(self.values.len())].clone()
        }
    }

    /// One structural change at a random place of `t`.
    fn mutate_table(&self, t: &mut Table, r: &mut Rng) {
        if t.is_empty() {
            return;
        }
        let key = t.keys().nth(r.below(t.len())).cloned().unwrap_or_default();
        let descend = r.below(3) != 0;
        if descend {
            match t.get_mut(&key) {
                Some(Value::Table(inner)) if !inner.is_empty() => return self.mutate_table(inner, r),
                Some(Value::Array(a)) if !a.is_empty() => {
                    let i = r.below(a.len());
                    match r.below(4) {
                        0 | 1 => match &mut a[i] {
                            Value::Table(inner) => self.mutate_table(inner, r),
                            slot => *slot = self.random_value(r),
                        },
                        2 => {
                            let copy = a[i].clone();
                            a.insert(i, copy);
                        }
                        _ => {
                            a.remove(i);
                        }
                    }
                    return;
                }
                _ => {}
            }
        }
        match r.below(5) {
            0 => {
                t.remove(&key);
            }
            1 => {
                if let Some(v) = t.remove(&key) {
                    let new = if r.one_in(2) { self.keys[r.below(self.keys.len())].clone() } else { format!("{key}_") };
                    t.insert(new, v);
                }
            }
            2 => {
                let k = self.keys[r.below(self.keys.len())].clone();
                t.insert(k, self.random_value(r));
            }
            _ => {
                t.insert(key, self.random_value(r));
            }
        }
    }

    /// FOLD input made by `r`.
    pub fn fold_input(&self, r: &mut Rng) -> Vec<u8> {
        let generated = |r: &mut Rng| generated_pattern(r).to_json().to_string().into_bytes();
        let with_files = !self.folds.is_empty();
        let base = match r.below(8) {
            0 => return generated(r),
            1..=3 => generated(r),
            _ if !with_files => generated(r),
            _ if r.one_in(128) => self.folds[r.below(self.folds.len())].bytes.clone(),
            _ if self.small_folds.is_empty() => generated(r),
            _ => self.folds[self.small_folds[r.below(self.small_folds.len())]].bytes.clone(),
        };
        match r.below(3) {
            0 => fold_format::fuzz::mutate(&base, r.next_u64()),
            1 => mutate_text(&base, r, 4),
            _ => mutate_text(&fold_format::fuzz::mutate(&base, r.next_u64()), r, 2),
        }
    }
}
