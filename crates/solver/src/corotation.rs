//! Corotating a held factorization: groups of 3-vector unknowns that turn together.
//!
//! Modified Newton solves with an iteration matrix `S₀` factorized at an earlier state `q₀`. When
//! parts of the system turn rigidly between `q₀` and the current iterate `q` (an origami facet
//! folding), the tangent of an objective force turns with them: `K(q) ≈ T K(q₀) Tᵀ`, where `T`
//! rotates every 3-vector unknown of a part by that part's rotation `R = E(q) E(q₀)ᵀ`. A constant
//! mass of the form `M = M̄ ⊗ I₃` is unchanged by the same rotation within a part. The stiff
//! in-plane (membrane) terms of a thin facet are what makes `S₀` stale first, and they follow the
//! rotation exactly, so
//!
//! ```text
//!     S(q)⁻¹ b ≈ T S₀⁻¹ Tᵀ b
//! ```
//!
//! costs two block rotations more than the plain held solve and stays a good iteration matrix
//! for much larger rotations. It changes only the iteration matrix of modified Newton, never the
//! residual: the converged answer is the same.
//!
//! A system describes its parts with a [`Corotation`] ([`crate::SecondOrderSystem::corotation`]):
//! for each group the 3-vectors whose values define its frame `E` (each with a 2-D weight, e.g.
//! which of an element's two gradient directions it is), and for every rotated 3-vector the groups it
//! belongs to (a vector shared by two groups, as a crease node's position, turns with the
//! orthonormalised mean of their rotations).

/// Which DOF triples turn with which groups (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Corotation {
    /// Number of groups.
    pub groups: usize,
    /// Frame sources: `(group, DOF triple, weight)`. The group's frame is the orthonormalised
    /// pair `Σ q_v w₀`, `Σ q_v w₁` (first column first) completed by their cross product.
    pub frame: Vec<(usize, [usize; 3], [f64; 2])>,
    /// Rotated 3-vectors: `(DOF triple, groups)`, at least one group each.
    pub vectors: Vec<([usize; 3], Vec<usize>)>,
}

impl Corotation {
    /// Every index in range: DOF below `dof`, groups below [`groups`](Self::groups), each
    /// rotated vector in at least one group and with three distinct DOF, and no DOF in two
    /// rotated vectors (`T` must be orthogonal).
    pub fn validate(&self, dof: usize) -> Result<(), crate::SolverError> {
        let bad = |what: String| Err(crate::SolverError::InvalidPattern(format!("corotation: {what}")));
        for (i, (g, d, w)) in self.frame.iter().enumerate() {
            if *g >= self.groups || d.iter().any(|&k| k >= dof) || !w.iter().all(|x| x.is_finite()) {
                return bad(format!("frame source {i} (group {g}, DOF {d:?}) is out of range or not finite"));
            }
        }
        for (i, (d, groups)) in self.vectors.iter().enumerate() {
            let distinct = d[0] != d[1] && d[1] != d[2] && d[0] != d[2];
            if groups.is_empty() || groups.iter().any(|&g| g >= self.groups) || d.iter().any(|&k| k >= dof) || !distinct
            {
                return bad(format!("vector {i} (DOF {d:?}, groups {groups:?}) is out of range"));
            }
        }
        let mut seen = vec![false; dof];
        for (i, (d, _)) in self.vectors.iter().enumerate() {
            for &k in d {
                if std::mem::replace(&mut seen[k], true) {
                    return bad(format!("DOF {k} of vector {i} is already in another rotated vector"));
                }
            }
        }
        Ok(())
    }
}

/// `3×3` matrix, column-major columns.
type Mat3 = [[f64; 3]; 3];

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Gram–Schmidt of the first two columns completed by their cross product; `None` when the pair
/// is degenerate.
fn orthonormal(a: [f64; 3], b: [f64; 3]) -> Option<Mat3> {
    let na = dot(&a, &a).sqrt();
    if !(na > 0.0 && na.is_finite()) {
        return None;
    }
    let e1 = a.map(|x| x / na);
    let p = dot(&b, &e1);
    let c = [b[0] - p * e1[0], b[1] - p * e1[1], b[2] - p * e1[2]];
    let nc = dot(&c, &c).sqrt();
    if !(nc > 1e-8 * dot(&b, &b).sqrt() && nc.is_finite()) {
        return None;
    }
    let e2 = c.map(|x| x / nc);
    Some([e1, e2, cross(&e1, &e2)])
}

/// The held frames and the current rotations of every group and vector (all buffers allocated
/// once, in [`Corotator::new`]): [`anchor`](Self::anchor) at the state a factorization is formed
/// at, [`update`](Self::update) at each iterate, then `apply(b, true)`, the held solve, and
/// `apply(x, false)`. The Newton engine does this; it is public for integrators written
/// elsewhere.
#[derive(Clone, Debug)]
pub struct Corotator {
    map: Corotation,
    /// Frame of each group at the factorized state (`None`: degenerate, not rotated).
    anchor: Vec<Option<Mat3>>,
    /// Frame of each group at the current iterate (scratch of [`update`](Self::update)).
    now: Vec<Option<Mat3>>,
    /// Weighted sums of each group's frame sources (scratch).
    sums: Vec<[[f64; 3]; 2]>,
    /// Rotation of each group from the anchor to the current iterate (`None`: a degenerate
    /// frame, the group does not count).
    rotation: Vec<Option<Mat3>>,
    /// Rotation of each vector (its groups' orthonormalised mean).
    vector_rotation: Vec<Mat3>,
}

