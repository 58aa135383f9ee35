//! The sheet's plates as contact surfaces, and adding ground contact to a model.

use crate::ground::{GroundContact, Plane};
use crate::law::{Friction, NormalLaw};
use crate::points::PointSet;
use crate::self_contact::SelfContact;
use crate::ContactError;
use ancf_assembly::{AssemblyError, Model, SheetMesh, SlotRef};
use ancf_element::shape::SLOTS;
use ancf_element::{GaussOrder, Vec3};

/// One plate element of a sheet as a contact surface: its slots, straight size `(a, b)` and
/// stress-free reference (what [`PointSet::plate`] and self-contact need beyond the model).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateSurface {
    /// Slot → unknown map of the element.
    pub slots: [SlotRef; SLOTS],
    /// Straight size `(a, b)`.
    pub size: (f64, f64),
    /// Stress-free reference `e_o`.
    pub reference: [Vec3; SLOTS],
    /// Sheet nodes at the element's corners.
    pub nodes: [usize; 4],
}

impl PlateSurface {
    /// Every element of a meshed sheet, in element order (the order of
    /// [`Model::from_sheet`]'s elements).
    pub fn of_sheet(mesh: &SheetMesh) -> Vec<PlateSurface> {
        mesh.elements
            .iter()
            .map(|e| PlateSurface { slots: e.slots, size: (e.a, e.b), reference: e.reference, nodes: e.nodes })
            .collect()
    }
}

/// Ground contact for a sheet: what [`add_ground_contact`] builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundSpec {
    /// The plane.
    pub plane: Plane,
    /// Normal law.
    pub law: NormalLaw,
    /// Friction.
    pub friction: Friction,
    /// Gauss rule of the sample points of every plate.
    pub order: GaussOrder,
    /// Sheet thickness (the contact radius is half of it).
    pub thickness: f64,
}

/// Errors of adding contact to a model.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum AddError {
    /// Bad contact data.
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// The model refused the connector.
    #[error(transparent)]
    Assembly(#[from] AssemblyError),
}

/// One [`GroundContact`] connector per plate, over its Gauss points; returns the connector indices.
pub fn add_ground_contact(
    model: &mut Model,
    plates: &[PlateSurface],
    spec: &GroundSpec,
) -> Result<Vec<usize>, AddError> {
    plates
        .iter()
        .map(|p| {
            let points = PointSet::plate(p.slots, p.size, &p.reference, spec.order, 0.5 * spec.thickness)?;
            let con = GroundContact::new(points, spec.plane, spec.law, spec.friction);
            Ok(model.add_connector(Box::new(con))?)
        })
        .collect()
}

/// One [`SelfContact`] connector for every pair of plates that share no node (plates that do —
/// neighbours in a facet and the two sides of a crease — are the crease neighbourhood, left out
/// so that a crease can close). Returns the connector indices.
///
/// The pattern of [`ancf_assembly::System`] is fixed when it is built, so every candidate pair is
/// in it from the start; at evaluation a pair whose nodal boxes are apart costs one box test.
/// This is quadratic in the number of plates: meant for folds of tens of plates, not thousands.
pub fn add_self_contact(
    model: &mut Model,
    plates: &[PlateSurface],
    law: NormalLaw,
    order: GaussOrder,
    thickness: f64,
) -> Result<Vec<usize>, AddError> {
    let mut added = Vec::new();
    for (i, a) in plates.iter().enumerate() {
        for b in &plates[i + 1..] {
            if a.nodes.iter().any(|n| b.nodes.contains(n)) {
                continue;
            }
            let con = SelfContact::new(a, b, order, thickness, law)?;
            added.push(model.add_connector(Box::new(con))?);
        }
    }
    Ok(added)
}
