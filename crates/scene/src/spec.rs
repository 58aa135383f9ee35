//! The validated, unit-converted scene description and its reading from TOML.

use crate::error::{Result, SceneError};
use crate::raw::*;
use crate::units::{self, Dimension, UnitError};
use ancf_assembly::{CreaseCoefficient, Distribution, SupportKind};
use origami_patterns::{MiuraFoldState, MiuraParameters};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;
use toml::{Spanned, Value};
use tsda::Actuation;

pub(crate) mod fold_pattern;
pub(crate) mod fold_to;
pub use fold_pattern::{FoldPattern, FoldReference};
pub use fold_to::FoldTo;

/// Largest number of plate elements a scene may ask for. Checked from the counts in the scene
/// text, before any geometry is generated: a plate needs ≈ 17 kB (4×4 Gauss points, element
/// blocks, scatter map), so this caps a model at a few hundred MB.
pub const MAX_ELEMENTS: u64 = 20_000;
/// Largest count accepted for one direction of `elements`, `elements_per_facet` or `cells`.
pub const MAX_COUNT: u64 = 10_000;
/// Largest number of points of an actuation table.
pub const MAX_TABLE_POINTS: usize = 100_000;

/// The effects a scene may switch on. Only what is on is assembled (and so ever evaluated).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Effects {
    /// Gravity on the sheet's own mass and on the payload masses (`[world] gravity`).
    pub gravity: bool,
    /// The `[[masses]]` payloads.
    pub masses: bool,
    /// Crease springs (`[creases] stiffness_*`).
    pub crease_springs: bool,
    /// Crease dampers (`[creases] damping_*`).
    pub crease_damping: bool,
    /// Crease actuator moments (`[creases] actuator`).
    pub crease_actuation: bool,
    /// The `[[connectors]]`.
    pub connectors: bool,
    /// The `[[loads]]`.
    pub loads: bool,
    /// Plate membrane energy.
    pub membrane: bool,
    /// Plate bending energy.
    pub bending: bool,
}

impl Default for Effects {
    /// Everything off except membrane and bending.
    fn default() -> Self {
        Effects {
            gravity: false,
            masses: false,
            crease_springs: false,
            crease_damping: false,
            crease_actuation: false,
            connectors: false,
            loads: false,
            membrane: true,
            bending: true,
        }
    }
}

impl Effects {
    /// Every effect by its `[effects]` name, with its state.
    pub fn list(&self) -> [(&'static str, bool); 9] {
        [
            ("gravity", self.gravity),
            ("masses", self.masses),
            ("crease_springs", self.crease_springs),
            ("crease_damping", self.crease_damping),
            ("crease_actuation", self.crease_actuation),
            ("connectors", self.connectors),
            ("loads", self.loads),
            ("membrane", self.membrane),
            ("bending", self.bending),
        ]
    }
}

/// The sheet material and section (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SheetSpec {
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Gauss points per direction (3, 4 or 5).
    pub gauss_order: usize,
}

/// The Miura-ori fold state as the scene gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MiuraState {
    /// Fold angle from flat of the zigzag creases (rad).
    ZigzagFoldAngle(f64),
    /// Fold angle from flat of the straight creases (rad).
    StraightFoldAngle(f64),
    /// Angle between a facet and the sheet's mean plane (rad).
    FacetInclination(f64),
    /// Height parameter `h` (m).
    Height(f64),
}

/// The crease pattern and its meshing (SI; angles in rad).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum PatternSpec {
    /// [`origami_patterns::plate`].
    Plate {
        /// Edge lengths.
        size: [f64; 2],
        /// Elements along each edge.
        elements: [usize; 2],
        /// Angle of the second edge from +X (rad).
        skew: f64,
    },
    /// [`origami_patterns::simple_fold`].
    SimpleFold {
        /// Facet length (away from the crease).
        facet_length: f64,
        /// Facet width (along the crease).
        facet_width: f64,
        /// Stress-free fold angle from flat (rad) (a dihedral angle δ is stored as π − δ).
        fold_angle: f64,
        /// Elements per facet along the length and along the width.
        elements_per_facet: [usize; 2],
    },
    /// [`origami_patterns::miura_ori`].
    MiuraOri {
        /// Unit cells.
        cells: [usize; 2],
        /// `a` edge length.
        a: f64,
        /// `b` edge length.
        b: f64,
        /// Sector angle γ (rad).
        gamma: f64,
        /// Fold state.
        state: MiuraState,
        /// Swap mountains and valleys.
        invert: bool,
        /// Elements per facet along `a` and along `b`.
        elements_per_facet: [usize; 2],
    },
    /// A FOLD file (`kind = "fold"`), read, validated and meshed when the scene is read.
    Fold(Arc<FoldPattern>),
}

impl PatternSpec {
    /// Number of plate elements this pattern will have.
    pub fn element_count(&self) -> u64 {
        match *self {
            PatternSpec::Plate { elements, .. } => elements[0] as u64 * elements[1] as u64,
            PatternSpec::SimpleFold { elements_per_facet: e, .. } => 2 * e[0] as u64 * e[1] as u64,
            PatternSpec::MiuraOri { cells: c, elements_per_facet: e, .. } => {
                4 * c[0] as u64 * c[1] as u64 * e[0] as u64 * e[1] as u64
            }
            PatternSpec::Fold(ref f) => f.mesh.quads.len() as u64,
        }
    }

    /// Miura parameters in the form of `origami-patterns` (the inclination resolved to a height).
    pub(crate) fn miura_parameters(&self) -> Option<std::result::Result<MiuraParameters, String>> {
        let PatternSpec::MiuraOri { cells, a, b, gamma, state, invert, elements_per_facet } = *self else {
            return None;
        };
        let state = match state {
            MiuraState::ZigzagFoldAngle(t) => MiuraFoldState::ZigzagFoldAngle(t),
            MiuraState::StraightFoldAngle(t) => MiuraFoldState::StraightFoldAngle(t),
            MiuraState::Height(h) => MiuraFoldState::Height(h),
            MiuraState::FacetInclination(i) => match crate::miura_height_from_inclination(a, b, gamma, i) {
                Some(h) => MiuraFoldState::Height(h),
                None => return Some(Err(format!("no fold state has a facet inclination of {:.4}°", i.to_degrees()))),
            },
        };
        Some(Ok(MiuraParameters { cells, a, b, gamma, state, invert, elements_per_facet }))
    }
}

/// How a node set is named in the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeSelection {
    /// A named set of the pattern (`"top-edge"`).
    Named(String),
    /// The node whose stress-free position is nearest to this point (m).
    Near([f64; 3]),
}

/// A node set with the key and line it came from (for error messages when it is resolved).
#[derive(Clone, Debug, PartialEq)]
pub struct NodeSet {
    /// The selection.
    pub selection: NodeSelection,
    /// Key (`supports[0].nodes`).
    pub key: String,
    /// Line.
    pub line: usize,
}

