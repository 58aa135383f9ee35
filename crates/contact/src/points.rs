//! Contact point sets: points whose positions are fixed linear combinations of a few slots,
//! `r_i = Σ_k w_ik E_k`, each standing for a piece of surface of area `A_i` and carrying a
//! contact radius (half the sheet thickness: the sheet is the set of points within `t/2` of its
//! mid-surface).
//!
//! A plate element gives its Gauss points ([`PointSet::plate`], weights = the shape functions of
//! seed Appendix A.1, areas = Gauss weight × reference area Jacobian). Any other surface whose
//! points move linearly with its unknowns fits the same set — e.g. a rigid body in natural
//! coordinates (a point and three axis vectors: `r = r₀ + x a₁ + y a₂ + z a₃`, weights
//! `(1, x, y, z)`), so a body shape enters ground contact as one more point set.

use crate::ContactError;
use ancf_assembly::SlotRef;
use ancf_element::shape::{ShapeValues, SLOTS};
use ancf_element::{GaussOrder, Vec3};

/// Sample points of one surface (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    slots: Vec<SlotRef>,
    /// `points × slots` row-major interpolation weights.
    weights: Vec<f64>,
    areas: Vec<f64>,
    radius: f64,
}

impl PointSet {
    /// A point set from its slots, the row-major `points × slots` weights, the area of each point
    /// and the contact radius.
    pub fn new(slots: Vec<SlotRef>, weights: Vec<f64>, areas: Vec<f64>, radius: f64) -> Result<Self, ContactError> {
        if slots.is_empty() || weights.len() != slots.len() * areas.len() {
            return Err(ContactError::Shape(format!(
                "{} weights for {} slots and {} points",
                weights.len(),
                slots.len(),
                areas.len()
            )));
        }
        if let Some(a) = areas.iter().find(|a| !(a.is_finite() && **a >= 0.0)) {
            return Err(ContactError::InvalidParameter {
                name: "point area",
                value: *a,
                reason: "must be finite and non-negative",
            });
        }
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(ContactError::InvalidParameter {
                name: "contact radius",
                value: radius,
                reason: "must be finite and non-negative",
            });
        }
        Ok(PointSet { slots, weights, areas, radius })
    }

    /// The Gauss points (rule `order`) of an `a × b` ANCF plate with stress-free reference
    /// `reference`, each with its share `w_g a b |X_x × X_y|` of the reference area.
    pub fn plate(
        slots: [SlotRef; SLOTS],
        (a, b): (f64, f64),
        reference: &[Vec3; SLOTS],
        order: GaussOrder,
        radius: f64,
    ) -> Result<Self, ContactError> {
        let (mut weights, mut areas) = (Vec::new(), Vec::new());
        for (xi, eta, w) in order.square() {
            let sv = ShapeValues::at(xi, eta, a, b);
            let rx: Vec3 = (0..SLOTS).map(|k| sv.sx[k] * reference[k]).sum();
            let ry: Vec3 = (0..SLOTS).map(|k| sv.sy[k] * reference[k]).sum();
            weights.extend_from_slice(&sv.s);
            areas.push(w * a * b * rx.cross(&ry).norm());
        }
        PointSet::new(slots.to_vec(), weights, areas, radius)
    }

    /// The slots the points move with.
    pub fn slots(&self) -> &[SlotRef] {
        &self.slots
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.areas.len()
    }
    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.areas.is_empty()
    }
    /// Interpolation weights of point `i` (one per slot).
    pub fn weights(&self, i: usize) -> &[f64] {
        let n = self.slots.len();
        &self.weights[i * n..(i + 1) * n]
    }
    /// Area point `i` stands for.
    pub fn area(&self, i: usize) -> f64 {
        self.areas[i]
    }
    /// Total area.
    pub fn total_area(&self) -> f64 {
        self.areas.iter().sum()
    }
    /// Contact radius (half the thickness for a sheet).
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Position `Σ_k w_ik E_k` of point `i` from the slot values `e`.
    pub fn position(&self, i: usize, e: &[Vec3]) -> Vec3 {
        self.weights(i).iter().zip(e).map(|(w, x)| *w * x).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ancf_element::ThinPlate;

    /// The Gauss areas of a tilted, skewed reference add up to its area, and the points
    /// interpolate the reference (a point's weights applied to `e_o` give the reference point).
    #[test]
    fn plate_points_cover_the_reference_area() {
        let (a, b) = (0.02, 0.01);
        let gx = Vec3::new(0.8, 0.0, 0.6);
        let gy = Vec3::new(0.3, 0.9, 0.0);
        let reference = ThinPlate::affine_reference(a, b, Vec3::new(0.1, 0.2, 0.3), gx, gy);
        let slots = std::array::from_fn(SlotRef::plain);
        let set = PointSet::plate(slots, (a, b), &reference, GaussOrder::G3, 1e-4).unwrap();
        assert_eq!(set.len(), 9);
        approx::assert_relative_eq!(set.total_area(), a * b * gx.cross(&gy).norm(), max_relative = 1e-12);
        let centre = set.position(4, &reference);
        let expect = Vec3::new(0.1, 0.2, 0.3) + 0.5 * a * gx + 0.5 * b * gy;
        assert!((centre - expect).norm() < 1e-15, "{centre} vs {expect}");
    }

    #[test]
    fn mismatched_weights_are_rejected() {
        let e = PointSet::new(vec![SlotRef::plain(0)], vec![1.0, 0.0], vec![1.0], 0.0).unwrap_err();
        assert!(e.to_string().contains("2 weights for 1 slots and 1 points"), "{e}");
    }
}