const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

impl Corotator {
    /// Buffers for `map` (validate it first: [`Corotation::validate`]).
    pub fn new(map: Corotation) -> Self {
        let (g, v) = (map.groups, map.vectors.len());
        Corotator {
            map,
            anchor: vec![None; g],
            now: vec![None; g],
            sums: vec![[[0.0; 3]; 2]; g],
            rotation: vec![None; g],
            vector_rotation: vec![IDENTITY; v],
        }
    }

    /// The frames of every group at `q` (into `self.now`).
    fn frames(&mut self, q: &[f64]) {
        self.sums.fill([[0.0; 3]; 2]);
        for (g, d, w) in &self.map.frame {
            let sum = &mut self.sums[*g];
            for c in 0..3 {
                sum[0][c] += w[0] * q[d[c]];
                sum[1][c] += w[1] * q[d[c]];
            }
        }
        for (o, s) in self.now.iter_mut().zip(&self.sums) {
            *o = orthonormal(s[0], s[1]);
        }
    }

    /// Hold the frames of the state a factorization was formed at.
    pub fn anchor(&mut self, q: &[f64]) {
        self.frames(q);
        self.anchor.copy_from_slice(&self.now);
    }

    /// The rotations from the anchor to the iterate `q`: `R = E(q) E(q₀)ᵀ` per group, and per
    /// vector the orthonormalised mean of the rotations of its groups with a frame (the identity
    /// when none has one).
    pub fn update(&mut self, q: &[f64]) {
        self.frames(q);
        for ((r, a), n) in self.rotation.iter_mut().zip(&self.anchor).zip(&self.now) {
            *r = match (a, n) {
                (Some(a), Some(n)) => {
                    let mut r = [[0.0; 3]; 3];
                    for (col, rc) in r.iter_mut().enumerate() {
                        for (row, x) in rc.iter_mut().enumerate() {
                            *x = n[0][row] * a[0][col] + n[1][row] * a[1][col] + n[2][row] * a[2][col];
                        }
                    }
                    Some(r)
                }
                _ => None,
            };
        }
        for (vr, (_, groups)) in self.vector_rotation.iter_mut().zip(&self.map.vectors) {
            let mut turning = groups.iter().filter_map(|g| self.rotation[*g].as_ref());
            *vr = match (turning.next(), turning.next()) {
                (None, _) => IDENTITY,
                (Some(r), None) => *r,
                (Some(first), Some(second)) => {
                    let mut sum = [[0.0; 3]; 2];
                    for r in [first, second].into_iter().chain(turning) {
                        for (s, c) in sum.iter_mut().zip(r) {
                            for k in 0..3 {
                                s[k] += c[k];
                            }
                        }
                    }
                    orthonormal(sum[0], sum[1]).unwrap_or(IDENTITY)
                }
            };
        }
    }