/// The `[creases]` table (SI). A coefficient that is `None` was not given.
#[derive(Clone, Debug, PartialEq)]
pub struct CreasesSpec {
    /// Torsional stiffness.
    pub stiffness: Option<CreaseCoefficient>,
    /// Torsional damping.
    pub damping: Option<CreaseCoefficient>,
    /// Actuator moment per crease node (N·m) (positive decreases the fold angle).
    pub actuator: Option<Actuation>,
    /// The `fold-to` actuator (FOLD patterns): each crease driven to a share of its file angle.
    /// Exclusive with `actuator`.
    pub fold_to: Option<FoldTo>,
    /// How per-length coefficients are shared among a segment's nodes.
    pub distribution: Distribution,
}

/// A support.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportSpec {
    /// Nodes.
    pub nodes: NodeSet,
    /// Clamped or pinned.
    pub kind: SupportKind,
}

/// A payload: `mass` (kg) in total, shared equally by the set's nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct MassSpec {
    /// Nodes.
    pub nodes: NodeSet,
    /// Total mass (kg).
    pub mass: f64,
}

/// A `tsda-ground` connector at every node of a set (each node gets the full coefficients).
#[derive(Clone, Debug, PartialEq)]
pub struct ConnectorSpec {
    /// Nodes.
    pub nodes: NodeSet,
    /// Torsional stiffness (N·m/rad) per node, if any.
    pub stiffness: Option<f64>,
    /// Torsional damping (N·m·s/rad) per node, if any.
    pub damping: Option<f64>,
    /// Unit axis (global).
    pub axis: [f64; 3],
    /// Actuator moment per node (N·m), if any.
    pub actuator: Option<Actuation>,
}

/// What a load applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadKind {
    /// A force (N) (total).
    Force([f64; 3]),
    /// A moment (N·m) (total), applied through the nodal gradients.
    Moment([f64; 3]),
}

/// A constant load, its total shared equally by the set's nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadSpec {
    /// Nodes.
    pub nodes: NodeSet,
    /// Force or moment.
    pub kind: LoadKind,
}

/// What a probe records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeKind {
    /// Node positions.
    Position,
    /// Fold angles of the crease nodes in the set.
    FoldAngle,
}

/// A probe.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSpec {
    /// Name (unique).
    pub name: String,
    /// What it records.
    pub kind: ProbeKind,
    /// Nodes.
    pub nodes: NodeSet,
}

/// Newton variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonKind {
    /// Fresh tangent every iteration.
    Full,
    /// Reused factorization.
    Modified,
}

/// Time integrator (or static solve) and its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegratorKind {
    /// Generalized-α (Chung–Hulbert).
    GeneralizedAlpha {
        /// Spectral radius at infinite frequency, in [0, 1].
        rho_inf: f64,
    },
    /// Newmark-β.
    Newmark {
        /// β.
        beta: f64,
        /// γ.
        gamma: f64,
        /// The energy-conserving mean-value form of average acceleration (β = ¼, γ = ½ only;
        /// `solver::integrator::Newmark::energy_conserving`).
        energy_conserving: bool,
        /// α of the mean-value form (`Newmark::energy_decaying`): 0 conserves, > 0 removes
        /// α‖Δq̇‖²_M per step. Only with `energy_conserving`.
        energy_dissipation: f64,
    },
    /// Static Newton with load stepping.
    Static {
        /// Number of load steps.
        load_steps: usize,
    },
}

/// Integrator settings (plain data for the CLI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    /// Kind and its parameters.
    pub kind: IntegratorKind,
    /// Time step (s) (dynamic kinds; 0 for static).
    pub time_step: f64,
    /// Duration (s) (dynamic kinds; 0 for static).
    pub duration: f64,
    /// Adaptive step control (dynamic kinds).
    pub adaptive: bool,
    /// Newton variant.
    pub newton: NewtonKind,
    /// Newton tolerance (scaled increment and residual).
    pub tolerance: f64,
    /// Newton iterations per attempt.
    pub max_iterations: usize,
    /// How often a failed step may be halved.
    pub max_step_halvings: usize,
    /// Residual backtracking halvings per Newton update (`None`: the solver's default; 0 turns
    /// the line search off).
    pub max_backtracks: Option<usize>,
}

/// Output settings (plain data for the CLI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputSettings {
    /// Time between frames (s); `None`: every step.
    pub frame_interval: Option<f64>,
    /// Write VTK frames.
    pub vtk: bool,
}

/// A validated scene in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Title.
    pub title: String,
    /// Sheet material.
    pub sheet: SheetSpec,
    /// Pattern.
    pub pattern: PatternSpec,
    /// Creases, if the table is present.
    pub creases: Option<CreasesSpec>,
    /// Supports (always applied: they are constraints, not effects).
    pub supports: Vec<SupportSpec>,
    /// Payload masses.
    pub masses: Vec<MassSpec>,
    /// Connectors.
    pub connectors: Vec<ConnectorSpec>,
    /// Loads.
    pub loads: Vec<LoadSpec>,
    /// Gravitational acceleration (m/s²).
    pub gravity: [f64; 3],
    /// Whether `[world] gravity` was written.
    pub gravity_given: bool,
    /// Effects.
    pub effects: Effects,
    /// Integrator.
    pub integrator: IntegratorSettings,
    /// Probes.
    pub probes: Vec<ProbeSpec>,
    /// Output.
    pub output: OutputSettings,
}

impl Scene {
    /// Read and validate a scene from TOML text.
    pub fn from_toml(src: &str) -> Result<Scene> {
        parse(src)
    }

    /// Read and validate a scene file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Scene> {
        let path = path.as_ref();
        let src = std::fs::read_to_string(path)
            .map_err(|e| SceneError::Io { path: path.display().to_string(), message: e.to_string() })?;
        parse_in(&src, path.parent().unwrap_or(Path::new("")))
    }
}

// ---------------------------------------------------------------------------------------------
// Reading.

struct Cx<'a> {
    src: &'a str,
    /// The scene file's folder (relative `pattern.file` paths start there).
    base: &'a Path,
}

fn line_of(src: &str, offset: usize) -> usize {
    let end = offset.min(src.len());
    src.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The table path (`creases`, `supports[1]`) in force at a line, from the headers above it.
fn table_path_at(src: &str, line: usize) -> String {
    let lines: Vec<&str> = src.lines().collect();
    let header = |l: &str| -> Option<(bool, String)> {
        let t = l.trim();
        let t = t.split('#').next().unwrap_or("").trim();
        if let Some(inner) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            return Some((true, inner.trim().to_string()));
        }
        let inner = t.strip_prefix('[').and_then(|r| r.strip_suffix(']'))?;
        inner.trim().starts_with(|c: char| c.is_ascii_alphabetic()).then(|| (false, inner.trim().to_string()))
    };
    for i in (0..line.saturating_sub(1).min(lines.len())).rev() {
        if let Some((array, name)) = header(lines[i]) {
            if !array {
                return name;
            }
            let index = lines[..i].iter().filter(|l| header(l) == Some((true, name.clone()))).count();
            return format!("{name}[{index}]");
        }
    }
    String::new()
}

