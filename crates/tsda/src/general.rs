//! The general TSDA of the seed (Eqs. 10–13) between a node and ground or between
//! two nodes, done robustly: Gram–Schmidt nodal triads, relative rotation through a
//! unit quaternion (Shepperd), signed revolute angle about a body-fixed axis, and
//! the Eq. (11) G matrix of the gradient-deficient plate node (also used as a test
//! oracle for the crease force, with the corrected sign of Eq. 12).

use nalgebra::{Matrix3, Quaternion, SMatrix, UnitQuaternion, Vector3};

use crate::error::TsdaError;
use crate::fold_angle::{all_finite, skew, wrap_angle, PARALLEL_TOLERANCE};
use crate::moment::{ConservativeForce, LinearSpringDamper, MomentLaw, MomentValue};

/// Relative central-difference step of [`RevoluteTsda::evaluate`]'s tangent `K`;
/// the absolute step of a node is this times `max(|r_x|, |r_y|)` of that node.
pub const TANGENT_FD_STEP: f64 = 1e-6;

/// Gram–Schmidt triad of a node with its exact spin derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriadSpin {
    /// `A = [v1 v2 v3]`, `v1 = r_x/|r_x|`, `v3 = r_x×r_y/|r_x×r_y|`, `v2 = v3×v1` (seed Eq. 13's `A^i`).
    pub triad: Matrix3<f64>,
    /// `∂π/∂r_x`: the spin `δπ` (with `δA = [δπ]×A`) per unit `δr_x`.
    pub d_spin_d_r_x: Matrix3<f64>,
    /// `∂π/∂r_y`.
    pub d_spin_d_r_y: Matrix3<f64>,
}

fn checked_normal(r_x: &Vector3<f64>, r_y: &Vector3<f64>) -> Result<(f64, f64), TsdaError> {
    if !all_finite(&[r_x, r_y]) {
        return Err(TsdaError::NonFiniteInput);
    }
    let l = r_x.norm();
    let n = r_x.cross(r_y).norm();
    if l.is_nan() || n.is_nan() || l <= 0.0 || n <= 0.0 || n <= PARALLEL_TOLERANCE * l * r_y.norm() {
        return Err(TsdaError::DegenerateTriad);
    }
    Ok((l, n))
}

/// Gram–Schmidt nodal triad `A = [v1 v2 v3]` from `(r_x, r_y)` (seed Eq. 13's `A^i`).
///
/// # Errors
/// [`TsdaError::DegenerateTriad`] if `r_x` is zero or parallel to `r_y`;
/// [`TsdaError::NonFiniteInput`].
pub fn node_triad(r_x: &Vector3<f64>, r_y: &Vector3<f64>) -> Result<Matrix3<f64>, TsdaError> {
    node_triad_spin(r_x, r_y).map(|s| s.triad)
}

/// Triad and its exact spin derivative. With `α = r_y·v1`, `ℓ = r_y·v2 = |r_x×r_y|/|r_x|`:
/// `∂π/∂r_x = −(α/(Lℓ)) v1v3ᵀ − v2v3ᵀ/L + v3v2ᵀ/L`, `∂π/∂r_y = v1v3ᵀ/ℓ`.
///
/// # Errors
/// As [`node_triad`].
pub fn node_triad_spin(r_x: &Vector3<f64>, r_y: &Vector3<f64>) -> Result<TriadSpin, TsdaError> {
    let (l, n) = checked_normal(r_x, r_y)?;
    let v1 = r_x / l;
    let v3 = r_x.cross(r_y) / n;
    let v2 = v3.cross(&v1);
    let alpha = r_y.dot(&v1);
    let ell = n / l;
    let d_spin_d_r_x = -(alpha / n) * v1 * v3.transpose() - v2 * v3.transpose() / l + v3 * v2.transpose() / l;
    let d_spin_d_r_y = v1 * v3.transpose() / ell;
    Ok(TriadSpin { triad: Matrix3::from_columns(&[v1, v2, v3]), d_spin_d_r_x, d_spin_d_r_y })
}

/// Relative rotation `A^{ij} = A^{iT} A^j` (seed Eq. 13).
pub fn relative_rotation(a_i: &Matrix3<f64>, a_j: &Matrix3<f64>) -> Matrix3<f64> {
    a_i.transpose() * a_j
}

