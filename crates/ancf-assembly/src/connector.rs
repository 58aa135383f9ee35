//! Connectors: anything that adds a generalized force on a few unknowns (TSDAs, applied moments,
//! a user's own spring or contact law).
//!
//! A connector is shaped like an element: it names the unknowns it touches ([`SlotRef`]s, with
//! coefficients) and, from the gathered local coordinates and velocities, returns the generalized
//! force `Q` and, on request, the tangents `K = −∂Q/∂e` and `C = −∂Q/∂ė` as dense row-major
//! `(3n)×(3n)` matrices into caller-owned buffers.

use crate::dof::SlotRef;
use ancf_element::Vec3;
use tsda::{CreaseState, CreaseTsda, LinearSpringDamper, MomentLaw, TsdaEnergy, TsdaError};

/// Output buffers handed to [`Connector::evaluate`]; all are overwritten.
pub struct ConnectorOutput<'a> {
    /// Generalized force `Q` on each local slot.
    pub force: &'a mut [Vec3],
    /// `K = −∂Q/∂e`, `(3n)²` row-major, when requested.
    pub stiffness: Option<&'a mut [f64]>,
    /// `C = −∂Q/∂ė`, `(3n)²` row-major, when requested.
    pub damping: Option<&'a mut [f64]>,
}

/// Energy bookkeeping of a connector at one instant (for the energy balance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConnectorEnergy {
    /// Stored potential energy (0 if the law has none).
    pub potential: f64,
    /// Power dissipated (≥ 0 for a passive damper).
    pub dissipated_power: f64,
    /// Power delivered to the structure by actuators or applied loads that have no potential.
    pub actuator_power: f64,
}

impl From<TsdaEnergy> for ConnectorEnergy {
    /// A TSDA's terms; a law without a potential stores 0.
    fn from(e: TsdaEnergy) -> Self {
        ConnectorEnergy {
            potential: e.potential.unwrap_or(0.0),
            dissipated_power: e.dissipated_power,
            actuator_power: e.actuator_power,
        }
    }
}

/// What [`Connector::evaluate`] returns: the energy terms of the state, or why it has none.
pub type ConnectorResult = Result<ConnectorEnergy, ConnectorError>;

/// Error of a connector evaluation (e.g. an undefined fold angle).
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("{0}")]
pub struct ConnectorError(pub String);

impl From<TsdaError> for ConnectorError {
    fn from(e: TsdaError) -> Self {
        ConnectorError(e.to_string())
    }
}

/// A force contribution on a few unknowns.
///
/// # Example: a linear spring pulling one node towards a fixed point
/// ```
/// use ancf_assembly::{Connector, ConnectorEnergy, ConnectorError, ConnectorOutput, ConnectorResult, SlotRef};
/// use ancf_element::Vec3;
/// struct Tether { slots: [SlotRef; 1], anchor: Vec3, stiffness: f64 }
/// impl Connector for Tether {
///     fn slots(&self) -> &[SlotRef] { &self.slots }
///     fn evaluate(&self, e: &[Vec3], _v: &[Vec3], _t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
///         let d = e[0] - self.anchor;
///         out.force[0] = -self.stiffness * d;
///         if let Some(k) = out.stiffness {
///             k.fill(0.0);
///             for i in 0..3 { k[4 * i] = self.stiffness; }
///         }
///         if let Some(c) = out.damping { c.fill(0.0); }
///         Ok(ConnectorEnergy { potential: 0.5 * self.stiffness * d.norm_squared(), ..Default::default() })
///     }
///     // Optional: lets energy-conserving integration use the model.
///     fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
///         let d = e[0] - self.anchor;
///         force[0] = -self.stiffness * d;
///         Ok(Some(0.5 * self.stiffness * d.norm_squared()))
///     }
/// }
/// let tether = Tether { slots: [SlotRef::plain(0)], anchor: Vec3::zeros(), stiffness: 2.0 };
/// let mut f = [Vec3::zeros()];
/// let out = ConnectorOutput { force: &mut f, stiffness: None, damping: None };
/// tether.evaluate(&[Vec3::new(1.0, 0.0, 0.0)], &[Vec3::zeros()], 0.0, out).unwrap();
/// assert_eq!(f[0].x, -2.0);
/// ```
pub trait Connector: Send + Sync {
    /// The unknowns it touches: local slot `i` is `coeff_i · q[gvec_i]`.
    fn slots(&self) -> &[SlotRef];