fn toml_error(src: &str, e: &toml::de::Error) -> SceneError {
    let offset = e.span().map_or(0, |s| s.start);
    let line = line_of(src, offset);
    let message = e.message().trim().to_string();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        if let Some((name, hint)) = rest.split_once('`') {
            let line_start = src[..offset.min(src.len())].rfind('\n').map_or(0, |p| p + 1);
            let before = &src[line_start..offset.min(src.len())];
            let is_header = before.trim_start().starts_with('[');
            let mut path = if is_header { String::new() } else { table_path_at(src, line) };
            // An inline table on this line (`actuator = { kind = "ramp", bad = 1 }`).
            if let Some(brace) = before.rfind('{') {
                let lhs = before[..brace].trim_end().trim_end_matches('=').trim();
                let inline = lhs.rsplit([',', '{', ' ']).next().unwrap_or("");
                if !inline.is_empty() {
                    path = if path.is_empty() { inline.to_string() } else { format!("{path}.{inline}") };
                }
            }
            let key = if path.is_empty() { name.to_string() } else { format!("{path}.{name}") };
            return SceneError::UnknownKey { key, line, hint: hint.to_string() };
        }
    }
    SceneError::Syntax { line, message }
}

fn describe(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

impl<'a> Cx<'a> {
    fn line(&self, s: &Spanned<impl Sized>) -> usize {
        line_of(self.src, s.span().start)
    }

    fn invalid(&self, key: &str, line: usize, reason: impl Into<String>) -> SceneError {
        SceneError::Invalid { key: key.to_string(), line, reason: reason.into() }
    }

    fn req<'v>(&self, key: &str, v: &'v V, table_line: usize, what: &str) -> Result<&'v Spanned<Value>> {
        v.as_ref().ok_or_else(|| SceneError::Missing { key: key.to_string(), line: table_line, reason: what.into() })
    }

    /// A scalar from a TOML value: a number (SI) or a quantity string.
    fn value_num(&self, key: &str, line: usize, v: &Value, dim: Dimension) -> Result<f64> {
        let x = match v {
            Value::Integer(i) => *i as f64,
            Value::Float(f) => *f,
            Value::String(s) => units::convert(s, dim).map_err(|e| match e {
                UnitError::NotANumber(_) | UnitError::NotFinite(_) => self.invalid(key, line, e.to_string()),
                _ => SceneError::WrongUnits { key: key.to_string(), line, reason: e.to_string() },
            })?,
            other => {
                return Err(self.invalid(
                    key,
                    line,
                    format!("expected a number or a quantity string in {dim}, got {}", describe(other)),
                ))
            }
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(key, line, format!("must be a finite number, got {x}")))
        }
    }

    fn num(&self, key: &str, v: &Spanned<Value>, dim: Dimension) -> Result<f64> {
        self.value_num(key, self.line(v), v.get_ref(), dim)
    }

    fn checked(&self, key: &str, v: &Spanned<Value>, dim: Dimension, ok: fn(f64) -> bool, req: &str) -> Result<f64> {
        let x = self.num(key, v, dim)?;
        if ok(x) {
            Ok(x)
        } else {
            Err(self.invalid(key, self.line(v), format!("{req} (got {x} in SI units)")))
        }
    }

    fn positive(&self, key: &str, v: &Spanned<Value>, dim: Dimension) -> Result<f64> {
        self.checked(key, v, dim, |x| x > 0.0, "must be positive")
    }

    fn non_negative(&self, key: &str, v: &Spanned<Value>, dim: Dimension) -> Result<f64> {
        self.checked(key, v, dim, |x| x >= 0.0, "must not be negative")
    }

    fn string<'v>(&self, key: &str, v: &'v Spanned<Value>) -> Result<&'v str> {
        v.get_ref()
            .as_str()
            .ok_or_else(|| self.invalid(key, self.line(v), format!("expected a string, got {}", describe(v.get_ref()))))
    }

    fn choice<'v>(&self, key: &str, v: &'v Spanned<Value>, options: &[&str]) -> Result<&'v str> {
        let s = self.string(key, v)?;
        if options.contains(&s) {
            Ok(s)
        } else {
            Err(self.invalid(key, self.line(v), format!("`{s}` is not one of: {}", options.join(", "))))
        }
    }

    fn boolean(&self, key: &str, v: &V, default: bool) -> Result<bool> {
        match v {
            None => Ok(default),
            Some(s) => s.get_ref().as_bool().ok_or_else(|| {
                self.invalid(key, self.line(s), format!("expected true or false, got {}", describe(s.get_ref())))
            }),
        }
    }

    fn integer(&self, key: &str, line: usize, v: &Value, lo: u64, hi: u64) -> Result<usize> {
        match v {
            Value::Integer(i) if *i >= lo as i64 && *i <= hi as i64 => Ok(*i as usize),
            Value::Integer(i) => Err(self.invalid(key, line, format!("must be an integer in {lo}..={hi}, got {i}"))),
            other => Err(self.invalid(key, line, format!("expected an integer, got {}", describe(other)))),
        }
    }

    fn array<'v>(&self, key: &str, v: &'v Spanned<Value>, n: usize) -> Result<&'v [Value]> {
        match v.get_ref() {
            Value::Array(a) if a.len() == n => Ok(a),
            other => Err(self.invalid(
                key,
                self.line(v),
                format!("expected an array of {n} values, got {}", describe(other)),
            )),
        }
    }

    fn counts(&self, key: &str, v: &Spanned<Value>) -> Result<[usize; 2]> {
        let a = self.array(key, v, 2)?;
        let line = self.line(v);
        Ok([
            self.integer(&format!("{key}[0]"), line, &a[0], 1, MAX_COUNT)?,
            self.integer(&format!("{key}[1]"), line, &a[1], 1, MAX_COUNT)?,
        ])
    }

    fn vector<const N: usize>(&self, key: &str, v: &Spanned<Value>, dim: Dimension) -> Result<[f64; N]> {
        let a = self.array(key, v, N)?;
        let line = self.line(v);
        let mut out = [0.0; N];
        for (i, x) in a.iter().enumerate() {
            out[i] = self.value_num(&format!("{key}[{i}]"), line, x, dim)?;
        }
        Ok(out)
    }

    /// Reject present keys that do not belong to the chosen kind.
    fn only(&self, table: &str, kind: &str, keys: &[(&str, &V)], allowed: &[&str]) -> Result<()> {
        for (name, v) in keys {
            if let Some(s) = v {
                if !allowed.contains(name) {
                    return Err(SceneError::UnknownKey {
                        key: format!("{table}.{name}"),
                        line: self.line(s),
                        hint: format!(" (not a key of {table} kind `{kind}`; its keys are: {})", allowed.join(", ")),
                    });
                }
            }
        }
        Ok(())
    }

    /// Exactly one of several keys.
    fn exactly_one<'v>(
        &self,
        table: &str,
        line: usize,
        keys: &[(&'static str, &'v V)],
    ) -> Result<(&'static str, &'v Spanned<Value>)> {
        let given: Vec<_> = keys.iter().filter_map(|(n, v)| v.as_ref().map(|s| (*n, s))).collect();
        let names: Vec<&str> = keys.iter().map(|k| k.0).collect();
        match given.as_slice() {
            [one] => Ok(*one),
            [] => Err(SceneError::Missing {
                key: format!("{table}.{}", keys[0].0),
                line,
                reason: format!("give exactly one of {}", names.join(", ")),
            }),
            [_, second, ..] => Err(self.invalid(
                &format!("{table}.{}", second.0),
                self.line(second.1),
                format!(
                    "give exactly one of {}, not {}",
                    names.join(", "),
                    given.iter().map(|g| g.0).collect::<Vec<_>>().join(" and ")
                ),
            )),
        }
    }

    fn node_set(&self, key: &str, v: &Spanned<Value>) -> Result<NodeSet> {
        let line = self.line(v);
        let selection = match v.get_ref() {
            Value::String(s) if !s.is_empty() => NodeSelection::Named(s.clone()),
            Value::Table(t) => {
                if let Some(k) = t.keys().find(|k| *k != "near") {
                    return Err(SceneError::UnknownKey {
                        key: format!("{key}.{k}"),
                        line,
                        hint: ", expected `near`".into(),
                    });
                }
                let near = t.get("near").ok_or_else(|| SceneError::Missing {
                    key: format!("{key}.near"),
                    line,
                    reason: "a node set is a set name or { near = [x, y, z] }".into(),
                })?;
                let a = match near {
                    Value::Array(a) if a.len() == 3 => a,
                    other => {
                        return Err(self.invalid(
                            &format!("{key}.near"),
                            line,
                            format!("expected [x, y, z], got {}", describe(other)),
                        ))
                    }
                };
                let mut p = [0.0; 3];
                for (i, x) in a.iter().enumerate() {
                    p[i] = self.value_num(&format!("{key}.near[{i}]"), line, x, Dimension::LENGTH)?;
                }
                NodeSelection::Near(p)
            }
            other => {
                return Err(self.invalid(
                    key,
                    line,
                    format!("expected a node set name or {{ near = [x, y, z] }}, got {}", describe(other)),
                ))
            }
        };
        Ok(NodeSet { selection, key: key.to_string(), line })
    }

    fn actuator(&self, key: &str, raw: &Spanned<RawActuator>, moment_dim: Dimension) -> Result<Actuation> {
        let line = self.line(raw);
        let r = raw.get_ref();
        let k = |n: &str| format!("{key}.{n}");
        let kind = self.choice(
            &k("kind"),
            self.req(&k("kind"), &r.kind, line, "constant | ramp | table | sine")?,
            &["constant", "ramp", "table", "sine"],
        )?;
        let keys = r.keys();
        let opt = |name: &str, v: &V, dim: Dimension| -> Result<f64> {
            v.as_ref().map_or(Ok(0.0), |s| self.num(&k(name), s, dim))
        };
        let need = |name: &str, v: &V, dim: Dimension| -> Result<f64> {
            self.num(&k(name), self.req(&k(name), v, line, &format!("an actuator of kind `{kind}` needs it"))?, dim)
        };
        match kind {
            "constant" => {
                self.only(key, kind, &keys, &["kind", "moment"])?;
                Ok(Actuation::Constant(need("moment", &r.moment, moment_dim)?))
            }
            "ramp" => {
                self.only(key, kind, &keys, &["kind", "start_time", "end_time", "start_moment", "end_moment"])?;
                let start_time = opt("start_time", &r.start_time, Dimension::TIME)?;
                let end_time = need("end_time", &r.end_time, Dimension::TIME)?;
                if end_time < start_time {
                    return Err(self.invalid(&k("end_time"), line, "must not be before start_time"));
                }
                Ok(Actuation::Ramp {
                    start_time,
                    end_time,
                    start_moment: opt("start_moment", &r.start_moment, moment_dim)?,
                    end_moment: need("end_moment", &r.end_moment, moment_dim)?,
                })
            }
            "table" => {
                self.only(key, kind, &keys, &["kind", "points"])?;
                let pts = self.req(&k("points"), &r.points, line, "points = [[t, M], ...]")?;
                let pline = self.line(pts);
                let list = match pts.get_ref() {
                    Value::Array(a) if !a.is_empty() && a.len() <= MAX_TABLE_POINTS => a,
                    _ => {
                        return Err(self.invalid(
                            &k("points"),
                            pline,
                            format!("expected 1 to {MAX_TABLE_POINTS} points [[t, M], ...]"),
                        ))
                    }
                };
                let mut points = Vec::with_capacity(list.len());
                for (i, p) in list.iter().enumerate() {
                    let pk = format!("{}[{i}]", k("points"));
                    let Value::Array(tm) = p else {
                        return Err(self.invalid(&pk, pline, "expected a pair [t, M]"));
                    };
                    if tm.len() != 2 {
                        return Err(self.invalid(&pk, pline, "expected a pair [t, M]"));
                    }
                    points.push((
                        self.value_num(&format!("{pk}[0]"), pline, &tm[0], Dimension::TIME)?,
                        self.value_num(&format!("{pk}[1]"), pline, &tm[1], moment_dim)?,
                    ));
                }
                Actuation::table(points).map_err(|e| self.invalid(&k("points"), pline, e.to_string()))
            }
            _ => {
                self.only(key, kind, &keys, &["kind", "amplitude", "frequency", "phase", "offset"])?;
                let frequency = need("frequency", &r.frequency, Dimension::FREQUENCY)?;
                if frequency < 0.0 {
                    return Err(self.invalid(&k("frequency"), line, "must not be negative"));
                }
                Ok(Actuation::Sine {
                    amplitude: need("amplitude", &r.amplitude, moment_dim)?,
                    frequency_hz: frequency,
                    phase: opt("phase", &r.phase, Dimension::ANGLE)?,
                    offset: opt("offset", &r.offset, moment_dim)?,
                })
            }
        }
    }
}

