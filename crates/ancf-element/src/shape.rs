//! The twelve shape functions of the gradient-deficient ANCF thin plate (seed, Appendix A.1).
//!
//! Straight (parameter) domain `x ∈ [0, a]`, `y ∈ [0, b]`, with `ξ = x/a`, `η = y/b`.
//! Local nodes run counter-clockwise: 1 = (0, 0), 2 = (a, 0), 3 = (a, b), 4 = (0, b).
//! Each node carries three 3-vectors, `r`, `r_x = ∂r/∂x`, `r_y = ∂r/∂y`, so slot `k` (0-based)
//! belongs to node `k / 3` and is of kind `k % 3` (0: position, 1: `r_x`, 2: `r_y`).
//! The interpolation is `r(x, y) = Σ_k s_k(x, y) E_k` (seed Eq. 1, `r = S e`), where `E_k` is the
//! 3-vector of slot `k`; the 3×36 matrix `S` is never formed.
//!
//! All twelve functions as printed in the seed's appendix were checked against the 144 Hermite
//! interpolation conditions (see the tests) and found correct; they are evaluated here from one
//! integer coefficient table over the monomials
//! `(1, ξ, η, ξ², ξη, η², ξ³, ξ²η, ξη², η³, ξ³η, ξη³)`: a complete cubic plus `ξ³η`, `ξη³`
//! (the Adini–Clough–Melosh space), which reproduces every field up to `x²`, `xy`, `y²` exactly
//! but not `x²y²`.

/// Number of 3-vector slots of the thin plate (4 nodes × [r, r_x, r_y]).
pub const SLOTS: usize = 12;

/// Integer coefficients `C[k][j]` of slot `k` over the 12 monomials; `s_k = scale_k Σ_j C_kj m_j`,
/// with `scale` = 1 for position slots, `a` for `r_x` slots and `b` for `r_y` slots.
const COEFF: [[i8; 12]; SLOTS] = [
    // 1  ξ  η ξ² ξη η² ξ³ ξ²η ξη² η³ ξ³η ξη³
    [1, 0, 0, -3, -1, -3, 2, 3, 3, 2, -2, -2], // s1  r   node 1
    [0, 1, 0, -2, -1, 0, 1, 2, 0, 0, -1, 0],   // s2  r_x node 1
    [0, 0, 1, 0, -1, -2, 0, 0, 2, 1, 0, -1],   // s3  r_y node 1
    [0, 0, 0, 3, 1, 0, -2, -3, -3, 0, 2, 2],   // s4  r   node 2
    [0, 0, 0, -1, 0, 0, 1, 1, 0, 0, -1, 0],    // s5  r_x node 2
    [0, 0, 0, 0, 1, 0, 0, 0, -2, 0, 0, 1],     // s6  r_y node 2
    [0, 0, 0, 0, -1, 0, 0, 3, 3, 0, -2, -2],   // s7  r   node 3
    [0, 0, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0],     // s8  r_x node 3
    [0, 0, 0, 0, 0, 0, 0, 0, -1, 0, 0, 1],     // s9  r_y node 3
    [0, 0, 0, 0, 1, 3, 0, -3, -3, -2, 2, 2],   // s10 r   node 4
    [0, 0, 0, 0, 1, 0, 0, -2, 0, 0, 1, 0],     // s11 r_x node 4
    [0, 0, 0, 0, 0, -1, 0, 0, 1, 1, 0, -1],    // s12 r_y node 4
];

/// Values and straight-coordinate derivatives of the 12 shape functions at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeValues {
    /// `s_k`
    pub s: [f64; SLOTS],
    /// `∂s_k/∂x`
    pub sx: [f64; SLOTS],
    /// `∂s_k/∂y`
    pub sy: [f64; SLOTS],
    /// `∂²s_k/∂x²`
    pub sxx: [f64; SLOTS],
    /// `∂²s_k/∂x∂y`
    pub sxy: [f64; SLOTS],
    /// `∂²s_k/∂y²`
    pub syy: [f64; SLOTS],
}

