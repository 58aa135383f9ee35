//! Scene files: broken scenes name the key and line; the example scenes build the expected models;
//! effects that are off are never evaluated.

use ancf_assembly::Output;
use approx::assert_relative_eq;
use origami_scene::{
    build, parse, BuiltScene, IntegratorKind, NodeSelection, PatternSpec, ProbeKind, SceneError, MAX_ELEMENTS,
};

mod common;
use common::line_of;

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Replace `from` by `to` in the simple-fold scene; return the new text and the line of `to`.
fn broken(from: &str, to: &str) -> (String, usize) {
    let base = data("simple_fold.toml");
    assert!(base.contains(from), "`{from}` not in the base scene");
    let src = base.replacen(from, to, 1);
    let line = if to.is_empty() { 0 } else { line_of(&src, to) };
    (src, line)
}

/// Parse and build; the error must name `key` and `line` (in the message, too).
fn expect_error(src: &str, key: &str, line: usize) -> SceneError {
    common::expect_error_in(src, std::path::Path::new(""), key, line)
}

#[test]
fn unknown_keys() {
    let (src, line) = broken("thickness = \"0.127 mm\"", "thicknes = \"0.127 mm\"");
    let e = expect_error(&src, "sheet.thicknes", line);
    assert!(matches!(e, SceneError::UnknownKey { .. }));
    assert!(e.to_string().contains("thickness"), "hint lists the known keys: {e}");
    let (src, line) = broken("kind = \"clamped\"", "kind = \"clamped\"\nwhere = 1");
    expect_error(&src, "supports[0].where", line + 1);
    let (src, line) = broken("gravity = true", "gravityy = true");
    expect_error(&src, "effects.gravityy", line);
    let (src, line) = broken("[output]", "[outputs]");
    expect_error(&src, "outputs", line);
    // A key of another pattern kind.
    let (src, line) = broken("elements_per_facet = [4, 4]", "elements_per_facet = [4, 4]\ncells = [2, 2]");
    let e = expect_error(&src, "pattern.cells", line + 1);
    assert!(e.to_string().contains("simple-fold"), "{e}");
    // Inside an inline table.
    let (src, line) = broken("distribution = \"even\"", "actuator = { kind = \"constant\", moment = 1, torque = 2 }");
    expect_error(&src, "creases.actuator.torque", line);
    let (src, line) = broken("kind = \"generalized-alpha\"", "kind = \"static\"");
    expect_error(&src, "integrator.rho_inf", line + 1);
    let (src, line) = broken("nodes = \"bottom-edge\"", "nodes = { near = [0, 0, 0], far = 1 }");
    expect_error(&src, "masses[0].nodes.far", line);
}

#[test]
fn missing_values() {
    let base = data("simple_fold.toml");
    let sheet_line = line_of(&base, "[sheet]");
    let (src, _) = broken("thickness = \"0.127 mm\"\n", "");
    let e = expect_error(&src, "sheet.thickness", sheet_line);
    assert!(matches!(e, SceneError::Missing { .. }));
    let (src, _) = broken("mass = \"5.43 g\"\n", "");
    expect_error(&src, "masses[0].mass", line_of(&base, "[[masses]]"));
    let (src, _) = broken("fold_angle = \"60 deg\"", "");
    expect_error(&src, "pattern.fold_angle", line_of(&base, "[pattern]"));
    // An effect that is on needs its data.
    let (src, _) = broken("damping_per_node = \"2e-5 N*mm*s/rad\"\n", "");
    expect_error(&src, "creases.damping_per_node", line_of(&base, "[creases]"));
    let (src, line) = broken("crease_damping = true", "crease_damping = true\ncrease_actuation = true");
    let _ = line;
    expect_error(&src, "creases.actuator", line_of(&base, "[creases]"));
    let (src, _) = broken("time_step = \"0.1 ms\"\n", "");
    expect_error(&src, "integrator.time_step", line_of(&base, "[integrator]"));
    // A missing table.
    let (a, b) = base.split_once("[integrator]").unwrap();
    let src = format!("{a}{}", &b[b.find("[[probes]]").unwrap()..]);
    expect_error(&src, "integrator", 1);
}