fn sheet(cx: &Cx, raw: &Spanned<RawSheet>) -> Result<SheetSpec> {
    let line = cx.line(raw);
    let r = raw.get_ref();
    let youngs_modulus = cx.positive(
        "sheet.youngs_modulus",
        cx.req("sheet.youngs_modulus", &r.youngs_modulus, line, "e.g. \"7.09 GPa\"")?,
        Dimension::PRESSURE,
    )?;
    let poisson_ratio = cx.checked(
        "sheet.poisson_ratio",
        cx.req("sheet.poisson_ratio", &r.poisson_ratio, line, "e.g. 0.3")?,
        Dimension::NONE,
        |x| x > -1.0 && x < 0.5,
        "must lie in (-1, 0.5)",
    )?;
    let thickness = cx.positive(
        "sheet.thickness",
        cx.req("sheet.thickness", &r.thickness, line, "e.g. \"0.127 mm\"")?,
        Dimension::LENGTH,
    )?;
    let density = cx.positive(
        "sheet.density",
        cx.req("sheet.density", &r.density, line, "e.g. \"1384 kg/m^3\"")?,
        Dimension::DENSITY,
    )?;
    let gauss_order = match &r.gauss_order {
        None => 4,
        Some(g) => cx.integer("sheet.gauss_order", cx.line(g), g.get_ref(), 3, 5)?,
    };
    Ok(SheetSpec { youngs_modulus, poisson_ratio, thickness, density, gauss_order })
}