/// Unit quaternion of a rotation matrix by Shepperd's method (pivot on the largest of
/// `tr A, a11, a22, a33`, so no division by a small number), sign chosen with `q_w ≥ 0`.
/// The result is normalised, so a slightly non-orthogonal input is tolerated.
///
/// # Errors
/// [`TsdaError::NonFiniteInput`].
pub fn rotation_quaternion(a: &Matrix3<f64>) -> Result<UnitQuaternion<f64>, TsdaError> {
    if !a.iter().all(|x| x.is_finite()) {
        return Err(TsdaError::NonFiniteInput);
    }
    let tr = a[(0, 0)] + a[(1, 1)] + a[(2, 2)];
    let d = [tr, a[(0, 0)], a[(1, 1)], a[(2, 2)]];
    let mut k = 0;
    for i in 1..4 {
        if d[i] > d[k] {
            k = i;
        }
    }
    let (w, x, y, z);
    match k {
        0 => {
            let s = 0.5 * (1.0 + tr).max(0.0).sqrt();
            let f = 0.25 / s;
            w = s;
            x = (a[(2, 1)] - a[(1, 2)]) * f;
            y = (a[(0, 2)] - a[(2, 0)]) * f;
            z = (a[(1, 0)] - a[(0, 1)]) * f;
        }
        1 => {
            let s = 0.5 * (1.0 + a[(0, 0)] - a[(1, 1)] - a[(2, 2)]).max(0.0).sqrt();
            let f = 0.25 / s;
            x = s;
            w = (a[(2, 1)] - a[(1, 2)]) * f;
            y = (a[(0, 1)] + a[(1, 0)]) * f;
            z = (a[(0, 2)] + a[(2, 0)]) * f;
        }
        2 => {
            let s = 0.5 * (1.0 - a[(0, 0)] + a[(1, 1)] - a[(2, 2)]).max(0.0).sqrt();
            let f = 0.25 / s;
            y = s;
            w = (a[(0, 2)] - a[(2, 0)]) * f;
            x = (a[(0, 1)] + a[(1, 0)]) * f;
            z = (a[(1, 2)] + a[(2, 1)]) * f;
        }
        _ => {
            let s = 0.5 * (1.0 - a[(0, 0)] - a[(1, 1)] + a[(2, 2)]).max(0.0).sqrt();
            let f = 0.25 / s;
            z = s;
            w = (a[(1, 0)] - a[(0, 1)]) * f;
            x = (a[(0, 2)] + a[(2, 0)]) * f;
            y = (a[(1, 2)] + a[(2, 1)]) * f;
        }
    }
    let mut q = Quaternion::new(w, x, y, z);
    if q.w < 0.0 {
        q = -q;
    }
    let n = q.norm();
    if n.is_nan() || n <= 0.0 || !n.is_finite() {
        return Err(TsdaError::NonFiniteInput);
    }
    Ok(UnitQuaternion::new_unchecked(q / n))
}

/// Rotation vector `θh = 2 atan2(|q_v|, q_w) q_v/|q_v|`, with the series
/// `(2/q_w)(1 − |q_v|²/(3q_w²)) q_v` for small `|q_v|` (no 0/0 at the identity).
/// Expects `q_w ≥ 0` (as returned by [`rotation_quaternion`]); then `|θ| ≤ π`.
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let v = q.imag();
    let s = v.norm();
    let w = q.w;
    if s < 1e-6 * w.abs() {
        let r = s / w;
        (2.0 / w) * (1.0 - r * r / 3.0) * v
    } else {
        (2.0 * s.atan2(w) / s) * v
    }
}

/// Signed revolute angle `θ = 2 atan2(q_v·ĥ, q_w) ∈ [−π, π]` about the unit axis `ĥ`
/// (design note §5.1). `axis` need not be normalised.
///
/// # Errors
/// [`TsdaError::ZeroAxis`], [`TsdaError::RevoluteAngleUndefined`].
pub fn revolute_angle(q: &UnitQuaternion<f64>, axis: &Vector3<f64>) -> Result<f64, TsdaError> {
    let h = unit_axis(axis)?;
    let a = q.imag().dot(&h);
    if a * a + q.w * q.w <= 1e-24 {
        return Err(TsdaError::RevoluteAngleUndefined);
    }
    Ok(2.0 * a.atan2(q.w))
}

fn unit_axis(axis: &Vector3<f64>) -> Result<Vector3<f64>, TsdaError> {
    if !all_finite(&[axis]) {
        return Err(TsdaError::NonFiniteInput);
    }
    let n = axis.norm();
    if n.is_nan() || n <= 0.0 {
        return Err(TsdaError::ZeroAxis);
    }
    Ok(axis / n)
}

/// The G matrix of seed Eq. (11) for a gradient-deficient plate node, 3×6 on `(r_x, r_y)`:
/// `G = ½ Σ_m [J⁻¹]_m × ∂r_m/∂e`, `J = [r_x r_y n̂]`, `r_3 := n̂` (unit normal, design note §5.1),
/// `∂n̂/∂r_x = −Π[r_y]×/N`, `∂n̂/∂r_y = Π[r_x]×/N`, `N = |r_x×r_y|`, `Π = I − n̂n̂ᵀ`.
/// The rows of `J⁻¹` are the dual vectors `(r_y×n̂)/N`, `(n̂×r_x)/N`, `n̂`.
///
/// # Errors
/// As [`node_triad`].
pub fn g_matrix(r_x: &Vector3<f64>, r_y: &Vector3<f64>) -> Result<SMatrix<f64, 3, 6>, TsdaError> {
    let (_, n) = checked_normal(r_x, r_y)?;
    let k = r_x.cross(r_y) / n;
    let d1 = r_y.cross(&k) / n;
    let d2 = k.cross(r_x) / n;
    let p = Matrix3::identity() - k * k.transpose();
    let dk_drx = -p * skew(r_y) / n;
    let dk_dry = p * skew(r_x) / n;
    let sk = skew(&k);
    let gx = 0.5 * (skew(&d1) + sk * dk_drx);
    let gy = 0.5 * (skew(&d2) + sk * dk_dry);
    let mut g = SMatrix::<f64, 3, 6>::zeros();
    g.fixed_view_mut::<3, 3>(0, 0).copy_from(&gx);
    g.fixed_view_mut::<3, 3>(0, 3).copy_from(&gy);
    Ok(g)
}