#[test]
fn wrong_units_and_non_physical_values() {
    let (src, line) = broken("\"0.127 mm\"", "\"7 kg\"");
    let e = expect_error(&src, "sheet.thickness", line);
    assert!(matches!(e, SceneError::WrongUnits { .. }) && e.to_string().contains("wrong units"), "{e}");
    let (src, line) = broken("\"0.127 mm\"", "\"0.127 furlong\"");
    expect_error(&src, "sheet.thickness", line);
    let (src, line) = broken("\"7.09 GPa\"", "\"7.09 GPa/m\"");
    expect_error(&src, "sheet.youngs_modulus", line);
    let (src, line) = broken("\"0.1 ms\"", "\"0.1 mm\"");
    expect_error(&src, "integrator.time_step", line);
    let (src, line) = broken("\"60 deg\"", "\"60 mm\"");
    expect_error(&src, "pattern.fold_angle", line);
    let (src, line) = broken("\"0.188 N/rad\"", "\"0.188 N*rad\"");
    expect_error(&src, "creases.stiffness_per_length", line);

    let (src, line) = broken("\"0.127 mm\"", "\"-0.127 mm\"");
    let e = expect_error(&src, "sheet.thickness", line);
    assert!(matches!(e, SceneError::Invalid { .. }));
    let (src, line) = broken("poisson_ratio = 0.187", "poisson_ratio = 0.5");
    expect_error(&src, "sheet.poisson_ratio", line);
    let (src, line) = broken("poisson_ratio = 0.187", "poisson_ratio = 0.7");
    expect_error(&src, "sheet.poisson_ratio", line);
    let (src, line) = broken("elements_per_facet = [4, 4]", "elements_per_facet = [0, 4]");
    expect_error(&src, "pattern.elements_per_facet[0]", line);
    let (src, line) = broken("thickness = \"0.127 mm\"", "thickness = nan");
    let e = expect_error(&src, "sheet.thickness", line);
    assert!(e.to_string().contains("NaN"), "{e}");
    let (src, line) = broken("poisson_ratio = 0.187", "poisson_ratio = -nan");
    expect_error(&src, "sheet.poisson_ratio", line);
    let (src, line) = broken("\"5.43 g\"", "\"nan g\"");
    expect_error(&src, "masses[0].mass", line);
    let (src, line) = broken("\"5.43 g\"", "inf");
    expect_error(&src, "masses[0].mass", line);
    let (src, line) = broken("rho_inf = 0.8", "rho_inf = 1.5");
    expect_error(&src, "integrator.rho_inf", line);
    let (src, line) = broken("\"60 deg\"", "\"180 deg\"");
    expect_error(&src, "pattern.fold_angle", line);
    let (src, line) = broken("name = \"crease\"", "name = \"marker\" # twice");
    expect_error(&src, "probes[1].name", line);
    let (src, line) = broken("kind = \"clamped\"", "kind = \"glued\"");
    expect_error(&src, "supports[0].kind", line);
    let (src, line) = broken("elements_per_facet = [4, 4]", "elements_per_facet = [4, \"4\"]");
    expect_error(&src, "pattern.elements_per_facet[1]", line);
    // The energy-conserving form exists for average acceleration only, and only for Newmark.
    let (src, line) = broken(
        "kind = \"generalized-alpha\"\nrho_inf = 0.8",
        "kind = \"newmark\"\ngamma = 0.6\nbeta = 0.3025\nenergy_conserving = true",
    );
    let e = expect_error(&src, "integrator.energy_conserving", line + 3);
    assert!(e.to_string().contains("average acceleration"), "{e}");
    let (src, line) = broken("rho_inf = 0.8", "energy_conserving = true");
    expect_error(&src, "integrator.energy_conserving", line);
    let (src, _) = broken("rho_inf = 0.8", "energy_conserving = \"yes\"");
    assert!(parse(&src).and_then(|s| build(&s)).is_err());
}

