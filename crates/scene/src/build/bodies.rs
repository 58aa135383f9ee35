//! The `[[bodies]]` on the model (effect `rigid_bodies`): each body's unknowns, element and joint
//! through [`rigid_body::add_body`], and the body-point probes resolved to body coordinates.

use super::effects::Assembly;
use crate::error::{Result, SceneError};
use crate::spec::{BodyAttach, BodyInertia, BodyProbeSpec, BodySpec};
use ancf_element::Vec3;
use nalgebra::Matrix3;
use rigid_body::{add_body, Attachment, BodyDefinition, MassProperties, PlacedBody};

/// A body the scene built.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltBody {
    /// Name.
    pub name: String,
    /// The placed body: element, unknowns, shape, pose queries.
    pub placed: PlacedBody,
}

/// A body-point probe resolved: which body, and the point in body coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedBodyProbe {
    /// Name.
    pub name: String,
    /// Index into [`super::BuiltScene::bodies`].
    pub body: usize,
    /// The point's initial position (m); [`PlacedBody::point`] follows it.
    pub initial: Vec3,
}

fn invalid(key: &str, line: usize, reason: impl std::fmt::Display) -> SceneError {
    SceneError::Invalid { key: key.to_string(), line, reason: reason.to_string() }
}

fn definition(spec: &BodySpec, attachment: Attachment) -> Result<BodyDefinition> {
    let properties = match spec.inertia {
        BodyInertia::Tensor(t) => MassProperties::new(spec.mass, Matrix3::from_fn(|i, j| t[i][j]))
            .map_err(|e| invalid(&format!("{}.inertia", spec.key), spec.line, e))?,
        BodyInertia::Shape => {
            let shape = spec.shape.expect("the reader requires a shape without an inertia tensor");
            MassProperties::of_shape(&shape, spec.mass)
                .map_err(|e| invalid(&format!("{}.shape", spec.key), spec.line, e))?
        }
    };
    Ok(BodyDefinition {
        properties,
        center: Vec3::from(spec.center),
        shape: spec.shape,
        attachment,
        penalty_frequency: 2.0 * std::f64::consts::PI * spec.rigidity_frequency,
    })
}

impl Assembly<'_> {
    /// Every body with its joint (`attach_nodes[i]`: the resolved node set of a ball or weld).
    pub fn bodies(&mut self, attach_nodes: &[Option<Vec<usize>>]) -> Result<Vec<BuiltBody>> {
        let scene = self.scene;
        let mut built = Vec::new();
        self.entries(scene.effects.rigid_bodies, "rigid_bodies", "[[bodies]]", scene.bodies.len(), |a| {
            for (spec, nodes) in scene.bodies.iter().zip(attach_nodes) {
                let node = |set_key: &str| -> Result<usize> {
                    match nodes.as_deref() {
                        Some([n]) => Ok(*n),
                        Some(ns) => Err(invalid(
                            set_key,
                            spec.line,
                            format!("a joint needs one node; the set has {}", ns.len()),
                        )),
                        None => unreachable!("ball and weld joints have a resolved node set"),
                    }
                };
                let attachment = match &spec.attach {
                    BodyAttach::Free => Attachment::Free,
                    BodyAttach::Ground(p) => Attachment::GroundBall(Vec3::from(*p)),
                    BodyAttach::Ball(set) => Attachment::Ball(node(&set.key)?),
                    BodyAttach::Weld(set) => Attachment::Weld(node(&set.key)?),
                };
                let placed = add_body(&mut a.model, &definition(spec, attachment)?)
                    .map_err(|e| invalid(&format!("{}.attach", spec.key), spec.line, e))?;
                built.push(BuiltBody { name: spec.name.clone(), placed });
            }
            Ok(())
        })?;
        Ok(built)
    }
}

/// Body-point probes on the built bodies (a probe of a body that was not built is an error).
pub(super) fn resolve_probes(probes: &[BodyProbeSpec], bodies: &[BuiltBody]) -> Result<Vec<ResolvedBodyProbe>> {
    probes
        .iter()
        .map(|p| {
            let body = bodies.iter().position(|b| b.name == p.body).ok_or_else(|| {
                invalid(
                    &format!("{}.body", p.key),
                    p.line,
                    format!("body `{}` is not built: effect `rigid_bodies` is off", p.body),
                )
            })?;
            Ok(ResolvedBodyProbe { name: p.name.clone(), body, initial: Vec3::from(p.point) })
        })
        .collect()
}
