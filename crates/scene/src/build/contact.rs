//! Contact effects: the ground plane of `[world] ground` under `ground_contact` (one
//! [`::contact::GroundContact`] connector per plate, over its Gauss points).

use super::effects::Assembly;
use super::{build_err, off};
use crate::error::Result;
use crate::spec::GroundContactSpec;
use ::contact::{add_ground_contact, Friction, GroundSpec, NormalLaw, Plane, PlateSurface};
use ancf_element::{GaussOrder, Vec3};

/// Standard gravity for the default penalty stiffness (independent of `[world] gravity`, so a
/// scene without gravity still gets a finite stiffness).
const STANDARD_GRAVITY: f64 = 9.81;

/// The contact law of a ground spec with the sheet's defaults filled in.
pub(super) fn ground_spec(
    g: &GroundContactSpec,
    thickness: f64,
    density: f64,
    order: GaussOrder,
) -> Result<GroundSpec> {
    let stiffness = g.stiffness.unwrap_or(1000.0 * density.max(f64::MIN_POSITIVE) * STANDARD_GRAVITY);
    let damping = g.damping.unwrap_or(2.0 * (stiffness * density * thickness).sqrt());
    let smoothing = g.smoothing.unwrap_or(0.01 * thickness);
    let err = |e| build_err("world.ground", e);
    Ok(GroundSpec {
        plane: Plane::new(Vec3::from(g.point), Vec3::from(g.normal)).map_err(err)?,
        law: NormalLaw::new(stiffness, damping, smoothing).map_err(err)?,
        friction: Friction::new(g.friction, g.slip_velocity).map_err(err)?,
        order,
        thickness,
    })
}

impl Assembly<'_> {
    /// Ground contact on every plate (`plates`: the mesh's elements, taken before the model
    /// consumed the mesh; `None` when the effect is off).
    pub fn ground_contact(&mut self, plates: Option<&[PlateSurface]>) -> Result<()> {
        let (on, ground) = (self.scene.effects.ground_contact, self.scene.ground.as_ref());
        match (on, ground, plates) {
            (true, Some(g), Some(plates)) => {
                let sh = &self.scene.sheet;
                let order = GaussOrder::new(sh.gauss_order).map_err(|e| build_err("sheet.gauss_order", e))?;
                let spec = ground_spec(g, sh.thickness, sh.density, order)?;
                add_ground_contact(&mut self.model, plates, &spec).map_err(|e| build_err("world.ground", e))?;
                self.effects.push("ground_contact".into());
            }
            (false, Some(_), _) => off(&mut self.notes, "[world] ground".into(), "ground_contact"),
            _ => {}
        }
        Ok(())
    }
}