/// A misspelt crease actuator kind lists every crease actuator, `fold-to` included.
#[test]
fn crease_actuator_kinds_include_fold_to() {
    let (src, line) = broken(
        "stiffness_per_length = \"0.188 N/rad\"",
        "stiffness_per_length = \"0.188 N/rad\"\nactuator = { kind = \"fold_to\" }",
    );
    let e = expect_error(&src, "creases.actuator.kind", line + 1);
    assert!(e.to_string().contains("fold-to"), "{e}");
}

#[test]
fn energy_conserving_newmark_is_read() {
    let (src, _) =
        broken("kind = \"generalized-alpha\"\nrho_inf = 0.8", "kind = \"newmark\"\nenergy_conserving = true");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert_eq!(
        built.settings.integrator.kind,
        origami_scene::IntegratorKind::Newmark {
            beta: 0.25,
            gamma: 0.5,
            energy_conserving: true,
            energy_dissipation: 0.0
        }
    );
    // The conserving forms default to a tighter Newton tolerance (their balance drifts with it).
    assert_eq!(built.settings.integrator.tolerance, origami_scene::MEAN_VALUE_TOLERANCE);
    let plain = build(&parse(&data("simple_fold.toml")).unwrap()).unwrap();
    assert_eq!(plain.settings.integrator.tolerance, origami_scene::DEFAULT_TOLERANCE);
    let (src, _) = broken(
        "kind = \"generalized-alpha\"\nrho_inf = 0.8",
        "kind = \"newmark\"\nenergy_conserving = true\nenergy_dissipation = 0.1",
    );
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(matches!(
        built.settings.integrator.kind,
        origami_scene::IntegratorKind::Newmark { energy_dissipation, .. } if energy_dissipation == 0.1
    ));
    // Out of range, and without the conserving form it belongs to.
    let (src, line) = broken(
        "kind = \"generalized-alpha\"\nrho_inf = 0.8",
        "kind = \"newmark\"\nenergy_conserving = true\nenergy_dissipation = 0.7",
    );
    expect_error(&src, "integrator.energy_dissipation", line + 2);
    let (src, line) =
        broken("kind = \"generalized-alpha\"\nrho_inf = 0.8", "kind = \"newmark\"\nenergy_dissipation = 0.1");
    expect_error(&src, "integrator.energy_dissipation", line + 1);
}

#[test]
fn adaptive_accuracy_is_read_and_checked() {
    let plain = build(&parse(&data("simple_fold.toml")).unwrap()).unwrap();
    assert!(!plain.settings.integrator.adaptive);
    assert_eq!(plain.settings.integrator.accuracy, origami_scene::DEFAULT_ACCURACY);
    let (src, _) = broken("rho_inf = 0.8", "rho_inf = 0.8\nadaptive = true\naccuracy = 0.003");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(built.settings.integrator.adaptive);
    assert_eq!(built.settings.integrator.accuracy, 0.003);
    let (src, _) = broken("rho_inf = 0.8", "rho_inf = 0.8\nadaptive = true");
    assert_eq!(build(&parse(&src).unwrap()).unwrap().settings.integrator.accuracy, 0.01);
    // Out of range, and without the adaptive control it is the target of.
    for bad in ["0", "1", "-0.1"] {
        let (src, line) = broken("rho_inf = 0.8", &format!("rho_inf = 0.8\nadaptive = true\naccuracy = {bad}"));
        expect_error(&src, "integrator.accuracy", line + 2);
    }
    let (src, line) = broken("rho_inf = 0.8", "rho_inf = 0.8\naccuracy = 0.01");
    expect_error(&src, "integrator.accuracy", line + 1);
}

#[test]
fn newton_backtracking_limit_is_read_and_checked() {
    let built = build(&parse(&data("simple_fold.toml")).unwrap()).unwrap();
    assert_eq!(built.settings.integrator.max_backtracks, None, "default: the solver's own");
    for (text, expect) in [("0", Some(0)), ("12", Some(12))] {
        let (src, _) = broken("rho_inf = 0.8", &format!("rho_inf = 0.8\nmax_backtracks = {text}"));
        let built = build(&parse(&src).unwrap()).unwrap();
        assert_eq!(built.settings.integrator.max_backtracks, expect);
    }
    for bad in ["61", "-1", "2.5", "\"8\""] {
        let (src, line) = broken("rho_inf = 0.8", &format!("rho_inf = 0.8\nmax_backtracks = {bad}"));
        expect_error(&src, "integrator.max_backtracks", line + 1);
    }
}