fn pattern(cx: &Cx, raw: &Spanned<RawPattern>) -> Result<PatternSpec> {
    let line = cx.line(raw);
    let r = raw.get_ref();
    let kind = cx.choice(
        "pattern.kind",
        cx.req("pattern.kind", &r.kind, line, "plate | simple-fold | miura-ori | fold")?,
        &["plate", "simple-fold", "miura-ori", "fold"],
    )?;
    let keys: [(&str, &V); 23] = [
        ("kind", &r.kind),
        ("size", &r.size),
        ("elements", &r.elements),
        ("skew", &r.skew),
        ("facet_length", &r.facet_length),
        ("facet_width", &r.facet_width),
        ("fold_angle", &r.fold_angle),
        ("dihedral_angle", &r.dihedral_angle),
        ("elements_per_facet", &r.elements_per_facet),
        ("cells", &r.cells),
        ("a", &r.a),
        ("b", &r.b),
        ("gamma", &r.gamma),
        ("zigzag_fold_angle", &r.zigzag_fold_angle),
        ("straight_fold_angle", &r.straight_fold_angle),
        ("facet_inclination", &r.facet_inclination),
        ("height", &r.height),
        ("invert", &r.invert),
        ("file", &r.file),
        ("frame", &r.frame),
        ("reference", &r.reference),
        ("element_size", &r.element_size),
        ("unit", &r.unit),
    ];
    fn need<'v>(cx: &Cx, kind: &str, line: usize, name: &str, v: &'v V) -> Result<&'v Spanned<Value>> {
        cx.req(&format!("pattern.{name}"), v, line, &format!("a `{kind}` pattern needs it"))
    }
    let spec = match kind {
        "plate" => {
            cx.only("pattern", kind, &keys, &["kind", "size", "elements", "skew"])?;
            let size: [f64; 2] =
                cx.vector("pattern.size", need(cx, kind, line, "size", &r.size)?, Dimension::LENGTH)?;
            for (i, s) in size.iter().enumerate() {
                if *s <= 0.0 {
                    return Err(cx.invalid(
                        &format!("pattern.size[{i}]"),
                        cx.line(need(cx, kind, line, "size", &r.size)?),
                        "must be positive",
                    ));
                }
            }
            let elements = cx.counts("pattern.elements", need(cx, kind, line, "elements", &r.elements)?)?;
            let skew = match &r.skew {
                None => PI / 2.0,
                Some(s) => cx.checked(
                    "pattern.skew",
                    s,
                    Dimension::ANGLE,
                    |x| x > 1f64.to_radians() && x < 179f64.to_radians(),
                    "must lie in (1°, 179°)",
                )?,
            };
            PatternSpec::Plate { size, elements, skew }
        }
        "simple-fold" => {
            cx.only(
                "pattern",
                kind,
                &keys,
                &["kind", "facet_length", "facet_width", "fold_angle", "dihedral_angle", "elements_per_facet"],
            )?;
            let facet_length = cx.positive(
                "pattern.facet_length",
                need(cx, kind, line, "facet_length", &r.facet_length)?,
                Dimension::LENGTH,
            )?;
            let facet_width = cx.positive(
                "pattern.facet_width",
                need(cx, kind, line, "facet_width", &r.facet_width)?,
                Dimension::LENGTH,
            )?;
            let (which, v) = cx.exactly_one(
                "pattern",
                line,
                &[("fold_angle", &r.fold_angle), ("dihedral_angle", &r.dihedral_angle)],
            )?;
            let fold_angle = if which == "fold_angle" {
                cx.checked(
                    "pattern.fold_angle",
                    v,
                    Dimension::ANGLE,
                    |x| x.abs() < PI - 1e-6,
                    "must lie strictly between -180° and 180°",
                )?
            } else {
                PI - cx.checked(
                    "pattern.dihedral_angle",
                    v,
                    Dimension::ANGLE,
                    |x| x > 1e-6 && x < 2.0 * PI - 1e-6,
                    "must lie strictly between 0° and 360°",
                )?
            };
            let elements_per_facet = cx.counts(
                "pattern.elements_per_facet",
                need(cx, kind, line, "elements_per_facet", &r.elements_per_facet)?,
            )?;
            PatternSpec::SimpleFold { facet_length, facet_width, fold_angle, elements_per_facet }
        }
        "fold" => {
            cx.only("pattern", kind, &keys, &["kind", "file", "frame", "reference", "element_size", "unit"])?;
            fold_pattern::read(cx, line, r)?
        }
        _ => {
            cx.only(
                "pattern",
                kind,
                &keys,
                &[
                    "kind",
                    "cells",
                    "a",
                    "b",
                    "gamma",
                    "zigzag_fold_angle",
                    "straight_fold_angle",
                    "facet_inclination",
                    "height",
                    "invert",
                    "elements_per_facet",
                ],
            )?;
            let cells = cx.counts("pattern.cells", need(cx, kind, line, "cells", &r.cells)?)?;
            let a = cx.positive("pattern.a", need(cx, kind, line, "a", &r.a)?, Dimension::LENGTH)?;
            let b = cx.positive("pattern.b", need(cx, kind, line, "b", &r.b)?, Dimension::LENGTH)?;
            let gamma = cx.checked(
                "pattern.gamma",
                need(cx, kind, line, "gamma", &r.gamma)?,
                Dimension::ANGLE,
                |x| x > 1e-3 && x < PI / 2.0 - 1e-3,
                "must lie in (0°, 90°)",
            )?;
            let (which, v) = cx.exactly_one(
                "pattern",
                line,
                &[
                    ("zigzag_fold_angle", &r.zigzag_fold_angle),
                    ("straight_fold_angle", &r.straight_fold_angle),
                    ("facet_inclination", &r.facet_inclination),
                    ("height", &r.height),
                ],
            )?;
            let key = format!("pattern.{which}");
            let state = match which {
                "zigzag_fold_angle" => MiuraState::ZigzagFoldAngle(cx.checked(
                    &key,
                    v,
                    Dimension::ANGLE,
                    |x| x > 0.0 && x < PI,
                    "must lie in (0°, 180°)",
                )?),
                "straight_fold_angle" => MiuraState::StraightFoldAngle(cx.checked(
                    &key,
                    v,
                    Dimension::ANGLE,
                    |x| x > 0.0 && x < PI,
                    "must lie in (0°, 180°)",
                )?),
                "facet_inclination" => MiuraState::FacetInclination(cx.checked(
                    &key,
                    v,
                    Dimension::ANGLE,
                    |x| x > 0.0 && x < PI / 2.0,
                    "must lie in (0°, 90°)",
                )?),
                _ => {
                    let h = cx.non_negative(&key, v, Dimension::LENGTH)?;
                    if h >= a * gamma.sin() {
                        return Err(cx.invalid(
                            &key,
                            cx.line(v),
                            format!("must be below a·sin γ = {} m", a * gamma.sin()),
                        ));
                    }
                    MiuraState::Height(h)
                }
            };
            let invert = cx.boolean("pattern.invert", &r.invert, false)?;
            let elements_per_facet = cx.counts(
                "pattern.elements_per_facet",
                need(cx, kind, line, "elements_per_facet", &r.elements_per_facet)?,
            )?;
            let spec = PatternSpec::MiuraOri { cells, a, b, gamma, state, invert, elements_per_facet };
            // Check that the fold state is reachable, reporting the key that sets it.
            let reachable = match spec.miura_parameters() {
                Some(Ok(p)) => origami_patterns::miura_fold_state(&p).map(|_| ()).map_err(|e| e.to_string()),
                Some(Err(e)) => Err(e),
                None => Ok(()),
            };
            reachable.map_err(|e| cx.invalid(&key, cx.line(v), e))?;
            spec
        }
    };
    let n = spec.element_count();
    if n > MAX_ELEMENTS {
        let key = match kind {
            "plate" => "pattern.elements",
            "miura-ori" => "pattern.cells",
            "fold" => "pattern.element_size",
            _ => "pattern.elements_per_facet",
        };
        let v = match kind {
            "plate" => &r.elements,
            "miura-ori" => &r.cells,
            "fold" => &r.element_size,
            _ => &r.elements_per_facet,
        };
        return Err(cx.invalid(
            key,
            v.as_ref().map_or(line, |s| cx.line(s)),
            format!("the mesh would have {n} plate elements; at most {MAX_ELEMENTS} are allowed"),
        ));
    }
    Ok(spec)
}

