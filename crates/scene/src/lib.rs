//! # origami-scene — TOML scene files → validated description → assembled model
//!
//! This crate owns the scene file of ancf-origami (format: `docs/scene-format.md`):
//!
//! * reading the TOML text ([`parse`], [`Scene::from_file`]) with **every value checked**: unknown
//!   keys, missing values, wrong units, NaN and non-physical values are errors that name the key
//!   and its line ([`SceneError`]); nothing panics, and mesh sizes are checked before anything is
//!   allocated ([`MAX_ELEMENTS`]);
//! * the small unit parser ([`units`]): `"0.127 mm"`, `"7.09 GPa"`, `"2e-5 N*mm*s/rad"` → SI, with
//!   the dimension checked against what the key expects;
//! * the validated, SI description [`Scene`];
//! * [`build`]: the pattern (`origami-patterns`) → the sheet model (`ancf-assembly`) with supports
//!   and **only the effects that are on** (gravity, payload masses, crease springs, dampers and
//!   actuators, ground TSDAs, loads, plate membrane and bending): a term that is off has no object
//!   in the model and is never evaluated. Crease TSDAs (seed Eq. 10, per-node coefficients as in
//!   seed §3) use [`SceneMomentLaw`], which holds only the active terms;
//! * the integrator and output settings as plain data ([`RunSettings`]) for the CLI, which runs them.
//!
//! The source follows the file: `spec/types.rs` is the validated [`Scene`], `spec/<table>.rs` reads
//! one table (its keys as serde reads them, their checks), `spec/cursor.rs` the values every table
//! has (quantities, counts, node sets, kind checks, error lines); `build.rs` assembles the model:
//! plates and supports, then `build/creases.rs` (crease TSDAs, their law in `build/law.rs`),
//! `build/effects.rs` (gravity, masses, ground connectors, loads), `build/probes.rs`.
//!
//! ## Adding a pattern kind
//!
//! A pattern kind is one reader and one builder, registered in one list (`pattern_kinds.rs`):
//!
//! 1. the validated data: a variant of [`PatternSpec`] and its name in [`PatternSpec::kind`];
//! 2. `spec/pattern/<kind>.rs`, the reader: `KEYS` (its keys besides `kind`), `read` (each key
//!    through the cursor, so errors name `pattern.<key>` and its line) and `element_count`;
//! 3. `build/pattern/<kind>.rs`, the builder: `mesh`, the variant → a
//!    [`origami_patterns::PatternMesh`] (sheet mesh and named node sets);
//! 4. one `PatternKind` entry in `pattern_kinds::KINDS`: name, keys, the key blamed for too
//!    large a mesh, reader, element count, builder.
//!
//! `[pattern]` then accepts the new keys (and still refuses a key no kind has, with the list of
//! all keys), `kind` lists the new kind, and a key of another kind is refused with this kind's
//! keys; `docs/scene-format.md` documents the keys for users.
//!
//! ```
//! let scene = origami_scene::parse(r#"
//!     [sheet]
//!     youngs_modulus = "7.09 GPa"
//!     poisson_ratio = 0.187
//!     thickness = "0.127 mm"
//!     density = "1384 kg/m^3"
//!     [pattern]
//!     kind = "plate"
//!     size = ["40 mm", "20 mm"]
//!     elements = [2, 1]
//!     [[supports]]
//!     nodes = "edge-x0"
//!     kind = "clamped"
//!     [effects]
//!     gravity = true
//!     [integrator]
//!     kind = "static"
//! "#).unwrap();
//! let built = origami_scene::build(&scene).unwrap();
//! assert_eq!(built.system.dof_total(), 54);
//! assert!(built.system.effects().iter().any(|e| e == "gravity"));
//! ```
#![warn(missing_docs)]

mod build;
mod error;
mod fold_template;
mod overrides;
mod pattern_kinds;
mod spec;
pub mod units;

pub use build::{
    build, build_with, BuildOptions, BuiltBody, BuiltScene, CounterSnapshot, CreaseTsdaInfo, EvaluationCounters,
    LawFamily, ResolvedBodyProbe, ResolvedProbe, RunSettings, SceneMomentLaw, FOLDED_SHARING_TOLERANCE,
};
pub use error::{Result, SceneError};
pub use fold_template::{fold_template, readable_unit};
/// The Miura-ori facet inclination and its inverse live with the Miura-ori geometry.
pub use origami_patterns::{miura_facet_inclination, miura_height_from_inclination};
pub use overrides::{apply_overrides, parse_with_overrides, Overridden};
pub use spec::{
    parse, parse_in, BodyAttach, BodyInertia, BodyProbeSpec, BodySpec, ConnectorSpec, CreasesSpec, Effects,
    FoldPattern, FoldReference, FoldTo, GroundContactSpec, IntegratorKind, IntegratorSettings, LoadKind, LoadSpec,
    MassSpec, MiuraState, NewtonKind, NodeSelection, NodeSet, OutputSettings, PatternSpec, ProbeKind, ProbeSpec, Scene,
    SheetSpec, SupportSpec, DEFAULT_ACCURACY, DEFAULT_RIGIDITY_FREQUENCY, DEFAULT_TOLERANCE, MAX_COUNT, MAX_ELEMENTS,
    MAX_TABLE_POINTS, MEAN_VALUE_TOLERANCE,
};

/// Read, validate and build a scene from TOML text in one call.
pub fn load(src: &str) -> Result<BuiltScene> {
    build(&parse(src)?)
}
