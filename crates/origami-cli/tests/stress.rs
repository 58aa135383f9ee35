//! Numerical-stability stress tests of the `origami` binary: FAST variants (coarse meshes, short
//! spans) of the scenes in `validation/stress/` (run in full by `cargo xtask stress`, which writes
//! `docs/robustness.md`). Each test states its pass criterion next to the assertion.

mod common;

use common::{run_scene_file, stderr, summary};
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("origami-stress-tests", name)
}

/// Write `scene` into `dir/<name>.toml` and run it into `dir/<name>`.
fn run_scene(dir: &Path, name: &str, scene: &str) -> (Output, PathBuf) {
    let out = dir.join(name);
    (run_scene_file(&dir.join(format!("{name}.toml")), scene, &out), out)
}

/// Run and require success; returns the output directory.
fn run_ok(dir: &Path, name: &str, scene: &str) -> PathBuf {
    let (o, out) = run_scene(dir, name, scene);
    assert!(o.status.success(), "{name} failed: {}", stderr(&o));
    out
}

/// A CSV file as named columns.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let (header, rows) = common::read_csv(path);
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// Energy columns of a run.
struct Energy {
    total_balance: Vec<f64>,
    /// kinetic + membrane + bending + crease + gravity.
    mechanical: Vec<f64>,
    actuator_work: Vec<f64>,
    /// Energy scale: max over time of |gravity| and kinetic.
    scale: f64,
}

fn energy(out: &Path) -> Energy {
    let e = Csv::read(&out.join("energy.csv"));
    let (k, m, b, c, g) = (e.col("kinetic"), e.col("membrane"), e.col("bending"), e.col("crease"), e.col("gravity"));
    let mechanical = (0..k.len()).map(|i| k[i] + m[i] + b[i] + c[i] + g[i]).collect();
    let scale = g.iter().chain(&k).fold(0.0f64, |a, v| a.max(v.abs()));
    Energy { total_balance: e.col("total_balance"), mechanical, actuator_work: e.col("actuator_work"), scale }
}

/// Largest |x_i − x_0|.
fn max_drift(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max((v - x[0]).abs()))
}

/// Mechanical energy minus its initial value minus the external work, at its largest.
fn max_energy_growth(e: &Energy) -> f64 {
    (0..e.mechanical.len())
        .map(|i| e.mechanical[i] - e.mechanical[0] - e.actuator_work[i])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Simple fold: facets `length` × 20 mm, PET, clamped top edge, payload on the bottom edge.
struct Fold<'a> {
    thickness: &'a str,
    length: &'a str,
    elements: &'a str,
    fold_angle: &'a str,
    crease: &'a str,
    payload: &'a str,
    gravity: bool,
    /// Extra tables (e.g. `[world]`).
    world: &'a str,
    loads: &'a str,
    integrator: &'a str,
    step: &'a str,
    duration: &'a str,
}

impl Fold<'_> {
    fn scene(&self) -> String {
        let Fold {
            thickness,
            length,
            elements,
            fold_angle,
            crease,
            payload,
            gravity,
            world,
            loads,
            integrator,
            step,
            duration,
        } = self;
        let loads_on = !loads.is_empty();
        format!(
            r#"
title = "stress: simple fold"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "{thickness}"
density = "1384 kg/m^3"
[pattern]
kind = "simple-fold"
facet_length = "{length}"
facet_width = "20 mm"
fold_angle = "{fold_angle}"
elements_per_facet = {elements}
[creases]
{crease}
[[supports]]
nodes = "top-edge"
kind = "clamped"
[[masses]]
nodes = "bottom-edge"
mass = "{payload}"
{loads}
{world}
[effects]
gravity = {gravity}
masses = true
crease_springs = true
crease_damping = {damping}
crease_actuation = {actuation}
loads = {loads_on}
[integrator]
{integrator}
time_step = "{step}"
duration = "{duration}"
[[probes]]
name = "marker"
nodes = "bottom-edge-mid"
[[probes]]
name = "crease"
kind = "fold-angle"
nodes = "crease"
[output]
vtk = false
"#,
            damping = crease.contains("damping"),
            actuation = crease.contains("actuator"),
        )
    }
}