fn coefficient(
    cx: &Cx,
    table_line: usize,
    per_length: (&str, &V, Dimension),
    per_node: (&str, &V, Dimension),
    distribution: Distribution,
) -> Result<Option<CreaseCoefficient>> {
    match (per_length.1, per_node.1) {
        (None, None) => Ok(None),
        (Some(_), Some(second)) => Err(cx.invalid(
            &format!("creases.{}", per_node.0),
            cx.line(second),
            format!("give one of {} and {}, not both", per_length.0, per_node.0),
        )),
        (Some(v), None) => {
            let value = cx.non_negative(&format!("creases.{}", per_length.0), v, per_length.2)?;
            Ok(Some(CreaseCoefficient::PerLength { value, distribution }))
        }
        (None, Some(v)) => {
            let _ = table_line;
            Ok(Some(CreaseCoefficient::PerNode(cx.non_negative(&format!("creases.{}", per_node.0), v, per_node.2)?)))
        }
    }
}

fn creases(cx: &Cx, raw: &Spanned<RawCreases>, pattern: &PatternSpec) -> Result<CreasesSpec> {
    let line = cx.line(raw);
    let r = raw.get_ref();
    let distribution = match &r.distribution {
        None => Distribution::Even,
        Some(v) => match cx.choice("creases.distribution", v, &["even", "tributary"])? {
            "even" => Distribution::Even,
            _ => Distribution::Tributary,
        },
    };
    let stiffness = coefficient(
        cx,
        line,
        ("stiffness_per_length", &r.stiffness_per_length, Dimension::TORSIONAL_STIFFNESS_PER_LENGTH),
        ("stiffness_per_node", &r.stiffness_per_node, Dimension::TORSIONAL_STIFFNESS),
        distribution,
    )?;
    let damping = coefficient(
        cx,
        line,
        ("damping_per_length", &r.damping_per_length, Dimension::TORSIONAL_DAMPING_PER_LENGTH),
        ("damping_per_node", &r.damping_per_node, Dimension::TORSIONAL_DAMPING),
        distribution,
    )?;
    let fold_to_kind =
        |a: &Spanned<RawActuator>| a.get_ref().kind.as_ref().is_some_and(|k| k.get_ref().as_str() == Some("fold-to"));
    let (actuator, fold_to) = match &r.actuator {
        None => (None, None),
        Some(a) if fold_to_kind(a) => {
            (None, Some(fold_to::read(cx, "creases.actuator", a, pattern, stiffness.is_some())?))
        }
        Some(a) => {
            // A crease actuator may also be `fold-to` (dispatched above): say so when the kind is wrong.
            if let Some(kind) = &a.get_ref().kind {
                cx.choice("creases.actuator.kind", kind, &["constant", "ramp", "table", "sine", "fold-to"])?;
            }
            (Some(cx.actuator("creases.actuator", a, Dimension::MOMENT)?), None)
        }
    };
    Ok(CreasesSpec { stiffness, damping, actuator, fold_to, distribution })
}

