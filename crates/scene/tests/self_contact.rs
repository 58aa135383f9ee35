//! `[effects] self_contact` and `[world] self_contact` through the scene: assembled only when on
//! (off, the system is the one without it), the crease pairs kept, bad input named by key and
//! line, and the all-pairs limit an error naming the effect.

mod common;

use common::{expect_error_in, line_of, PET_SHEET};
use origami_scene::{build, parse};
use std::path::Path;

/// A 120° simple fold of 2×2 elements per facet; `world` spliced into `[world]`.
fn scene(on: bool, world: &str, elements: usize) -> String {
    format!(
        r#"title = "fold"
{PET_SHEET}[pattern]
kind = "simple-fold"
facet_length = "20 mm"
facet_width = "20 mm"
fold_angle = "120 deg"
elements_per_facet = [{elements}, {elements}]

[world]
{world}

[effects]
self_contact = {on}

[integrator]
kind = "newmark"
time_step = "1 ms"
duration = "1 ms"
"#
    )
}

/// 8 plates, 4 per facet: of the 28 pairs the 2 × 6 in-facet neighbour pairs (every pair of a
/// 2×2 facet shares a node) are left out, the 16 across the crease kept — 16 connectors. Off,
/// nothing is assembled and a written law is a note.
#[test]
fn self_contact_is_assembled_only_when_on() {
    let on = build(&parse(&scene(true, "", 2)).unwrap()).unwrap();
    assert!(on.effects.iter().any(|e| e == "self_contact"), "{:?}", on.effects);
    assert_eq!(on.self_contact.len(), 16);
    assert_eq!(on.system.model().connectors().len(), 16);
    let mut ws = on.system.workspace();
    let q0 = on.system.reference_free();
    on.system.expand(&mut ws, &q0, &vec![0.0; q0.len()], 0.0);
    let gap = on.self_contact_gap(on.system.full_state(&ws)).unwrap();
    assert!(gap > 0.0, "the 120° fold is open: {gap:e}");
    let law = r#"self_contact = { stiffness = "1e10 N/m^3", exclusion_radius = "1 mm" }"#;
    let off = build(&parse(&scene(false, law, 2)).unwrap()).unwrap();
    assert!(off.self_contact.is_empty() && off.system.model().connectors().is_empty());
    assert!(off.notes.iter().any(|n| n.contains("[world] self_contact parsed but not assembled")), "{:?}", off.notes);
    let plain = build(&parse(&scene(false, "", 2)).unwrap()).unwrap();
    assert_eq!(off.system.col_ptr(), plain.system.col_ptr());
    let spec = parse(&scene(true, law, 2)).unwrap().self_contact.unwrap();
    assert_eq!((spec.stiffness, spec.exclusion_radius, spec.smoothing), (Some(1e10), Some(1e-3), None));
}

#[test]
fn bad_self_contact_input_is_named() {
    let base = Path::new("");
    let src = scene(true, r#"self_contact = { stiffness = "-1 N/m^3" }"#, 2);
    expect_error_in(&src, base, "world.self_contact.stiffness", line_of(&src, "self_contact = {"));
    let src = scene(true, r#"self_contact = { exclusion_radius = "2 s" }"#, 2);
    expect_error_in(&src, base, "world.self_contact.exclusion_radius", line_of(&src, "self_contact = {"));
    let src = scene(true, r#"self_contact = { smoothing = 0 }"#, 2);
    expect_error_in(&src, base, "world.self_contact.smoothing", line_of(&src, "self_contact = {"));
    // 2 × 6 × 6 = 72 plates: above the all-pairs limit.
    let err = build(&parse(&scene(true, "", 6)).unwrap()).err().expect("too many plates");
    let msg = err.to_string();
    assert!(msg.contains("effects.self_contact") && msg.contains("at most 64"), "{msg}");
}
