//! The sheet's plates as contact surfaces, and adding ground contact and self-contact to a model.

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
    /// Facet the element belongs to.
    pub facet: usize,
}

impl PlateSurface {
    /// Every element of a meshed sheet, in element order (the order of
    /// [`Model::from_sheet`]'s elements).
    pub fn of_sheet(mesh: &SheetMesh) -> Vec<PlateSurface> {
        mesh.elements
            .iter()
            .map(|e| PlateSurface {
                slots: e.slots,
                size: (e.a, e.b),
                reference: e.reference,
                nodes: e.nodes,
                facet: e.facet,
            })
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
    /// Too many plates for the all-pairs self-contact.
    #[error("self-contact on {plates} plates: at most {max} are supported (every pair is a connector on the fixed sparse pattern)")]
    TooManyPlates {
        /// Plates of the sheet.
        plates: usize,
        /// The limit, [`MAX_SELF_CONTACT_PLATES`].
        max: usize,
    },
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

/// Self-contact for a sheet: what [`add_self_contact`] builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfContactSpec {
    /// Normal law (self-contact is frictionless; its damping is not used).
    pub law: NormalLaw,
    /// Gauss rule of the sample points of every plate.
    pub order: GaussOrder,
    /// Sheet thickness: two surfaces touch when their mid-surfaces are closer than this.
    pub thickness: f64,
    /// Exclusion radius around the nodes two plates of different facets share (`None`: the
    /// default of [`default_exclusion_radius`]).
    pub exclusion_radius: Option<f64>,
}

/// Most plates self-contact takes: every pair is a connector on the fixed sparse pattern (see
/// [`add_self_contact`]), so the pattern and its scatter maps grow with the square of this.
pub const MAX_SELF_CONTACT_PLATES: usize = 64;

/// The default exclusion radius of a crease pair of plates of sizes `a` and `b`:
/// `min(10 t, ½ × the smallest element edge)`.
///
/// Within the radius the two sides of a closing crease are left free (the mid-surfaces of a crease
/// closed flat meet on the crease line, where a real sheet bends round over a few thicknesses);
/// beyond it they repel. At 10 t a crease whose facets stay flat closes to within
/// `t/r ≤ 0.1 rad` of 180° at the first contacting point; at half an element edge at most the two
/// Gauss rows next to the crease are left out (0.07 and 0.33 of the edge for 4×4) and the outer
/// half of the first element row always takes part, so that row cannot pass through the other.
pub fn default_exclusion_radius(thickness: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let edge = a.0.min(a.1).min(b.0).min(b.1);
    (10.0 * thickness).min(0.5 * edge)
}

/// One [`SelfContact`] connector for every pair of plates except neighbours in one facet (plates
/// of one facet that share a node); a pair across a crease (different facets sharing crease
/// nodes) leaves out its points within the exclusion radius of the shared nodes
/// ([`SelfContact::excluding`]), so that the crease can close. Returns the connector indices.
///
/// The pattern of [`ancf_assembly::System`] is fixed when it is built, so every candidate pair is
/// in it from the start (the broad phase is per-pair: a pair whose grown nodal boxes are apart
/// costs one box test at evaluation). This is quadratic in the number of plates: more than
/// [`MAX_SELF_CONTACT_PLATES`] is an error ([`AddError::TooManyPlates`]).
pub fn add_self_contact(
    model: &mut Model,
    plates: &[PlateSurface],
    spec: &SelfContactSpec,
) -> Result<Vec<usize>, AddError> {
    if plates.len() > MAX_SELF_CONTACT_PLATES {
        return Err(AddError::TooManyPlates { plates: plates.len(), max: MAX_SELF_CONTACT_PLATES });
    }
    let mut added = Vec::new();
    for (i, a) in plates.iter().enumerate() {
        for b in &plates[i + 1..] {
            let shares = a.nodes.iter().any(|n| b.nodes.contains(n));
            if shares && a.facet == b.facet {
                continue;
            }
            let mut con = SelfContact::new(a, b, spec.order, spec.thickness, spec.law)?;
            if shares {
                let radius =
                    spec.exclusion_radius.unwrap_or_else(|| default_exclusion_radius(spec.thickness, a.size, b.size));
                con = con.excluding(radius);
            }
            added.push(model.add_connector(Box::new(con))?);
        }
    }
    Ok(added)
}
