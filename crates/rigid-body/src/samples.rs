//! Surface sample points of the shapes for contact: the centres of a grid of surface cells, each
//! with its cell's area (centred on the centre of mass, initial axes). A contact pressure summed
//! over them is the midpoint quadrature of the pressure over the surface, so a box face resting
//! flat carries its load spread evenly over `n × n` points.

use crate::inertia::Shape;
use crate::surface::transverse;
use ancf_element::Vec3;
use std::f64::consts::PI;

/// Midpoints `(i + ½)/n` of `n` cells of the unit interval.
fn mids(n: usize) -> impl Iterator<Item = f64> + Clone {
    (0..n).map(move |i| (i as f64 + 0.5) / n as f64)
}

impl Shape {
    /// Sample points `(x, area)`: a box's faces in `n × n` cells; a cylinder's side in `4n`
    /// (around) × `n` (along) cells and each end in `n` rings × `4n` sectors; a sphere in `n`
    /// latitude bands (equal in `cos θ`, so equal areas) × `4n` sectors. `n ≥ 1`.
    pub fn sample_points(&self, n: usize) -> Vec<(Vec3, f64)> {
        let n = n.max(1);
        let around = 4 * n;
        let dphi = 2.0 * PI / around as f64;
        let angles = || mids(around).map(|u| 2.0 * PI * u);
        let mut out = Vec::new();
        match *self {
            Shape::Box { size } => {
                let h = Vec3::from(size) * 0.5;
                for axis in 0..3 {
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let area = size[u] * size[v] / (n * n) as f64;
                    for sign in [-1.0, 1.0] {
                        for a in mids(n) {
                            for b in mids(n) {
                                let mut x = Vec3::zeros();
                                x[axis] = sign * h[axis];
                                x[u] = (2.0 * a - 1.0) * h[u];
                                x[v] = (2.0 * b - 1.0) * h[v];
                                out.push((x, area));
                            }
                        }
                    }
                }
            }
            Shape::Cylinder { radius, length, axis } => {
                let (a, b) = transverse(&axis);
                let radial = |phi: f64| a * phi.cos() + b * phi.sin();
                for z in mids(n) {
                    for phi in angles() {
                        out.push((
                            axis * ((z - 0.5) * length) + radial(phi) * radius,
                            radius * dphi * length / n as f64,
                        ));
                    }
                }
                for end in [-0.5, 0.5] {
                    for i in 0..n {
                        let (r0, r1) = (radius * i as f64 / n as f64, radius * (i + 1) as f64 / n as f64);
                        let r = 0.5 * (r0 + r1);
                        for phi in angles() {
                            out.push((axis * (end * length) + radial(phi) * r, 0.5 * dphi * (r1 * r1 - r0 * r0)));
                        }
                    }
                }
            }
            Shape::Sphere { radius } => {
                let area = 4.0 * PI * radius * radius / (n * around) as f64;
                for c in mids(n) {
                    let (cos, sin) = (2.0 * c - 1.0, (1.0 - (2.0 * c - 1.0).powi(2)).sqrt());
                    for phi in angles() {
                        out.push((Vec3::new(sin * phi.cos(), sin * phi.sin(), cos) * radius, area));
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The areas add up to the surface area (exactly: box, cylinder, sphere bands are exact), and
    /// the points lie on the surface; a box's bottom face has `n²` points at its height.
    #[test]
    fn samples_cover_the_surface() {
        let (r, l) = (0.006, 0.046);
        let shapes = [
            (Shape::Box { size: [0.3, 0.2, 0.1] }, 2.0 * (0.06 + 0.03 + 0.02)),
            (Shape::Cylinder { radius: r, length: l, axis: Vec3::new(0.0, 0.6, 0.8) }, 2.0 * PI * r * (r + l)),
            (Shape::Sphere { radius: 0.01 }, 4.0 * PI * 1e-4),
        ];
        for (shape, area) in shapes {
            let s = shape.sample_points(5);
            assert_relative_eq!(s.iter().map(|p| p.1).sum::<f64>(), area, max_relative = 1e-12);
            if let Shape::Sphere { radius } = shape {
                assert!(s.iter().all(|(x, _)| (x.norm() - radius).abs() < 1e-15));
            }
        }
        let bottom = Shape::Box { size: [0.3, 0.2, 0.1] }.sample_points(5);
        assert_eq!(bottom.iter().filter(|(x, _)| (x.z + 0.05).abs() < 1e-15).count(), 25);
    }
}
