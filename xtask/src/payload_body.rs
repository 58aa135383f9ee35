//! The Miura-ori with its payload as a rigid body (issue 15 item 2) in `cargo xtask validate`:
//! `validation/scenes/miura-2x2-payload-body.toml` (a 40.56 g steel cylinder on a ball joint at
//! the corner) against the point-mass scene `miura-2x2.toml`, both as written (3 × 3 plates per
//! facet, 0.5 s; frames off). One figure (corner and payload heights, zigzag fold angle) and a section of
//! docs/validation.md with the differences in % of the point-mass run's range and the body's
//! rigidity error read from its probes. `cargo xtask validate --only payload-body` runs this part only
//! and writes the section to `target/xtask-work/payload-body.md`.

use crate::plot::{self, Chart, Series};
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use crate::validate::{figure_list, figures_dir, no_frames};

/// The body must stay rigid to this fraction of its size (issue 15).
const RIGIDITY_LIMIT: f64 = 1e-6;

/// Heading of this part's section of docs/validation.md (it follows the FOLD sections).
pub const HEADING: &str = "Miura-ori with the payload as a rigid body (issue 15)";

/// `(time, value)` of probe column `name`, one sample per time.
fn column(run: &Run, name: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let t = run.probes.column("time").ok_or("probes.csv has no time column")?;
    let y = run.probes.column(name).ok_or_else(|| format!("{}: no probe column {name}", run.label))?;
    let mut out = (Vec::new(), Vec::new());
    for (&ti, &yi) in t.iter().zip(y) {
        if out.0.last().map_or(true, |&l: &f64| ti > l) {
            out.0.push(ti);
            out.1.push(yi);
        }
    }
    Ok(out)
}

/// Linear interpolation of a history at `t`.
fn at((ts, ys): &(Vec<f64>, Vec<f64>), t: f64) -> f64 {
    let i = ts.partition_point(|&x| x < t).clamp(1, ts.len().max(2) - 1);
    let (t0, t1) = (ts[i - 1], ts[i]);
    let w = if t1 > t0 { ((t - t0) / (t1 - t0)).clamp(0.0, 1.0) } else { 0.0 };
    ys[i - 1] + w * (ys[i] - ys[i - 1])
}

/// Largest difference of `b` from `a` over `a`'s times, in % of `a`'s range.
fn difference_pct(a: &(Vec<f64>, Vec<f64>), b: &(Vec<f64>, Vec<f64>)) -> f64 {
    let (lo, hi) = a.1.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &y| (l.min(y), h.max(y)));
    let worst = a.0.iter().zip(&a.1).fold(0.0_f64, |m, (&t, &y)| m.max((at(b, t) - y).abs()));
    100.0 * worst / (hi - lo)
}

/// Largest relative change of the distance between two body-point probes.
fn rigidity(run: &Run, p: &str, q: &str) -> Result<f64, String> {
    let read = |name: &str| -> Result<Vec<[f64; 3]>, String> {
        let cols: Vec<_> =
            ["x", "y", "z"].iter().map(|c| column(run, &format!("{name}.{c}"))).collect::<Result<_, _>>()?;
        Ok((0..cols[0].1.len()).map(|i| [cols[0].1[i], cols[1].1[i], cols[2].1[i]]).collect())
    };
    let (a, b) = (read(p)?, read(q)?);
    let dist = |i: usize| ((0..3).map(|c| (a[i][c] - b[i][c]).powi(2)).sum::<f64>()).sqrt();
    let d0 = dist(0);
    Ok((0..a.len().min(b.len())).fold(0.0_f64, |m, i| m.max((dist(i) - d0).abs() / d0)))
}

fn millimetres(name: &str, (t, y): &(Vec<f64>, Vec<f64>)) -> Series {
    Series::line(name, t.iter().zip(y).map(|(t, y)| (*t, 1e3 * y)).collect())
}

/// The comparison, its figure and its section; false if it could not run or the body was not
/// rigid to [`RIGIDITY_LIMIT`].
pub fn full(runner: &mut Runner, md: &mut Md) -> bool {
    md.h2(HEADING);
    match compare(runner, md) {
        Ok(ok) => ok,
        Err(e) => {
            eprintln!("error: payload body: {e}");
            md.line(&format!("**Not produced:** {e}"));
            md.blank();
            false
        }
    }
}

