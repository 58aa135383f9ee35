//! Stress case 6b (issue 15 item 5): the bistable snap with a payload body on a ball joint at the
//! crease (`validation/stress/bistable-snap-payload-body.toml`).

use super::{not_completed, row, scene, Ctx, Out, Row};

/// Largest relative change of the distance between two body-point probes.
fn rigidity(o: &Out, p: &str, q: &str) -> Result<f64, String> {
    let read = |name: &str| -> Result<Vec<Vec<f64>>, String> {
        ["x", "y", "z"].iter().map(|c| o.col("probes.csv", &format!("{name}.{c}"))).collect()
    };
    let (a, b) = (read(p)?, read(q)?);
    let dist = |i: usize| ((0..3).map(|c| (a[c][i] - b[c][i]).powi(2)).sum::<f64>()).sqrt();
    let d0 = dist(0);
    Ok((0..a[0].len()).fold(0.0_f64, |m, i| m.max((dist(i) - d0).abs() / d0)))
}

pub(super) fn bistable_snap_payload_body(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "6b bistable snap with a payload body";
    let o = ctx.run("bistable-snap-payload-body", &scene("bistable-snap-payload-body.toml")?)?;
    if !o.completed() {
        not_completed(rows, case, &o);
        return Ok(());
    }
    let th = o.col("probes.csv", "crease.fold_angle")?;
    let last = *th.last().unwrap_or(&f64::NAN);
    let swing = {
        let x = o.col("probes.csv", "bob-bottom.x")?;
        let j = o.col("probes.csv", "bob-joint.x")?;
        x.iter().zip(&j).map(|(b, j)| (b - j).abs()).fold(0.0_f64, f64::max)
    };
    let rigid = rigidity(&o, "bob-joint", "bob-bottom")?;
    let g = o.max_growth();
    row(
        rows,
        case,
        "20 N with a 2.1 g sphere hanging from the crease: completes, ends on the mirror side (θ < −15°), no energy created, the body rigid to 1e-6",
        last < -15f64.to_radians() && g <= 1e-2 && rigid < 1e-6,
        format!(
            "{}; final θ {:.2}°, largest sideways swing of the sphere's bottom {:.2} mm, rigidity error {rigid:.1e}, energy growth {g:.1e} × scale",
            o.status(),
            last.to_degrees(),
            swing * 1e3
        ),
        o.wall,
    );
    Ok(())
}
