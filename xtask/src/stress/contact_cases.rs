//! Stress cases with contact: a drop onto the ground (case 10) and a fold closed flat against
//! itself (case 11).

use super::{not_completed, row, scene, Ctx, Row};

/// Thickness of the drop scene's sheet and its ground plane (point, unit normal).
const THICKNESS: f64 = 1.27e-4;
const GROUND_POINT: [f64; 3] = [0.020, 0.0, -0.001];
const GROUND_NORMAL: [f64; 3] = [-0.2, 0.0, 1.0];
/// Friction coefficient and the default slip velocity ε of the regularisation (m/s).
const MU: f64 = 0.3;
const SLIP_VELOCITY: f64 = 1e-4;

pub(super) fn ground_drop(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "10 drop onto the ground";
    let o = ctx.run("ground-drop", &scene("ground-drop.toml")?)?;
    if !o.completed() {
        not_completed(rows, case, &o);
        return Ok(());
    }
    let growth = o.max_growth();
    row(
        rows,
        case,
        "completes; energy never grows (energy-decaying form, ≤ 1e-6 × scale)",
        growth <= 1e-6,
        format!(
            "{}; growth {growth:.1e} × scale (the rejected steps are Newton stalls at impact: the friction \
             tangent is not symmetric and the Cholesky path solves its symmetric part)",
            o.status()
        ),
        o.wall,
    );
    let t = o.col("probes.csv", "time")?;
    let len = GROUND_NORMAL.iter().map(|c| c * c).sum::<f64>().sqrt();
    let (mut worst, mut final_pen, mut moved) = (f64::MIN, f64::MIN, 0.0_f64);
    // Resting on the slope, regularised friction creeps at w with μ w/√(w² + ε²) = tan θ.
    let ratio = GROUND_NORMAL[0].abs() / GROUND_NORMAL[2] / MU;
    let creep = SLIP_VELOCITY * ratio / (1.0 - ratio * ratio).sqrt();
    let last = t.len() - 1;
    let first_of_tail = t.iter().position(|&s| s >= t[last] - 0.010).unwrap_or(last);
    for corner in ["c00", "c10", "c11", "c01"] {
        let xyz: Vec<Vec<f64>> =
            ["x", "y", "z"].iter().map(|c| o.col("probes.csv", &format!("{corner}.{c}"))).collect::<Result<_, _>>()?;
        let pen = |i: usize| {
            let h: f64 = (0..3).map(|c| GROUND_NORMAL[c] / len * (xyz[c][i] - GROUND_POINT[c])).sum();
            0.5 * THICKNESS - h
        };
        worst = (0..t.len()).map(pen).fold(worst, f64::max);
        final_pen = final_pen.max(pen(last));
        let d: f64 = (0..3).map(|c| (xyz[c][last] - xyz[c][first_of_tail]).powi(2)).sum::<f64>().sqrt();
        moved = moved.max(d);
    }
    let speed = moved / (t[last] - t[first_of_tail]);
    row(
        rows,
        case,
        "at the end every corner rests at the static penetration (< 1 % of t) and creeps down the slope at the \
         regularised-friction speed ε r/√(1 − r²), r = tan θ/μ (within 2 %)",
        final_pen.abs() < 0.01 * THICKNESS && (speed / creep - 1.0).abs() < 0.02,
        format!(
            "final penetration {:.2e} t; creep {speed:.3e} m/s against {creep:.3e} m/s; largest dynamic corner \
             penetration {:.2} t (corners lie outside the outermost Gauss points)",
            final_pen / THICKNESS,
            worst / THICKNESS
        ),
        0.0,
    );
    Ok(())
}

/// Case 11: `closed-flat.toml`, a fold driven past flat with self-contact.
pub(super) fn closed_flat(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "11 fold closed flat (self-contact)";
    let o = ctx.run("closed-flat", &scene("closed-flat.toml")?)?;
    if !o.completed() {
        not_completed(rows, case, &o);
        return Ok(());
    }
    let rejected = o.summary.as_ref().map_or(usize::MAX, |s| s.rejected_steps);
    let growth = o.max_growth();
    row(
        rows,
        case,
        "completes with no rejected step at the scene's 0.25 ms step; the energy minus the actuator's work never \
         grows (energy-decaying form, ≤ 1e-6 × scale)",
        rejected == 0 && growth <= 1e-6,
        format!("{}; growth {growth:.1e} × scale", o.status()),
        o.wall,
    );
    let gap = o.col("probes.csv", origami_run::SELF_CONTACT_GAP_COLUMN)?;
    let angle = o.col("probes.csv", "crease.fold_angle")?;
    let min = gap.iter().copied().filter(|g| g.is_finite()).fold(f64::INFINITY, f64::min);
    let last_gap = gap.last().copied().unwrap_or(f64::NAN);
    let last_angle = angle.last().copied().unwrap_or(f64::NAN).to_degrees();
    row(
        rows,
        case,
        "every pair of sample points that takes part stays ≥ 0.9 t apart, and the facets end in contact (< 1.2 t)",
        min + THICKNESS >= 0.9 * THICKNESS && last_gap + THICKNESS < 1.2 * THICKNESS,
        format!(
            "min gap / t = {:.3}; at the end {:.3} t with the crease at {last_angle:.2}° (the crease nodes bend past \
             flat inside the exclusion radius)",
            min / THICKNESS + 1.0,
            last_gap / THICKNESS + 1.0
        ),
        0.0,
    );
    Ok(())
}