/// **Test oracle.** Crease force from the G-matrix form (seed Eqs. 11–12) with the
/// corrected sign (design note §5.6): `Q^i = +G^{iT}(M t̂)`, `Q^j = −G^{jT}(M t̂)`, with
/// `G^i = G(r_x, y_a)`, `G^j = G(r_x, y_b)` and the two `r_x` parts summed. Returned on
/// `(r_x, y_a, y_b)`; equals `−M ∇θ`.
///
/// The seed prints `Q^i = −G^{iT}M h`, `Q^j = +G^{jT}M h`: with `θ` the rotation of `j`
/// relative to `i` about `h` that is the negative, i.e. an anti-restoring spring.
///
/// # Errors
/// [`TsdaError::DegenerateTriad`] (also for a zero `r_x`), [`TsdaError::NonFiniteInput`].
pub fn crease_force_g_matrix(
    crease_tangent: &Vector3<f64>,
    transverse_a: &Vector3<f64>,
    transverse_b: &Vector3<f64>,
    moment: f64,
) -> Result<[Vector3<f64>; 3], TsdaError> {
    let gi = g_matrix(crease_tangent, transverse_a)?;
    let gj = g_matrix(crease_tangent, transverse_b)?;
    let mt = moment * crease_tangent.normalize();
    let qi = gi.transpose() * mt;
    let qj = -(gj.transpose() * mt);
    Ok([
        qi.fixed_rows::<3>(0) + qj.fixed_rows::<3>(0),
        qi.fixed_rows::<3>(3).into_owned(),
        qj.fixed_rows::<3>(3).into_owned(),
    ])
}

/// One end of a general TSDA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TsdaEnd {
    /// Ground with a fixed triad (a proper rotation matrix, columns = body axes).
    Ground(Matrix3<f64>),
    /// A plate node with gradients `(r_x, r_y)` and their rates.
    Node {
        /// `(r_x, r_y)`.
        coordinates: [Vector3<f64>; 2],
        /// `(ṙ_x, ṙ_y)`.
        velocities: [Vector3<f64>; 2],
    },
}

impl TsdaEnd {
    /// A node at rest.
    pub fn node(r_x: Vector3<f64>, r_y: Vector3<f64>) -> Self {
        TsdaEnd::Node { coordinates: [r_x, r_y], velocities: [Vector3::zeros(); 2] }
    }
}

/// Signed revolute angle and its exact gradient on `[[i.r_x, i.r_y], [j.r_x, j.r_y]]`
/// (zero blocks for a ground end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevoluteAngle {
    /// `θ = 2 atan2(q_v·ĥ, q_w)` of `A^{ij}`.
    pub angle: f64,
    /// `∂θ/∂e`, `[[i.r_x, i.r_y], [j.r_x, j.r_y]]`.
    pub gradient: [[Vector3<f64>; 2]; 2],
}

/// Response of a revolute-type general TSDA. Blocks are ordered
/// `(i.r_x, i.r_y, j.r_x, j.r_y)`; blocks of a ground end are zero.
/// Energy signs as in [`crate::crease::CreaseResponse`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevoluteTsdaResponse {
    /// Signed revolute angle `θ`.
    pub angle: f64,
    /// `ψ = wrap(θ − θ₀)`.
    pub angle_deviation: f64,
    /// `θ̇ = ∂θ/∂e·ė`.
    pub rate: f64,
    /// Moment law value at `(ψ, θ̇, t)`.
    pub moment: MomentValue,
    /// `∂θ/∂e`.
    pub gradient: [[Vector3<f64>; 2]; 2],
    /// `Q = −M ∂θ/∂e`.
    pub force: [[Vector3<f64>; 2]; 2],
    /// `K = −∂Q/∂e` by central differences of the analytic force (see [`RevoluteTsda::evaluate`]).
    pub stiffness: [[Matrix3<f64>; 4]; 4],
    /// `C = −∂Q/∂ė = c_eff ∇θ∇θᵀ` (analytic).
    pub damping: [[Matrix3<f64>; 4]; 4],
    /// Stored energy if the law knows it.
    pub potential: Option<f64>,
    /// Damper power `M_d θ̇`.
    pub dissipated_power: f64,
    /// Actuator power delivered to the structure, `−M_t θ̇`.
    pub actuator_power: f64,
}

/// Per-node blocks `[[i.r_x, i.r_y], [j.r_x, j.r_y]]` of a revolute TSDA's force or gradient.
pub type NodeBlocks = [[Vector3<f64>; 2]; 2];

/// A revolute-type general TSDA (seed Eqs. 10–13): moment law acting on the signed
/// rotation of end `j` relative to end `i` about `axis` (fixed in the triad of end `i`,
/// local components). `Q = −M ∂θ/∂e`.
#[derive(Debug, Clone, PartialEq)]
pub struct RevoluteTsda<L: MomentLaw = LinearSpringDamper> {
    /// Moment law `M(ψ, θ̇, t)`.
    pub law: L,
    /// Revolute axis in the local frame of end `i` (need not be unit).
    pub axis: Vector3<f64>,
    /// Rest angle `θ₀`.
    pub rest_angle: f64,
}

/// Internal result of one force evaluation.
struct ForceEval {
    ra: RevoluteAngle,
    psi: f64,
    rate: f64,
    mv: MomentValue,
    f: [Vector3<f64>; 4],
}

struct EndGeom {
    triad: Matrix3<f64>,
    sx: Matrix3<f64>,
    sy: Matrix3<f64>,
    moving: bool,
}

fn end_geom(end: &TsdaEnd, coords: Option<&[Vector3<f64>; 2]>) -> Result<EndGeom, TsdaError> {
    match end {
        TsdaEnd::Ground(a) => {
            if !a.iter().all(|x| x.is_finite()) {
                return Err(TsdaError::NonFiniteInput);
            }
            Ok(EndGeom { triad: *a, sx: Matrix3::zeros(), sy: Matrix3::zeros(), moving: false })
        }
        TsdaEnd::Node { coordinates, .. } => {
            let c = coords.unwrap_or(coordinates);
            let s = node_triad_spin(&c[0], &c[1])?;
            Ok(EndGeom { triad: s.triad, sx: s.d_spin_d_r_x, sy: s.d_spin_d_r_y, moving: true })
        }
    }
}

