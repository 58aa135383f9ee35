//! Ground contact on a `[[bodies]]` shape: a free 10 g box released 0.5 mm above the ground falls,
//! is caught by the penalty over its bottom face's sample points and rests with its weight carried
//! by the contact at the static penetration of the law; the energy never grows.

mod common;

use ancf_assembly::Assembled;
use common::{energy_never_grows, integrate_decaying, PET_SHEET};
use origami_scene::{build, parse};

/// Ground at z = −50 mm (k = 1e9 N/m³, c = 3e5 N·s/m³ ≈ critical for the box's 25 kg/m² over its
/// bottom face, δ = t/100), a 20 × 20 × 10 mm box of 10 g with its bottom face 0.5 mm above it,
/// and the clamped plate a scene needs (well above the ground).
fn scene(shape: &str) -> String {
    format!(
        r#"title = "box drop"
{PET_SHEET}[pattern]
kind = "plate"
size = ["20 mm", "20 mm"]
elements = [1, 1]

[[supports]]
nodes = "edge-x0"
kind = "clamped"

[[bodies]]
name = "box"
mass = "10 g"
{shape}
center = ["60 mm", "0 mm", "-44.5 mm"]

[world]
ground = {{ point = [0, 0, "-50 mm"], normal = [0, 0, 1], stiffness = "1e9 N/m^3", damping = "3e5 N*s/m^3" }}

[effects]
gravity = true
rigid_bodies = true
ground_contact = true

[integrator]
kind = "newmark"
energy_conserving = true
energy_dissipation = 0.1
time_step = "0.1 ms"
duration = "60 ms"
"#
    )
}

const BOX: &str = r#"shape = { kind = "box", size = ["20 mm", "20 mm", "10 mm"] }"#;

/// One contact connector per plate and one for the box; a body given by its tensor alone gets a
/// note and none.
#[test]
fn a_body_shape_gets_one_ground_contact_connector() {
    let built = build(&parse(&scene(BOX)).unwrap()).unwrap();
    assert_eq!(built.system.model().connectors().len(), 2);
    let tensor = r#"inertia = [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 1e-6]]"#;
    let built = build(&parse(&scene(tensor)).unwrap()).unwrap();
    assert_eq!(built.system.model().connectors().len(), 1);
    assert!(built.notes.iter().any(|n| n.contains("body `box` has no shape")), "{:?}", built.notes);
}

/// The box comes to rest with `k φ(p) A = m g` over its 4 cm² bottom face (φ on the quadratic
/// branch: `p = √(2 δ m g / (k A))` = 0.79 µm, within 1e-3 — below 1e-4 of the box height), with
/// no vertical velocity left, and the total energy never grows from one step to the next (to
/// 1e-9 of its largest value).
#[test]
fn a_dropped_box_rests_on_the_ground() {
    let built = build(&parse(&scene(BOX)).unwrap()).unwrap();
    let gvec = built.bodies[0].placed.gvecs[0];
    let mut sys = Assembled::new(built.system);
    let (states, stats) = integrate_decaying(&mut sys, 1e-4, 0.06);
    assert!(stats.rejected_steps <= 1, "{} steps rejected", stats.rejected_steps);
    let z = sys.system.free_index(gvec, 2).unwrap();
    let (_, q, v) = states.last().unwrap();
    let penetration = -0.05 + 0.005 - q[z];
    let (m, g, k, area, delta): (f64, f64, f64, f64, f64) = (0.01, 9.81, 1e9, 4e-4, 1.27e-6);
    let expected = (2.0 * delta * m * g / (k * area)).sqrt();
    assert!(m * g / (k * area) < 0.5 * delta, "the quadratic branch");
    approx::assert_relative_eq!(penetration, expected, max_relative = 1e-3);
    assert!(v[z].abs() < 1e-6, "vertical velocity {:e}", v[z]);
    assert!(energy_never_grows(&sys.system, &states), "the energy grew");
}