fn compare(runner: &mut Runner, md: &mut Md) -> Result<bool, String> {
    let scene = |name: &str| -> Result<(toml::Table, String), String> {
        let (mut s, rel) = runner::base_scene(name)?;
        no_frames(&mut s);
        Ok((s, rel))
    };
    let (point_scene, point_rel) = scene("miura-2x2.toml")?;
    let (body_scene, body_rel) = scene("miura-2x2-payload-body.toml")?;
    let point = runner.run("payload-point-mass", &point_scene)?;
    let body = runner.run("payload-rigid-body", &body_scene)?;
    let corner = |run: &Run, c: &str| column(run, &format!("payload.{c}"));
    let (pz, bz) = (corner(&point, "z")?, corner(&body, "z")?);
    let (py, by) = (corner(&point, "y")?, corner(&body, "y")?);
    let (pzig, bzig) = (column(&point, "zigzag.fold_angle")?, column(&body, "zigzag.fold_angle")?);
    let (pstr, bstr) = (column(&point, "straight.fold_angle")?, column(&body, "straight.fold_angle")?);
    let center_z = column(&body, "payload-center.z")?;
    let rigid = rigidity(&body, "payload", "payload-bottom")?.max(rigidity(&body, "payload-center", "payload-bottom")?);
    let files = [
        chart(
            "miura-payload-body",
            "Miura-ori 2×2: payload as a point mass and as a rigid cylinder",
            "height (mm)",
            vec![
                millimetres("corner, point mass", &pz),
                millimetres("corner (joint), rigid body", &bz),
                millimetres("cylinder centre, rigid body", &center_z),
            ],
        ),
        chart(
            "miura-payload-body-angle",
            "Miura-ori 2×2: zigzag fold angle",
            "mean zigzag fold angle (deg)",
            vec![
                Series::line("point mass", pzig.0.iter().zip(&pzig.1).map(|(t, y)| (*t, y.to_degrees())).collect()),
                Series::line("rigid body", bzig.0.iter().zip(&bzig.1).map(|(t, y)| (*t, y.to_degrees())).collect()),
            ],
        ),
    ]
    .concat();
    let rows = vec![
        vec!["corner height (z)".to_string(), fmt_pct(difference_pct(&pz, &bz))],
        vec!["corner y".to_string(), fmt_pct(difference_pct(&py, &by))],
        vec!["zigzag fold angle".to_string(), fmt_pct(difference_pct(&pzig, &bzig))],
        vec!["straight fold angle".to_string(), fmt_pct(difference_pct(&pstr, &bstr))],
    ];
    md.line(&format!(
        "`{body_rel}` hangs the 40.56 g payload from the corner as a rigid steel cylinder (r = 6 mm, \
         L = 46 mm, centre 30 mm below the joint) on a ball joint, where `{point_rel}` puts it at the corner node \
         as a point mass. Both run as written (3×3 plates per facet, 0.5 s). The body swings about the joint while the sheet deploys, so \
         the corner feels the pendulum's reactions instead of a fixed weight. Difference of the rigid-body run from \
         the point-mass run, max over time, in % of the point-mass run's range:"
    ));
    md.blank();
    md.table(&["history", "max difference"], &rows);
    md.blank();
    let ok = rigid < RIGIDITY_LIMIT;
    md.line(&format!(
        "Rigidity: the distances between the body probes (joint, centre, bottom) change by at most {rigid:.1e} of \
         themselves ({}; limit {RIGIDITY_LIMIT:.0e}). Runs: point mass {} steps in {}, rigid body {} steps in {}.",
        if ok { "ok" } else { "FAILED" },
        point.summary.accepted_steps,
        fmt_s(point.wall_time()),
        body.summary.accepted_steps,
        fmt_s(body.wall_time())
    ));
    md.blank();
    figure_list(md, &files);
    Ok(ok)
}

fn chart(stem: &str, title: &str, y_label: &str, series: Vec<Series>) -> Vec<String> {
    let c = Chart { title, x_label: "time (s)", y_label, log_x: false, log_y: false, guides: Vec::new() };
    plot::chart(&figures_dir().join(stem), &c, &series).unwrap_or_else(|e| {
        eprintln!("warning: figure {stem} failed: {e}");
        Vec::new()
    })
}

/// `cargo xtask validate --only payload-body`: this part alone, its section in
/// `target/xtask-work/payload-body.md`.
pub fn only(runner: &mut Runner) -> Result<bool, String> {
    std::fs::create_dir_all(figures_dir()).map_err(|e| e.to_string())?;
    let mut md = Md::default();
    let ok = full(runner, &mut md);
    let path = runner::target_dir().join("xtask-work").join("payload-body.md");
    std::fs::write(&path, md.text()).map_err(|e| e.to_string())?;
    println!("wrote {}", path.display());
    Ok(ok)
}