fn velocities(end: &TsdaEnd) -> [Vector3<f64>; 2] {
    match end {
        TsdaEnd::Ground(_) => [Vector3::zeros(); 2],
        TsdaEnd::Node { velocities, .. } => *velocities,
    }
}

impl<L: MomentLaw> RevoluteTsda<L> {
    /// Connector with the given law, axis (local to end `i`) and rest angle.
    pub fn new(law: L, axis: Vector3<f64>, rest_angle: f64) -> Self {
        Self { law, axis, rest_angle }
    }

    /// Connector whose rest angle is the angle of the reference ends (`θ₀ = θ(e_o)`).
    ///
    /// # Errors
    /// As [`RevoluteTsda::angle`].
    pub fn from_reference(law: L, axis: Vector3<f64>, end_i: &TsdaEnd, end_j: &TsdaEnd) -> Result<Self, TsdaError> {
        let mut s = Self::new(law, axis, 0.0);
        s.rest_angle = s.angle(end_i, end_j)?.angle;
        Ok(s)
    }

    fn angle_at(
        &self,
        end_i: &TsdaEnd,
        ci: Option<&[Vector3<f64>; 2]>,
        end_j: &TsdaEnd,
        cj: Option<&[Vector3<f64>; 2]>,
    ) -> Result<RevoluteAngle, TsdaError> {
        let h = unit_axis(&self.axis)?;
        let gi = end_geom(end_i, ci)?;
        let gj = end_geom(end_j, cj)?;
        let q = rotation_quaternion(&relative_rotation(&gi.triad, &gj.triad))?;
        let v = q.imag();
        let w = q.w;
        let a = v.dot(&h);
        let den = a * a + w * w;
        if den <= 1e-24 {
            return Err(TsdaError::RevoluteAngleUndefined);
        }
        let angle = 2.0 * a.atan2(w);
        // δA^{ij} = [φ]× A^{ij} with φ = A^{iT}(δπ_j − δπ_i); δq = ½(0,φ)⊗q, so
        // δθ = b·φ, b = (w(wĥ + q_v×ĥ) + a q_v)/(a² + w²); globally b_g = A^i b.
        let b = (w * (w * h + v.cross(&h)) + a * v) / den;
        let bg = gi.triad * b;
        let mut gradient = [[Vector3::zeros(); 2]; 2];
        if gi.moving {
            gradient[0] = [-(gi.sx.transpose() * bg), -(gi.sy.transpose() * bg)];
        }
        if gj.moving {
            gradient[1] = [gj.sx.transpose() * bg, gj.sy.transpose() * bg];
        }
        Ok(RevoluteAngle { angle, gradient })
    }

    /// Signed revolute angle of end `j` relative to end `i` about the axis, and its
    /// exact gradient (chain rule through the quaternion of the Gram–Schmidt triads).
    ///
    /// # Errors
    /// [`TsdaError::DegenerateTriad`], [`TsdaError::ZeroAxis`],
    /// [`TsdaError::RevoluteAngleUndefined`], [`TsdaError::NonFiniteInput`].
    pub fn angle(&self, end_i: &TsdaEnd, end_j: &TsdaEnd) -> Result<RevoluteAngle, TsdaError> {
        self.angle_at(end_i, None, end_j, None)
    }

    /// The conservative part: spring energy `V(ψ)` and `Q_c = −M_e(ψ) ∂θ/∂e` (blocks as in
    /// [`RevoluteTsdaResponse::force`]), or `None` if the law has no potential.
    ///
    /// # Errors
    /// As [`RevoluteTsda::angle`].
    pub fn conservative_force(
        &self,
        end_i: &TsdaEnd,
        end_j: &TsdaEnd,
    ) -> Result<Option<ConservativeForce<NodeBlocks>>, TsdaError> {
        let ra = self.angle(end_i, end_j)?;
        let psi = wrap_angle(ra.angle - self.rest_angle);
        let (Some(v), Some(m)) = (self.law.potential(psi), self.law.elastic_moment(psi)) else {
            return Ok(None);
        };
        Ok(Some(ConservativeForce { potential: v, force: ra.gradient.map(|b| b.map(|x| -m * x)) }))
    }

    fn force_at(
        &self,
        end_i: &TsdaEnd,
        ci: Option<&[Vector3<f64>; 2]>,
        end_j: &TsdaEnd,
        cj: Option<&[Vector3<f64>; 2]>,
        time: f64,
    ) -> Result<ForceEval, TsdaError> {
        let ra = self.angle_at(end_i, ci, end_j, cj)?;
        let vi = velocities(end_i);
        let vj = velocities(end_j);
        let g = &ra.gradient;
        let rate = g[0][0].dot(&vi[0]) + g[0][1].dot(&vi[1]) + g[1][0].dot(&vj[0]) + g[1][1].dot(&vj[1]);
        let psi = wrap_angle(ra.angle - self.rest_angle);
        let mv = self.law.evaluate(psi, rate, time);
        let m = mv.moment;
        let f = [-m * g[0][0], -m * g[0][1], -m * g[1][0], -m * g[1][1]];
        Ok(ForceEval { ra, psi, rate, mv, f })
    }