    /// `x ← Tᵀ x` (`transpose`) or `x ← T x`, with the rotations of the last
    /// [`update`](Self::update).
    pub fn apply(&self, x: &mut [f64], transpose: bool) {
        for (r, (d, _)) in self.vector_rotation.iter().zip(&self.map.vectors) {
            let v = [x[d[0]], x[d[1]], x[d[2]]];
            for row in 0..3 {
                x[d[row]] =
                    if transpose { dot(&r[row], &v) } else { r[0][row] * v[0] + r[1][row] * v[1] + r[2][row] * v[2] };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Rotation by `angle` about the unit `axis` (Rodrigues), as columns.
    fn rotation(axis: [f64; 3], angle: f64) -> Mat3 {
        let (s, c) = angle.sin_cos();
        let k = |i: usize, j: usize| -> f64 {
            let cross = match (i, j) {
                (0, 1) => -axis[2],
                (1, 0) => axis[2],
                (0, 2) => axis[1],
                (2, 0) => -axis[1],
                (1, 2) => -axis[0],
                (2, 1) => axis[0],
                _ => 0.0,
            };
            let delta = if i == j { 1.0 } else { 0.0 };
            c * delta + s * cross + (1.0 - c) * axis[i] * axis[j]
        };
        let mut r = [[0.0; 3]; 3];
        for (col, rc) in r.iter_mut().enumerate() {
            for (row, x) in rc.iter_mut().enumerate() {
                *x = k(row, col);
            }
        }
        r
    }

    fn times(r: &Mat3, v: &[f64]) -> [f64; 3] {
        [0, 1, 2].map(|row| r[0][row] * v[0] + r[1][row] * v[1] + r[2][row] * v[2])
    }

    /// `q0` with each listed vector `v` turned by its rotation.
    fn turned(q0: &[f64], turns: &[(usize, &Mat3)]) -> Vec<f64> {
        let mut q = q0.to_vec();
        for (v, r) in turns {
            q[3 * v..3 * v + 3].copy_from_slice(&times(r, &q0[3 * v..3 * v + 3]));
        }
        q
    }

    fn assert_rotation_eq(a: &Mat3, b: &Mat3) {
        for (ca, cb) in a.iter().zip(b) {
            for (x, y) in ca.iter().zip(cb) {
                assert_relative_eq!(x, y, epsilon = 1e-14);
            }
        }
    }

    /// Two groups of two gradient-like vectors each, and a shared vector; DOF 0..15.
    fn two_groups() -> Corotation {
        Corotation {
            groups: 2,
            frame: vec![
                (0, [0, 1, 2], [1.0, 0.0]),
                (0, [3, 4, 5], [0.0, 1.0]),
                (1, [6, 7, 8], [1.0, 0.0]),
                (1, [9, 10, 11], [0.0, 1.0]),
            ],
            vectors: vec![
                ([0, 1, 2], vec![0]),
                ([3, 4, 5], vec![0]),
                ([6, 7, 8], vec![1]),
                ([9, 10, 11], vec![1]),
                ([12, 13, 14], vec![0, 1]),
            ],
        }
    }

    /// A group turned rigidly by `R` gets exactly `R`, and `T` then `Tᵀ` is the identity.
    #[test]
    fn rigid_rotation_of_a_group_is_recovered_exactly() {
        let q0: Vec<f64> = vec![1.1, 0.1, 0.0, -0.2, 0.9, 0.05, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.3, -0.4, 0.5];
        let r = rotation([0.0, 0.6, 0.8], 0.7);
        let q = turned(&q0, &[(0, &r), (1, &r), (2, &r), (3, &r), (4, &r)]);
        let mut state = Corotator::new(two_groups());
        state.anchor(&q0);
        state.update(&q);
        for g in 0..2 {
            assert_rotation_eq(&state.rotation[g].unwrap(), &r);
        }
        // Both groups turned alike: the shared vector turns with them.
        let mut x = q0.clone();
        state.apply(&mut x, false);
        for (a, b) in x.iter().zip(&q) {
            assert_relative_eq!(a, b, epsilon = 1e-14);
        }
        state.apply(&mut x, true);
        for (a, b) in x.iter().zip(&q0) {
            assert_relative_eq!(a, b, epsilon = 1e-14);
        }
    }

    /// Groups turned by different rotations: each vector of one group follows its group; the
    /// shared vector's rotation is orthogonal and lies between the two (half the relative angle
    /// for rotations about one axis).
    #[test]
    fn a_shared_vector_turns_with_the_mean_of_its_groups() {
        let q0: Vec<f64> = vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0];
        let (ra, rb) = (rotation([1.0, 0.0, 0.0], 0.2), rotation([1.0, 0.0, 0.0], 0.8));
        let q = turned(&q0, &[(0, &ra), (1, &ra), (2, &rb), (3, &rb)]);
        let mut state = Corotator::new(two_groups());
        state.anchor(&q0);
        state.update(&q);
        assert_rotation_eq(&state.vector_rotation[4], &rotation([1.0, 0.0, 0.0], 0.5));
    }

    /// A degenerate frame (a group whose sources vanish) does not count: alone, its vectors
    /// are not rotated; shared, the other group's rotation is taken.
    #[test]
    fn a_degenerate_group_is_left_alone() {
        let q0 = vec![0.0; 15];
        let mut state = Corotator::new(two_groups());
        state.anchor(&q0);
        state.update(&[1.0; 15]);
        assert_eq!(state.rotation[0], None);
        let mut x: Vec<f64> = (0..15).map(f64::from).collect();
        let before = x.clone();
        state.apply(&mut x, true);
        assert_eq!(x, before);
    }

    /// A vector shared with a degenerate group turns with the other group alone.
    #[test]
    fn a_shared_vector_ignores_a_degenerate_group() {
        let mut q0 = vec![0.0; 15];
        q0[..6].copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let r = rotation([0.0, 0.0, 1.0], 0.3);
        let q = turned(&q0, &[(0, &r), (1, &r)]);
        let mut state = Corotator::new(two_groups());
        state.anchor(&q0);
        state.update(&q);
        assert_eq!(state.rotation[1], None);
        assert_eq!(state.vector_rotation[2], IDENTITY);
        assert_rotation_eq(&state.vector_rotation[4], &r);
    }

    /// A map that would rotate a DOF twice, point outside the system or name no group is refused.
    #[test]
    fn invalid_maps_are_refused() {
        assert!(two_groups().validate(15).is_ok());
        assert!(two_groups().validate(14).is_err());
        let mut twice = two_groups();
        twice.vectors.push(([0, 1, 2], vec![0]));
        assert!(twice.validate(15).is_err());
        let mut orphan = two_groups();
        orphan.vectors[4].1.clear();
        assert!(orphan.validate(15).is_err());
        let mut group = two_groups();
        group.frame[0].0 = 2;
        assert!(group.validate(15).is_err());
    }
}