    /// Generalized force and (optionally) tangents at local coordinates `e`, velocities `v`, time `t`.
    fn evaluate(&self, e: &[Vec3], v: &[Vec3], t: f64, out: ConnectorOutput<'_>) -> ConnectorResult;

    /// The fold angle this connector measures, if it is a crease connector.
    fn fold_angle(&self, _e: &[Vec3]) -> Option<f64> {
        None
    }

    /// Called with the local coordinates of every accepted state (end of an accepted step or
    /// load level, [`System::accept_state`](crate::System::accept_state)): a connector with
    /// memory updates it here — a crease its turn count. Default: nothing.
    fn accept(&self, _e: &[Vec3]) {}

    /// The smallest contact gap this connector measures at `e` (m; negative: penetration), if it
    /// is a contact connector with surfaces near each other. Default: `None`.
    fn contact_gap(&self, _e: &[Vec3]) -> Option<f64> {
        None
    }

    /// The conservative part of the force: writes `Q_c = −∂V/∂e` into `force` and returns the
    /// potential `V(e)` (dampers, actuators and time-dependent loads left out; a connector with
    /// none of its own returns `Some(0.0)` and zero force). Energy-conserving integration needs it
    /// of every connector; the default `Ok(None)` ("not known") makes such a run refuse the model.
    fn conservative(&self, _e: &[Vec3], _force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        Ok(None)
    }
}

/// Crease TSDA at one crease node (seed Eqs. 10, 15–17 with the signed fold angle of the `tsda`
/// crate): local slots `(crease tangent r_x, transverse y_a, transverse y_b)`.
pub struct CreaseConnector<L: MomentLaw = LinearSpringDamper> {
    slots: [SlotRef; 3],
    tsda: CreaseTsda<L>,
    rate_stiffness: bool,
}

impl<L: MomentLaw> CreaseConnector<L> {
    /// A crease connector whose rest angle is the fold angle of the reference coordinates
    /// (`θ₀ = θ(e_o)`, design note §5.8): `reference` are the local reference values of the slots.
    pub fn from_reference(law: L, slots: [SlotRef; 3], reference: [Vec3; 3]) -> Result<Self, TsdaError> {
        let tsda = CreaseTsda::from_reference(law, &reference[0], &reference[1], &reference[2])?;
        Ok(CreaseConnector { slots, tsda, rate_stiffness: true })
    }

    /// Rest angle `θ₀`.
    pub fn rest_angle(&self) -> f64 {
        self.tsda.rest_angle
    }

    /// The moment law.
    pub fn law(&self) -> &L {
        &self.tsda.law
    }
}

fn write_blocks(dst: &mut [f64], blocks: &[[nalgebra::Matrix3<f64>; 3]; 3]) {
    for i in 0..3 {
        for j in 0..3 {
            for c in 0..3 {
                for d in 0..3 {
                    dst[(3 * i + c) * 9 + 3 * j + d] = blocks[i][j][(c, d)];
                }
            }
        }
    }
}

impl<L: MomentLaw> Connector for CreaseConnector<L> {
    fn slots(&self) -> &[SlotRef] {
        &self.slots
    }

    fn evaluate(&self, e: &[Vec3], v: &[Vec3], t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
        let state = CreaseState { coordinates: [e[0], e[1], e[2]], velocities: [v[0], v[1], v[2]] };
        if out.stiffness.is_none() && out.damping.is_none() {
            let r = self.tsda.force(&state, t)?;
            out.force[..3].copy_from_slice(&r.force);
            return Ok(TsdaEnergy::of(&self.tsda.law, r.angle_deviation, r.fold_rate, t).into());
        }
        let r = self.tsda.evaluate_with(&state, t, self.rate_stiffness)?;
        out.force[..3].copy_from_slice(&r.force);
        if let Some(k) = out.stiffness {
            write_blocks(k, &r.stiffness);
        }
        if let Some(c) = out.damping {
            write_blocks(c, &r.damping);
        }
        Ok(r.energy.into())
    }

    /// The fold angle on the branch of the last accepted state: past ±180° it keeps counting
    /// (200°, not −160°); the geometric value itself, bit for bit, while no turn is crossed.
    fn fold_angle(&self, e: &[Vec3]) -> Option<f64> {
        let raw = tsda::fold_angle(&e[0], &e[1], &e[2]).ok()?;
        let psi = self.tsda.deviation(raw);
        Some(if psi == tsda::wrap_angle(raw - self.tsda.rest_angle) { raw } else { self.tsda.rest_angle + psi })
    }

    fn accept(&self, e: &[Vec3]) {
        // A degenerate state cannot be an accepted one; if it were, the last turn count stays.
        let _ = self.tsda.accept(&[e[0], e[1], e[2]]);
    }

    fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        let Some(c) = self.tsda.conservative_force(&[e[0], e[1], e[2]])? else {
            return Ok(None);
        };
        force[..3].copy_from_slice(&c.force);
        Ok(Some(c.potential))
    }
}

