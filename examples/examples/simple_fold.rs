//! A simple fold built in Rust, simulated, and written to probes.csv, energy.csv and VTU frames.
//!
//! The seed's experiment (Fig. 5): two 40 mm × 20 mm PET facets joined by one crease folded 60°,
//! the top edge clamped, a 5.43 g payload on the free edge, released under gravity. The scene is
//! described with the scene crate's own types (what a TOML file turns into, but written in Rust),
//! built into an assembled model and run by `origami-run`, which writes the same files as
//! `origami run`.
//!
//! ```sh
//! cargo run -p ancf-origami-examples --release --example simple_fold -- out/simple-fold-rs 0.5
//! ```
//! then open `out/simple-fold-rs/series.pvd` in ParaView.

use ancf_assembly::{CreaseCoefficient, Distribution, SupportKind};
use ancf_origami_examples::{generalized_alpha, out_and_duration, report, run_into};
use origami_run::RunSummary;
use origami_scene::{
    CreasesSpec, Effects, MassSpec, NodeSelection, NodeSet, OutputSettings, PatternSpec, ProbeKind, ProbeSpec, Scene,
    SheetSpec, SupportSpec,
};
use std::path::Path;

/// A named node set of the pattern (`key` is what an error message would name).
fn named(set: &str, key: &str) -> NodeSet {
    NodeSet { selection: NodeSelection::Named(set.into()), key: key.into(), line: 0 }
}

/// The scene: `elements` per facet in each direction, generalized-α (ρ∞ = 0.8) with `time_step`
/// over `duration` (s), a frame every 5 ms. Everything in SI units.
pub fn scene(elements: usize, time_step: f64, duration: f64) -> Scene {
    Scene {
        title: "Simple fold under a 5.43 g payload, built in Rust".into(),
        sheet: SheetSpec {
            youngs_modulus: 7.09e9,
            poisson_ratio: 0.187,
            thickness: 1.27e-4,
            density: 1384.0,
            gauss_order: 4,
        },
        pattern: PatternSpec::SimpleFold {
            facet_length: 0.040,
            facet_width: 0.020,
            fold_angle: 60f64.to_radians(),
            elements_per_facet: [elements, elements],
        },
        creases: Some(CreasesSpec {
            // 0.188 N/rad per metre of crease, shared evenly by its nodes (seed §3).
            stiffness: Some(CreaseCoefficient::PerLength { value: 0.188, distribution: Distribution::Even }),
            damping: Some(CreaseCoefficient::PerNode(2e-8)),
            actuator: None,
            fold_to: None,
            distribution: Distribution::Even,
        }),
        supports: vec![SupportSpec { nodes: named("top-edge", "supports[0].nodes"), kind: SupportKind::Clamped }],
        masses: vec![MassSpec { nodes: named("bottom-edge", "masses[0].nodes"), mass: 5.43e-3 }],
        connectors: vec![],
        loads: vec![],
        bodies: vec![],
        gravity: [0.0, 0.0, -9.81],
        gravity_given: true,
        ground: None,
        self_contact: None,
        effects: Effects {
            gravity: true,
            masses: true,
            crease_springs: true,
            crease_damping: true,
            ..Effects::default()
        },
        integrator: generalized_alpha(time_step, duration),
        probes: vec![
            ProbeSpec {
                name: "marker".into(),
                kind: ProbeKind::Position,
                nodes: named("bottom-edge-mid", "probes[0]"),
            },
            ProbeSpec { name: "crease".into(), kind: ProbeKind::FoldAngle, nodes: named("crease", "probes[1]") },
        ],
        body_probes: vec![],
        output: OutputSettings { frame_interval: Some(0.005), vtk: true },
    }
}

/// Build `scene`, run it into `out` and write `summary.json` there.
pub fn run(scene: &Scene, out: &Path) -> anyhow::Result<RunSummary> {
    let built = origami_scene::build(scene)?;
    print!("{}", built.summary());
    run_into(built, "simple_fold example", out)
}

fn main() -> anyhow::Result<()> {
    let (out, duration) = out_and_duration("out/examples/simple-fold", 0.5)?;
    report(&run(&scene(4, 1e-4, duration), &out)?, &out);
    Ok(())
}
