//! Triangulated surfaces of the shapes (centred on the centre of mass, initial axes), for frames
//! (contact samples the surface in `samples.rs`).

use crate::inertia::{MassProperties, Shape};
use ancf_element::Vec3;
use std::f64::consts::PI;

/// A closed triangle surface: vertices and outward-wound triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    /// Vertices (m).
    pub points: Vec<Vec3>,
    /// Triangles (vertex indices, counter-clockwise seen from outside).
    pub triangles: Vec<[usize; 3]>,
}

/// Two unit vectors completing `axis` to a right-handed orthonormal frame.
pub(crate) fn transverse(axis: &Vec3) -> (Vec3, Vec3) {
    let helper = if axis.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    let a = axis.cross(&helper).normalize();
    (a, axis.cross(&a))
}

impl Shape {
    /// The surface, `segments` around a circle (cylinder, sphere; at least 3).
    pub fn surface(&self, segments: usize) -> Surface {
        let n = segments.max(3);
        let mut s = Surface::default();
        match *self {
            Shape::Box { size } => {
                let h = Vec3::from(size) * 0.5;
                for k in 0..8 {
                    let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    s.points.push(Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z));
                }
                // Faces as quads (outward), split into two triangles each.
                for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
                    s.triangles.push([q[0], q[1], q[2]]);
                    s.triangles.push([q[0], q[2], q[3]]);
                }
            }
            Shape::Cylinder { radius, length, axis } => {
                let (a, b) = transverse(&axis);
                for end in [-0.5, 0.5] {
                    for k in 0..n {
                        let phi = 2.0 * PI * k as f64 / n as f64;
                        s.points.push(axis * (end * length) + (a * phi.cos() + b * phi.sin()) * radius);
                    }
                }
                s.points.push(axis * (-0.5 * length));
                s.points.push(axis * (0.5 * length));
                let (bottom, top) = (2 * n, 2 * n + 1);
                for k in 0..n {
                    let j = (k + 1) % n;
                    s.triangles.push([k, j, n + j]);
                    s.triangles.push([k, n + j, n + k]);
                    s.triangles.push([bottom, j, k]);
                    s.triangles.push([top, n + k, n + j]);
                }
            }
            Shape::Sphere { radius } => {
                let rings = n.div_ceil(2).max(2);
                s.points.push(Vec3::new(0.0, 0.0, -radius));
                for i in 1..rings {
                    let theta = PI * i as f64 / rings as f64;
                    for k in 0..n {
                        let phi = 2.0 * PI * k as f64 / n as f64;
                        s.points
                            .push(Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), -theta.cos()) * radius);
                    }
                }
                s.points.push(Vec3::new(0.0, 0.0, radius));
                let ring = |i: usize, k: usize| 1 + (i - 1) * n + k % n;
                let top = s.points.len() - 1;
                for k in 0..n {
                    s.triangles.push([0, ring(1, k + 1), ring(1, k)]);
                    s.triangles.push([top, ring(rings - 1, k), ring(rings - 1, k + 1)]);
                    for i in 1..rings - 1 {
                        s.triangles.push([ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)]);
                        s.triangles.push([ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)]);
                    }
                }
            }
        }
        s
    }
}

impl MassProperties {
    /// The box (initial global axes) with the same second moments along x, y, z, `√(12 E_ii / m)`
    /// per edge: what a frame shows of a body given by its inertia tensor alone.
    pub fn equivalent_box(&self) -> Shape {
        let e = self.second_moment();
        Shape::Box { size: [0, 1, 2].map(|i| (12.0 * e[(i, i)].max(0.0) / self.mass).sqrt()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Closed and outward: the divergence theorem gives the enclosed volume `Σ (a·(b×c))/6`
    /// (exact for the box, the inscribed polyhedron's for cylinder and sphere), and every edge is
    /// shared by exactly two triangles.
    #[test]
    fn surfaces_are_closed_outward_and_enclose_the_volume() {
        let shapes = [
            (Shape::Box { size: [0.3, 0.2, 0.1] }, 1e-12),
            (Shape::Cylinder { radius: 0.006, length: 0.046, axis: Vec3::new(0.0, 0.6, 0.8) }, 2e-3),
            (Shape::Sphere { radius: 0.01 }, 1e-2),
        ];
        for (shape, tolerance) in shapes {
            let s = shape.surface(96);
            let v: f64 =
                s.triangles.iter().map(|t| s.points[t[0]].dot(&s.points[t[1]].cross(&s.points[t[2]])) / 6.0).sum();
            assert_relative_eq!(v, shape.volume(), max_relative = tolerance);
            let mut edges = std::collections::HashMap::new();
            for t in &s.triangles {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                }
            }
            assert!(edges.values().all(|&c| c == 2), "{shape:?}: an edge is not shared by two triangles");
        }
    }

    #[test]
    fn the_equivalent_box_of_a_box_is_the_box() {
        let shape = Shape::Box { size: [0.3, 0.2, 0.1] };
        let props = MassProperties::of_shape(&shape, 2.0).unwrap();
        let Shape::Box { size } = props.equivalent_box() else { panic!("a box") };
        for (a, b) in size.iter().zip([0.3, 0.2, 0.1]) {
            assert_relative_eq!(*a, b, max_relative = 1e-12);
        }
    }
}