fn integrator(cx: &Cx, raw: &Spanned<RawIntegrator>) -> Result<IntegratorSettings> {
    let line = cx.line(raw);
    let r = raw.get_ref();
    let kind = cx.choice(
        "integrator.kind",
        cx.req("integrator.kind", &r.kind, line, "generalized-alpha | newmark | static")?,
        &["generalized-alpha", "newmark", "static"],
    )?;
    let keys: [(&str, &V); 15] = [
        ("kind", &r.kind),
        ("rho_inf", &r.rho_inf),
        ("beta", &r.beta),
        ("gamma", &r.gamma),
        ("time_step", &r.time_step),
        ("duration", &r.duration),
        ("load_steps", &r.load_steps),
        ("newton", &r.newton),
        ("tolerance", &r.tolerance),
        ("max_iterations", &r.max_iterations),
        ("max_step_halvings", &r.max_step_halvings),
        ("max_backtracks", &r.max_backtracks),
        ("adaptive", &r.adaptive),
        ("energy_conserving", &r.energy_conserving),
        ("energy_dissipation", &r.energy_dissipation),
    ];
    let common = ["kind", "newton", "tolerance", "max_iterations", "max_step_halvings", "max_backtracks"];
    let with = |extra: &[&'static str]| -> Vec<&str> { common.iter().chain(extra).copied().collect() };
    let dynamic = |cx: &Cx| -> Result<(f64, f64, bool)> {
        let dt = cx.positive(
            "integrator.time_step",
            cx.req("integrator.time_step", &r.time_step, line, "e.g. \"0.1 ms\"")?,
            Dimension::TIME,
        )?;
        let dur_v = cx.req("integrator.duration", &r.duration, line, "e.g. \"0.5 s\"")?;
        let duration = cx.positive("integrator.duration", dur_v, Dimension::TIME)?;
        if dt > duration {
            return Err(cx.invalid(
                "integrator.time_step",
                cx.line(r.time_step.as_ref().unwrap_or(dur_v)),
                "must not exceed the duration",
            ));
        }
        Ok((dt, duration, cx.boolean("integrator.adaptive", &r.adaptive, false)?))
    };
    let (kind, time_step, duration, adaptive) = match kind {
        "generalized-alpha" => {
            cx.only("integrator", kind, &keys, &with(&["rho_inf", "time_step", "duration", "adaptive"]))?;
            let rho_inf = match &r.rho_inf {
                None => 0.8,
                Some(v) => cx.checked(
                    "integrator.rho_inf",
                    v,
                    Dimension::NONE,
                    |x| (0.0..=1.0).contains(&x),
                    "must lie in [0, 1]",
                )?,
            };
            let (dt, d, a) = dynamic(cx)?;
            (IntegratorKind::GeneralizedAlpha { rho_inf }, dt, d, a)
        }
        "newmark" => {
            cx.only(
                "integrator",
                kind,
                &keys,
                &with(&[
                    "beta",
                    "gamma",
                    "time_step",
                    "duration",
                    "adaptive",
                    "energy_conserving",
                    "energy_dissipation",
                ]),
            )?;
            let beta = match &r.beta {
                None => 0.25,
                Some(v) => {
                    cx.checked("integrator.beta", v, Dimension::NONE, |x| x > 0.0 && x <= 0.5, "must lie in (0, 0.5]")?
                }
            };
            let gamma = match &r.gamma {
                None => 0.5,
                Some(v) => cx.checked(
                    "integrator.gamma",
                    v,
                    Dimension::NONE,
                    |x| (0.5..=1.0).contains(&x),
                    "must lie in [0.5, 1]",
                )?,
            };
            let energy_conserving = cx.boolean("integrator.energy_conserving", &r.energy_conserving, false)?;
            if energy_conserving && (beta != 0.25 || gamma != 0.5) {
                let at = r.energy_conserving.as_ref().map_or(line, |v| cx.line(v));
                return Err(cx.invalid(
                    "integrator.energy_conserving",
                    at,
                    format!(
                        "the energy-conserving form is average acceleration (beta = 0.25, gamma = 0.5), \
                         got beta = {beta}, gamma = {gamma}"
                    ),
                ));
            }
            let energy_dissipation = match &r.energy_dissipation {
                None => 0.0,
                Some(v) if !energy_conserving => {
                    return Err(cx.invalid(
                        "integrator.energy_dissipation",
                        cx.line(v),
                        "needs energy_conserving = true (it is the decay of the energy-conserving form)",
                    ))
                }
                Some(v) => cx.checked(
                    "integrator.energy_dissipation",
                    v,
                    Dimension::NONE,
                    |x| (0.0..=0.5).contains(&x),
                    "must lie in [0, 0.5]",
                )?,
            };
            let (dt, d, a) = dynamic(cx)?;
            (IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation }, dt, d, a)
        }
        _ => {
            cx.only("integrator", kind, &keys, &with(&["load_steps"]))?;
            let load_steps = match &r.load_steps {
                None => 1,
                Some(v) => cx.integer("integrator.load_steps", cx.line(v), v.get_ref(), 1, 1_000_000)?,
            };
            (IntegratorKind::Static { load_steps }, 0.0, 0.0, false)
        }
    };
    let newton = match &r.newton {
        // Modified Newton (docs/solver.md): with the mass-scaled residual test it matches full
        // Newton on every validated scene, including the stiff rigid pendulum, at a third of the cost.
        None => NewtonKind::Modified,
        Some(v) => match cx.choice("integrator.newton", v, &["full", "modified"])? {
            "full" => NewtonKind::Full,
            _ => NewtonKind::Modified,
        },
    };
    let tolerance = match &r.tolerance {
        None => match kind {
            IntegratorKind::Newmark { energy_conserving: true, .. } => MEAN_VALUE_TOLERANCE,
            _ => DEFAULT_TOLERANCE,
        },
        Some(v) => {
            cx.checked("integrator.tolerance", v, Dimension::NONE, |x| x > 0.0 && x < 1.0, "must lie in (0, 1)")?
        }
    };
    let max_iterations = match &r.max_iterations {
        None => 25,
        Some(v) => cx.integer("integrator.max_iterations", cx.line(v), v.get_ref(), 1, 10_000)?,
    };
    let max_step_halvings = match &r.max_step_halvings {
        None => 8,
        Some(v) => cx.integer("integrator.max_step_halvings", cx.line(v), v.get_ref(), 0, 60)?,
    };
    let max_backtracks = match &r.max_backtracks {
        None => None,
        Some(v) => Some(cx.integer("integrator.max_backtracks", cx.line(v), v.get_ref(), 0, 60)?),
    };
    Ok(IntegratorSettings {
        kind,
        time_step,
        duration,
        adaptive,
        newton,
        tolerance,
        max_iterations,
        max_step_halvings,
        max_backtracks,
    })
}

/// Default Newton tolerance (scaled increment and residual) of a scene. Chosen from the
/// validated scenes' data (docs/solver.md): against full Newton at 1e-10, modified Newton at 1e-6
/// moves the main job's marker history by 1.5e-7 and its fold angle by 6.3e-7 of their ranges,
/// the rigid pendulum's tip by 2.6e-8.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Default Newton tolerance of the energy-conserving and energy-decaying Newmark forms
/// (`energy_conserving = true`): their energy balance holds to the Newton tolerance, and it drifts
/// in proportion to it — on the undamped soft pendulum of `validation/stress/long-run.toml`, 1 s:
/// 9.3e-9, 7.5e-10 and 4.6e-11 J at 1e-6, 1e-7 and 1e-8, for 10,618, 10,939 and 11,367 Newton
/// iterations. A scene that asks for a conserving scheme asks for the balance: 1e-8.
pub const MEAN_VALUE_TOLERANCE: f64 = 1e-8;

/// Read and validate a scene from TOML text (see `docs/scene-format.md`). A relative
/// `pattern.file` is taken relative to the current directory; [`parse_in`] and
/// [`Scene::from_file`] take it relative to the scene file's folder.
pub fn parse(src: &str) -> Result<Scene> {
    parse_in(src, Path::new(""))
}