    /// Force `Q = −M ∂θ/∂e`, tangents and energy terms.
    ///
    /// `K` is computed **by central differences of the analytic force** (which is exact):
    /// each of the ≤ 12 node coordinates is perturbed by `±TANGENT_FD_STEP·max(|r_x|,|r_y|)`
    /// of its node, velocities and time held fixed (≤ 24 force evaluations, truncation
    /// error ~1e-10 relative). `C = c_eff ∇θ∇θᵀ` is analytic.
    ///
    /// # Errors
    /// As [`RevoluteTsda::angle`] (also if a perturbed configuration is degenerate).
    pub fn evaluate(&self, end_i: &TsdaEnd, end_j: &TsdaEnd, time: f64) -> Result<RevoluteTsdaResponse, TsdaError> {
        let ForceEval { ra, psi, rate, mv, f } = self.force_at(end_i, None, end_j, None, time)?;
        let g = ra.gradient;
        let gl = [g[0][0], g[0][1], g[1][0], g[1][1]];
        let c = mv.d_moment_d_rate;
        let damping: [[Matrix3<f64>; 4]; 4] =
            std::array::from_fn(|a| std::array::from_fn(|b| c * gl[a] * gl[b].transpose()));
        let mut stiffness = [[Matrix3::zeros(); 4]; 4];
        for (e, end) in [end_i, end_j].into_iter().enumerate() {
            let TsdaEnd::Node { coordinates, .. } = end else {
                continue;
            };
            let step = TANGENT_FD_STEP * coordinates[0].norm().max(coordinates[1].norm());
            for s in 0..2 {
                for comp in 0..3 {
                    let mut cp = *coordinates;
                    let mut cm = *coordinates;
                    cp[s][comp] += step;
                    cm[s][comp] -= step;
                    let (fp, fm) = if e == 0 {
                        (
                            self.force_at(end_i, Some(&cp), end_j, None, time)?.f,
                            self.force_at(end_i, Some(&cm), end_j, None, time)?.f,
                        )
                    } else {
                        (
                            self.force_at(end_i, None, end_j, Some(&cp), time)?.f,
                            self.force_at(end_i, None, end_j, Some(&cm), time)?.f,
                        )
                    };
                    let col = 2 * e + s;
                    for row in 0..4 {
                        let d = -(fp[row] - fm[row]) / (2.0 * step);
                        stiffness[row][col].set_column(comp, &d);
                    }
                }
            }
        }
        Ok(RevoluteTsdaResponse {
            angle: ra.angle,
            angle_deviation: psi,
            rate,
            moment: mv,
            gradient: g,
            force: [[f[0], f[1]], [f[2], f[3]]],
            stiffness,
            damping,
            potential: self.law.potential(psi),
            dissipated_power: self.law.dissipated_power(psi, rate, time),
            actuator_power: -self.law.actuator_moment(time) * rate,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fold_angle::fold_angle_gradient;
    use crate::test_util::{max_abs, random_crease, rot, Rng};
    use approx::assert_abs_diff_eq;
    use std::f64::consts::PI;

    fn random_node(rng: &mut Rng) -> [Vector3<f64>; 2] {
        loop {
            let rx = rng.vec3() * rng.range(0.5, 2.0);
            let ry = rng.vec3() * rng.range(0.5, 2.0);
            if rx.norm() > 0.3 && ry.norm() > 0.3 && rx.cross(&ry).norm() > 0.4 * rx.norm() * ry.norm() {
                return [rx, ry];
            }
        }
    }

    fn split6(v: &SMatrix<f64, 6, 1>) -> (Vector3<f64>, Vector3<f64>) {
        (v.fixed_rows::<3>(0).into_owned(), v.fixed_rows::<3>(3).into_owned())
    }

    /// Design note T17: t̂·(G^j δe^j − G^i δe^i) = ∇θ·δe, and −M∇θ = G-matrix form.
    #[test]
    fn g_matrix_identity_and_force_oracle() {
        let mut rng = Rng::new(31);
        for _ in 0..20 {
            let [rx, ya, yb] = random_crease(&mut rng);
            let g = fold_angle_gradient(&rx, &ya, &yb).unwrap();
            let gi = g_matrix(&rx, &ya).unwrap();
            let gj = g_matrix(&rx, &yb).unwrap();
            let t = rx.normalize();
            let d = [rng.vec3(), rng.vec3(), rng.vec3()];
            let mut dei = SMatrix::<f64, 6, 1>::zeros();
            dei.fixed_rows_mut::<3>(0).copy_from(&d[0]);
            dei.fixed_rows_mut::<3>(3).copy_from(&d[1]);
            let mut dej = dei;
            dej.fixed_rows_mut::<3>(3).copy_from(&d[2]);
            let lhs = t.dot(&(gj * dej - gi * dei));
            let rhs = g.directional(&d);
            let scale = max_abs(&g.gradient) * max_abs(&d);
            assert!((lhs - rhs).abs() <= 1e-10 * scale, "{lhs} vs {rhs}");

            let m = rng.range(-2.0, 2.0);
            let qg = crease_force_g_matrix(&rx, &ya, &yb, m).unwrap();
            for (qk, gk) in qg.iter().zip(&g.gradient) {
                let diff = (qk + m * gk).amax();
                assert!(diff <= 1e-12 * (1.0 + m.abs() * max_abs(&g.gradient)));
            }
            // the seed's printed sign Q^i = −G^{iT}(M h) gives +M∇θ: anti-restoring.
            let (qix, qiy) = split6(&(-(gi.transpose() * (m * t))));
            assert!((qiy - m * g.gradient[1]).amax() <= 1e-12 * (1.0 + m.abs()));
            let _ = qix;
        }
    }

    /// G is exact for rigid rotations: G·(ω×r_x, ω×r_y) = ω.
    #[test]
    fn g_matrix_rigid_spin() {
        let mut rng = Rng::new(37);
        for _ in 0..10 {
            let [rx, ry] = random_node(&mut rng);
            let w = rng.vec3();
            let g = g_matrix(&rx, &ry).unwrap();
            let mut de = SMatrix::<f64, 6, 1>::zeros();
            de.fixed_rows_mut::<3>(0).copy_from(&w.cross(&rx));
            de.fixed_rows_mut::<3>(3).copy_from(&w.cross(&ry));
            assert!((g * de - w).amax() <= 1e-13);
        }
    }

    /// Exact triad spin: δA = [S δe]× A to first order (central FD).
    #[test]
    fn triad_spin_vs_fd() {
        let mut rng = Rng::new(41);
        let h = 1e-6;
        for _ in 0..20 {
            let [rx, ry] = random_node(&mut rng);
            let (dx, dy) = (rng.vec3(), rng.vec3());
            let s = node_triad_spin(&rx, &ry).unwrap();
            let ap = node_triad(&(rx + h * dx), &(ry + h * dy)).unwrap();
            let am = node_triad(&(rx - h * dx), &(ry - h * dy)).unwrap();
            let da = (ap - am) / (2.0 * h);
            let spin = s.d_spin_d_r_x * dx + s.d_spin_d_r_y * dy;
            assert!((da - skew(&spin) * s.triad).amax() <= 1e-7 * (1.0 + spin.norm()));
            // orthonormal, right-handed
            assert!((s.triad.transpose() * s.triad - Matrix3::identity()).amax() <= 1e-14);
            assert_abs_diff_eq!(s.triad.determinant(), 1.0, epsilon = 1e-14);
        }
    }

    #[test]
    fn quaternion_extraction_near_zero_and_pi() {
        let mut rng = Rng::new(43);
        let angles = [0.0, 1e-14, 1e-10, 1e-7, 1e-3, 0.7, PI / 2.0, 2.5, PI - 1e-3, PI - 1e-7, PI - 1e-10, PI];
        for _ in 0..10 {
            let axis = rng.vec3().normalize();
            for &ang in &angles {
                let r = rot(&axis, ang);
                let q = rotation_quaternion(&r).unwrap();
                assert!(q.w >= 0.0);
                // the rotation is reproduced
                assert!((q.to_rotation_matrix().into_inner() - r).amax() <= 1e-14);
                // agrees with the known quaternion (up to the sign fixed by q_w ≥ 0)
                let known = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), ang);
                let d = (q.coords - known.coords).amax().min((q.coords + known.coords).amax());
                assert!(d <= 1e-14, "angle {ang}: quaternion mismatch {d}");
                // rotation vector: exact angle·axis below π, ±π·axis at π
                let rv = rotation_vector(&q);
                if ang < PI - 1e-9 {
                    let err = (rv - ang * axis).amax();
                    let tol = if ang < 1.0 { 1e-15 + 1e-12 * ang } else { 1e-12 };
                    assert!(err <= tol, "angle {ang}: rotation vector error {err}");
                } else {
                    assert_abs_diff_eq!(rv.norm(), ang, epsilon = 1e-9);
                    assert_abs_diff_eq!(rv.normalize().dot(&axis).abs(), 1.0, epsilon = 1e-12);
                }
            }
        }
        // series branch and atan branch agree at the switch-over
        for s in [0.999e-6, 1.001e-6] {
            let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 2.0 * s);
            assert_abs_diff_eq!(rotation_vector(&q).z, 2.0 * s, epsilon = 1e-20);
        }
        assert_eq!(rotation_vector(&UnitQuaternion::identity()), Vector3::zeros());
        let nan = Matrix3::from_element(f64::NAN);
        assert_eq!(rotation_quaternion(&nan), Err(TsdaError::NonFiniteInput));
    }