/// General revolute-type TSDA (seed Eqs. 10–13) between a node and ground, or between two nodes:
/// the moment law acts on the signed rotation of the second frame relative to the first about an
/// axis fixed in the first (node triads by Gram–Schmidt from `r_x`, `r_y`; relative rotation
/// through a unit quaternion, so θ → 0 is harmless). Local slots: `(r_x, r_y)` of the node for a
/// ground TSDA, `(r_xⁱ, r_yⁱ, r_xʲ, r_yʲ)` between two nodes.
pub struct RevoluteConnector<L: MomentLaw = LinearSpringDamper> {
    slots: Vec<SlotRef>,
    tsda: tsda::RevoluteTsda<L>,
    ground: Option<nalgebra::Matrix3<f64>>,
}

impl<L: MomentLaw> RevoluteConnector<L> {
    /// A TSDA from ground (frame = global axes) to a node, about the global `axis`; the rest angle is
    /// that of the reference gradients `reference = (r_x, r_y)` (zero for a frame aligned with it).
    pub fn to_ground(law: L, axis: Vec3, slots: [SlotRef; 2], reference: [Vec3; 2]) -> Result<Self, TsdaError> {
        let ground = nalgebra::Matrix3::identity();
        let tsda = tsda::RevoluteTsda::from_reference(
            law,
            axis,
            &tsda::TsdaEnd::Ground(ground),
            &tsda::TsdaEnd::node(reference[0], reference[1]),
        )?;
        Ok(RevoluteConnector { slots: slots.to_vec(), tsda, ground: Some(ground) })
    }

    /// A TSDA between two nodes about `axis` fixed in the first node's triad (local components).
    pub fn between_nodes(law: L, axis: Vec3, slots: [SlotRef; 4], reference: [Vec3; 4]) -> Result<Self, TsdaError> {
        let tsda = tsda::RevoluteTsda::from_reference(
            law,
            axis,
            &tsda::TsdaEnd::node(reference[0], reference[1]),
            &tsda::TsdaEnd::node(reference[2], reference[3]),
        )?;
        Ok(RevoluteConnector { slots: slots.to_vec(), tsda, ground: None })
    }

    /// Rest angle `θ₀`.
    pub fn rest_angle(&self) -> f64 {
        self.tsda.rest_angle
    }

    /// The two TSDA ends from the local slots (`velocities(k)`: rates of the node whose `r_x` is slot
    /// `k`), and the response block of local slot 0 (2 for a ground TSDA, whose end `i` is ground).
    fn ends(&self, e: &[Vec3], velocities: impl Fn(usize) -> [Vec3; 2]) -> (tsda::TsdaEnd, tsda::TsdaEnd, usize) {
        let node = |k: usize| tsda::TsdaEnd::Node { coordinates: [e[k], e[k + 1]], velocities: velocities(k) };
        match self.ground {
            Some(g) => (tsda::TsdaEnd::Ground(g), node(0), 1usize),
            None => (node(0), node(2), 0usize),
        }
    }
}

impl<L: MomentLaw> Connector for RevoluteConnector<L> {
    fn slots(&self) -> &[SlotRef] {
        &self.slots
    }

    fn evaluate(&self, e: &[Vec3], v: &[Vec3], t: f64, out: ConnectorOutput<'_>) -> ConnectorResult {
        let (end_i, end_j, first) = self.ends(e, |k| [v[k], v[k + 1]]);
        let r = self.tsda.evaluate(&end_i, &end_j, t)?;
        // Response blocks are (i.r_x, i.r_y, j.r_x, j.r_y); a ground end owns blocks 0, 1.
        let n = self.slots.len();
        let block = |local: usize| local + 2 * first;
        for a in 0..n {
            let b = block(a);
            out.force[a] = r.force[b / 2][b % 2];
        }
        for (dst, src) in [(out.stiffness, &r.stiffness), (out.damping, &r.damping)] {
            let Some(dst) = dst else { continue };
            for a in 0..n {
                for b in 0..n {
                    let m = src[block(a)][block(b)];
                    for c in 0..3 {
                        for d in 0..3 {
                            dst[(3 * a + c) * 3 * n + 3 * b + d] = m[(c, d)];
                        }
                    }
                }
            }
        }
        Ok(r.energy.into())
    }

    fn conservative(&self, e: &[Vec3], force: &mut [Vec3]) -> Result<Option<f64>, ConnectorError> {
        let (end_i, end_j, first) = self.ends(e, |_| [Vec3::zeros(); 2]);
        let Some(c) = self.tsda.conservative_force(&end_i, &end_j)? else {
            return Ok(None);
        };
        for a in 0..self.slots.len() {
            let b = a + 2 * first;
            force[a] = c.force[b / 2][b % 2];
        }
        Ok(Some(c.potential))
    }

    fn fold_angle(&self, _e: &[Vec3]) -> Option<f64> {
        None
    }
}