#[test]
fn huge_meshes_are_rejected_before_allocating() {
    let (src, line) = broken("elements_per_facet = [4, 4]", "elements_per_facet = [100000, 100000]");
    expect_error(&src, "pattern.elements_per_facet[0]", line);
    let (src, line) = broken("elements_per_facet = [4, 4]", "elements_per_facet = [10000, 10000]");
    let e = expect_error(&src, "pattern.elements_per_facet", line);
    assert!(e.to_string().contains(&MAX_ELEMENTS.to_string()), "{e}");
    let plate = data("plate_pendulum.toml");
    let src = plate.replace("elements = [2, 4]", "elements = [100000, 100000]");
    expect_error(&src, "pattern.elements[0]", line_of(&src, "elements = [100000"));
    let src = plate.replace("elements = [2, 4]", "elements = [9999, 9999]");
    expect_error(&src, "pattern.elements", line_of(&src, "elements = [9999"));
    let miura = data("miura_2x2.toml");
    let src = miura.replace("cells = [2, 2]", "cells = [10000, 10000]");
    expect_error(&src, "pattern.cells", line_of(&src, "cells = [10000"));
    // A Scene built by hand is checked again by `build`.
    let mut scene = parse(&data("simple_fold.toml")).unwrap();
    if let PatternSpec::SimpleFold { elements_per_facet, .. } = &mut scene.pattern {
        *elements_per_facet = [10_000, 10_000];
    }
    assert!(matches!(build(&scene), Err(SceneError::Build(_))));
}

#[test]
fn fold_angle_readings_are_exclusive() {
    let (src, line) = broken("fold_angle = \"60 deg\"", "fold_angle = \"60 deg\"\ndihedral_angle = \"120 deg\"");
    let e = expect_error(&src, "pattern.dihedral_angle", line + 1);
    assert!(e.to_string().contains("exactly one"), "{e}");
    // The dihedral reading gives the same model.
    let (src, _) = broken("fold_angle = \"60 deg\"", "dihedral_angle = \"120 deg\"");
    let a = parse(&src).unwrap();
    let b = parse(&data("simple_fold.toml")).unwrap();
    match (a.pattern, b.pattern) {
        (PatternSpec::SimpleFold { fold_angle: x, .. }, PatternSpec::SimpleFold { fold_angle: y, .. }) => {
            assert_relative_eq!(x, y, epsilon = 1e-12)
        }
        _ => panic!("not a simple fold"),
    }
    let miura = data("miura_2x2.toml");
    let src = miura.replace("zigzag_fold_angle = \"80 deg\"", "zigzag_fold_angle = \"80 deg\"\nheight = \"1 mm\"");
    expect_error(&src, "pattern.height", line_of(&src, "height ="));
    let src = miura.replace("zigzag_fold_angle = \"80 deg\"", "facet_inclination = \"95 deg\"");
    expect_error(&src, "pattern.facet_inclination", line_of(&src, "facet_inclination"));
    let src = miura.replace("zigzag_fold_angle = \"80 deg\"", "height = \"18 mm\"");
    expect_error(&src, "pattern.height", line_of(&src, "height ="));
}

#[test]
fn node_sets_by_name_and_by_point() {
    let (src, line) = broken("nodes = \"top-edge\"", "nodes = \"top-edgee\"");
    let e = expect_error(&src, "supports[0].nodes", line);
    assert!(e.to_string().contains("top-edge,") || e.to_string().contains("top-edge"), "lists the sets: {e}");
    let (src, line) = broken("nodes = \"bottom-edge-mid\"", "nodes = { near = [0, \"1 kg\", 0] }");
    expect_error(&src, "probes[0].nodes.near[1]", line);
    let (src, line) = broken("nodes = \"bottom-edge-mid\"", "nodes = 3");
    expect_error(&src, "probes[0].nodes", line);
    // { near = ... } picks the node nearest to a point of the stress-free sheet.
    let s60 = 60f64.to_radians().sin() * 40.0;
    let (src, _) =
        broken("nodes = \"bottom-edge-mid\"", &format!("nodes = {{ near = [\"{s60} mm\", \"11 mm\", \"-59 mm\"] }}"));
    let scene = parse(&src).unwrap();
    assert!(matches!(scene.probes[0].nodes.selection, NodeSelection::Near(_)));
    let built = build(&scene).unwrap();
    assert_eq!(built.probes[0].nodes, built.node_sets["bottom-edge-mid"]);
}

