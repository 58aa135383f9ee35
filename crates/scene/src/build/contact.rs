//! Contact effects: the ground plane of `[world] ground` under `ground_contact` (one
//! [`::contact::GroundContact`] connector per plate, over its Gauss points, and one per body
//! shape, over its surface sample points) and the sheet's contact with itself under
//! `self_contact` ([`::contact::add_self_contact`], law from `[world] self_contact`).

use super::bodies::BuiltBody;
use super::effects::Assembly;
use super::{build_err, off};
use crate::error::Result;
use crate::spec::GroundContactSpec;
use ::contact::{
    add_ground_contact, add_self_contact, Friction, GroundContact, GroundSpec, NormalLaw, Plane, PlateSurface,
    PointSet, SelfContactSpec,
};
use ancf_assembly::SlotRef;
use ancf_element::{GaussOrder, Vec3};

/// Standard gravity for the default penalty stiffness (independent of `[world] gravity`, so a
/// scene without gravity still gets a finite stiffness).
const STANDARD_GRAVITY: f64 = 9.81;

/// Cells per edge of a body shape's surface sampling (per face edge of a box; along a cylinder,
/// and `4×` that around it and over a sphere's longitude).
const BODY_SAMPLES: usize = 6;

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
    /// consumed the mesh; `None` when no contact effect is on).
    pub fn ground_contact(&mut self, plates: Option<&[PlateSurface]>) -> Result<()> {
        let (on, ground) = (self.scene.effects.ground_contact, self.scene.ground.as_ref());
        match (on, ground, plates, self.ground()?) {
            (true, Some(_), Some(plates), Some(spec)) => {
                add_ground_contact(&mut self.model, plates, &spec).map_err(|e| build_err("world.ground", e))?;
                self.effects.push("ground_contact".into());
            }
            (false, Some(_), _, _) => off(&mut self.notes, "[world] ground".into(), "ground_contact"),
            _ => {}
        }
        Ok(())
    }

    /// The ground's law with the sheet's defaults, if ground contact is on.
    fn ground(&self) -> Result<Option<GroundSpec>> {
        let (Some(g), true) = (self.scene.ground.as_ref(), self.scene.effects.ground_contact) else {
            return Ok(None);
        };
        let sh = &self.scene.sheet;
        let order = GaussOrder::new(sh.gauss_order).map_err(|e| build_err("sheet.gauss_order", e))?;
        ground_spec(g, sh.thickness, sh.density, order).map(Some)
    }

    /// Ground contact on every body shape (sample points of its surface moving with the body's
    /// natural coordinates, weights `(1, x, y, z)`); a body without a shape gets none (a note).
    pub fn body_ground_contact(&mut self, bodies: &[BuiltBody]) -> Result<()> {
        let Some(spec) = self.ground()? else { return Ok(()) };
        for b in bodies {
            let Some(shape) = b.placed.shape else {
                self.notes.push(format!("body `{}` has no shape: no ground contact", b.name));
                continue;
            };
            let samples = shape.sample_points(BODY_SAMPLES);
            let offset = b.placed.body.offset();
            let weights =
                samples.iter().flat_map(|(x, _)| [1.0, offset.x + x.x, offset.y + x.y, offset.z + x.z]).collect();
            let areas = samples.iter().map(|(_, a)| *a).collect();
            let slots = b.placed.gvecs.map(SlotRef::plain).to_vec();
            let err = |e| build_err(&format!("bodies `{}` ground contact", b.name), e);
            let points = PointSet::new(slots, weights, areas, 0.0).map_err(err)?;
            let con = GroundContact::new(points, spec.plane, spec.law, spec.friction);
            self.model.add_connector(Box::new(con)).map_err(|e| build_err("world.ground", e))?;
        }
        Ok(())
    }

    /// Self-contact of the sheet (`plates` as for [`Assembly::ground_contact`]); returns the
    /// connector indices (empty when the effect is off).
    pub fn self_contact(&mut self, plates: Option<&[PlateSurface]>) -> Result<Vec<usize>> {
        let law = self.scene.self_contact;
        let (true, Some(plates)) = (self.scene.effects.self_contact, plates) else {
            if law.is_some() {
                off(&mut self.notes, "[world] self_contact".into(), "self_contact");
            }
            return Ok(Vec::new());
        };
        let sh = &self.scene.sheet;
        let stiffness = law.and_then(|l| l.stiffness).unwrap_or(sh.youngs_modulus / (1e4 * sh.thickness));
        let smoothing = law.and_then(|l| l.smoothing).unwrap_or(0.05 * sh.thickness);
        let spec = SelfContactSpec {
            law: NormalLaw::new(stiffness, 0.0, smoothing).map_err(|e| build_err("world.self_contact", e))?,
            order: GaussOrder::new(sh.gauss_order).map_err(|e| build_err("sheet.gauss_order", e))?,
            thickness: sh.thickness,
            exclusion_radius: law.and_then(|l| l.exclusion_radius),
        };
        let added =
            add_self_contact(&mut self.model, plates, &spec).map_err(|e| build_err("effects.self_contact", e))?;
        self.effects.push("self_contact".into());
        Ok(added)
    }
}
