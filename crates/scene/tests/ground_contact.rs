//! `[world] ground` and the effect `ground_contact` through the scene: parsed, defaulted from the
//! sheet, assembled only when on, bad input named by key and line, and a dropped plate coming to
//! rest on the ground at its static penetration.

mod common;

use ancf_assembly::Assembled;
use common::{energy_never_grows, expect_error_in, integrate_decaying, line_of, PET_SHEET};
use origami_scene::{build, parse};
use std::path::Path;

/// A 20 mm PET plate of 2×2 elements at z = 0 and the ground 0.2 mm below its lower face.
fn scene(ground: &str, on: bool) -> String {
    format!(
        r#"title = "plate drop"
{PET_SHEET}
[pattern]
kind = "plate"
size = ["20 mm", "20 mm"]
elements = [2, 2]

[world]
ground = {ground}

[effects]
gravity = true
ground_contact = {on}

[integrator]
kind = "newmark"
energy_conserving = true
energy_dissipation = 0.1
time_step = "0.1 ms"
duration = "50 ms"
"#
    )
}

const GROUND: &str = r#"{ point = [0, 0, "-0.2635 mm"], normal = [0, 0, 2], friction = 0.3 }"#;

#[test]
fn ground_contact_is_assembled_only_when_on() {
    let on = build(&parse(&scene(GROUND, true)).unwrap()).unwrap();
    assert!(on.effects.iter().any(|e| e == "ground_contact"), "{:?}", on.effects);
    let model = on.system.model();
    assert_eq!(model.connectors().len(), model.elements().len());
    let off = build(&parse(&scene(GROUND, false)).unwrap()).unwrap();
    assert!(off.system.model().connectors().is_empty());
    assert!(off.notes.iter().any(|n| n.contains("[world] ground parsed but not assembled")), "{:?}", off.notes);
    assert_eq!(off.system.col_ptr(), on.system.col_ptr(), "contact on one plate adds no coupling");
    let g = parse(&scene(GROUND, true)).unwrap().ground.unwrap();
    assert_eq!(g.normal, [0.0, 0.0, 1.0]);
    assert!((g.point[2] + 2.635e-4).abs() < 1e-15 && g.friction == 0.3 && g.stiffness.is_none());
}

/// Released 0.2 mm above the ground, the plate falls, is caught by the damped penalty and rests
/// with its lower face pressed in by the static penetration of the default law (`k = 1000 ρ g₀`,
/// smoothing δ = t/100: `p = √(2δ ρ t g/k)` = 0.0045 t < 1 % of t, within 1e-3). The
/// energy never grows under the energy-decaying scheme.
#[test]
fn a_dropped_plate_rests_on_the_ground() {
    let built = build(&parse(&scene(GROUND, true)).unwrap()).unwrap();
    let settings = built.settings.integrator;
    let mut sys = Assembled::new(built.system);
    let (states, stats) = integrate_decaying(&mut sys, settings.time_step, settings.duration);
    // First touch may halve one step (the predictor is out of contact, the corrector deep in it).
    assert!(stats.rejected_steps <= 2, "{} steps rejected", stats.rejected_steps);
    let system = &sys.system;
    let z_ids: Vec<usize> = system.model().nodes().iter().filter_map(|n| system.free_index(n.position, 2)).collect();
    let (_, q, _) = states.last().unwrap();
    let z = z_ids.iter().map(|&i| q[i]).sum::<f64>() / z_ids.len() as f64;
    let t = 1.27e-4;
    let penetration = -2.635e-4 + 0.5 * t - z;
    let expected = (2.0 * 0.01 * t * 1384.0 * t * 9.81 / (1000.0 * 1384.0 * 9.81)).sqrt();
    assert!(penetration < 0.01 * t, "penetration {penetration:e}");
    approx::assert_relative_eq!(penetration, expected, max_relative = 1e-3);
    assert!(energy_never_grows(system, &states), "the energy grew");
}

#[test]
fn bad_ground_input_is_named() {
    let base = Path::new("");
    let src = scene("{ point = [0, 0, 0], normal = [0, 0, 0] }", true);
    expect_error_in(&src, base, "world.ground.normal", line_of(&src, "ground ="));
    let src = scene(r#"{ point = [0, 0, 0], normal = [0, 0, 1], stiffness = "3 N" }"#, true);
    expect_error_in(&src, base, "world.ground.stiffness", line_of(&src, "ground ="));
    let src = scene(r#"{ point = [0, 0, 0], normal = [0, 0, 1], friction = -0.1 }"#, true);
    expect_error_in(&src, base, "world.ground.friction", line_of(&src, "ground ="));
    let src = scene(r#"{ normal = [0, 0, 1] }"#, true);
    expect_error_in(&src, base, "world.ground.point", line_of(&src, "ground ="));
    // The effect without the plane.
    let src = scene(GROUND, true).replace(&format!("ground = {GROUND}\n"), "");
    expect_error_in(&src, base, "world.ground", line_of(&src, "ground_contact = true"));
    // Units: a stiffness per area in N/mm^3 is accepted.
    let ok = scene(r#"{ point = [0, 0, 0], normal = [0, 0, 1], stiffness = "2 N/mm^3", damping = "1 N*s/m^3" }"#, true);
    let g = parse(&ok).unwrap().ground.unwrap();
    approx::assert_relative_eq!(g.stiffness.unwrap(), 2e9, max_relative = 1e-12);
}