#[test]
fn syntax_errors_have_lines() {
    let (src, line) = broken("poisson_ratio = 0.187", "poisson_ratio = = 0.187");
    let e = parse(&src).unwrap_err();
    assert!(matches!(e, SceneError::Syntax { .. }));
    assert_eq!(e.line(), Some(line), "{e}");
    let (src, line) = broken("rho_inf = 0.8", "rho_inf = 0.8\nrho_inf = 0.9");
    assert_eq!(parse(&src).unwrap_err().line(), Some(line + 1));
}

fn evaluate(built: &BuiltScene, times: usize) {
    let sys = &built.system;
    let mut ws = sys.workspace();
    let q = sys.reference_free();
    let v: Vec<f64> = (0..q.len()).map(|i| 1e-3 * ((i % 7) as f64 - 3.0)).collect();
    let mut f = vec![0.0; sys.dof_free()];
    let mut k = vec![0.0; sys.row_idx().len()];
    let mut c = vec![0.0; sys.row_idx().len()];
    for i in 0..times {
        let out = if i % 2 == 0 {
            Output { force: &mut f, stiffness: Some(&mut k), damping: Some(&mut c) }
        } else {
            Output { force: &mut f, stiffness: None, damping: None }
        };
        sys.evaluate(&mut ws, &q, &v, 1e-3 * i as f64, out).unwrap();
        assert!(f.iter().all(|x| x.is_finite()));
    }
    sys.energy(&mut ws, &q, &v, 0.0).unwrap();
}

#[test]
fn simple_fold_scene_builds_as_in_the_paper() {
    let scene = parse(&data("simple_fold.toml")).unwrap();
    assert_eq!(scene.title, "Simple fold under a 5.43 g payload");
    assert_relative_eq!(scene.sheet.thickness, 1.27e-4, max_relative = 1e-14);
    assert_relative_eq!(scene.sheet.youngs_modulus, 7.09e9, max_relative = 1e-14);
    assert_relative_eq!(scene.masses[0].mass, 5.43e-3, max_relative = 1e-14);
    assert!(matches!(scene.integrator.kind, IntegratorKind::GeneralizedAlpha { rho_inf } if rho_inf == 0.8));
    assert_relative_eq!(scene.integrator.time_step, 1e-4, max_relative = 1e-14);
    assert_eq!(scene.output.frame_interval, Some(1e-3));
    let built = build(&scene).unwrap();
    let sys = &built.system;
    assert_eq!(sys.dof_total(), 420);
    assert_eq!(sys.dof_free(), 375);
    assert_eq!(built.crease_connectors.len(), 5);
    for c in &built.crease_connectors {
        // 0.188 N/rad × 20 mm / 5 nodes (even distribution, as the paper).
        assert_relative_eq!(c.stiffness.unwrap(), 7.52e-4, max_relative = 1e-12);
        assert_relative_eq!(c.damping.unwrap(), 2e-8, max_relative = 1e-12);
        assert_relative_eq!(c.rest_angle, 60f64.to_radians(), epsilon = 1e-12);
    }
    assert_eq!(built.effects, ["membrane", "bending", "gravity", "masses", "crease_springs", "crease_damping"]);
    assert!(built.notes.is_empty(), "{:?}", built.notes);
    let effects = sys.effects().join("; ");
    assert!(effects.contains("gravity") && effects.contains("point masses (5)"), "{effects}");
    // Payload shared by the 5 bottom-edge nodes.
    assert_eq!(built.node_sets["bottom-edge"].len(), 5);
    let marker = &built.probes[0];
    assert_eq!((marker.name.as_str(), marker.kind), ("marker", ProbeKind::Position));
    assert_eq!(marker.nodes.len(), 1);
    let crease = &built.probes[1];
    assert_eq!(crease.kind, ProbeKind::FoldAngle);
    assert_eq!(crease.crease_nodes.len(), 5);
    assert_eq!(crease.crease_connectors, built.crease_connectors.iter().map(|c| c.connector).collect::<Vec<_>>());
    let summary = built.summary();
    assert!(summary.contains("420 DOF (375 free)"), "{summary}");
    // The model is consistent: at the stress-free reference only gravity acts.
    evaluate(&built, 2);
}

