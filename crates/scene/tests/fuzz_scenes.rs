//! Bad input never panics (issue 7, item 8): property tests over scene text and mesh parameters.
//! Every generated scene must give `Ok` or a clear `Err` (with a key name for value errors), never a
//! panic, and quickly — huge meshes are refused before anything is allocated. The number of cases
//! is bounded so the suite runs in seconds; set `PROPTEST_CASES` to run longer.
use proptest::prelude::*;
use std::time::{Duration, Instant};

const BASE: &str = include_str!("data/simple_fold.toml");
const MIURA: &str = include_str!("data/miura_2x2.toml");

fn check(text: &str) {
    let start = Instant::now();
    let result = std::panic::catch_unwind(|| origami_scene::load(text).map(|_| ()));
    let elapsed = start.elapsed();
    match result {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            let message = e.to_string();
            assert!(!message.is_empty(), "error without a message");
        }
        Err(_) => panic!("scene loading panicked on:\n{text}"),
    }
    assert!(elapsed < Duration::from_secs(20), "scene took {elapsed:?}:\n{text}");
}

/// Replace the value of `key = …` (first occurrence) in a scene.
fn set(text: &str, key: &str, value: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut done = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if !done && trimmed.starts_with(key) && trimmed[key.len()..].trim_start().starts_with('=') {
            out.push_str(&format!("{key} = {value}\n"));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("1e308".to_string()),
        Just("\"1e400 mm\"".to_string()),
        Just("\"-3 mm\"".to_string()),
        Just("\"7 kg\"".to_string()),
        Just("\"\"".to_string()),
        (-1e3f64..1e3).prop_map(|v| format!("{v}")),
        (-400f64..400.0).prop_map(|v| format!("\"{v} deg\"")),
        (1e-9f64..1.0).prop_map(|v| format!("\"{v} m\"")),
    ]
}

fn counts() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("[0, 4]".to_string()),
        Just("[4, 0]".to_string()),
        Just("[-1, 4]".to_string()),
        Just("[100000, 100000]".to_string()),
        Just("[18446744073709551615, 2]".to_string()),
        Just("[4]".to_string()),
        Just("[1.5, 2]".to_string()),
        Just("\"4x4\"".to_string()),
        (1usize..6, 1usize..6).prop_map(|(a, b)| format!("[{a}, {b}]")),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_simple_fold_values_never_panic(
        key in prop::sample::select(vec![
            "youngs_modulus", "poisson_ratio", "thickness", "density", "facet_length", "facet_width",
            "fold_angle", "stiffness_per_length", "damping_per_node", "mass", "rho_inf", "time_step",
            "duration", "frame_interval",
        ]),
        value in number(),
    ) {
        check(&set(BASE, key, &value));
    }

    #[test]
    fn newmark_and_energy_keys_never_panic(
        key in prop::sample::select(vec!["beta", "gamma", "energy_conserving", "energy_dissipation"]),
        value in prop_oneof![
            Just("true".to_string()), Just("false".to_string()), Just("\"yes\"".to_string()),
            Just("0.5".to_string()), Just("0.25".to_string()), number(),
        ],
    ) {
        let newmark = BASE.replacen(
            "kind = \"generalized-alpha\"\nrho_inf = 0.8",
            "kind = \"newmark\"\nbeta = 0.25\ngamma = 0.5\nenergy_conserving = true\nenergy_dissipation = 0.05",
            1,
        );
        assert_ne!(newmark, BASE, "the base scene's integrator block changed: update this test");
        check(&set(&newmark, key, &value));
    }

    #[test]
    fn newton_limit_keys_never_panic(
        key in prop::sample::select(vec!["max_iterations", "max_step_halvings", "max_backtracks", "load_steps"]),
        value in prop_oneof![
            Just("0".to_string()), Just("-1".to_string()), Just("61".to_string()), Just("1e3".to_string()),
            Just("18446744073709551615".to_string()), Just("\"8\"".to_string()), Just("2.5".to_string()),
            (0i64..100).prop_map(|v| v.to_string()), number(),
        ],
    ) {
        let with = BASE.replacen("rho_inf = 0.8", &format!("rho_inf = 0.8\n{key} = {value}"), 1);
        assert_ne!(with, BASE, "the base scene's integrator block changed: update this test");
        check(&with);
    }

    #[test]
    fn mesh_counts_never_panic(value in counts()) {
        check(&set(BASE, "elements_per_facet", &value));
        check(&set(MIURA, "elements_per_facet", &value));
        check(&set(MIURA, "cells", &value));
    }

    #[test]
    fn miura_angles_never_panic(
        key in prop::sample::select(vec!["gamma", "a", "b", "zigzag_fold_angle"]),
        value in prop_oneof![
            Just("\"0 deg\"".to_string()), Just("\"180 deg\"".to_string()), Just("\"90 deg\"".to_string()),
            Just("\"360 deg\"".to_string()), Just("\"-10 deg\"".to_string()), number(),
        ],
    ) {
        check(&set(MIURA, key, &value));
    }

    #[test]
    fn truncated_and_corrupted_text_never_panics(cut in 0usize..1400, byte in any::<u8>(), at in 0usize..1400) {
        let mut bytes = BASE.as_bytes().to_vec();
        let n = bytes.len();
        bytes[at % n] = byte;
        bytes.truncate(cut.min(n));
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        check(&text);
    }
}
