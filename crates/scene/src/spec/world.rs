//! `[world]`: the gravitational acceleration, the ground plane (`ground = { point, normal, … }`,
//! assembled only under the effect `ground_contact`) and the self-contact law (`self_contact =
//! { stiffness, … }`, optional, used only under the effect `self_contact`).

use super::cursor::{Cx, V};
use crate::error::Result;
use crate::units::Dimension;
use serde::Deserialize;
use toml::Spanned;

/// `[world]` as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWorld {
    pub gravity: V,
    pub ground: Option<Spanned<RawGround>>,
    pub self_contact: Option<Spanned<RawSelfContact>>,
}

/// `[world] self_contact` as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSelfContact {
    stiffness: V,
    smoothing: V,
    exclusion_radius: V,
}

/// The self-contact law (SI); `None` values take the defaults of `docs/scene-format.md`, resolved
/// from the sheet when the scene is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfContactLawSpec {
    /// Penalty stiffness per area (N/m³); default `E/(10⁴ t)`.
    pub stiffness: Option<f64>,
    /// Smoothing depth of the penalty (m); default 5 % of the thickness.
    pub smoothing: Option<f64>,
    /// Exclusion radius around shared crease nodes (m); default
    /// [`::contact::default_exclusion_radius`] per pair.
    pub exclusion_radius: Option<f64>,
    /// Line of `self_contact` in the scene.
    pub line: usize,
}

/// `[world] ground` as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGround {
    point: V,
    normal: V,
    stiffness: V,
    damping: V,
    smoothing: V,
    friction: V,
    slip_velocity: V,
}

/// The ground plane and its contact law (SI); `None` values take the defaults documented in
/// `docs/scene-format.md`, which depend on the sheet and are resolved when the scene is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundContactSpec {
    /// A point on the plane (m).
    pub point: [f64; 3],
    /// Unit normal, out of the ground.
    pub normal: [f64; 3],
    /// Penalty stiffness per area (N/m³); default `1000 ρ g₀` (the sheet's own weight compresses
    /// it by t/1000), g₀ = 9.81 m/s².
    pub stiffness: Option<f64>,
    /// Damping per area (N·s/m³); default critical for the sheet's areal mass, `2 √(k ρ t)`.
    pub damping: Option<f64>,
    /// Smoothing depth of the penalty (m); default 1 % of the thickness.
    pub smoothing: Option<f64>,
    /// Coulomb friction coefficient μ (default 0).
    pub friction: f64,
    /// Slip velocity of the friction regularisation (m/s, default 1e-4).
    pub slip_velocity: f64,
    /// Line of `ground` in the scene.
    pub line: usize,
}

/// Default slip velocity of the friction regularisation (m/s).
const DEFAULT_SLIP_VELOCITY: f64 = 1e-4;

/// Read `[world]`: gravity (default `[0, 0, -9.81]` m/s²) and whether it was written.
pub(crate) fn read(cx: &Cx, raw: Option<&Spanned<RawWorld>>) -> Result<([f64; 3], bool)> {
    match raw.and_then(|w| w.get_ref().gravity.as_ref()) {
        None => Ok(([0.0, 0.0, -9.81], false)),
        Some(g) => Ok((cx.vector("world.gravity", g, Dimension::ACCELERATION)?, true)),
    }
}

/// Read `[world] ground`, if written.
pub(crate) fn ground(cx: &Cx, raw: Option<&Spanned<RawWorld>>) -> Result<Option<GroundContactSpec>> {
    let Some(g) = raw.and_then(|w| w.get_ref().ground.as_ref()) else {
        return Ok(None);
    };
    let (line, r) = (cx.line(g), g.get_ref());
    let point = cx.vector(
        "world.ground.point",
        cx.req("world.ground.point", &r.point, line, "e.g. [0, 0, 0]")?,
        Dimension::LENGTH,
    )?;
    let nv = cx.req("world.ground.normal", &r.normal, line, "e.g. [0, 0, 1]")?;
    let n: [f64; 3] = cx.vector("world.ground.normal", nv, Dimension::NONE)?;
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if !(len > 1e-12 && len.is_finite()) {
        return Err(cx.invalid("world.ground.normal", cx.line(nv), "must be a non-zero vector"));
    }
    let positive = |name: &str, v: &V, dim: Dimension| {
        v.as_ref().map(|v| cx.positive(&format!("world.ground.{name}"), v, dim)).transpose()
    };
    let stiffness = positive("stiffness", &r.stiffness, Dimension::new(-2, 1, -2, 0))?;
    let damping = r
        .damping
        .as_ref()
        .map(|v| cx.non_negative("world.ground.damping", v, Dimension::new(-2, 1, -1, 0)))
        .transpose()?;
    let smoothing = positive("smoothing", &r.smoothing, Dimension::LENGTH)?;
    let friction =
        r.friction.as_ref().map_or(Ok(0.0), |v| cx.non_negative("world.ground.friction", v, Dimension::NONE))?;
    let slip_velocity =
        positive("slip_velocity", &r.slip_velocity, Dimension::new(1, 0, -1, 0))?.unwrap_or(DEFAULT_SLIP_VELOCITY);
    Ok(Some(GroundContactSpec {
        point,
        normal: [n[0] / len, n[1] / len, n[2] / len],
        stiffness,
        damping,
        smoothing,
        friction,
        slip_velocity,
        line,
    }))
}

/// Read `[world] self_contact`, if written.
pub(crate) fn self_contact(cx: &Cx, raw: Option<&Spanned<RawWorld>>) -> Result<Option<SelfContactLawSpec>> {
    let Some(sc) = raw.and_then(|w| w.get_ref().self_contact.as_ref()) else {
        return Ok(None);
    };
    let (line, r) = (cx.line(sc), sc.get_ref());
    let positive = |name: &str, v: &V, dim: Dimension| {
        v.as_ref().map(|v| cx.positive(&format!("world.self_contact.{name}"), v, dim)).transpose()
    };
    Ok(Some(SelfContactLawSpec {
        stiffness: positive("stiffness", &r.stiffness, Dimension::new(-2, 1, -2, 0))?,
        smoothing: positive("smoothing", &r.smoothing, Dimension::LENGTH)?,
        exclusion_radius: positive("exclusion_radius", &r.exclusion_radius, Dimension::LENGTH)?,
        line,
    }))
}