/// [`parse`] for a scene whose file lives in the folder `base`: a relative `pattern.file` (FOLD
/// patterns) is read from there.
pub fn parse_in(src: &str, base: &Path) -> Result<Scene> {
    let raw: RawScene = toml::from_str(src).map_err(|e| toml_error(src, &e))?;
    let cx = Cx { src, base };
    let title = match &raw.title {
        None => String::new(),
        Some(t) => cx.string("title", t)?.to_string(),
    };
    let sheet = sheet(&cx, raw.sheet.as_ref().ok_or_else(|| missing_table("sheet"))?)?;
    let pattern = pattern(&cx, raw.pattern.as_ref().ok_or_else(|| missing_table("pattern"))?)?;
    let creases = raw.creases.as_ref().map(|c| creases(&cx, c, &pattern)).transpose()?;

    let mut supports = Vec::new();
    for (i, s) in raw.supports.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("supports[{i}]"));
        let nodes =
            cx.node_set(&format!("{key}.nodes"), cx.req(&format!("{key}.nodes"), &r.nodes, line, "a node set")?)?;
        let kind = match cx.choice(
            &format!("{key}.kind"),
            cx.req(&format!("{key}.kind"), &r.kind, line, "clamped | pinned")?,
            &["clamped", "pinned"],
        )? {
            "clamped" => SupportKind::Clamped,
            _ => SupportKind::Pinned,
        };
        supports.push(SupportSpec { nodes, kind });
    }
    let mut masses = Vec::new();
    for (i, s) in raw.masses.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("masses[{i}]"));
        let nodes =
            cx.node_set(&format!("{key}.nodes"), cx.req(&format!("{key}.nodes"), &r.nodes, line, "a node set")?)?;
        let mass = cx.positive(
            &format!("{key}.mass"),
            cx.req(&format!("{key}.mass"), &r.mass, line, "e.g. \"5.43 g\"")?,
            Dimension::MASS,
        )?;
        masses.push(MassSpec { nodes, mass });
    }
    let mut connectors = Vec::new();
    for (i, s) in raw.connectors.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("connectors[{i}]"));
        cx.choice(
            &format!("{key}.kind"),
            cx.req(&format!("{key}.kind"), &r.kind, line, "tsda-ground")?,
            &["tsda-ground"],
        )?;
        let nodes =
            cx.node_set(&format!("{key}.nodes"), cx.req(&format!("{key}.nodes"), &r.nodes, line, "a node set")?)?;
        let stiffness = r
            .stiffness
            .as_ref()
            .map(|v| cx.non_negative(&format!("{key}.stiffness"), v, Dimension::TORSIONAL_STIFFNESS))
            .transpose()?;
        let damping = r
            .damping
            .as_ref()
            .map(|v| cx.non_negative(&format!("{key}.damping"), v, Dimension::TORSIONAL_DAMPING))
            .transpose()?;
        let actuator =
            r.actuator.as_ref().map(|a| cx.actuator(&format!("{key}.actuator"), a, Dimension::MOMENT)).transpose()?;
        if stiffness.is_none() && damping.is_none() && actuator.is_none() {
            return Err(SceneError::Missing {
                key: format!("{key}.stiffness"),
                line,
                reason: "a connector needs a stiffness, a damping or an actuator".into(),
            });
        }
        let axis = match &r.axis {
            None => [0.0, 0.0, 1.0],
            Some(v) => {
                let a: [f64; 3] = cx.vector(&format!("{key}.axis"), v, Dimension::NONE)?;
                let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if !(n > 1e-12 && n.is_finite()) {
                    return Err(cx.invalid(&format!("{key}.axis"), cx.line(v), "must be a non-zero vector"));
                }
                [a[0] / n, a[1] / n, a[2] / n]
            }
        };
        connectors.push(ConnectorSpec { nodes, stiffness, damping, axis, actuator });
    }
    let mut loads = Vec::new();
    for (i, s) in raw.loads.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("loads[{i}]"));
        let kind_v = cx.req(&format!("{key}.kind"), &r.kind, line, "force | moment")?;
        let kind = cx.choice(&format!("{key}.kind"), kind_v, &["force", "moment"])?;
        let keys: [(&str, &V); 4] =
            [("kind", &r.kind), ("nodes", &r.nodes), ("force", &r.force), ("moment", &r.moment)];
        let nodes =
            cx.node_set(&format!("{key}.nodes"), cx.req(&format!("{key}.nodes"), &r.nodes, line, "a node set")?)?;
        let kind = if kind == "force" {
            cx.only(&key, kind, &keys, &["kind", "nodes", "force"])?;
            let f = cx.req(&format!("{key}.force"), &r.force, line, "force = [fx, fy, fz]")?;
            LoadKind::Force(cx.vector(&format!("{key}.force"), f, Dimension::FORCE)?)
        } else {
            cx.only(&key, kind, &keys, &["kind", "nodes", "moment"])?;
            let m = cx.req(&format!("{key}.moment"), &r.moment, line, "moment = [mx, my, mz]")?;
            LoadKind::Moment(cx.vector(&format!("{key}.moment"), m, Dimension::MOMENT)?)
        };
        loads.push(LoadSpec { nodes, kind });
    }

    let (gravity, gravity_given) = match raw.world.as_ref().and_then(|w| w.get_ref().gravity.as_ref()) {
        None => ([0.0, 0.0, -9.81], false),
        Some(g) => (cx.vector("world.gravity", g, Dimension::ACCELERATION)?, true),
    };

    let mut effects = Effects::default();
    let mut effect_lines = [1usize; 9];
    if let Some(e) = &raw.effects {
        let r = e.get_ref();
        let d = Effects::default();
        let fields: [(&str, &V, bool, &mut bool); 9] = [
            ("gravity", &r.gravity, d.gravity, &mut effects.gravity),
            ("masses", &r.masses, d.masses, &mut effects.masses),
            ("crease_springs", &r.crease_springs, d.crease_springs, &mut effects.crease_springs),
            ("crease_damping", &r.crease_damping, d.crease_damping, &mut effects.crease_damping),
            ("crease_actuation", &r.crease_actuation, d.crease_actuation, &mut effects.crease_actuation),
            ("connectors", &r.connectors, d.connectors, &mut effects.connectors),
            ("loads", &r.loads, d.loads, &mut effects.loads),
            ("membrane", &r.membrane, d.membrane, &mut effects.membrane),
            ("bending", &r.bending, d.bending, &mut effects.bending),
        ];
        for (i, (name, v, default, slot)) in fields.into_iter().enumerate() {
            *slot = cx.boolean(&format!("effects.{name}"), v, default)?;
            effect_lines[i] = v.as_ref().map_or(cx.line(e), |s| cx.line(s));
        }
    }
    // An effect that is on needs its data.
    let creases_line = raw.creases.as_ref().map(|c| cx.line(c));
    let crease_need = [
        (
            effects.crease_springs,
            2,
            "crease_springs",
            "stiffness_per_length",
            creases.as_ref().map(|c| c.stiffness.is_some()),
        ),
        (
            effects.crease_damping,
            3,
            "crease_damping",
            "damping_per_node",
            creases.as_ref().map(|c| c.damping.is_some()),
        ),
        (
            effects.crease_actuation,
            4,
            "crease_actuation",
            "actuator",
            creases.as_ref().map(|c| c.actuator.is_some() || c.fold_to.is_some()),
        ),
    ];
    for (on, idx, effect, key, given) in crease_need {
        if on && given != Some(true) {
            return Err(SceneError::Missing {
                key: format!("creases.{key}"),
                line: creases_line.unwrap_or(effect_lines[idx]),
                reason: format!("effects.{effect} = true needs it in [creases]"),
            });
        }
    }

    let mut probes: Vec<ProbeSpec> = Vec::new();
    for (i, s) in raw.probes.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("probes[{i}]"));
        let name_v = cx.req(&format!("{key}.name"), &r.name, line, "a probe needs a name")?;
        let name = cx.string(&format!("{key}.name"), name_v)?.to_string();
        if name.is_empty() || probes.iter().any(|p| p.name == name) {
            return Err(cx.invalid(
                &format!("{key}.name"),
                cx.line(name_v),
                format!("probe name `{name}` is empty or used twice"),
            ));
        }
        let nodes =
            cx.node_set(&format!("{key}.nodes"), cx.req(&format!("{key}.nodes"), &r.nodes, line, "a node set")?)?;
        let kind = match &r.kind {
            None => ProbeKind::Position,
            Some(v) => match cx.choice(&format!("{key}.kind"), v, &["position", "fold-angle"])? {
                "position" => ProbeKind::Position,
                _ => ProbeKind::FoldAngle,
            },
        };
        probes.push(ProbeSpec { name, kind, nodes });
    }
    let integrator = integrator(&cx, raw.integrator.as_ref().ok_or_else(|| missing_table("integrator"))?)?;
    let output = match &raw.output {
        None => OutputSettings { frame_interval: None, vtk: true },
        Some(o) => {
            let r = o.get_ref();
            OutputSettings {
                frame_interval: r
                    .frame_interval
                    .as_ref()
                    .map(|v| cx.positive("output.frame_interval", v, Dimension::TIME))
                    .transpose()?,
                vtk: cx.boolean("output.vtk", &r.vtk, true)?,
            }
        }
    };
    Ok(Scene {
        title,
        sheet,
        pattern,
        creases,
        supports,
        masses,
        connectors,
        loads,
        gravity,
        gravity_given,
        effects,
        integrator,
        probes,
        output,
    })
}

fn missing_table(name: &str) -> SceneError {
    SceneError::Missing { key: name.to_string(), line: 1, reason: format!("the scene needs a [{name}] table") }
}
