//! Mass properties: the inertia tensor of a box, cylinder or sphere (or one given), about the
//! centre of mass in global axes, and the second-moment tensor the natural-coordinate mass
//! matrix needs.

use crate::BodyError;
use ancf_element::Vec3;
use nalgebra::Matrix3;

/// A body's shape in global axes at its initial pose (centred on the centre of mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A box with edge lengths along global x, y, z.
    Box {
        /// Edge lengths (m).
        size: [f64; 3],
    },
    /// A solid circular cylinder.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along the axis (m).
        length: f64,
        /// Unit axis (global, initial pose).
        axis: Vec3,
    },
    /// A solid sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

impl Shape {
    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        match *self {
            Shape::Box { size } => size[0] * size[1] * size[2],
            Shape::Cylinder { radius, length, .. } => std::f64::consts::PI * radius * radius * length,
            Shape::Sphere { radius } => 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
        }
    }

    /// The largest distance of a shape point from its centre (m): the body size of the rigidity
    /// error.
    pub fn extent(&self) -> f64 {
        match *self {
            Shape::Box { size } => 0.5 * Vec3::from(size).norm(),
            Shape::Cylinder { radius, length, .. } => (radius * radius + 0.25 * length * length).sqrt(),
            Shape::Sphere { radius } => radius,
        }
    }

    /// Inertia tensor of a uniform solid of this shape and `mass` about its centre (global axes).
    pub fn inertia(&self, mass: f64) -> Matrix3<f64> {
        match *self {
            Shape::Box { size: [a, b, c] } => {
                Matrix3::from_diagonal(&Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (mass / 12.0)
            }
            Shape::Cylinder { radius: r, length: l, axis } => {
                let axial = 0.5 * mass * r * r;
                let transverse = mass * (3.0 * r * r + l * l) / 12.0;
                Matrix3::identity() * transverse + axis * axis.transpose() * (axial - transverse)
            }
            Shape::Sphere { radius } => Matrix3::identity() * (0.4 * mass * radius * radius),
        }
    }

    /// Check the dimensions (positive, finite; a unit cylinder axis).
    pub fn validate(&self) -> Result<(), BodyError> {
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(BodyError::Invalid { name, value: v, reason: "must be finite and positive" })
            }
        };
        match *self {
            Shape::Box { size } => size.iter().try_for_each(|&s| positive("box size", s)),
            Shape::Cylinder { radius, length, axis } => {
                positive("cylinder radius", radius)?;
                positive("cylinder length", length)?;
                if (axis.norm() - 1.0).abs() > 1e-12 {
                    return Err(BodyError::Invalid {
                        name: "cylinder axis",
                        value: axis.norm(),
                        reason: "must be a unit vector",
                    });
                }
                Ok(())
            }
            Shape::Sphere { radius } => positive("sphere radius", radius),
        }
    }
}

/// Mass, centre of mass and inertia of a rigid body at its initial pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor about the centre of mass, global axes at the initial pose (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    /// Checked mass properties: positive mass, a symmetric inertia tensor whose second-moment
    /// tensor [`MassProperties::second_moment`] is positive definite (the strict triangle
    /// inequalities of the principal moments), so the mass matrix is.
    pub fn new(mass: f64, inertia: Matrix3<f64>) -> Result<Self, BodyError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(BodyError::Invalid { name: "mass", value: mass, reason: "must be finite and positive" });
        }
        let scale = inertia.abs().max();
        let asymmetry = (inertia - inertia.transpose()).abs().max();
        if !inertia.iter().all(|v| v.is_finite()) || asymmetry > 1e-9 * scale {
            return Err(BodyError::Invalid {
                name: "inertia",
                value: asymmetry,
                reason: "must be finite and symmetric",
            });
        }
        let props = MassProperties { mass, inertia: 0.5 * (inertia + inertia.transpose()) };
        let smallest = props.second_moment().symmetric_eigenvalues().min();
        if smallest.is_nan() || smallest <= 1e-12 * scale {
            return Err(BodyError::Invalid {
                name: "inertia",
                value: smallest,
                reason: "principal moments must be positive and each smaller than the sum of the other two",
            });
        }
        Ok(props)
    }

    /// A uniform solid `shape` of `mass`.
    pub fn of_shape(shape: &Shape, mass: f64) -> Result<Self, BodyError> {
        shape.validate()?;
        Self::new(mass, shape.inertia(mass))
    }

    /// Second moment of mass about the centre, `E = ∫ρ X Xᵀ dV = ½ tr(I) 𝟙 − I`.
    pub fn second_moment(&self) -> Matrix3<f64> {
        Matrix3::identity() * (0.5 * self.inertia.trace()) - self.inertia
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Second moments of a box by 8×8×8 midpoint sums of its cells (exact for the quadratic
    /// integrand up to the cell-size term, which the Richardson pair removes).
    #[test]
    fn box_second_moment_matches_a_direct_sum() {
        let size = [0.3, 0.2, 0.1];
        let shape = Shape::Box { size };
        let props = MassProperties::of_shape(&shape, 6.0).unwrap();
        let e = props.second_moment();
        let sum = |n: usize| {
            let mut s = Matrix3::zeros();
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let x = Vec3::new(
                            ((i as f64 + 0.5) / n as f64 - 0.5) * size[0],
                            ((j as f64 + 0.5) / n as f64 - 0.5) * size[1],
                            ((k as f64 + 0.5) / n as f64 - 0.5) * size[2],
                        );
                        s += x * x.transpose() * (6.0 / (n * n * n) as f64);
                    }
                }
            }
            s
        };
        let richardson = (sum(16) * 4.0 - sum(8)) / 3.0;
        assert!((e - richardson).abs().max() < 1e-12 * e.abs().max(), "{e} vs {richardson}");
    }

    #[test]
    fn cylinder_inertia_about_a_tilted_axis_has_the_axial_and_transverse_moments() {
        let axis = Vec3::new(1.0, 2.0, 2.0) / 3.0;
        let shape = Shape::Cylinder { radius: 0.006, length: 0.046, axis };
        let i = shape.inertia(0.04056);
        assert_relative_eq!((i * axis).dot(&axis), 0.5 * 0.04056 * 0.006 * 0.006, max_relative = 1e-12);
        let t = axis.cross(&Vec3::z()).normalize();
        let transverse = 0.04056 * (3.0 * 0.006 * 0.006 + 0.046 * 0.046) / 12.0;
        assert_relative_eq!((i * t).dot(&t), transverse, max_relative = 1e-12);
    }

    #[test]
    fn an_inertia_breaking_the_triangle_inequality_is_refused() {
        let bad = Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, 2.5));
        assert!(matches!(MassProperties::new(1.0, bad), Err(BodyError::Invalid { name: "inertia", .. })));
        assert!(MassProperties::new(-1.0, Matrix3::identity()).is_err());
        assert!(Shape::Sphere { radius: 0.0 }.validate().is_err());
    }
}
