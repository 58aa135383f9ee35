//! The validated scene description in SI units: what a scene file means once every value has
//! been read, checked and converted ([`Scene`] and its parts). The readers that make these from
//! the TOML text are the sibling modules, one per table.

use super::fold_pattern::FoldPattern;
use super::fold_to::FoldTo;
use crate::error::{Result, SceneError};
use ancf_assembly::{CreaseCoefficient, Distribution, SupportKind};
use std::path::Path;
use std::sync::Arc;
use tsda::Actuation;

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
    /// Contact of the sheet with the ground plane (`[world] ground`).
    pub ground_contact: bool,
    /// The `[[bodies]]` (rigid bodies and their joints).
    pub rigid_bodies: bool,
    /// Contact of the sheet with itself (`[world] self_contact` for its law).
    pub self_contact: bool,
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
            ground_contact: false,
            rigid_bodies: false,
            self_contact: false,
        }
    }
}

/// Number of effects in [`Effects::list`].
pub const EFFECT_COUNT: usize = 12;

impl Effects {
    /// Every effect by its `[effects]` name, with its state.
    pub fn list(&self) -> [(&'static str, bool); EFFECT_COUNT] {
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
            ("ground_contact", self.ground_contact),
            ("rigid_bodies", self.rigid_bodies),
            ("self_contact", self.self_contact),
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
    /// The `kind` of `[pattern]` this pattern was read as (`"plate"`, `"miura-ori"`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            PatternSpec::Plate { .. } => "plate",
            PatternSpec::SimpleFold { .. } => "simple-fold",
            PatternSpec::MiuraOri { .. } => "miura-ori",
            PatternSpec::Fold(_) => "fold",
        }
    }

    /// Number of plate elements this pattern will have.
    pub fn element_count(&self) -> u64 {
        crate::pattern_kinds::of(self).map_or(0, |k| (k.element_count)(self))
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

/// A probe following a body point (`[[probes]]` with `body`).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyProbeSpec {
    /// Name (unique among all probes).
    pub name: String,
    /// Body name.
    pub body: String,
    /// The body point, at its initial position (m).
    pub point: [f64; 3],
    /// Key (`probes[2]`) and line, for build errors.
    pub key: String,
    /// Line.
    pub line: usize,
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
    /// Relative accuracy of the displacement history the adaptive control aims at
    /// (`integrator.accuracy`, default 0.01; unused without `adaptive`).
    pub accuracy: f64,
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
    /// Modified Newton corotates its held factorization to each iterate (`integrator.corotate`,
    /// default `true`; `solver::corotation`). Changes the iteration matrix only, not the answer.
    pub corotate: bool,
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
    /// Rigid bodies.
    pub bodies: Vec<super::BodySpec>,
    /// Gravitational acceleration (m/s²).
    pub gravity: [f64; 3],
    /// Whether `[world] gravity` was written.
    pub gravity_given: bool,
    /// The ground plane (`[world] ground`), if written.
    pub ground: Option<super::GroundContactSpec>,
    /// The self-contact law (`[world] self_contact`), if written.
    pub self_contact: Option<super::SelfContactLawSpec>,
    /// Effects.
    pub effects: Effects,
    /// Integrator.
    pub integrator: IntegratorSettings,
    /// Probes of nodes and fold angles.
    pub probes: Vec<ProbeSpec>,
    /// Probes following body points (written after the node probes in probes.csv).
    pub body_probes: Vec<BodyProbeSpec>,
    /// Output.
    pub output: OutputSettings,
}

impl Scene {
    /// Read and validate a scene from TOML text.
    pub fn from_toml(src: &str) -> Result<Scene> {
        super::parse(src)
    }

    /// Read and validate a scene file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Scene> {
        let path = path.as_ref();
        let src = std::fs::read_to_string(path)
            .map_err(|e| SceneError::Io { path: path.display().to_string(), message: e.to_string() })?;
        super::parse_in(&src, path.parent().unwrap_or(Path::new("")))
    }
}
