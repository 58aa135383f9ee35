//! Tests of the accuracy study's pieces (no run).

use super::*;

#[test]
fn the_cheapest_run_at_least_as_accurate_is_chosen() {
    // (error, cost): the cheapest is not the least accurate one that qualifies.
    let runs = [(1e-3, 0.5), (4e-4, 0.2), (1e-4, 0.9), (f64::NAN, 0.01), (1e-6, f64::NAN)];
    assert_eq!(cheapest_as_accurate(&runs, 1e-3), Some(1));
    assert_eq!(cheapest_as_accurate(&runs, 4e-4), Some(1));
    assert_eq!(cheapest_as_accurate(&runs, 3.9e-4), Some(2));
    // Only the failed (NaN) runs would be that accurate.
    assert_eq!(cheapest_as_accurate(&runs, 1e-5), None);
}

#[test]
fn adaptive_scene_asks_for_the_accuracy_from_the_compared_step() {
    let t = adaptive_scene(&super::super::PROBLEMS[1], 1e-3).unwrap();
    let get = |k: &str| crate::data::get(&t, k).cloned();
    assert_eq!(get("integrator.adaptive"), Some(toml::Value::Boolean(true)));
    assert_eq!(get("integrator.accuracy"), Some(toml::Value::Float(1e-3)));
    assert_eq!(get("integrator.time_step"), Some(toml::Value::String(format!("{STEP_MS} ms"))));
    assert_eq!(get("pattern.elements").and_then(|v| v.as_array().map(|a| a.len())), Some(2));
}
