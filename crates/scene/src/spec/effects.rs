//! `[effects]`: which effects are on (only those are assembled), and the check that an effect
//! that is on has its data.

use super::cursor::{Cx, V};
use super::types::{CreasesSpec, Effects, EFFECT_COUNT};
use super::GroundContactSpec;
use crate::error::{Result, SceneError};
use serde::Deserialize;
use toml::Spanned;

/// `[effects]` as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEffects {
    pub gravity: V,
    pub masses: V,
    pub crease_springs: V,
    pub crease_damping: V,
    pub crease_actuation: V,
    pub connectors: V,
    pub loads: V,
    pub membrane: V,
    pub bending: V,
    pub ground_contact: V,
    pub rigid_bodies: V,
    pub self_contact: V,
}

/// Read `[effects]` (absent: [`Effects::default`]): the effects and, for each in
/// [`Effects::list`] order, the line that set it (the table's line if not written, else 1).
pub(crate) fn read(cx: &Cx, raw: Option<&Spanned<RawEffects>>) -> Result<(Effects, [usize; EFFECT_COUNT])> {
    let mut effects = Effects::default();
    let mut lines = [1usize; EFFECT_COUNT];
    let Some(e) = raw else {
        return Ok((effects, lines));
    };
    let r = e.get_ref();
    let d = Effects::default();
    let fields: [(&str, &V, bool, &mut bool); EFFECT_COUNT] = [
        ("gravity", &r.gravity, d.gravity, &mut effects.gravity),
        ("masses", &r.masses, d.masses, &mut effects.masses),
        ("crease_springs", &r.crease_springs, d.crease_springs, &mut effects.crease_springs),
        ("crease_damping", &r.crease_damping, d.crease_damping, &mut effects.crease_damping),
        ("crease_actuation", &r.crease_actuation, d.crease_actuation, &mut effects.crease_actuation),
        ("connectors", &r.connectors, d.connectors, &mut effects.connectors),
        ("loads", &r.loads, d.loads, &mut effects.loads),
        ("membrane", &r.membrane, d.membrane, &mut effects.membrane),
        ("bending", &r.bending, d.bending, &mut effects.bending),
        ("ground_contact", &r.ground_contact, d.ground_contact, &mut effects.ground_contact),
        ("rigid_bodies", &r.rigid_bodies, d.rigid_bodies, &mut effects.rigid_bodies),
        ("self_contact", &r.self_contact, d.self_contact, &mut effects.self_contact),
    ];
    for (i, (name, v, default, slot)) in fields.into_iter().enumerate() {
        *slot = cx.boolean(&format!("effects.{name}"), v, default)?;
        lines[i] = v.as_ref().map_or(cx.line(e), |s| cx.line(s));
    }
    Ok((effects, lines))
}

/// A crease effect that is on needs its data in `[creases]` (at `creases_line`, if the table is
/// there; else the error names the effect's line from `lines`).
pub(crate) fn check_crease_data(
    effects: &Effects,
    lines: &[usize; EFFECT_COUNT],
    creases: Option<&CreasesSpec>,
    creases_line: Option<usize>,
) -> Result<()> {
    let needs = [
        (effects.crease_springs, 2, "crease_springs", "stiffness_per_length", creases.map(|c| c.stiffness.is_some())),
        (effects.crease_damping, 3, "crease_damping", "damping_per_node", creases.map(|c| c.damping.is_some())),
        (
            effects.crease_actuation,
            4,
            "crease_actuation",
            "actuator",
            creases.map(|c| c.actuator.is_some() || c.fold_to.is_some()),
        ),
    ];
    for (on, index, effect, key, given) in needs {
        if on && given != Some(true) {
            return Err(SceneError::Missing {
                key: format!("creases.{key}"),
                line: creases_line.unwrap_or(lines[index]),
                reason: format!("effects.{effect} = true needs it in [creases]"),
            });
        }
    }
    Ok(())
}

/// `ground_contact = true` needs `[world] ground`.
pub(crate) fn check_ground(
    effects: &Effects,
    lines: &[usize; EFFECT_COUNT],
    ground: Option<&GroundContactSpec>,
) -> Result<()> {
    if effects.ground_contact && ground.is_none() {
        return Err(SceneError::Missing {
            key: "world.ground".into(),
            line: lines[9],
            reason: "effects.ground_contact = true needs `ground = { point = [...], normal = [...] }` in [world]"
                .into(),
        });
    }
    Ok(())
}