    fn rotated_end(node: &[Vector3<f64>; 2], r: &Matrix3<f64>) -> TsdaEnd {
        // same triad as r·node, but stretched and sheared in-plane
        TsdaEnd::node(1.4 * r * node[0], r * (0.8 * node[1] + 0.3 * node[0]))
    }

    #[test]
    fn signed_revolute_angle_node_node_and_ground() {
        let mut rng = Rng::new(47);
        let law = LinearSpringDamper::new(1.0, 0.0);
        for _ in 0..5 {
            let node = random_node(&mut rng);
            let ai = node_triad(&node[0], &node[1]).unwrap();
            let h_loc = rng.vec3().normalize();
            let tsda = RevoluteTsda::new(law.clone(), 3.0 * h_loc, 0.0);
            for deg in [-170.0, -90.0, -10.0, -1e-6, 0.0, 1e-6, 10.0, 90.0, 170.0] {
                let phi = f64::to_radians(deg);
                let r = rot(&(ai * h_loc), phi);
                let ei = TsdaEnd::node(node[0], node[1]);
                let ej = rotated_end(&node, &r);
                let th = tsda.angle(&ei, &ej).unwrap().angle;
                assert_abs_diff_eq!(th, phi, epsilon = 1e-12);
                // ground at the node's reference triad
                let th_g = tsda.angle(&TsdaEnd::Ground(ai), &ej).unwrap().angle;
                assert_abs_diff_eq!(th_g, phi, epsilon = 1e-12);
                // swapping ends reverses the sign (axis is fixed in both frames for a pure revolute)
                let th_s = tsda.angle(&ej, &ei).unwrap().angle;
                assert_abs_diff_eq!(th_s, -phi, epsilon = 1e-12);
            }
        }
    }

