//! Placing a body in a [`Model`]: its unknowns, its element, its joint — and the queries that read
//! a placed body's pose from a state (for probes, frames and contact).
//!
//! * **ball** at a sheet node: the body point *is* the node's position unknown (shared gvec), so
//!   the spherical joint is exact and costs no DOF;
//! * **ball** at ground: the body point is an unknown fixed at the joint;
//! * **weld** at a sheet node: the ball's shared point plus the [`Weld`] penalty on the axes;
//! * **free**: the body point is the centre of mass, an unknown of its own.

use crate::body::RigidBody;
use crate::inertia::{MassProperties, Shape};
use crate::weld::Weld;
use crate::BodyError;
use ancf_assembly::{GvecKind, Model, SlotRef};
use ancf_element::Vec3;
use nalgebra::Matrix3;

/// How a body is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attachment {
    /// Not held.
    Free,
    /// A spherical joint to ground at this point (m).
    GroundBall(Vec3),
    /// A spherical joint at a sheet node (index into [`Model::nodes`]).
    Ball(usize),
    /// Welded to a sheet node's material frame.
    Weld(usize),
}

/// What a body is, before it is placed.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyDefinition {
    /// Mass and inertia about the centre of mass.
    pub properties: MassProperties,
    /// Initial centre of mass (m).
    pub center: Vec3,
    /// Shape (for frames and contact; the inertia is in `properties`).
    pub shape: Option<Shape>,
    /// Joint.
    pub attachment: Attachment,
    /// Rigidity penalty frequency `ω_p` (rad/s).
    pub penalty_frequency: f64,
}

/// A body placed in a model.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedBody {
    /// The element (its slots hold the point and axes).
    pub body: RigidBody,
    /// Element index in [`Model::elements`].
    pub element: usize,
    /// Unknowns of the point and the three axes.
    pub gvecs: [usize; 4],
    /// Initial position of the body point (m).
    pub point_reference: Vec3,
    /// Mass and inertia.
    pub properties: MassProperties,
    /// Shape, centred on the centre of mass, in body axes.
    pub shape: Option<Shape>,
    /// The weld connector's index, if welded.
    pub weld: Option<usize>,
}

/// Add a body's unknowns, element and joint to `model`.
pub fn add_body(model: &mut Model, def: &BodyDefinition) -> Result<PlacedBody, BodyError> {
    let node_point = |model: &Model, node: usize| {
        model.nodes().get(node).map(|n| (n.position, n.reference)).ok_or(BodyError::NoNode(node))
    };
    let (point, point_reference) = match def.attachment {
        Attachment::Free => (model.add_gvec(GvecKind::Other, None, def.center), def.center),
        Attachment::GroundBall(p) => {
            let g = model.add_gvec(GvecKind::Other, None, p);
            model.fix_gvec(g, [true; 3]).map_err(BodyError::Assembly)?;
            (g, p)
        }
        Attachment::Ball(n) | Attachment::Weld(n) => node_point(model, n)?,
    };
    let body = RigidBody::new(&def.properties, def.center - point_reference, def.penalty_frequency)?;
    let axes = [Vec3::x(), Vec3::y(), Vec3::z()].map(|a| model.add_gvec(GvecKind::Other, None, a));
    let gvecs = [point, axes[0], axes[1], axes[2]];
    let nodes = match def.attachment {
        Attachment::Ball(n) | Attachment::Weld(n) => vec![n],
        _ => Vec::new(),
    };
    let element = model
        .add_element(Box::new(body.clone()), gvecs.map(SlotRef::plain).to_vec(), nodes)
        .map_err(BodyError::Assembly)?;
    let weld = match def.attachment {
        Attachment::Weld(n) => {
            let gradients = model.gradient_slots(n).map_err(BodyError::Assembly)?;
            let gradients0 = gradients.map(|s| s.reference_value(model.gvecs()));
            let w = Weld::new(axes.map(SlotRef::plain), gradients, gradients0, body.penalty())
                .map_err(|e| BodyError::Joint(e.0))?;
            Some(model.add_connector(Box::new(w)).map_err(BodyError::Assembly)?)
        }
        _ => None,
    };
    Ok(PlacedBody { body, element, gvecs, point_reference, properties: def.properties, shape: def.shape, weld })
}

impl PlacedBody {
    /// The body's slot values `(p, u₁, u₂, u₃)` in a full state (every unknown).
    pub fn slots(&self, full_state: &[Vec3]) -> [Vec3; 4] {
        self.gvecs.map(|g| full_state[g])
    }

    /// Body coordinates of the material point that starts at `initial` (global, m).
    pub fn body_coordinates(&self, initial: Vec3) -> Vec3 {
        initial - self.point_reference
    }

    /// Current position of the material point that started at `initial`.
    pub fn point(&self, full_state: &[Vec3], initial: Vec3) -> Vec3 {
        RigidBody::point(&self.slots(full_state), &self.body_coordinates(initial))
    }

    /// Current pose: centre of mass and rotation from the initial pose (orthonormal), so a shape
    /// point `x` (from the centre, initial axes) is at `center + R x`.
    pub fn pose(&self, full_state: &[Vec3]) -> (Vec3, Matrix3<f64>) {
        let e = self.slots(full_state);
        (self.body.center(&e), RigidBody::rotation(&e))
    }

    /// Rigidity error of a state (see [`RigidBody::rigidity_error`]).
    pub fn rigidity_error(&self, full_state: &[Vec3]) -> f64 {
        RigidBody::rigidity_error(&self.slots(full_state))
    }
}
