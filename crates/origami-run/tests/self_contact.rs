//! The closed-flat fold with self-contact through the run pipeline (a coarse version of stress
//! case 11, `validation/stress/closed-flat.toml`, at 2×2 elements per facet): a crease actuator
//! drives a 120° simple fold towards 200°; self-contact stops it with the facets about a
//! thickness apart, with no rejected step at the scene's step and no energy growth.

use origami_run::{load_scene_text, run, RunOptions, RunStatus, SELF_CONTACT_GAP_COLUMN};
use std::path::Path;
use std::sync::Arc;

const THICKNESS: f64 = 1.27e-4;

/// The stress scene at 2×2 elements per facet with the default self-contact law (k = E/(10⁴ t):
/// the first contacting Gauss row lies 3.3 mm from the crease here, twice as far as at 4×4, and
/// takes a quarter of the pressure), self-contact on or off.
fn scene(self_contact: bool) -> String {
    let src = include_str!("../../../validation/stress/closed-flat.toml");
    let out = src
        .replace("elements_per_facet = [4, 4]", "elements_per_facet = [2, 2]")
        .replace("self_contact = { stiffness = \"2.2e10 N/m^3\" }\n", "")
        .replace("self_contact = true", &format!("self_contact = {self_contact}"));
    assert!(!out.contains("self_contact = { stiffness"), "the scene's law is replaced by the default");
    out
}

/// A CSV file's header and rows.
type Table = (Vec<String>, Vec<Vec<f64>>);

fn table(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Runs `src` into `target/tmp/<name>`; the summary and probes.csv.
fn run_scene(name: &str, src: &str) -> (origami_run::RunSummary, Table) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    let built = Arc::new(load_scene_text(src, &path, &dir, &[]).unwrap());
    let options = RunOptions::new("scene.toml", dir.join("out"));
    let summary = run(&built, &options, &mut ()).unwrap();
    (summary, table(&options.out.join("probes.csv")))
}

/// Every recorded state keeps the mid-surfaces ≥ 0.9 t apart (the smallest distance over every
/// pair of sample points that takes part), no step is rejected at the scene's 0.25 ms step, the
/// energy minus the actuator's work never grows beyond its start (energy-decaying scheme; the
/// summary's growth, ≤ 1e-6 of the energy scale), and the facets end in contact. Without
/// self-contact the same fold passes through itself.
#[test]
fn a_fold_driven_past_flat_stops_a_thickness_apart() {
    let (summary, (header, rows)) = run_scene("self-contact-closed-flat", &scene(true));
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.failure);
    let gap_col = header.iter().position(|h| h == SELF_CONTACT_GAP_COLUMN).expect("the gap column");
    let angle_col = header.iter().position(|h| h == "crease.fold_angle").unwrap();
    let gaps: Vec<f64> = rows.iter().map(|r| r[gap_col]).filter(|g| g.is_finite()).collect();
    let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let last = rows.last().unwrap();
    eprintln!(
        "min gap {:.3} t, final gap {:.3} t, final angle {:.2} deg, {} rejected, growth {:e}",
        min_gap / THICKNESS + 1.0,
        last[gap_col] / THICKNESS + 1.0,
        last[angle_col].to_degrees(),
        summary.rejected_steps,
        summary.energy_balance.max_growth
    );
    assert_eq!(summary.rejected_steps, 0, "{:?}", summary.rejections);
    assert!(min_gap + THICKNESS >= 0.9 * THICKNESS, "min gap {:.3} t", min_gap / THICKNESS + 1.0);
    assert!(summary.energy_balance.max_growth <= 1e-6, "growth {:e}", summary.energy_balance.max_growth);
    assert!(last[gap_col] + THICKNESS < 1.2 * THICKNESS, "the facets end a thickness apart");
    assert!(last[angle_col].to_degrees() > 170.0, "final angle {}", last[angle_col].to_degrees());

    let (free, (header, rows)) = run_scene("self-contact-closed-flat-off", &scene(false));
    assert_eq!(free.status, RunStatus::Completed, "{:?}", free.failure);
    assert!(!header.iter().any(|h| h == SELF_CONTACT_GAP_COLUMN));
    let angle_col = header.iter().position(|h| h == "crease.fold_angle").unwrap();
    assert!(rows.last().unwrap()[angle_col].to_degrees() > 190.0, "without contact the fold passes flat");
}
