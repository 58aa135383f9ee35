//! From a validated [`Scene`] to the assembled [`System`]: only the effects that are on are built.

use crate::error::{Result, SceneError};
use crate::spec::*;
use ancf_assembly::{Model, System};
use ancf_element::{GaussOrder, PlateSection, PlateSettings, PlateTerms, Vec3};
use effects::Assembly;
use origami_patterns::PatternMesh;
use std::collections::BTreeMap;
use std::sync::Arc;

mod bodies;
mod contact;
mod creases;
mod effects;
mod law;
pub(crate) mod pattern;
mod probes;

pub use bodies::{BuiltBody, ResolvedBodyProbe};
pub use law::{CounterSnapshot, EvaluationCounters, LawFamily, SceneMomentLaw};
pub use pattern::fold::FOLDED_SHARING_TOLERANCE;

/// A probe resolved on the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedProbe {
    /// Name.
    pub name: String,
    /// What it records.
    pub kind: ProbeKind,
    /// Node indices (into [`Model::nodes`]).
    pub nodes: Vec<usize>,
    /// For fold-angle probes: indices into [`Model::crease_nodes`] of the crease nodes of the crease
    /// segments lying entirely in the set (if none does: of every crease node at the set's nodes).
    pub crease_nodes: Vec<usize>,
    /// For fold-angle probes: connector indices of the crease TSDAs at those crease nodes (empty if
    /// no crease term is on; the fold angle can still be measured from `crease_nodes`).
    pub crease_connectors: Vec<usize>,
}

/// One scene-built crease TSDA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreaseTsdaInfo {
    /// Connector index (into [`Model::connectors`]).
    pub connector: usize,
    /// Crease node index (into [`Model::crease_nodes`]).
    pub crease_node: usize,
    /// Torsional stiffness at this node (N·m/rad), if springs are on.
    pub stiffness: Option<f64>,
    /// Torsional damping at this node (N·m·s/rad), if damping is on.
    pub damping: Option<f64>,
    /// Rest (stress-free) fold angle (rad), from the reference geometry.
    pub rest_angle: f64,
}

/// Integrator and output settings, as plain data for the CLI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    /// Integrator.
    pub integrator: IntegratorSettings,
    /// Output.
    pub output: OutputSettings,
}

/// A scene turned into an assembled system.
pub struct BuiltScene {
    /// Title.
    pub title: String,
    /// The assembled system (its model via [`System::model`]).
    pub system: System,
    /// Probes resolved to node and connector indices.
    pub probes: Vec<ResolvedProbe>,
    /// The `[effects]` names that are on and were assembled.
    pub effects: Vec<String>,
    /// What was parsed but not assembled (an effect that is off) or is on with nothing to build.
    pub notes: Vec<String>,
    /// Warnings about the input that did not stop the build, one line each naming its key (today
    /// the FOLD reader's, [`FoldPattern::warnings`]); [`BuiltScene::summary`] lists them.
    pub warnings: Vec<String>,
    /// Integrator and output settings.
    pub settings: RunSettings,
    /// The pattern's named node sets.
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Every crease TSDA the scene built, in connector order (built with the scene's own
    /// [`SceneMomentLaw`] and registered through [`Model::add_crease_connector`], so
    /// [`Model::crease_connectors`] and [`System::fold_angles`] list them in the same order).
    pub crease_connectors: Vec<CreaseTsdaInfo>,
    /// Evaluation counters of the scene-built terms.
    pub counters: Arc<EvaluationCounters>,
    /// The FOLD pattern (file, frame, mesh), for `kind = "fold"` scenes.
    pub fold: Option<Arc<FoldPattern>>,
    /// The rigid bodies built (effect `rigid_bodies`), in `[[bodies]]` order.
    pub bodies: Vec<BuiltBody>,
    /// Probes following body points.
    pub body_probes: Vec<ResolvedBodyProbe>,
    /// The self-contact connectors (effect `self_contact`; empty when off), indices into
    /// [`Model::connectors`]: their [`ancf_assembly::Connector::contact_gap`] is the smallest gap
    /// between the sheet's surfaces (probes.csv `self_contact.min_gap`).
    pub self_contact: Vec<usize>,
}

impl BuiltScene {
    /// The smallest signed gap between the sheet's surfaces at the full state `full` (m; over
    /// the self-contact pairs near each other; `None` when none is, or self-contact is off).
    pub fn self_contact_gap(&self, full: &[ancf_element::Vec3]) -> Option<f64> {
        let connectors = self.system.model().connectors();
        let mut e = Vec::new();
        self.self_contact
            .iter()
            .filter_map(|&i| {
                let con = &connectors[i];
                e.clear();
                e.extend(con.slots().iter().map(|s| s.value(full)));
                con.contact_gap(&e)
            })
            .reduce(f64::min)
    }