const SOFT_CREASE: &str = r#"stiffness_per_length = "0.0188 N/rad""#;

/// Case 1 — through flat: a 20° fold, undamped, Newmark average acceleration in its
/// energy-conserving form; the payload swings the lower facet through flat into the mountain side
/// and back. FAST: a 1 mm sheet under 10 g (quarter period ≈ 20 ms) at 0.2 ms.
#[test]
fn through_flat_newmark_undamped() {
    let dir = temp_dir("through_flat");
    let fold = Fold {
        thickness: "1 mm",
        length: "20 mm",
        elements: "[2, 2]",
        fold_angle: "20 deg",
        crease: SOFT_CREASE,
        payload: "5.43 g",
        gravity: true,
        world: "[world]\ngravity = [0, 0, -98.1]",
        loads: "",
        integrator: "kind = \"newmark\"\nenergy_conserving = true",
        step: "0.2 ms",
        duration: "80 ms",
    };
    let out = run_ok(&dir, "fold", &fold.scene());
    let p = Csv::read(&out.join("probes.csv"));
    let th = p.col("crease.fold_angle");
    let t = p.col("time");
    // Passes through flat into the opposite fold, and comes back.
    let first_neg = th.iter().position(|&a| a < 0.0).expect("the fold angle changes sign (passes through flat)");
    assert!(th[first_neg..].iter().any(|&a| a > 0.0), "…and comes back through flat");
    assert!(th.iter().cloned().fold(f64::INFINITY, f64::min) < -0.1, "well into the opposite fold");
    // No jump: the payload's point-mass pendulum bound |θ̇| ≤ sqrt(2 g (1 − cos θ0) / L), the facet
    // mass and the crease spring only lower it; a factor 2 for the plate's own vibration.
    let dt = t[1] - t[0];
    let rate = (2.0 * 98.1 * (1.0 - 20f64.to_radians().cos()) / 0.020).sqrt();
    let bound = 2.0 * rate * dt;
    let jump = th.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
    assert!(jump <= bound, "largest jump {jump} rad per row > bound {bound}");
    // Energy balance, undamped: 1e-4 of the scale (the issue's criterion). The conserving form
    // holds it to the Newton tolerance (measured ≈ 1e-12); the plain trapezoidal rule drifts by
    // 7.4e-4 of the scale on this run (O(Δt²): 6.0e-3 at 1 ms).
    let e = energy(&out);
    let drift = max_drift(&e.total_balance);
    eprintln!("through flat: jump {jump:.4} rad (bound {bound:.4}), balance drift {:.2e} of scale", drift / e.scale);
    assert!(drift <= 1e-4 * e.scale, "balance drift {drift:e} J vs scale {:e} J", e.scale);
}

/// Case 1 on the paper's 0.127 mm sheet (t/w = 6.35e-3): the plain trapezoidal rule pumps energy
/// into the stiff membrane modes (3.3e-2 of the scale within 8 ms here; it blows up later, see
/// docs/robustness.md), the energy-conserving form keeps the balance to the Newton tolerance
/// through flat and back. FAST: 10 g, 0.1 ms, 8 ms (through flat at ≈ 4.4 ms and back by 8 ms).
#[test]
fn through_flat_paper_sheet_conserving_vs_trapezoidal() {
    let dir = temp_dir("through_flat_thin");
    let fold = |integrator| Fold {
        thickness: "0.127 mm",
        length: "20 mm",
        elements: "[2, 2]",
        fold_angle: "20 deg",
        crease: SOFT_CREASE,
        payload: "5.43 g",
        gravity: true,
        world: "[world]\ngravity = [0, 0, -98.1]",
        loads: "",
        integrator,
        step: "0.1 ms",
        duration: "8 ms",
    };
    let out = run_ok(&dir, "conserving", &fold("kind = \"newmark\"\nenergy_conserving = true").scene());
    let th = Csv::read(&out.join("probes.csv")).col("crease.fold_angle");
    let first_neg = th.iter().position(|&a| a < 0.0).expect("passes through flat");
    assert!(th[first_neg..].iter().any(|&a| a > 0.0), "…and comes back");
    let e = energy(&out);
    let kept = max_drift(&e.total_balance) / e.scale;
    let plain = energy(&run_ok(&dir, "trapezoidal", &fold("kind = \"newmark\"").scene()));
    let lost = max_drift(&plain.total_balance) / plain.scale;
    eprintln!("0.127 mm sheet: conserving drift {kept:.2e}, trapezoidal drift {lost:.2e} of scale");
    assert!(kept <= 1e-4, "energy-conserving balance drift {kept:e} of scale");
    // The contrast that makes the test mean something: were the conserving form to fall back to
    // the trapezoidal rule, the first assertion would fail.
    assert!(lost > 1e-3, "trapezoidal drift {lost:e}: the case no longer separates the schemes");
}