impl ShapeValues {
    /// Evaluate at normalised coordinates `(ξ, η) ∈ [0, 1]²` of an `a × b` straight element.
    pub fn at(xi: f64, eta: f64, a: f64, b: f64) -> Self {
        let (x, y) = (xi, eta);
        let m =
            [1.0, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y, x * x * x * y, x * y * y * y];
        let m_x = [0.0, 1.0, 0.0, 2.0 * x, y, 0.0, 3.0 * x * x, 2.0 * x * y, y * y, 0.0, 3.0 * x * x * y, y * y * y];
        let m_y = [0.0, 0.0, 1.0, 0.0, x, 2.0 * y, 0.0, x * x, 2.0 * x * y, 3.0 * y * y, x * x * x, 3.0 * x * y * y];
        let m_xx = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 6.0 * x, 2.0 * y, 0.0, 0.0, 6.0 * x * y, 0.0];
        let m_xy = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0 * x, 2.0 * y, 0.0, 3.0 * x * x, 3.0 * y * y];
        let m_yy = [0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0 * x, 6.0 * y, 0.0, 6.0 * x * y];
        let mut out = ShapeValues {
            s: [0.0; SLOTS],
            sx: [0.0; SLOTS],
            sy: [0.0; SLOTS],
            sxx: [0.0; SLOTS],
            sxy: [0.0; SLOTS],
            syy: [0.0; SLOTS],
        };
        for k in 0..SLOTS {
            let scale = match k % 3 {
                0 => 1.0,
                1 => a,
                _ => b,
            };
            let dot = |mono: &[f64; 12]| -> f64 {
                COEFF[k].iter().zip(mono).map(|(&c, &v)| f64::from(c) * v).sum::<f64>() * scale
            };
            // ∂/∂x = (1/a) ∂/∂ξ, ∂/∂y = (1/b) ∂/∂η.
            out.s[k] = dot(&m);
            out.sx[k] = dot(&m_x) / a;
            out.sy[k] = dot(&m_y) / b;
            out.sxx[k] = dot(&m_xx) / (a * a);
            out.sxy[k] = dot(&m_xy) / (a * b);
            out.syy[k] = dot(&m_yy) / (b * b);
        }
        out
    }
}

