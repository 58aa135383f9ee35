//! The scene text as read by serde: every value kept with its span, nothing interpreted yet.

use serde::Deserialize;
use toml::{Spanned, Value};

/// An optional value with its span.
pub(crate) type V = Option<Spanned<Value>>;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScene {
    pub title: V,
    pub sheet: Option<Spanned<RawSheet>>,
    pub pattern: Option<Spanned<RawPattern>>,
    pub creases: Option<Spanned<RawCreases>>,
    #[serde(default)]
    pub supports: Vec<Spanned<RawSupport>>,
    #[serde(default)]
    pub masses: Vec<Spanned<RawMass>>,
    #[serde(default)]
    pub connectors: Vec<Spanned<RawConnector>>,
    #[serde(default)]
    pub loads: Vec<Spanned<RawLoad>>,
    pub effects: Option<Spanned<RawEffects>>,
    pub world: Option<Spanned<RawWorld>>,
    pub integrator: Option<Spanned<RawIntegrator>>,
    #[serde(default)]
    pub probes: Vec<Spanned<RawProbe>>,
    pub output: Option<Spanned<RawOutput>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSheet {
    pub youngs_modulus: V,
    pub poisson_ratio: V,
    pub thickness: V,
    pub density: V,
    pub gauss_order: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPattern {
    pub kind: V,
    // plate
    pub size: V,
    pub elements: V,
    pub skew: V,
    // simple-fold
    pub facet_length: V,
    pub facet_width: V,
    pub fold_angle: V,
    pub dihedral_angle: V,
    // simple-fold and miura-ori
    pub elements_per_facet: V,
    // miura-ori
    pub cells: V,
    pub a: V,
    pub b: V,
    pub gamma: V,
    pub zigzag_fold_angle: V,
    pub straight_fold_angle: V,
    pub facet_inclination: V,
    pub height: V,
    pub invert: V,
    // fold
    pub file: V,
    pub frame: V,
    pub reference: V,
    pub element_size: V,
    pub unit: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCreases {
    pub stiffness_per_length: V,
    pub stiffness_per_node: V,
    pub damping_per_node: V,
    pub damping_per_length: V,
    pub distribution: V,
    pub actuator: Option<Spanned<RawActuator>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawActuator {
    pub kind: V,
    pub moment: V,
    pub start_time: V,
    pub end_time: V,
    pub start_moment: V,
    pub end_moment: V,
    pub points: V,
    pub amplitude: V,
    pub frequency: V,
    pub phase: V,
    pub offset: V,
    pub fraction: V,
}

impl RawActuator {
    /// Every key with its value, for the kind checks.
    pub fn keys(&self) -> [(&'static str, &V); 12] {
        [
            ("kind", &self.kind),
            ("fraction", &self.fraction),
            ("moment", &self.moment),
            ("start_time", &self.start_time),
            ("end_time", &self.end_time),
            ("start_moment", &self.start_moment),
            ("end_moment", &self.end_moment),
            ("points", &self.points),
            ("amplitude", &self.amplitude),
            ("frequency", &self.frequency),
            ("phase", &self.phase),
            ("offset", &self.offset),
        ]
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSupport {
    pub nodes: V,
    pub kind: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMass {
    pub nodes: V,
    pub mass: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawConnector {
    pub kind: V,
    pub nodes: V,
    pub stiffness: V,
    pub damping: V,
    pub axis: V,
    pub actuator: Option<Spanned<RawActuator>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLoad {
    pub kind: V,
    pub nodes: V,
    pub force: V,
    pub moment: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEffects {
    pub gravity: V,
    pub masses: V,
    pub crease_springs: V,
    pub crease_damping: V,
    pub crease_actuation: V,
    pub connectors: V,
    pub loads: V,
    pub membrane: V,
    pub bending: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWorld {
    pub gravity: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawIntegrator {
    pub kind: V,
    pub rho_inf: V,
    pub beta: V,
    pub gamma: V,
    pub time_step: V,
    pub duration: V,
    pub load_steps: V,
    pub newton: V,
    pub tolerance: V,
    pub max_iterations: V,
    pub max_step_halvings: V,
    pub max_backtracks: V,
    pub adaptive: V,
    pub energy_conserving: V,
    pub energy_dissipation: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawProbe {
    pub name: V,
    pub nodes: V,
    pub kind: V,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOutput {
    pub frame_interval: V,
    pub vtk: V,
}