/// Case 2 — nearly closed: an actuator folds a 10° crease to 175° (facets nearly touching).
#[test]
fn nearly_closed_actuated_fold() {
    let dir = temp_dir("nearly_closed");
    // Per node: k = 1 N·mm/rad, so the static angle is 10° − M/k; M_end = −165° × k.
    let m_end = -(165f64.to_radians()) * 1.0;
    let crease = format!(
        "stiffness_per_node = \"1 N*mm/rad\"\ndamping_per_node = \"5e-3 N*mm*s/rad\"\n\
         actuator = {{ kind = \"ramp\", start_time = 0, end_time = \"50 ms\", end_moment = \"{m_end} N*mm\" }}"
    );
    let fold = Fold {
        thickness: "0.127 mm",
        length: "20 mm",
        elements: "[2, 2]",
        fold_angle: "10 deg",
        crease: &crease,
        payload: "0.01 g",
        gravity: false,
        world: "",
        loads: "",
        integrator: r#"kind = "generalized-alpha""#,
        step: "0.5 ms",
        duration: "100 ms",
    };
    let out = run_ok(&dir, "fold", &fold.scene());
    assert_eq!(summary(&out)["status"], "completed");
    let th = Csv::read(&out.join("probes.csv")).col("crease.fold_angle");
    let pi = std::f64::consts::PI;
    // Stays on its branch: within (0, π) throughout, no jump, monotone up to small wobbles.
    assert!(th.iter().all(|&a| a > 0.0 && a < pi), "left (0, π): {:?}", th.iter().cloned().fold(0.0, f64::max));
    let jump = th.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
    assert!(jump < 0.2, "jump {jump} rad between rows");
    let mut peak = th[0];
    for &a in &th {
        peak = peak.max(a);
        assert!(a > peak - 5f64.to_radians(), "fell back by more than 5° from {peak} to {a}");
    }
    let last = *th.last().unwrap();
    assert!(last > 170f64.to_radians(), "final fold angle {} deg", last.to_degrees());
}

/// Largest |Δz_a − Δz_b| of two histories' changes from their first value, over the times of
/// `a` that `b` has too (within 1e-9 s: the times are sums of steps).
fn history_difference((ta, za): (&[f64], &[f64]), (tb, zb): (&[f64], &[f64])) -> f64 {
    let mut worst = 0.0f64;
    for (t, z) in ta.iter().zip(za) {
        if let Some(j) = tb.iter().position(|s| (s - t).abs() <= 1e-9) {
            worst = worst.max(((z - za[0]) - (zb[j] - zb[0])).abs());
        }
    }
    worst
}