/// Local coordinates `(ξ, η)` of the four nodes, in node order.
pub const NODE_LOCAL: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The seed's Appendix A.1 functions, typed in exactly as printed (independent of the table).
    fn seed_printed(xi: f64, eta: f64, a: f64, b: f64) -> [f64; 12] {
        let (x, y) = (xi, eta);
        [
            -(x - 1.0) * (y - 1.0) * (2.0 * y * y - y + 2.0 * x * x - x - 1.0),
            -a * x * (x - 1.0).powi(2) * (y - 1.0),
            -b * y * (y - 1.0).powi(2) * (x - 1.0),
            x * (2.0 * y * y - y - 3.0 * x + 2.0 * x * x) * (y - 1.0),
            -a * x * x * (x - 1.0) * (y - 1.0),
            b * x * y * (y - 1.0).powi(2),
            -x * y * (1.0 - 3.0 * x - 3.0 * y + 2.0 * y * y + 2.0 * x * x),
            a * x * x * y * (x - 1.0),
            b * x * y * y * (y - 1.0),
            y * (x - 1.0) * (2.0 * x * x - x - 3.0 * y + 2.0 * y * y),
            a * x * y * (x - 1.0).powi(2),
            -b * y * y * (x - 1.0) * (y - 1.0),
        ]
    }

    const DIMS: [(f64, f64); 3] = [(10.0, 5.0), (0.37, 1.9), (1.0, 1.0)];

    #[test]
    fn table_matches_the_seed_appendix() {
        for &(a, b) in &DIMS {
            for i in 0..=7 {
                for j in 0..=7 {
                    let (xi, eta) = (i as f64 / 7.0, j as f64 / 7.0 * 0.93 + 0.01);
                    let sv = ShapeValues::at(xi, eta, a, b);
                    let printed = seed_printed(xi, eta, a, b);
                    for k in 0..SLOTS {
                        assert_relative_eq!(sv.s[k], printed[k], epsilon = 1e-13 * a.max(b));
                    }
                }
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (a, b) = (0.7, 1.3);
        let h = 1e-5;
        for &(xi, eta) in &[(0.2, 0.3), (0.77, 0.51), (0.5, 0.5)] {
            let sv = ShapeValues::at(xi, eta, a, b);
            let px = ShapeValues::at(xi + h / a, eta, a, b);
            let mx = ShapeValues::at(xi - h / a, eta, a, b);
            let py = ShapeValues::at(xi, eta + h / b, a, b);
            let my = ShapeValues::at(xi, eta - h / b, a, b);
            for k in 0..SLOTS {
                let tol = 1e-8;
                assert_relative_eq!(sv.sx[k], (px.s[k] - mx.s[k]) / (2.0 * h), epsilon = tol);
                assert_relative_eq!(sv.sy[k], (py.s[k] - my.s[k]) / (2.0 * h), epsilon = tol);
                assert_relative_eq!(sv.sxx[k], (px.sx[k] - mx.sx[k]) / (2.0 * h), epsilon = tol);
                assert_relative_eq!(sv.sxy[k], (py.sx[k] - my.sx[k]) / (2.0 * h), epsilon = tol);
                assert_relative_eq!(sv.syy[k], (py.sy[k] - my.sy[k]) / (2.0 * h), epsilon = tol);
            }
        }
    }

    /// Design note T1: the 12 nodal functionals applied to the 12 functions give the identity.
    #[test]
    fn hermite_interpolation_conditions() {
        for &(a, b) in &DIMS {
            for (n, p) in NODE_LOCAL.iter().enumerate() {
                let sv = ShapeValues::at(p[0], p[1], a, b);
                for k in 0..SLOTS {
                    let want = |kind: usize| if k == 3 * n + kind { 1.0 } else { 0.0 };
                    assert!((sv.s[k] - want(0)).abs() < 1e-13, "s_{k} at node {n}");
                    assert!((sv.sx[k] - want(1)).abs() < 1e-13, "s_x{k} at node {n}");
                    assert!((sv.sy[k] - want(2)).abs() < 1e-13, "s_y{k} at node {n}");
                }
            }
        }
    }

    #[test]
    fn partition_of_unity_and_centre_values() {
        let (a, b) = (10.0, 5.0);
        for i in 0..10 {
            let (xi, eta) = (0.1 * i as f64 + 0.03, 0.61 - 0.05 * i as f64);
            let sv = ShapeValues::at(xi, eta, a, b);
            assert_relative_eq!(sv.s[0] + sv.s[3] + sv.s[6] + sv.s[9], 1.0, epsilon = 1e-14);
        }
        // Design note §2.2 spot values at the centre.
        let c = ShapeValues::at(0.5, 0.5, a, b);
        assert_relative_eq!(c.s[1], a / 16.0, epsilon = 1e-14);
        assert_relative_eq!(c.s[11], -b / 16.0, epsilon = 1e-14);
        assert_relative_eq!(c.sx[0], -3.0 / (4.0 * a), epsilon = 1e-14);
        assert_relative_eq!(c.sxx[1], -1.0 / (2.0 * a), epsilon = 1e-14);
        assert_relative_eq!(c.sxy[0], 2.0 / (a * b), epsilon = 1e-14);
        assert_relative_eq!(c.sxy[5], -1.0 / (4.0 * a), epsilon = 1e-14);
    }

    /// Interpolate a scalar field from its nodal values and gradients.
    fn interpolate(f: &dyn Fn(f64, f64) -> [f64; 3], a: f64, b: f64, xi: f64, eta: f64) -> f64 {
        let sv = ShapeValues::at(xi, eta, a, b);
        let mut v = 0.0;
        for (n, p) in NODE_LOCAL.iter().enumerate() {
            let nodal = f(p[0] * a, p[1] * b); // [f, f_x, f_y]
            for kind in 0..3 {
                v += sv.s[3 * n + kind] * nodal[kind];
            }
        }
        v
    }

    /// Design note T2: every field of the 12-term space is reproduced exactly; x²y² is not.
    #[test]
    fn reproduces_the_polynomial_space_and_not_more() {
        let (a, b) = (10.0, 5.0);
        let c = [0.3, -1.1, 0.7, 0.05, -0.02, 0.08, 0.001, -0.003, 0.002, 0.004, -1e-4, 2e-4];
        let field = |x: f64, y: f64| -> [f64; 3] {
            let f = c[0]
                + c[1] * x
                + c[2] * y
                + c[3] * x * x
                + c[4] * x * y
                + c[5] * y * y
                + c[6] * x.powi(3)
                + c[7] * x * x * y
                + c[8] * x * y * y
                + c[9] * y.powi(3)
                + c[10] * x.powi(3) * y
                + c[11] * x * y.powi(3);
            let fx = c[1]
                + 2.0 * c[3] * x
                + c[4] * y
                + 3.0 * c[6] * x * x
                + 2.0 * c[7] * x * y
                + c[8] * y * y
                + 3.0 * c[10] * x * x * y
                + c[11] * y.powi(3);
            let fy = c[2]
                + c[4] * x
                + 2.0 * c[5] * y
                + c[7] * x * x
                + 2.0 * c[8] * x * y
                + 3.0 * c[9] * y * y
                + c[10] * x.powi(3)
                + 3.0 * c[11] * x * y * y;
            [f, fx, fy]
        };
        for &(xi, eta) in &[(0.13, 0.77), (0.5, 0.5), (0.91, 0.04)] {
            let exact = field(xi * a, eta * b)[0];
            assert_relative_eq!(interpolate(&field, a, b, xi, eta), exact, max_relative = 1e-12);
        }
        // Negative control: x²y² is outside the space; at the centre the interpolant is 0.
        let x2y2 = |x: f64, y: f64| [x * x * y * y, 2.0 * x * y * y, 2.0 * x * x * y];
        let centre = interpolate(&x2y2, a, b, 0.5, 0.5);
        assert!(centre.abs() < 1e-10, "interpolant of x²y² at the centre: {centre}");
        assert_relative_eq!(x2y2(a / 2.0, b / 2.0)[0], 156.25, epsilon = 1e-12);
    }
}
