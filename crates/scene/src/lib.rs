//! # origami-scene — TOML scene files → validated description → assembled model
//!
//! This crate owns the scene file of ancf-origami (format: `docs/scene-format.md`):
//!
//! * reading the TOML text ([`parse`], [`Scene::from_file`]) with **every value checked**: unknown
//!   keys, missing values, wrong units, NaN and non-physical values are errors that name the key
//!   and its line ([`SceneError`]); nothing panics, and mesh sizes are checked before anything is
//!   allocated ([`MAX_ELEMENTS`]);
//! * the small unit parser ([`units`]): `"0.127 mm"`, `"7.09 GPa"`, `"2e-5 N*mm*s/rad"` → SI, with
//!   the dimension checked against what the key expects;
//! * the validated, SI description [`Scene`];
//! * [`build`]: the pattern (`origami-patterns`) → the sheet model (`ancf-assembly`) with supports
//!   and **only the effects that are on** (gravity, payload masses, crease springs, dampers and
//!   actuators, ground TSDAs, loads, plate membrane and bending): a term that is off has no object
//!   in the model and is never evaluated. Crease TSDAs (seed Eq. 10, per-node coefficients as in
//!   seed §3) use [`SceneMomentLaw`], which holds only the active terms;
//! * the integrator and output settings as plain data ([`RunSettings`]) for the CLI, which runs them.
//!
//! ```
//! let scene = origami_scene::parse(r#"
//!     [sheet]
//!     youngs_modulus = "7.09 GPa"
//!     poisson_ratio = 0.187
//!     thickness = "0.127 mm"
//!     density = "1384 kg/m^3"
//!     [pattern]
//!     kind = "plate"
//!     size = ["40 mm", "20 mm"]
//!     elements = [2, 1]
//!     [[supports]]
//!     nodes = "edge-x0"
//!     kind = "clamped"
//!     [effects]
//!     gravity = true
//!     [integrator]
//!     kind = "static"
//! "#).unwrap();
//! let built = origami_scene::build(&scene).unwrap();
//! assert_eq!(built.system.dof_total(), 54);
//! assert!(built.system.effects().iter().any(|e| e == "gravity"));
//! ```
#![warn(missing_docs)]

mod build;
mod error;
mod fold_template;
mod overrides;
mod raw;
mod spec;
pub mod units;

pub use build::{
    build, build_with, BuildOptions, BuiltScene, CounterSnapshot, CreaseTsdaInfo, EvaluationCounters, LawFamily,
    ResolvedProbe, RunSettings, SceneMomentLaw, FOLDED_SHARING_TOLERANCE,
};
pub use error::{Result, SceneError};
pub use fold_template::fold_template;
pub use overrides::{apply_overrides, parse_with_overrides, Overridden};
pub use spec::{
    parse, parse_in, ConnectorSpec, CreasesSpec, Effects, FoldPattern, FoldReference, FoldTo, IntegratorKind,
    IntegratorSettings, LoadKind, LoadSpec, MassSpec, MiuraState, NewtonKind, NodeSelection, NodeSet, OutputSettings,
    PatternSpec, ProbeKind, ProbeSpec, Scene, SheetSpec, SupportSpec, DEFAULT_TOLERANCE, MAX_COUNT, MAX_ELEMENTS,
    MAX_TABLE_POINTS, MEAN_VALUE_TOLERANCE,
};

/// Read, validate and build a scene from TOML text in one call.
pub fn load(src: &str) -> Result<BuiltScene> {
    build(&parse(src)?)
}

/// Angle between facet (0, 0) of a rigidly folded Miura-ori and the sheet's mean plane (XY), for
/// the parametrisation of `origami-patterns` (design note §6.6): facet (0,0) has the folded
/// vertices `(0,0,0)`, `(p,0,h)`, `(q,s,0)` with `p = √(a²−h²)`, `q = ab cos γ / p`,
/// `s = √(b²−q²)`, so its normal is `(−hs, hq, ps)` and `cos(inclination) = ps/|n|`.
/// Every facet has the same inclination. `NaN` outside `0 ≤ h < a sin γ`.
pub fn miura_facet_inclination(a: f64, b: f64, gamma: f64, h: f64) -> f64 {
    if !(a > 0.0 && b > 0.0 && gamma > 0.0 && gamma < std::f64::consts::FRAC_PI_2 && h >= 0.0 && h < a * gamma.sin()) {
        return f64::NAN;
    }
    let p = (a * a - h * h).sqrt();
    let q = a * b * gamma.cos() / p;
    let s = (b * b - q * q).max(0.0).sqrt();
    let n = [-h * s, h * q, p * s];
    let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if norm > 0.0 {
        (n[2] / norm).clamp(-1.0, 1.0).acos()
    } else {
        f64::NAN
    }
}

/// The height `h` at which a Miura-ori's facets are inclined by `inclination` (rad) to the mean
/// plane: bisection on the monotone [`miura_facet_inclination`] over `[0, a sin γ)`, as
/// `origami-patterns` does for fold angles. `None` if unreachable (`inclination ∉ (0, 90°)`) or the
/// parameters are invalid.
pub fn miura_height_from_inclination(a: f64, b: f64, gamma: f64, inclination: f64) -> Option<f64> {
    let h_max = a * gamma.sin() * (1.0 - 1e-12);
    let f = |h: f64| miura_facet_inclination(a, b, gamma, h) - inclination;
    let (mut lo, mut hi) = (0.0, h_max);
    let (flo, fhi) = (f(lo), f(hi));
    if !(flo.is_finite() && fhi.is_finite() && flo <= 0.0 && fhi >= 0.0) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn miura_inclination_round_trip() {
        let (a, b, g) = (0.02, 0.02, 60f64.to_radians());
        assert_eq!(miura_facet_inclination(a, b, g, 0.0), 0.0);
        let mut last = 0.0;
        for k in 1..20 {
            let h = a * g.sin() * k as f64 / 20.0;
            let i = miura_facet_inclination(a, b, g, h);
            assert!(i > last, "monotone");
            last = i;
            assert_relative_eq!(miura_height_from_inclination(a, b, g, i).unwrap(), h, max_relative = 1e-9);
        }
        assert!(miura_height_from_inclination(a, b, g, 95f64.to_radians()).is_none());
        assert!(miura_height_from_inclination(a, b, g, -0.1).is_none());
        assert!(miura_height_from_inclination(a, f64::NAN, g, 0.5).is_none());
        assert!(miura_facet_inclination(a, b, g, a).is_nan());
    }
}