    /// A few lines for the run summary: size, effects on, notes.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        if !self.title.is_empty() {
            s += &format!("{}\n", self.title);
        }
        s += &format!(
            "{} DOF ({} free), {} plate elements, {} crease TSDAs\n",
            self.system.dof_total(),
            self.system.dof_free(),
            self.system.model().elements().len() - self.bodies.len(),
            self.crease_connectors.len()
        );
        s += &format!(
            "effects on: {}\n",
            if self.effects.is_empty() { "none".to_string() } else { self.effects.join(", ") }
        );
        s += &format!("assembled: {}\n", self.system.effects().join("; "));
        for n in &self.notes {
            s += &format!("note: {n}\n");
        }
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        s
    }

    /// Current evaluation counts.
    pub fn counts(&self) -> CounterSnapshot {
        self.counters.snapshot()
    }
}

/// The note for something given in the scene but not assembled because its effect is off.
fn off(notes: &mut Vec<String>, what: String, effect: &str) {
    notes.push(format!("{what} parsed but not assembled: effect `{effect}` is off"));
}

pub(crate) fn build_err(context: &str, e: impl std::fmt::Display) -> SceneError {
    SceneError::Build(format!("{context}: {e}"))
}

fn resolve(pm: &PatternMesh, set: &NodeSet) -> Result<Vec<usize>> {
    let nodes = match &set.selection {
        NodeSelection::Named(name) => pm.sets.get(name).cloned().ok_or_else(|| SceneError::Invalid {
            key: set.key.clone(),
            line: set.line,
            reason: format!(
                "unknown node set `{name}`; this pattern has: {}",
                pm.sets.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        })?,
        NodeSelection::Near(p) => {
            origami_patterns::nearest_reference(&pm.mesh, Vec3::new(p[0], p[1], p[2])).into_iter().collect()
        }
    };
    if nodes.is_empty() {
        return Err(SceneError::Invalid {
            key: set.key.clone(),
            line: set.line,
            reason: "the node set is empty".into(),
        });
    }
    Ok(nodes)
}

/// Build the model of a validated scene: pattern → mesh → plates, then supports and only the
/// effects that are on; assemble the [`System`]; resolve the probes.
pub fn build(scene: &Scene) -> Result<BuiltScene> {
    build_with(scene, BuildOptions::default())
}

/// Options of [`build_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildOptions {
    /// Treat the time argument of the assembled system as a static **load factor** λ: gravity
    /// (through [`Model::set_gravity_factor`]) and every `[[loads]]` entry are scaled by λ, so a
    /// static solve steps them in together from λ = 0 to 1. Off (default): loads are constant.
    pub static_load_factor: bool,
}

/// [`build`] with options (e.g. load-factor scaling for a static solve).
pub fn build_with(scene: &Scene, options: BuildOptions) -> Result<BuiltScene> {
    let n_elements = scene.pattern.element_count();
    if n_elements > MAX_ELEMENTS {
        return Err(SceneError::Build(format!(
            "the mesh would have {n_elements} plate elements; at most {MAX_ELEMENTS} are allowed"
        )));
    }
    let kind = crate::pattern_kinds::of(&scene.pattern)
        .ok_or_else(|| SceneError::Build(format!("no builder for a `{}` pattern", scene.pattern.kind())))?;
    finish(scene, options, (kind.mesh)(&scene.pattern)?)
}