    fn random_pair(rng: &mut Rng) -> (TsdaEnd, TsdaEnd) {
        let a = random_node(rng);
        let b = random_node(rng);
        (
            TsdaEnd::Node { coordinates: a, velocities: [rng.vec3(), rng.vec3()] },
            TsdaEnd::Node { coordinates: b, velocities: [rng.vec3(), rng.vec3()] },
        )
    }

    fn coords(e: &TsdaEnd) -> [Vector3<f64>; 2] {
        match e {
            TsdaEnd::Node { coordinates, .. } => *coordinates,
            TsdaEnd::Ground(_) => unreachable!(),
        }
    }

    fn with_coords(e: &TsdaEnd, c: [Vector3<f64>; 2]) -> TsdaEnd {
        match e {
            TsdaEnd::Node { velocities, .. } => TsdaEnd::Node { coordinates: c, velocities: *velocities },
            g => *g,
        }
    }

    #[test]
    fn revolute_conservative_force_is_the_spring_part() {
        // With damper and actuator: Q_c equals the force of the bare spring at rest velocities
        // (whose gradient is FD-checked below), and V is the law's ½kψ².
        let mut rng = Rng::new(57);
        let mut tested = 0;
        while tested < 10 {
            let (ei, ej) = random_pair(&mut rng);
            let axis = rng.vec3();
            let full = LinearSpringDamper::new(0.8, 0.2).with_actuator(crate::moment::Actuation::Constant(0.3));
            let probe = RevoluteTsda::new(LinearSpringDamper::new(0.8, 0.0), axis, 0.0);
            let Ok(ra) = probe.angle(&ei, &ej) else { continue };
            if ra.angle.abs() > 2.8 {
                continue;
            }
            tested += 1;
            let rest = ra.angle - 0.4;
            let ConservativeForce { potential: v, force: qc } =
                RevoluteTsda::new(full, axis, rest).conservative_force(&ei, &ej).unwrap().unwrap();
            let at_rest = |e: &TsdaEnd| TsdaEnd::Node { coordinates: coords(e), velocities: [Vector3::zeros(); 2] };
            let spring = RevoluteTsda::new(LinearSpringDamper::new(0.8, 0.0), axis, rest);
            let r = spring.evaluate(&at_rest(&ei), &at_rest(&ej), 0.0).unwrap();
            approx::assert_relative_eq!(v, 0.5 * 0.8 * r.angle_deviation.powi(2), max_relative = 1e-14);
            for a in 0..2 {
                for b in 0..2 {
                    approx::assert_abs_diff_eq!((qc[a][b] - r.force[a][b]).amax(), 0.0, epsilon = 1e-14);
                }
            }
        }
    }

    #[test]
    fn revolute_gradient_vs_fd_and_tangents() {
        let mut rng = Rng::new(53);
        let h = 1e-6;
        let mut tested = 0;
        while tested < 20 {
            let (ei, ej) = random_pair(&mut rng);
            let axis = rng.vec3();
            let law = LinearSpringDamper::new(0.8, 0.2);
            let tsda = RevoluteTsda::new(law, axis, 0.0);
            let Ok(ra) = tsda.angle(&ei, &ej) else { continue };
            if ra.angle.abs() > 2.8 {
                continue; // stay away from the ±π branch of 2·atan2
            }
            let tsda = RevoluteTsda::new(tsda.law.clone(), axis, ra.angle - 0.3);
            tested += 1;
            let gmax = ra.gradient.iter().flatten().map(|v| v.amax()).fold(0.0, f64::max);
            let r = tsda.evaluate(&ei, &ej, 0.0).unwrap();
            let kmax = r.stiffness.iter().flatten().map(|m| m.amax()).fold(0.0, f64::max);
            let fl = |e_i: &TsdaEnd, e_j: &TsdaEnd| {
                let f = tsda.evaluate(e_i, e_j, 0.0).unwrap().force;
                [f[0][0], f[0][1], f[1][0], f[1][1]]
            };
            for end in 0..2 {
                for s in 0..2 {
                    for c in 0..3 {
                        let base = if end == 0 { coords(&ei) } else { coords(&ej) };
                        let mut cp = base;
                        let mut cm = base;
                        cp[s][c] += h;
                        cm[s][c] -= h;
                        let (pi_, pj, mi, mj) = if end == 0 {
                            (with_coords(&ei, cp), ej, with_coords(&ei, cm), ej)
                        } else {
                            (ei, with_coords(&ej, cp), ei, with_coords(&ej, cm))
                        };
                        let tp = tsda.angle(&pi_, &pj).unwrap().angle;
                        let tm = tsda.angle(&mi, &mj).unwrap().angle;
                        let fd = (tp - tm) / (2.0 * h);
                        let an = ra.gradient[end][s][c];
                        assert!((fd - an).abs() <= 1e-6 * gmax, "grad FD {fd} vs {an}");
                        // independent FD of the force with another step checks K's layout
                        let (fp, fm) = (fl(&pi_, &pj), fl(&mi, &mj));
                        for row in 0..4 {
                            let kfd = -(fp[row] - fm[row]) / (2.0 * h);
                            let err = (kfd - r.stiffness[row][2 * end + s].column(c)).amax();
                            assert!(err <= 1e-6 * kmax, "K FD error {err}");
                        }
                    }
                }
            }
            // C = c ∇θ∇θᵀ, and the rate is ∇θ·ė
            let gl = [ra.gradient[0][0], ra.gradient[0][1], ra.gradient[1][0], ra.gradient[1][1]];
            for a in 0..4 {
                for b in 0..4 {
                    assert!((r.damping[a][b] - 0.2 * gl[a] * gl[b].transpose()).amax() <= 1e-15);
                }
            }
            let vi = velocities(&ei);
            let vj = velocities(&ej);
            let tp = tsda
                .angle(
                    &with_coords(&ei, [coords(&ei)[0] + h * vi[0], coords(&ei)[1] + h * vi[1]]),
                    &with_coords(&ej, [coords(&ej)[0] + h * vj[0], coords(&ej)[1] + h * vj[1]]),
                )
                .unwrap()
                .angle;
            let tm = tsda
                .angle(
                    &with_coords(&ei, [coords(&ei)[0] - h * vi[0], coords(&ei)[1] - h * vi[1]]),
                    &with_coords(&ej, [coords(&ej)[0] - h * vj[0], coords(&ej)[1] - h * vj[1]]),
                )
                .unwrap()
                .angle;
            assert!((r.rate - (tp - tm) / (2.0 * h)).abs() <= 1e-6 * (1.0 + r.rate.abs()));
            assert_abs_diff_eq!(r.dissipated_power, 0.2 * r.rate * r.rate, epsilon = 1e-14);
        }
    }