/// Case 3 — thin and stiff: thickness/width 1e-2, 1e-3, 1e-4 under the same payload, at the
/// scene's step and span (`validation/stress/thin-stiff.toml`; the full run adds the 8×8 mesh).
/// Newton converges at that step (no rejected step) on meshes 1×1, 2×2, 4×4 per facet; the 2×2
/// payload history is within 1 % of the 4×4 one; the condition estimate grows with slenderness.
/// (At 5× the step the 2 µm sheet on 4×4 needs halved steps where it wrinkles.)
#[test]
fn thin_and_stiff_sheets() {
    let dir = temp_dir("thin_stiff");
    let mut conds = Vec::new();
    for (i, thickness) in ["0.2 mm", "0.02 mm", "0.002 mm"].iter().enumerate() {
        let mut probes = Vec::new();
        for elements in ["[1, 1]", "[2, 2]", "[4, 4]"] {
            let fold = Fold {
                thickness,
                length: "20 mm",
                elements,
                fold_angle: "60 deg",
                crease: r#"stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad""#,
                payload: "1 g",
                gravity: true,
                world: "",
                loads: "",
                integrator: r#"kind = "generalized-alpha""#,
                step: "0.1 ms",
                duration: "20 ms",
            };
            let out = run_ok(&dir, &format!("t{i}-{}", &elements[1..2]), &fold.scene());
            let s = summary(&out);
            assert_eq!(s["status"], "completed", "{thickness} {elements}");
            assert_eq!(s["rejected_steps"], 0, "{thickness} {elements}: {}", s["rejections"]);
            assert_eq!(s["rejections"], serde_json::json!([]));
            let c = s["condition_estimate"].as_f64().expect("condition estimate");
            assert!(c.is_finite() && c > 1.0, "condition {c}");
            eprintln!("thickness {thickness}, mesh {elements}: condition {c:e}");
            if elements == "[4, 4]" {
                conds.push(c);
            }
            probes.push(Csv::read(&out.join("probes.csv")));
        }
        let z = probes[2].col("marker.z");
        let range = z.iter().map(|v| (v - z[0]).abs()).fold(0.0, f64::max);
        let (t2, z2, t4) = (probes[1].col("time"), probes[1].col("marker.z"), probes[2].col("time"));
        let diff = history_difference((&t2, &z2), (&t4, &z)) / range;
        eprintln!("thickness {thickness}: drop {range:e} m, 2×2 vs 4×4 {:.3} %", diff * 100.0);
        assert!(range > 1e-4 && diff < 0.01, "{thickness}: 2×2 vs 4×4 {diff}");
    }
    assert!(conds.windows(2).all(|w| w[1] > w[0]), "condition estimates {conds:?}");
}

/// Case 4 — large steps: generalized-α at 1×, 10×, 100× the step: no blow-up; against a run at
/// 0.1× the step the error grows with the order of the scheme from 1× to 10× (second order:
/// ~100-fold; measured order 1.64 here with ρ∞ = 0 on 1 × 1 elements, 1.87 and 1.99 in the full
/// runs; a first-order scheme would give ~1) and further at 100×.
#[test]
fn large_steps_generalized_alpha() {
    let dir = temp_dir("large_steps");
    let mut runs = Vec::new();
    for step in ["0.02 ms", "0.2 ms", "2 ms", "20 ms"] {
        let fold = Fold {
            thickness: "0.127 mm",
            length: "40 mm",
            elements: "[1, 1]",
            fold_angle: "60 deg",
            crease: r#"stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad""#,
            payload: "5.43 g",
            gravity: true,
            world: "",
            loads: "",
            // ρ∞ = 0: on this 1 × 1 mesh at ρ∞ = 0.8 (the default) the 100× run's mechanical
            // energy grows by 5.8 % of the scale, at ρ∞ = 0.5 by 0.48 %. (The full 2 × 2 scene in
            // `cargo xtask stress` keeps ρ∞ = 0.8.)
            integrator: "kind = \"generalized-alpha\"\nrho_inf = 0.0",
            step,
            duration: "0.1 s",
        };
        let out = run_ok(&dir, &format!("dt-{}", step.replace(' ', "")), &fold.scene());
        assert_eq!(summary(&out)["status"], "completed");
        let e = energy(&out);
        // No blow-up: mechanical energy ≤ initial + external work + 1e-3 × scale.
        let growth = max_energy_growth(&e);
        assert!(growth <= 1e-3 * e.scale, "{step}: energy grew by {growth:e} (scale {:e})", e.scale);
        let p = Csv::read(&out.join("probes.csv"));
        runs.push((p.col("time"), p.col("marker.z")));
    }
    // Errors against the 0.1× run (same start), at each run's own output times.
    let (t_ref, z_ref) = &runs[0];
    let err = |k: usize| history_difference((&runs[k].0, &runs[k].1), (t_ref, z_ref));
    let (e1, e10, e100) = (err(1), err(2), err(3));
    let order = (e10 / e1).log10();
    eprintln!("large steps: error 1× {e1:e} m, 10× {e10:e} m, 100× {e100:e} m; order {order:.2}");
    assert!((1.5..=2.5).contains(&order), "second order from 1× to 10×: {e1:e}, {e10:e} (order {order})");
    assert!(e100 > e10, "accuracy degrades further at 100×: {e10:e}, {e100:e}");
}

