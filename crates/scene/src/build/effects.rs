//! The effects beside plates and creases, each only if it is on: gravity, payload masses, ground
//! connectors, loads (scaled by the load factor λ = t under a static solve).

use super::law::{bump, EvaluationCounters, LawFamily, SceneMomentLaw};
use super::{build_err, off};
use crate::error::{Result, SceneError};
use crate::spec::{ConnectorSpec, LoadKind, LoadSpec, MassSpec, Scene};
use ancf_assembly::{Model, RevoluteConnector, VectorHistory};
use ancf_element::Vec3;
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

/// Entries of a table with their node sets resolved.
pub(super) type Resolved<'s, T> = [(Vec<usize>, &'s T)];

/// The model being built and what the build reports.
pub(super) struct Assembly<'s> {
    pub scene: &'s Scene,
    pub model: Model,
    pub counters: Arc<EvaluationCounters>,
    /// The `[effects]` names assembled.
    pub effects: Vec<String>,
    pub notes: Vec<String>,
    /// Loads and gravity scaled by the time argument (a static load factor).
    pub lambda: bool,
}

impl Assembly<'_> {
    /// The entries of `table` (`[[masses]]`) if `effect` is on (`add`); note them if it is off, or
    /// note that it is on with nothing to build.
    pub(super) fn entries(
        &mut self,
        on: bool,
        effect: &str,
        table: &str,
        count: usize,
        add: impl FnOnce(&mut Self) -> Result<()>,
    ) -> Result<()> {
        if on {
            add(self)?;
            if count == 0 {
                self.notes.push(format!("effect `{effect}` is on but no {table} are declared"));
            } else {
                self.effects.push(effect.into());
            }
        } else if count > 0 {
            off(&mut self.notes, format!("{table} ({count} entries)"), effect);
        }
        Ok(())
    }

    /// Gravity on the sheet and the payloads (`[world] gravity`).
    pub fn gravity(&mut self) -> Result<()> {
        if self.scene.effects.gravity {
            let g = self.scene.gravity;
            self.model.set_gravity(Vec3::new(g[0], g[1], g[2])).map_err(|e| build_err("world.gravity", e))?;
            if self.lambda {
                self.model.set_gravity_factor(Arc::new(|t| t));
            }
            self.effects.push("gravity".into());
        } else if self.scene.gravity_given {
            off(&mut self.notes, "[world] gravity".into(), "gravity");
        }
        Ok(())
    }

    /// Every payload, shared equally by its nodes.
    pub fn masses(&mut self, masses: &Resolved<MassSpec>) -> Result<()> {
        self.entries(self.scene.effects.masses, "masses", "[[masses]]", masses.len(), |a| {
            for (nodes, s) in masses {
                let each = s.mass / nodes.len() as f64;
                for &n in nodes {
                    a.model.add_point_mass(n, each).map_err(|e| build_err(&s.nodes.key, e))?;
                }
            }
            Ok(())
        })
    }

    /// A ground TSDA at every node of each connector's set.
    pub fn connectors(&mut self, connectors: &Resolved<ConnectorSpec>) -> Result<()> {
        self.entries(self.scene.effects.connectors, "connectors", "[[connectors]]", connectors.len(), |a| {
            for (nodes, s) in connectors {
                for &n in nodes {
                    a.ground_connector(n, s)?;
                }
            }
            Ok(())
        })
    }

    fn ground_connector(&mut self, n: usize, s: &ConnectorSpec) -> Result<()> {
        let axis = Vec3::new(s.axis[0], s.axis[1], s.axis[2]);
        let slots = self.model.gradient_slots(n).map_err(|_| SceneError::Invalid {
            key: s.nodes.key.clone(),
            line: s.nodes.line,
            reason: format!("node {n} belongs to no plate element"),
        })?;
        let reference = slots.map(|sl| sl.reference_value(self.model.gvecs()));
        let law = SceneMomentLaw::new(
            s.stiffness,
            s.damping,
            s.actuator.clone(),
            self.counters.clone(),
            LawFamily::Connector,
        );
        let con = RevoluteConnector::to_ground(law, axis, slots, reference).map_err(|e| build_err(&s.nodes.key, e))?;
        self.model.add_connector(Box::new(con)).map_err(|e| build_err(&s.nodes.key, e))?;
        Ok(())
    }

    /// Every load, its total shared equally by its nodes.
    pub fn loads(&mut self, loads: &Resolved<LoadSpec>) -> Result<()> {
        self.entries(self.scene.effects.loads, "loads", "[[loads]]", loads.len(), |a| {
            for (nodes, s) in loads {
                let share = 1.0 / nodes.len() as f64;
                for &n in nodes {
                    let (c, lambda) = (a.counters.clone(), a.lambda);
                    let added = match s.kind {
                        LoadKind::Force(f) => {
                            let f = Vec3::new(f[0], f[1], f[2]) * share;
                            a.model.add_point_force(n, history(f, lambda, c, |c| &c.point_forces)).map(|_| ())
                        }
                        LoadKind::Moment(m) => {
                            let m = Vec3::new(m[0], m[1], m[2]) * share;
                            a.model.add_nodal_moment(n, history(m, lambda, c, |c| &c.nodal_moments)).map(|_| ())
                        }
                    };
                    added.map_err(|e| build_err(&s.nodes.key, e))?;
                }
            }
            Ok(())
        })
    }
}

/// A constant vector `v` (times the load factor `t` if `lambda`), counted on `counter`.
fn history(
    v: Vec3,
    lambda: bool,
    counters: Arc<EvaluationCounters>,
    counter: fn(&EvaluationCounters) -> &AtomicUsize,
) -> VectorHistory {
    Arc::new(move |t| {
        bump(counter(&counters));
        if lambda {
            v * t
        } else {
            v
        }
    })
}