    /// Frames (r_x, y_a), (r_x, y_b) about local e1: the revolute angle is the crease fold angle,
    /// and the gradients agree (r_x parts summed).
    #[test]
    fn revolute_reduces_to_crease_angle() {
        let mut rng = Rng::new(59);
        let tsda = RevoluteTsda::new(LinearSpringDamper::new(1.0, 0.0), Vector3::x(), 0.0);
        for _ in 0..20 {
            let [rx, ya, yb] = random_crease(&mut rng);
            let g = fold_angle_gradient(&rx, &ya, &yb).unwrap();
            let ra = tsda.angle(&TsdaEnd::node(rx, ya), &TsdaEnd::node(rx, yb)).unwrap();
            assert_abs_diff_eq!(ra.angle, g.angle, epsilon = 1e-12);
            let s = max_abs(&g.gradient);
            assert!((ra.gradient[0][0] + ra.gradient[1][0] - g.gradient[0]).amax() <= 1e-10 * s);
            assert!((ra.gradient[0][1] - g.gradient[1]).amax() <= 1e-10 * s);
            assert!((ra.gradient[1][1] - g.gradient[2]).amax() <= 1e-10 * s);
        }
    }

    #[test]
    fn revolute_restoring_direction() {
        let mut rng = Rng::new(61);
        for i in 0..20 {
            let node = random_node(&mut rng);
            let ai = node_triad(&node[0], &node[1]).unwrap();
            let h_loc = rng.vec3().normalize();
            let r = rot(&(ai * h_loc), rng.range(-2.0, 2.0));
            let ej = rotated_end(&node, &r);
            let ground = TsdaEnd::Ground(ai);
            let ei = TsdaEnd::node(node[0], node[1]);
            let (a, b) = if i % 2 == 0 { (ei, ej) } else { (ground, ej) };
            let off = if i % 4 < 2 { 0.3 } else { -0.3 };
            let th = RevoluteTsda::new(LinearSpringDamper::new(1.0, 0.0), h_loc, 0.0).angle(&a, &b).unwrap().angle;
            let tsda = RevoluteTsda::new(LinearSpringDamper::new(1.0, 0.0), h_loc, th - off);
            let f = tsda.evaluate(&a, &b, 0.0).unwrap();
            let eps = 1e-4;
            let step = |e: &TsdaEnd, q: &[Vector3<f64>; 2]| match e {
                TsdaEnd::Node { coordinates, .. } => {
                    TsdaEnd::node(coordinates[0] + eps * q[0], coordinates[1] + eps * q[1])
                }
                g => *g,
            };
            let th2 = tsda.angle(&step(&a, &f.force[0]), &step(&b, &f.force[1])).unwrap().angle;
            assert!((th2 - tsda.rest_angle).abs() < off.abs(), "not restoring");
            if matches!(a, TsdaEnd::Ground(_)) {
                assert_eq!(f.force[0], [Vector3::zeros(); 2]);
            }
        }
    }

    #[test]
    fn general_errors() {
        let x = Vector3::x();
        assert_eq!(node_triad(&x, &(2.0 * x)), Err(TsdaError::DegenerateTriad));
        assert_eq!(node_triad(&Vector3::zeros(), &x), Err(TsdaError::DegenerateTriad));
        assert_eq!(g_matrix(&x, &x), Err(TsdaError::DegenerateTriad));
        let q = rotation_quaternion(&rot(&Vector3::y(), PI)).unwrap();
        assert_eq!(revolute_angle(&q, &x), Err(TsdaError::RevoluteAngleUndefined));
        assert_eq!(revolute_angle(&q, &Vector3::zeros()), Err(TsdaError::ZeroAxis));
        assert_abs_diff_eq!(revolute_angle(&q, &Vector3::y()).unwrap().abs(), PI, epsilon = 1e-15);
        let tsda = RevoluteTsda::new(LinearSpringDamper::new(1.0, 0.0), x, 0.0);
        let ei = TsdaEnd::node(x, Vector3::y());
        let ej = TsdaEnd::node(-x, Vector3::y()); // half-turn about y
        assert_eq!(tsda.angle(&ei, &ej), Err(TsdaError::RevoluteAngleUndefined));
        assert_eq!(tsda.evaluate(&ei, &TsdaEnd::node(x, x), 0.0), Err(TsdaError::DegenerateTriad));
        let rt = RevoluteTsda::from_reference(LinearSpringDamper::new(1.0, 0.0), x, &ei, &ei).unwrap();
        assert_eq!(rt.rest_angle, 0.0);
    }
}
