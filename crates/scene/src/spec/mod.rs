//! The scene file read: the validated, unit-converted description ([`types`]) and its reading
//! from TOML, one reader per table (`sheet.rs`, `pattern/`, `creases.rs`, `supports.rs`,
//! `masses.rs`, `connectors.rs`, `loads.rs`, `world.rs`, `effects.rs`, `probes.rs`,
//! `integrator.rs`, `output.rs`) on a common cursor (`cursor.rs`: spans → lines, TOML errors →
//! [`SceneError`]s, value readers). [`parse_in`] reads the tables in a fixed order, so a scene with
//! several errors always reports the same one.

mod actuator;
mod bodies;
mod connectors;
mod creases;
pub(crate) mod cursor;
mod effects;
pub(crate) mod fold_pattern;
pub(crate) mod fold_to;
mod integrator;
mod loads;
mod masses;
mod output;
pub(crate) mod pattern;
mod probes;
mod sheet;
mod supports;
mod types;
mod world;

pub use bodies::{BodyAttach, BodyInertia, BodySpec, DEFAULT_RIGIDITY_FREQUENCY};
pub use fold_pattern::{FoldPattern, FoldReference};
pub use fold_to::FoldTo;
pub use integrator::{DEFAULT_ACCURACY, DEFAULT_TOLERANCE, MEAN_VALUE_TOLERANCE};
pub use types::*;
pub use world::{GroundContactSpec, SelfContactLawSpec};

use crate::error::{Result, SceneError};
use cursor::{toml_error, Cx, V};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Largest number of plate elements a scene may ask for. Checked from the counts in the scene
/// text, before any geometry is generated: a plate needs ≈ 17 kB (4×4 Gauss points, element
/// blocks, scatter map), so this caps a model at a few hundred MB.
pub const MAX_ELEMENTS: u64 = 20_000;
/// Largest count accepted for one direction of `elements`, `elements_per_facet` or `cells`.
pub const MAX_COUNT: u64 = 10_000;
/// Largest number of points of an actuation table.
pub const MAX_TABLE_POINTS: usize = 100_000;

/// The scene text as read by serde: every value kept with its span, nothing interpreted yet.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawScene {
    title: V,
    sheet: Option<Spanned<sheet::RawSheet>>,
    pattern: Option<Spanned<pattern::RawPattern>>,
    creases: Option<Spanned<creases::RawCreases>>,
    #[serde(default)]
    supports: Vec<Spanned<supports::RawSupport>>,
    #[serde(default)]
    masses: Vec<Spanned<masses::RawMass>>,
    #[serde(default)]
    connectors: Vec<Spanned<connectors::RawConnector>>,
    #[serde(default)]
    loads: Vec<Spanned<loads::RawLoad>>,
    #[serde(default)]
    bodies: Vec<Spanned<bodies::RawBody>>,
    effects: Option<Spanned<effects::RawEffects>>,
    world: Option<Spanned<world::RawWorld>>,
    integrator: Option<Spanned<integrator::RawIntegrator>>,
    #[serde(default)]
    probes: Vec<Spanned<probes::RawProbe>>,
    output: Option<Spanned<output::RawOutput>>,
}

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
    let sheet = sheet::read(&cx, raw.sheet.as_ref().ok_or_else(|| missing_table("sheet"))?)?;
    let pattern = pattern::read(&cx, raw.pattern.as_ref().ok_or_else(|| missing_table("pattern"))?)?;
    let creases = raw.creases.as_ref().map(|c| creases::read(&cx, c, &pattern)).transpose()?;
    let supports = supports::read(&cx, &raw.supports)?;
    let masses = masses::read(&cx, &raw.masses)?;
    let connectors = connectors::read(&cx, &raw.connectors)?;
    let loads = loads::read(&cx, &raw.loads)?;
    let bodies = bodies::read(&cx, &raw.bodies)?;
    let (gravity, gravity_given) = world::read(&cx, raw.world.as_ref())?;
    let ground = world::ground(&cx, raw.world.as_ref())?;
    let self_contact = world::self_contact(&cx, raw.world.as_ref())?;
    let (effects, effect_lines) = effects::read(&cx, raw.effects.as_ref())?;
    effects::check_ground(&effects, &effect_lines, ground.as_ref())?;
    let creases_line = raw.creases.as_ref().map(|c| cx.line(c));
    effects::check_crease_data(&effects, &effect_lines, creases.as_ref(), creases_line)?;
    let (probes, body_probes) = probes::read(&cx, &raw.probes, &bodies)?;
    let integrator = integrator::read(&cx, raw.integrator.as_ref().ok_or_else(|| missing_table("integrator"))?)?;
    let output = output::read(&cx, raw.output.as_ref())?;
    Ok(Scene {
        title,
        sheet,
        pattern,
        creases,
        supports,
        masses,
        connectors,
        loads,
        bodies,
        gravity,
        gravity_given,
        ground,
        self_contact,
        effects,
        integrator,
        probes,
        body_probes,
        output,
    })
}

fn missing_table(name: &str) -> SceneError {
    SceneError::Missing { key: name.to_string(), line: 1, reason: format!("the scene needs a [{name}] table") }
}
