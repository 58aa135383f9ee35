//! `[[bodies]]` scenes: the reader names the key of every error, the effect builds only when on
//! (a scene without it is the same system), joints share or fix the right unknowns, body probes
//! resolve to the body.

use origami_scene::{build, parse, SceneError};

mod common;
use common::{line_of, PET_SHEET};

/// A 20 mm square plate clamped at one edge (the sheet a scene needs) and a 30 g steel sphere
/// on a ball joint: `attach` and the extra body keys are spliced in.
fn scene(body: &str, effects: &str) -> String {
    format!(
        r#"title = "body test"
{PET_SHEET}[pattern]
kind = "plate"
size = ["20 mm", "20 mm"]
elements = [2, 2]

[[supports]]
nodes = "edge-x0"
kind = "clamped"

[[bodies]]
name = "ball"
{body}

[effects]
gravity = true
{effects}

[integrator]
kind = "generalized-alpha"
rho_inf = 0.8
time_step = "1 ms"
duration = "10 ms"

[[probes]]
name = "bob"
body = "ball"
point = ["0 mm", "0 mm", "-50 mm"]
"#
    )
}

const SPHERE: &str = r#"mass = "30 g"
shape = { kind = "sphere", radius = "5 mm" }
center = ["0 mm", "0 mm", "-50 mm"]
attach = { ground = ["0 mm", "0 mm", "0 mm"], kind = "ball" }"#;

fn expect_error(src: &str, key: &str, line: usize) -> SceneError {
    common::expect_error_in(src, std::path::Path::new(""), key, line)
}

#[test]
fn a_body_on_a_ground_ball_adds_its_axes_and_a_fixed_point() {
    let off = build(&parse(&scene(SPHERE, "")).unwrap_or_else(|e| panic!("{e}")));
    // A body probe needs its body built.
    let e = off.err().expect("a body probe of a body that is not built is an error");
    assert_eq!(e.key(), Some("probes[0].body"), "{e}");
    let on = build(&parse(&scene(SPHERE, "rigid_bodies = true")).unwrap()).unwrap();
    let without = scene(SPHERE, "")
        .replace("[[probes]]\nname = \"bob\"\nbody = \"ball\"", "[[probes]]\nname = \"bob\"\nnodes = \"edge-x1\"");
    let without = without.replace("point = [\"0 mm\", \"0 mm\", \"-50 mm\"]\n", "");
    let off = build(&parse(&without).unwrap()).unwrap();
    assert!(off.notes.iter().any(|n| n.contains("[[bodies]]") && n.contains("rigid_bodies")), "{:?}", off.notes);
    assert!(off.bodies.is_empty());
    // Three axes are free unknowns; the joint point is fixed.
    assert_eq!(on.system.dof_free(), off.system.dof_free() + 9);
    assert_eq!(on.system.dof_total(), off.system.dof_total() + 12);
    assert_eq!(on.bodies.len(), 1);
    assert_eq!(on.body_probes[0].body, 0);
    assert!(on.effects.iter().any(|e| e == "rigid_bodies"));
    assert!(on.summary().contains("4 plate elements"), "{}", on.summary());
}

#[test]
fn a_ball_at_a_node_shares_the_node_position() {
    let body = r#"mass = "30 g"
shape = { kind = "cylinder", radius = "3 mm", length = "20 mm", axis = [0, 0, 1] }
center = ["20 mm", "10 mm", "-15 mm"]
attach = { nodes = { near = ["20 mm", "10 mm", "0 mm"] }, kind = "ball" }"#;
    let built = build(&parse(&scene(body, "rigid_bodies = true")).unwrap()).unwrap();
    let placed = &built.bodies[0].placed;
    let node = built.system.model().nodes().iter().position(|n| n.position == placed.gvecs[0]).expect("shared");
    let x = built.system.model().nodes()[node].reference;
    assert!((x - ancf_element::Vec3::new(0.02, 0.01, 0.0)).norm() < 1e-12);
    assert!((placed.body.offset() - ancf_element::Vec3::new(0.0, 0.0, -0.015)).norm() < 1e-12);
    let weld = built.system.dof_free();
    let welded =
        build(&parse(&scene(&body.replace("kind = \"ball\"", "kind = \"weld\""), "rigid_bodies = true")).unwrap())
            .unwrap();
    assert_eq!(welded.system.dof_free(), weld, "a weld adds a connector, no unknowns");
    assert!(welded.bodies[0].placed.weld.is_some());
}

#[test]
fn body_errors_name_the_key() {
    let cases: [(&str, &str, &str, &str); 9] = [
        ("radius = \"5 mm\"", "radius = \"-5 mm\"", "bodies[0].shape.radius", "positive"),
        ("{ kind = \"sphere\", radius = \"5 mm\" }", "{ kind = \"sphere\" }", "bodies[0].shape.radius", "needs"),
        ("radius = \"5 mm\"", "radius = \"5 kg\"", "bodies[0].shape.radius", "units"),
        ("kind = \"sphere\"", "kind = \"cone\"", "bodies[0].shape.kind", "not one of"),
        (
            "radius = \"5 mm\" }",
            "radius = \"5 mm\", size = [1, 1, 1] }",
            "bodies[0].shape.size",
            "not a key of a sphere",
        ),
        ("mass = \"30 g\"\n", "", "bodies[0].mass", "density"),
        ("mass = \"30 g\"", "mass = \"30 g\"\ndensity = \"7850 kg/m^3\"", "bodies[0].density", "not both"),
        (
            "ground = [\"0 mm\", \"0 mm\", \"0 mm\"], kind = \"ball\"",
            "ground = [\"0 mm\", \"0 mm\", \"0 mm\"], kind = \"weld\"",
            "bodies[0].attach.kind",
            "ground",
        ),
        ("attach = { ground", "attach = { nodes = \"edge-x0\", ground", "bodies[0].attach.ground", "exactly one"),
    ];
    for (from, to, key, says) in cases {
        let base = scene(SPHERE, "rigid_bodies = true");
        assert!(base.contains(from), "{from}");
        let src = base.replacen(from, to, 1);
        let line = if to.is_empty() { line_of(&src, "[[bodies]]") } else { line_of(&src, to.lines().last().unwrap()) };
        let e = expect_error(&src, key, line);
        assert!(e.to_string().contains(says), "{key}: {e}");
    }
    // A joint node set must be one node (a build error naming the set).
    let src =
        scene(SPHERE, "rigid_bodies = true").replace("ground = [\"0 mm\", \"0 mm\", \"0 mm\"]", "nodes = \"edge-x1\"");
    let e = build(&parse(&src).unwrap()).err().expect("a set of three nodes is refused");
    assert_eq!(e.key(), Some("bodies[0].attach.nodes"), "{e}");
    // An inertia tensor that no body has (principal moments breaking the triangle inequality).
    let src = scene(SPHERE, "rigid_bodies = true").replace(
        "shape = { kind = \"sphere\", radius = \"5 mm\" }",
        "inertia = [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 3e-6]]",
    );
    let e = build(&parse(&src).unwrap()).err().expect("a bad tensor is refused");
    assert_eq!(e.key(), Some("bodies[0].inertia"), "{e}");
    // A probe of an unknown body.
    let src = scene(SPHERE, "rigid_bodies = true").replace("body = \"ball\"", "body = \"bal\"");
    let line = line_of(&src, "body = \"bal\"");
    expect_error(&src, "probes[0].body", line);
}