#[test]
fn effects_that_are_off_are_never_evaluated() {
    let src = data("simple_fold.toml")
        .replace("crease_damping = true", "crease_damping = false")
        .replace("gravity = true", "gravity = false");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(!built.system.effects().iter().any(|e| e.contains("gravity")), "{:?}", built.system.effects());
    assert!(!built.effects.iter().any(|e| e == "gravity" || e == "crease_damping"));
    assert!(built.crease_connectors.iter().all(|c| c.stiffness.is_some() && c.damping.is_none()));
    assert!(
        built.notes.iter().any(|n| n.contains("damping") && n.contains("not assembled")),
        "the summary says the damping was parsed but not assembled: {:?}",
        built.notes
    );
    assert!(built.summary().contains("crease_damping"));
    assert_eq!(built.counts(), Default::default(), "nothing evaluated while building");
    evaluate(&built, 4);
    let n = built.counts();
    assert!(n.crease_spring >= 4 * 5, "{n:?}");
    assert_eq!(n.crease_damper, 0, "{n:?}");
    assert_eq!(n.crease_actuator, 0, "{n:?}");
    assert_eq!((n.connector_spring, n.point_forces, n.nodal_moments), (0, 0, 0));

    // No crease term on → no crease connector at all.
    let src = data("simple_fold.toml")
        .replace("crease_damping = true", "crease_damping = false")
        .replace("crease_springs = true", "crease_springs = false");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(built.crease_connectors.is_empty());
    assert!(built.system.model().connectors().is_empty());
    assert_eq!(built.notes.len(), 2, "{:?}", built.notes);
    // The fold-angle probe still finds its crease nodes.
    assert_eq!(built.probes[1].crease_nodes.len(), 5);
    assert!(built.probes[1].crease_connectors.is_empty());

    // Damping only: no spring term is ever computed.
    let src = data("simple_fold.toml").replace("crease_springs = true", "crease_springs = false");
    let built = build(&parse(&src).unwrap()).unwrap();
    evaluate(&built, 3);
    let n = built.counts();
    assert_eq!(n.crease_spring, 0, "{n:?}");
    assert!(n.crease_damper > 0, "{n:?}");
    // Its potential (energy-conserving integration) is known — zero for the creases — and taking
    // it evaluates neither the absent spring nor the damper.
    let q = built.system.reference_free();
    let mut qc = vec![0.0; q.len()];
    built.system.potential(&mut built.system.workspace(), &q, &mut qc).expect("damper-only creases have a potential");
    assert_eq!(built.counts(), n, "the potential evaluated a crease term");

    // Masses off: parsed, not assembled.
    let src = data("simple_fold.toml").replace("masses = true", "masses = false");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(!built.system.effects().iter().any(|e| e.contains("point masses")));
    assert!(built.notes.iter().any(|n| n.contains("[[masses]]")), "{:?}", built.notes);
}