fn finish(scene: &Scene, options: BuildOptions, pm: PatternMesh) -> Result<BuiltScene> {
    // Resolve every node set first (errors name the key and line).
    let with_nodes = |s| resolve(&pm, s);
    let supports: Vec<_> =
        scene.supports.iter().map(|s| with_nodes(&s.nodes).map(|n| (n, s))).collect::<Result<_>>()?;
    let masses: Vec<_> = scene.masses.iter().map(|s| with_nodes(&s.nodes).map(|n| (n, s))).collect::<Result<_>>()?;
    let connectors: Vec<_> =
        scene.connectors.iter().map(|s| with_nodes(&s.nodes).map(|n| (n, s))).collect::<Result<_>>()?;
    let loads: Vec<_> = scene.loads.iter().map(|s| with_nodes(&s.nodes).map(|n| (n, s))).collect::<Result<_>>()?;
    let probe_nodes: Vec<_> = scene.probes.iter().map(|p| with_nodes(&p.nodes)).collect::<Result<_>>()?;
    let body_nodes: Vec<_> = scene
        .bodies
        .iter()
        .map(|b| match &b.attach {
            BodyAttach::Ball(set) | BodyAttach::Weld(set) => with_nodes(set).map(Some),
            _ => Ok(None),
        })
        .collect::<Result<_>>()?;
    let node_sets = pm.sets.clone();
    // The plates as contact surfaces, only if a contact effect is on (the model consumes the mesh).
    let contact = scene.effects.ground_contact || scene.effects.self_contact;
    let surfaces = contact.then(|| ::contact::PlateSurface::of_sheet(&pm.mesh));

    let mut a = Assembly {
        scene,
        model: plates(scene, pm)?,
        counters: Arc::new(EvaluationCounters::default()),
        effects: Vec::new(),
        notes: Vec::new(),
        lambda: options.static_load_factor,
    };
    for (nodes, s) in &supports {
        for &n in nodes {
            a.model.support(n, s.kind).map_err(|e| build_err(&s.nodes.key, e))?;
        }
    }
    a.plate_terms();
    a.gravity()?;
    a.masses(&masses)?;
    // Creases: a law holding only the terms that are on; no connector at all if none is.
    let crease_connectors = creases::add(scene, &mut a.model, &a.counters, &mut a.notes, &mut a.effects)?;
    a.connectors(&connectors)?;
    a.loads(&loads)?;
    a.ground_contact(surfaces.as_deref())?;
    let self_contact = a.self_contact(surfaces.as_deref())?;
    let bodies = a.bodies(&body_nodes)?;
    a.body_ground_contact(&bodies)?;
    let body_probes = bodies::resolve_probes(&scene.body_probes, &bodies)?;
    let probes = probes::resolve(&a.model, &scene.probes, probe_nodes, &crease_connectors)?;

    let system = System::new(a.model).map_err(|e| build_err("assembly", e))?;
    let fold = match &scene.pattern {
        PatternSpec::Fold(fp) => Some(fp.clone()),
        _ => None,
    };
    Ok(BuiltScene {
        title: scene.title.clone(),
        system,
        probes,
        effects: a.effects,
        notes: a.notes,
        warnings: fold.as_ref().map_or_else(Vec::new, |fp| fp.warnings()),
        settings: RunSettings { integrator: scene.integrator, output: scene.output },
        node_sets,
        crease_connectors,
        counters: a.counters,
        fold,
        bodies,
        body_probes,
        self_contact,
    })
}

/// The plate elements of the mesh, with the sheet's section and the plate terms that are on.
fn plates(scene: &Scene, pm: PatternMesh) -> Result<Model> {
    let sh = &scene.sheet;
    let section = PlateSection::new(sh.youngs_modulus, sh.poisson_ratio, sh.thickness, sh.density)
        .map_err(|e| build_err("sheet", e))?;
    let settings = PlateSettings {
        terms: PlateTerms { membrane: scene.effects.membrane, bending: scene.effects.bending },
        quadrature: GaussOrder::new(sh.gauss_order).map_err(|e| build_err("sheet.gauss_order", e))?,
    };
    Model::from_sheet(pm.mesh, section, settings).map_err(|e| build_err("plates", e))
}

impl Assembly<'_> {
    /// Membrane and bending as effects (they are terms of the plates).
    fn plate_terms(&mut self) {
        let fx = &self.scene.effects;
        if fx.membrane {
            self.effects.push("membrane".to_string());
        }
        if fx.bending {
            self.effects.push("bending".to_string());
        }
        if !fx.membrane && !fx.bending {
            self.notes.push("membrane and bending are both off: the plates carry mass only".into());
        }
    }
}