fn pendulum(integrator: &str, step: &str, duration: &str) -> String {
    format!(
        r#"
title = "stress: undamped soft pendulum"
[sheet]
youngs_modulus = "1 MPa"
poisson_ratio = 0.47
thickness = "1 mm"
density = "1100 kg/m^3"
[pattern]
kind = "plate"
size = ["100 mm", "100 mm"]
elements = [2, 2]
[[supports]]
nodes = "corner-x0y0"
kind = "pinned"
[[supports]]
nodes = "corner-x0y1"
kind = "pinned"
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y0"
stiffness = "0.1 N*mm/rad"
axis = [0, 1, 0]
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y1"
stiffness = "0.1 N*mm/rad"
axis = [0, 1, 0]
[effects]
gravity = true
connectors = true
[integrator]
{integrator}
time_step = "{step}"
duration = "{duration}"
newton = "modified"
[[probes]]
name = "tip"
nodes = {{ near = ["100 mm", "50 mm", 0] }}
[output]
vtk = false
"#
    )
}

/// Case 5 — long run of the undamped soft pendulum; and case 9 — the balance catches an
/// integrator's numerical dissipation (Newmark γ = 0.6). FAST: energy-conserving Newmark over
/// 0.5 s at 1 ms (the plain trapezoidal rule drifts past 1e-3 × scale after ≈ 0.25 s here — 0.06
/// of the scale at 1 s, see `cargo xtask stress`), generalized-α over 1 s at 5 ms.
#[test]
fn long_run_and_integrator_independent_balance() {
    let dir = temp_dir("long_run");
    let conserving = "kind = \"newmark\"\nenergy_conserving = true";
    let nm = energy(&run_ok(&dir, "newmark", &pendulum(conserving, "1 ms", "0.5 s")));
    let drift = max_drift(&nm.total_balance);
    eprintln!("energy-conserving newmark: balance drift {drift:e} J, scale {:e} J", nm.scale);
    assert!(drift <= 1e-3 * nm.scale, "Newmark balance drift {drift:e} vs scale {:e}", nm.scale);

    let ga = energy(&run_ok(&dir, "galpha", &pendulum(r#"kind = "generalized-alpha""#, "5 ms", "1 s")));
    let growth = max_energy_growth(&ga);
    eprintln!("generalized-alpha: energy growth {growth:e} J, scale {:e} J", ga.scale);
    assert!(growth <= 1e-3 * ga.scale, "generalized-α energy grew by {growth:e}");

    // Case 9: γ = 0.6, β = (γ + ½)²/4 dissipates numerically; no damper is on, so the balance,
    // computed from the elements and springs alone, must fall — by far more than the drift the
    // energy-conserving run keeps (and than a 1e-4 × scale floor). At 2.5 ms: Newmark's numerical
    // dissipation is proven for linear systems only, and on this nonlinear pendulum at 5 ms the
    // balance rises by up to 3.6e-6 J (7e-4 of the scale) on single steps. Before modified Newton
    // fell back to full Newton, those 5 ms steps failed (62 rejections) and the driver ran them
    // at 2.5 ms, where the fall is monotone.
    let diss =
        energy(&run_ok(&dir, "gamma06", &pendulum("kind = \"newmark\"\ngamma = 0.6\nbeta = 0.3025", "2.5 ms", "1 s")));
    let fall = diss.total_balance[0] - diss.total_balance.last().unwrap();
    eprintln!("newmark gamma 0.6: balance fell by {fall:e} J");
    assert!(fall > 10.0 * drift.max(1e-4 * diss.scale), "γ = 0.6 balance fell {fall:e}, conserving {drift:e}");
    assert!(diss.total_balance.windows(2).all(|w| w[1] <= w[0] + 1e-4 * diss.scale), "monotone decrease");
}

/// Case 6 — snap-through: a large force pushes the lower facet through flat into the mountain
/// side, against the crease spring; the run completes and reports its rejected steps.
#[test]
fn snap_through_by_force() {
    let dir = temp_dir("snap");
    // A 1 mm sheet: the facets must be stiffer than the crease, or the force just bends them.
    let fold = Fold {
        thickness: "1 mm",
        length: "20 mm",
        elements: "[2, 2]",
        fold_angle: "30 deg",
        crease: r#"stiffness_per_length = "0.188 N/rad"
damping_per_node = "1e-2 N*mm*s/rad""#,
        payload: "0.1 g",
        gravity: false,
        world: "",
        loads: "[[loads]]\nkind = \"force\"\nnodes = \"bottom-edge\"\nforce = [\"FORCE\", 0, 0]",
        integrator: r#"kind = "generalized-alpha""#,
        step: "0.5 ms",
        duration: "100 ms",
    };
    // The force pushes against the initial x offset of the lower facet (towards flat and beyond).
    let probe = run_ok(&dir, "probe", &fold.scene().replace("FORCE", "0 N").replace("\"100 ms\"", "\"0.5 ms\""));
    let x0 = Csv::read(&probe.join("probes.csv")).col("marker.x")[0];
    let force = if x0 > 0.0 { "-0.3 N" } else { "0.3 N" };
    let (o, out) = run_scene(&dir, "snap", &fold.scene().replace("FORCE", force));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    assert!(s["rejected_steps"].is_u64(), "rejected steps reported");
    let th = Csv::read(&out.join("probes.csv")).col("crease.fold_angle");
    let last = *th.last().unwrap();
    eprintln!("snap: x0 {x0}, final fold angle {} deg, rejected {}", last.to_degrees(), s["rejected_steps"]);
    assert!(last < -10f64.to_radians(), "ends in the opposite fold: {} deg", last.to_degrees());
}

/// Case 6 — a real bistable snap: `validation/stress/bistable-snap.toml` (a 20° fold with both
/// outer edges pinned — a von Mises arch whose crease line has a second stable position, the mirror
/// image across the plane of the edges, at fold angle ≈ −20°), shortened to 5 ms. 20 N on the crease
/// is above the limit load: it snaps through (at ≈ 1.5 ms, with step halvings) and is on the mirror
/// side by 5 ms (energy-decaying scheme, α = 0.05: measured θ −19.2°, crease x 6.96 mm vs mirror
/// 6.84 mm, 20 rejected steps); 10 N is below and stays.
/// Generalized-α at this step creates energy here (it then snaps spuriously at 10 N over 50 ms,
/// see `cargo xtask stress`), which summary.json's energy monitor must report.
#[test]
fn bistable_fold_snaps_through_above_the_limit_load_only() {
    let dir = temp_dir("bistable");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../validation/stress/bistable-snap.toml");
    let base = std::fs::read_to_string(path).unwrap().replace("duration = \"20 ms\"", "duration = \"5 ms\"");
    assert!(base.contains("\"20 N\"") && base.contains("duration = \"5 ms\""), "scene changed: update this test");
    // Mirror of the crease (0, −L) across the line from the top edge (0, 0) to the bottom edge.
    let (l, a) = (0.020f64, 20f64.to_radians());
    let (bx, bz) = (l * a.sin(), -l - l * a.cos());
    let n = (bx * bx + bz * bz).sqrt();
    let along = -l * bz / n;
    let mirror = 2.0 * along * bx / n;

    let out = run_ok(&dir, "above", &base);
    let p = Csv::read(&out.join("probes.csv"));
    let (th, x) = (p.col("crease.fold_angle"), p.col("apex.x"));
    let s = summary(&out);
    let (last, xl) = (*th.last().unwrap(), *x.last().unwrap());
    eprintln!(
        "bistable 20 N: θ {:.2}°, x {:.3} mm (mirror {:.3}), rejected {}",
        last.to_degrees(),
        xl * 1e3,
        mirror * 1e3,
        s["rejected_steps"]
    );
    assert!(last < -15f64.to_radians(), "ends on the mirror side: {} deg", last.to_degrees());
    assert!((xl - mirror).abs() <= 0.1 * mirror, "crease x {xl} vs mirror {mirror}");
    assert!(s["rejected_steps"].as_u64().is_some_and(|r| r > 0), "the snap needs (and reports) retried steps");
    // Each rejected attempt is listed with its time, step, reason and worst DOF.
    let log = s["rejections"].as_array().expect("rejections listed");
    assert_eq!(log.len() as u64, s["rejected_steps"].as_u64().unwrap().min(100));
    for r in log {
        let t = r["time"].as_f64().unwrap();
        assert!((0.0..0.005).contains(&t) && r["step_size"].as_f64().unwrap() > 0.0, "{r}");
        assert!(!r["reason"].as_str().unwrap().is_empty(), "{r}");
        assert!(r["worst_dof_description"].as_str().unwrap().contains("node"), "{r}");
    }
    assert!(s["energy_balance"]["max_growth"].as_f64().unwrap() <= 1e-2, "{}", s["energy_balance"]);
    assert!(s["energy_balance"]["warning"].is_null());

    let below = base.replace("\"20 N\"", "\"10 N\"");
    let out = run_ok(&dir, "below", &below);
    let th = Csv::read(&out.join("probes.csv")).col("crease.fold_angle");
    let min = th.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(min > 15f64.to_radians(), "10 N is below the limit load: min θ {} deg", min.to_degrees());

    // Generalized-α on the same scene: energy is created, and the summary says so (stderr too).
    let ga = below.replace(
        "kind = \"newmark\"\nenergy_conserving = true\nenergy_dissipation = 0.05",
        "kind = \"generalized-alpha\"",
    );
    assert_ne!(ga, below);
    let (o, out) = run_scene(&dir, "galpha", &ga);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    let growth = s["energy_balance"]["max_growth"].as_f64().unwrap();
    eprintln!("bistable 10 N, generalized-α: energy growth {growth:.2e} of scale");
    assert!(growth > 1e-2 && s["energy_balance"]["warning"].is_string(), "{}", s["energy_balance"]);
    assert!(stderr(&o).contains("created energy"), "{}", stderr(&o));
}

/// Case 7 (Miura variant of cli.rs's diverging run): an absurd step, no halvings → exit 1 with
/// time, residual and worst DOF; probes.csv intact up to the last good step.
#[test]
fn miura_divergence_is_diagnosed() {
    let dir = temp_dir("miura_diverge");
    let scene = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "miura-ori"
cells = [1, 1]
a = "20 mm"
b = "20 mm"
gamma = "60 deg"
zigzag_fold_angle = "80 deg"
elements_per_facet = [1, 1]
[creases]
stiffness_per_length = "0.188 N/rad"
[[supports]]
nodes = "corner-00"
kind = "pinned"
[[supports]]
nodes = "corner-10"
kind = "pinned"
[[masses]]
nodes = "corner-01"
mass = "40.56 g"
[effects]
gravity = true
masses = true
crease_springs = true
[integrator]
kind = "generalized-alpha"
time_step = "50 ms"
duration = "2 s"
max_step_halvings = 0
[[probes]]
name = "payload"
nodes = "corner-01"
[output]
vtk = false
"#;
    let (o, out) = run_scene(&dir, "miura", scene);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("failed: time step failed at t = "), "{msg}");
    assert!(msg.contains("residual") && msg.contains("worst DOF"), "{msg}");
    assert!(msg.contains("node") && msg.contains("element"), "worst DOF names node and element: {msg}");
    assert!(!msg.contains("panicked"));
    let s = summary(&out);
    assert_eq!(s["status"], "failed");
    let accepted = s["accepted_steps"].as_u64().unwrap() as usize;
    let p = Csv::read(&out.join("probes.csv"));
    assert_eq!(p.rows.len(), accepted + 1, "initial state + every accepted step");
    assert!(p.rows.iter().flatten().all(|v| v.is_finite()), "no NaN written");
    let t_last = p.rows.last().unwrap()[0];
    assert!((t_last - s["final_time"].as_f64().unwrap()).abs() < 1e-12);
}