#[test]
fn plate_pendulum_with_ground_tsdas_builds() {
    let scene = parse(&data("plate_pendulum.toml")).unwrap();
    assert_eq!(scene.connectors.len(), 1);
    assert_eq!(scene.connectors[0].axis, [1.0, 0.0, 0.0]);
    assert_relative_eq!(scene.connectors[0].stiffness.unwrap(), 1e-4, max_relative = 1e-12);
    assert_relative_eq!(scene.gravity[1], -9.81);
    let built = build(&scene).unwrap();
    let sys = &built.system;
    // 3 × 5 nodes, 3 gvecs each; the 3 pinned nodes lose their positions.
    assert_eq!(sys.dof_total(), 135);
    assert_eq!(sys.dof_free(), 135 - 9);
    // 3 ground TSDAs on edge-y0 and one nodal moment.
    assert_eq!(sys.model().connectors().len(), 4);
    assert_eq!(built.effects, ["membrane", "bending", "gravity", "connectors", "loads"]);
    let tip = &built.probes[0];
    assert_eq!(tip.nodes.len(), 1);
    assert!((sys.model().nodes()[tip.nodes[0]].reference - ancf_element::Vec3::new(0.01, 0.04, 0.0)).norm() < 1e-15);
    evaluate(&built, 3);
    let n = built.counts();
    assert!(n.connector_spring > 0 && n.connector_damper > 0 && n.connector_actuator > 0, "{n:?}");
    assert!(n.point_forces > 0 && n.nodal_moments > 0, "{n:?}");
    assert_eq!((n.crease_spring, n.crease_damper, n.crease_actuator), (0, 0, 0));
    // The applied force is at the far corner, −1 mN along z.
    let mut ws = sys.workspace();
    let q = sys.reference_free();
    let zero = vec![0.0; q.len()];
    let mut f = vec![0.0; q.len()];
    sys.evaluate(&mut ws, &q, &zero, 0.0, Output { force: &mut f, stiffness: None, damping: None }).unwrap();
    let corner = built.node_sets["corner-x1y1"][0];
    let g = sys.model().nodes()[corner].position;
    let fz = f[sys.free_index(g, 2).unwrap()];
    assert_relative_eq!(fz, -1e-3, max_relative = 1e-9);

    // Everything off but the plates: no connectors, no loads.
    let src =
        data("plate_pendulum.toml").replace("connectors = true", "connectors = false").replace("loads = true", "");
    let built = build(&parse(&src).unwrap()).unwrap();
    assert!(built.system.model().connectors().is_empty());
    assert_eq!(built.notes.len(), 2, "{:?}", built.notes);
}

#[test]
fn miura_2x2_scene_builds() {
    let scene = parse(&data("miura_2x2.toml")).unwrap();
    assert!(matches!(scene.integrator.kind, IntegratorKind::Static { load_steps: 10 }));
    let built = build(&scene).unwrap();
    assert_eq!(built.system.dof_total(), 1755);
    assert_eq!(built.system.model().elements().len(), 16 * 9);
    assert!(!built.crease_connectors.is_empty());
    let zig = &built.probes[0];
    assert!(!zig.crease_connectors.is_empty());
    for &ci in &zig.crease_connectors {
        let info = built.crease_connectors.iter().find(|c| c.connector == ci).unwrap();
        assert_relative_eq!(info.rest_angle.abs(), 80f64.to_radians(), epsilon = 1e-9);
    }
    evaluate(&built, 2);
    let n = built.counts();
    assert!(n.crease_spring > 0 && n.crease_damper > 0 && n.crease_actuator > 0, "{n:?}");

    // The other readings of the fold state build the same model size.
    for state in ["straight_fold_angle = \"45.521 deg\"", "facet_inclination = \"50 deg\"", "height = \"11 mm\""] {
        let src = data("miura_2x2.toml").replace("zigzag_fold_angle = \"80 deg\"", state);
        let built = build(&parse(&src).unwrap()).unwrap_or_else(|e| panic!("{state}: {e}"));
        assert_eq!(built.system.dof_total(), 1755);
    }
}

#[test]
fn arbitrary_text_never_panics() {
    let base = data("simple_fold.toml");
    // Truncations and single-byte corruptions of a valid scene: errors, never panics.
    for cut in (0..base.len()).step_by(7) {
        if base.is_char_boundary(cut) {
            let _ = parse(&base[..cut]).map(|s| build(&s).map(|_| ()));
        }
    }
    for (i, _) in base.char_indices().step_by(11) {
        for junk in ["\"", "=", "[", "-", "9e99", "nan"] {
            let mut s = base.clone();
            s.replace_range(i..i + base[i..].chars().next().map_or(0, char::len_utf8), junk);
            let _ = parse(&s).map(|s| build(&s).map(|_| ()));
        }
    }
}
