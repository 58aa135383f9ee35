//! A crease law of your own: a stiffening torsional spring `M = kψ + k₃ψ³ + cθ̇`, written against
//! `tsda::MomentLaw`, placed at every crease node of a simple fold built by hand
//! (`origami-patterns` → `ancf_assembly::Model`), and run through `origami-run` to probes.csv,
//! energy.csv and VTU frames.
//!
//! ```sh
//! cargo run -p ancf-origami-examples --release --example custom_crease_law -- out/stiffening 0.3
//! ```
//!
//! A law supplies the moment and its two derivatives (for Newton's tangent) and, optionally, its
//! potential and elastic moment (for the energy balance and energy-conserving integration).

use ancf_assembly::{CreaseConnector, Model, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use ancf_origami_examples::{generalized_alpha, out_and_duration, report, run_into};
use origami_patterns::{simple_fold, SimpleFoldState};
use origami_run::RunSummary;
use origami_scene::{BuiltScene, CreaseTsdaInfo, OutputSettings, ProbeKind, ResolvedProbe, RunSettings};
use std::path::Path;
use tsda::{MomentLaw, MomentValue};

/// `M(ψ, θ̇) = kψ + k₃ψ³ + cθ̇`, stored energy `V(ψ) = ½kψ² + ¼k₃ψ⁴` (ψ: deviation from rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffeningSpring {
    /// Linear stiffness `k` (N·m/rad).
    pub k: f64,
    /// Cubic stiffness `k₃` (N·m/rad³).
    pub k3: f64,
    /// Damping `c` (N·m·s/rad).
    pub c: f64,
}

impl MomentLaw for StiffeningSpring {
    fn evaluate(&self, psi: f64, rate: f64, _time: f64) -> MomentValue {
        MomentValue {
            moment: self.k * psi + self.k3 * psi.powi(3) + self.c * rate,
            d_moment_d_angle: self.k + 3.0 * self.k3 * psi * psi,
            d_moment_d_rate: self.c,
        }
    }
    fn potential(&self, psi: f64) -> Option<f64> {
        Some(0.5 * self.k * psi * psi + 0.25 * self.k3 * psi.powi(4))
    }
    fn elastic_moment(&self, psi: f64) -> Option<f64> {
        Some(self.k * psi + self.k3 * psi.powi(3))
    }
    fn dissipated_power(&self, _psi: f64, rate: f64, _time: f64) -> f64 {
        self.c * rate * rate
    }
}

/// The seed's simple fold (40 mm × 20 mm PET facets at 60°, top edge clamped, 5.43 g on the free
/// edge, gravity) with `law` at every crease node; `elements` per facet in each direction.
/// Returns the system and, per crease node, its connector index and rest angle.
pub fn model(law: StiffeningSpring, elements: usize) -> anyhow::Result<(System, Vec<CreaseTsdaInfo>, Vec<usize>)> {
    let pattern = simple_fold(0.040, 0.020, SimpleFoldState::FoldAngle(60f64.to_radians()), [elements; 2])?;
    let mesh = pattern.mesh()?;
    let section = PlateSection::new(7.09e9, 0.187, 1.27e-4, 1384.0)?;
    let mut model = Model::from_sheet(mesh.mesh.clone(), section, PlateSettings::default())?;
    let mut creases = Vec::new();
    for (i, node) in mesh.mesh.crease_nodes.iter().enumerate() {
        // The connector's slots: the shared crease tangent and the two facets' transverse
        // gradients; its rest angle is the fold angle of their reference values.
        let slots = [node.tangent, node.transverse_a, node.transverse_b];
        let reference = slots.map(|s| s.reference_value(model.gvecs()));
        let connector = CreaseConnector::from_reference(law, slots, reference)?;
        let rest_angle = connector.rest_angle();
        let index = model.add_crease_connector(Box::new(connector), i)?;
        creases.push(CreaseTsdaInfo {
            connector: index,
            crease_node: i,
            stiffness: Some(law.k),
            damping: Some(law.c),
            rest_angle,
        });
    }
    for &n in mesh.set("top-edge").unwrap_or_default() {
        model.support(n, SupportKind::Clamped)?;
    }
    let payload = mesh.set("bottom-edge").unwrap_or_default();
    for &n in payload {
        model.add_point_mass(n, 5.43e-3 / payload.len() as f64)?;
    }
    model.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
    let marker = mesh.set("bottom-edge-mid").unwrap_or_default().to_vec();
    Ok((System::new(model)?, creases, marker))
}

/// Run the fold with `law` for `duration` (s, generalized-α with `time_step`) into `out`: probes
/// of the marker and of every crease node's fold angle, a frame every 5 ms.
pub fn run(
    law: StiffeningSpring,
    elements: usize,
    time_step: f64,
    duration: f64,
    out: &Path,
) -> anyhow::Result<RunSummary> {
    let (system, creases, marker) = model(law, elements)?;
    let mut probes = vec![ResolvedProbe {
        name: "marker".into(),
        kind: ProbeKind::Position,
        nodes: marker,
        crease_nodes: vec![],
        crease_connectors: vec![],
    }];
    for c in &creases {
        probes.push(ResolvedProbe {
            name: format!("crease{}", c.crease_node),
            kind: ProbeKind::FoldAngle,
            nodes: vec![system.model().crease_nodes()[c.crease_node].node],
            crease_nodes: vec![c.crease_node],
            crease_connectors: vec![c.connector],
        });
    }
    let integrator = generalized_alpha(time_step, duration);
    // What origami-run needs of a scene: the system, its probes and the run settings.
    let built = BuiltScene {
        title: "Simple fold with a stiffening crease law".into(),
        effects: system.effects().to_vec(),
        system,
        probes,
        notes: vec![],
        warnings: vec![],
        settings: RunSettings { integrator, output: OutputSettings { frame_interval: Some(0.005), vtk: true } },
        node_sets: Default::default(),
        crease_connectors: creases,
        counters: Default::default(),
        fold: None,
        bodies: vec![],
        body_probes: vec![],
        self_contact: vec![],
    };
    run_into(built, "custom_crease_law example", out)
}

fn main() -> anyhow::Result<()> {
    let (out, duration) = out_and_duration("out/examples/stiffening-crease", 0.3)?;
    // k: the seed's 0.188 N/rad per metre of crease shared by the 5 nodes of a 20 mm crease of 4
    // elements; k₃ doubles the moment at ψ = 0.5 rad.
    let (elements, k) = (4, 0.188 * 0.020 / 5.0);
    let law = StiffeningSpring { k, k3: 4.0 * k, c: 2e-8 };
    report(&run(law, elements, 1e-4, duration, &out)?, &out);
    Ok(())
}
