//! The FOLD-pattern scenes of `cargo xtask validate` (issue 12 item 8): the paper's Miura-ori as a
//! FOLD file against its generator, the third-party Miura-ori (rigidly folded by `rigid_fold`)
//! deploying under gravity, the waterbomb base
//! folded by `fold-to` actuation, the square twist released from its folded form. One figure per
//! scene (fold angles or a marker against time / load factor) and a section of docs/validation.md;
//! `--quick` checks the FOLD Miura-ori against its generator on a coarse mesh and the waterbomb
//! base's acceptance (90 % of its angles, no rejected load level).

use crate::data;
use crate::numerics::compare;
use crate::plot::{self, Chart, Series};
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use crate::validate::{figure_list, figures_dir, no_frames, variant};
use toml::Value;

/// The FOLD Miura-ori may differ from its generator by this much (% of the payload's range).
const SAME_AS_GENERATOR_PCT: f64 = 1e-4;
/// Waterbomb acceptance: each probe's mean fold angle within this many degrees of 0.9 × its file
/// angle (the per-node check is `crates/scene/tests/waterbomb_fold_to.rs`).
const WATERBOMB_TOLERANCE_DEG: f64 = 4.0;
/// Span of the full Miura comparison (s): the mesh study's span, so its generator run is reused.
const MIURA_SPAN: f64 = 0.1;

/// A FOLD scene of `validation/scenes/` with its `pattern.file` made absolute (the runs read their
/// scene from a work folder): relative to the scenes folder, or in `ORIGAMI_FOLD_DIR` when that is
/// set and the file is not there (a git worktree has no `../shared` beside it).
fn fold_scene(name: &str) -> Result<(toml::Table, String), String> {
    let (mut table, src) = runner::base_scene(name)?;
    let file = data::get(&table, "pattern.file").and_then(|v| v.as_str()).ok_or(format!("{name}: no pattern.file"))?;
    let mut path = runner::root().join("validation").join("scenes").join(file);
    if let (false, Some(dir)) = (path.exists(), std::env::var_os("ORIGAMI_FOLD_DIR")) {
        path = std::path::PathBuf::from(dir).join(path.file_name().unwrap_or_default());
    }
    data::set_key(&mut table, "pattern.file", Value::String(path.display().to_string()));
    Ok((table, src))
}

/// `(time, value)` of column `name` of a run's probes, one sample per time.
fn column(run: &Run, name: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let t = run.probes.column("time").ok_or("probes.csv has no time column")?;
    let y = run.probes.column(name).ok_or_else(|| format!("{}: no probe column {name}", run.label))?;
    let (mut ts, mut ys) = (Vec::new(), Vec::new());
    for (&ti, &yi) in t.iter().zip(y) {
        if ts.last().is_some_and(|&l: &f64| ti <= l) {
            continue;
        }
        ts.push(ti);
        ys.push(yi);
    }
    Ok((ts, ys))
}

fn chart(stem: &str, title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Vec<String> {
    let c = Chart { title, x_label, y_label, log_x: false, log_y: false, guides: Vec::new() };
    plot::chart(&figures_dir().join(stem), &c, &series).unwrap_or_else(|e| {
        eprintln!("warning: figure {stem} failed: {e}");
        Vec::new()
    })
}

fn degrees(name: &str, (t, y): &(Vec<f64>, Vec<f64>)) -> Series {
    Series::line(name, t.iter().zip(y).map(|(t, y)| (*t, y.to_degrees())).collect())
}

fn millimetres(name: &str, (t, y): &(Vec<f64>, Vec<f64>)) -> Series {
    let y0 = y.first().copied().unwrap_or(0.0);
    Series::line(name, t.iter().zip(y).map(|(t, y)| (*t, 1e3 * (y - y0))).collect())
}

fn run_row(run: &Run) -> Vec<String> {
    let s = &run.summary;
    vec![
        s.plate_elements.to_string(),
        s.dof_free.to_string(),
        s.accepted_steps.to_string(),
        s.rejected_steps.to_string(),
        s.newton_iterations.to_string(),
        fmt_s(run.wall_time()),
    ]
}

const RUN_HEADER: [&str; 6] = ["elements", "free DOF", "steps", "rejected", "Newton its", "wall"];

/// The FOLD Miura-ori and its generator over `span` s at `mesh` plates per facet; the FOLD scene
/// gets the element size that gives the same mesh (20 mm sides). Returns both runs and the max
/// difference of the payload's vertical displacement in % of its range.
fn miura_pair(runner: &mut Runner, mesh: i64, span: f64) -> Result<(Run, Run, f64), String> {
    let (gen, _) = runner::base_scene("miura-2x2.toml")?;
    let (fold, _) = fold_scene("miura-2x2-fold.toml")?;
    let mesh_value = Value::Array(vec![Value::Integer(mesh), Value::Integer(mesh)]);
    let mut g =
        variant(&gen, &[("pattern.elements_per_facet", mesh_value), ("integrator.duration", Value::Float(span))]);
    no_frames(&mut g);
    let size = format!("{} mm", 20.0 / mesh as f64 + 0.001);
    let mut f =
        variant(&fold, &[("pattern.element_size", Value::String(size)), ("integrator.duration", Value::Float(span))]);
    no_frames(&mut f);
    let rg = runner.run(&format!("miura-2x2-m{mesh}x{mesh}"), &g)?;
    let rf = runner.run(&format!("miura-2x2-fold-m{mesh}x{mesh}"), &f)?;
    let axis = data::vertical_axis(&gen);
    let (tg, yg) = rg.vertical("payload", axis)?;
    let (tf, yf) = rf.vertical("payload", axis)?;
    let d = compare(&tf, &yf, &tg, &yg);
    Ok((rg, rf, d.max_pct()))
}

fn miura_fold(runner: &mut Runner, md: &mut Md) -> Result<bool, String> {
    let (rg, rf, pct) = miura_pair(runner, 3, MIURA_SPAN)?;
    let axis = data::vertical_axis(&runner::base_scene("miura-2x2.toml")?.0);
    let (g, f) = (rg.vertical("payload", axis)?, rf.vertical("payload", axis)?);
    let diff: Vec<(f64, f64)> = f.0.iter().zip(&f.1).zip(&g.1).map(|((t, a), b)| (*t, 1e3 * (a - b))).collect();
    let files = chart(
        "miura-2x2-fold-payload",
        "Miura-ori 2×2 as a FOLD file: payload vertical displacement",
        "time (s)",
        "payload z displacement (mm); FOLD − generator",
        vec![
            Series::line("generator (miura-2x2.toml)", g.0.iter().zip(&g.1).map(|(t, y)| (*t, 1e3 * y)).collect()),
            Series::line("FOLD file (miura-2x2-fold.toml)", f.0.iter().zip(&f.1).map(|(t, y)| (*t, 1e3 * y)).collect()),
            Series::line("FOLD − generator", diff),
        ],
    );
    let ok = rg.summary.dof_free == rf.summary.dof_free && pct <= SAME_AS_GENERATOR_PCT;
    md.h2("Miura-ori 2×2 as a FOLD file (issue 12)");
    md.line(&format!(
        "Scene `validation/scenes/miura-2x2-fold.toml`: `miura-2x2.toml` with its pattern read from \
         `miura-2x2.fold` (`Pattern::to_fold` of the generator's geometry, `reference = \"folded\"`, \
         `element_size = \"6.7 mm\"` for 3 × 3 plates per facet), the first {MIURA_SPAN} s. The figure shows \
         the payload's vertical displacement by both scenes and their difference: {} of the range at \
         most (limit {}), {} DOF each.",
        fmt_pct(pct),
        fmt_pct(SAME_AS_GENERATOR_PCT),
        rf.summary.dof_free
    ));
    md.blank();
    figure_list(md, &files);
    let mut header = vec!["scene"];
    header.extend(RUN_HEADER);
    let mut rows = Vec::new();
    for (name, r) in [("generator", &rg), ("FOLD", &rf)] {
        let mut row = vec![name.to_string()];
        row.extend(run_row(r));
        rows.push(row);
    }
    md.table(&header, &rows);
    Ok(ok)
}

fn angle_scene(
    runner: &mut Runner,
    md: &mut Md,
    file: &str,
    title: &str,
    x_label: &str,
    reading: &dyn Fn(&Run) -> Result<String, String>,
) -> Result<Run, String> {
    let (base, src) = fold_scene(file)?;
    let mut scene = base.clone();
    no_frames(&mut scene);
    let key = file.trim_end_matches(".toml");
    let run = runner.run(key, &scene)?;
    let angles: Vec<String> =
        run.probes.header.iter().filter_map(|h| h.strip_suffix(".fold_angle").map(str::to_string)).collect();
    let mut series = Vec::new();
    for a in &angles {
        series.push(degrees(&format!("{a} (mean fold angle)"), &column(&run, &format!("{a}.fold_angle"))?));
    }
    let mut files =
        chart(&format!("{key}-angles"), &format!("{title}: fold angles"), x_label, "fold angle (deg)", series);
    if let Some(probe) = data::position_probe(&base) {
        let axis = data::vertical_axis(&base);
        let comp = ["x", "y", "z"][axis];
        let marker = column(&run, &format!("{probe}.{comp}"))?;
        files.extend(chart(
            &format!("{key}-marker"),
            &format!("{title}: {probe} {comp} displacement"),
            x_label,
            &format!("{probe} {comp} displacement (mm)"),
            vec![millimetres(&probe, &marker)],
        ));
    }
    md.h2(title);
    md.line(&format!("Scene `{src}`. {}", reading(&run)?));
    md.blank();
    figure_list(md, &files);
    md.table(&RUN_HEADER, &[run_row(&run)]);
    Ok(run)
}

/// Fold angle of the ORIPA Miura-ori's straight creases when its zigzag creases fold 80° (the
/// rigid folding; `crates/origami-patterns/src/fold_mesh/tests/kinematics.rs` checks it against
/// the generator).
const ORIPA_STRAIGHT_DEG: f64 = 61.3641;

/// First, smallest and largest mean fold angle (deg) of probe `name`.
fn range_deg(run: &Run, name: &str) -> Result<(f64, f64, f64), String> {
    let (_, a) = column(run, &format!("{name}.fold_angle"))?;
    let first = a.first().ok_or_else(|| format!("{name}: no rows"))?.to_degrees();
    let (lo, hi) = a.iter().fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x.to_degrees()), hi.max(x.to_degrees())));
    Ok((first, lo, hi))
}

/// Final mean fold angle (deg) of probe `name`.
fn last_deg(run: &Run, name: &str) -> Result<f64, String> {
    column(run, &format!("{name}.fold_angle"))?
        .1
        .last()
        .map(|a| a.to_degrees())
        .ok_or_else(|| format!("{name}: no rows"))
}

fn waterbomb_ok(run: &Run) -> Result<(bool, f64, f64), String> {
    let (d, m) = (last_deg(run, "diagonals")?, last_deg(run, "midlines")?);
    let ok = run.summary.rejected_steps == 0
        && (run.summary.final_time - 1.0).abs() < 1e-9
        && (d + 162.0).abs() <= WATERBOMB_TOLERANCE_DEG
        && (m - 81.0).abs() <= WATERBOMB_TOLERANCE_DEG;
    Ok((ok, d, m))
}

/// The full figures and sections; false when an acceptance check fails.
pub fn full(runner: &mut Runner, md: &mut Md) -> bool {
    let mut ok = true;
    let mut section = |name: &str, md: &mut Md, r: Result<bool, String>| match r {
        Ok(pass) => ok &= pass,
        Err(e) => {
            eprintln!("error: {name}: {e}");
            md.h2(name);
            md.line(&format!("**Not produced:** {e}"));
            md.blank();
            ok = false;
        }
    };
    let miura = miura_fold(runner, md);
    section("Miura-ori 2×2 as a FOLD file", md, miura);
    let gravity = angle_scene(
        runner,
        md,
        "miura-oripa-gravity.toml",
        "Third-party Miura-ori deploying under gravity (074_miuraoripa_Miura-ori.fold)",
        "time (s)",
        &|r| {
            let (z, s) = (range_deg(r, "zigzag")?, range_deg(r, "straight")?);
            let (_, x) = column(r, "payload.z")?;
            let (_, y) = column(r, "payload.y")?;
            let travel = |v: &[f64]| {
                1e3 * (v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min))
            };
            Ok(format!(
                "The ORIPA Miura-ori (boundary triangles included) has M/V assignments only; its stress-free state is \
                 the pattern rigidly folded by `rigid_fold = {{ edge = 18, angle = \"80 deg\" }}` (the kinematics \
                 solve closing every interior vertex: zigzag creases 80°, straight creases 61.36°; the probes on \
                 edge 18 and edge 27 read {:.6}° and {:.6}° at t = 0). Pinned at the two corners of its straight \
                 side y = 0, the paper's 40.56 g payload at the far corner of the x = 0 side, released under \
                 gravity normal to the folded sheet's mean plane. Over {:.2} s the zigzag crease moves between \
                 {:.2}° and {:.2}°, the straight one between {:.2}° and {:.2}°, while the payload travels {:.0} mm \
                 in y and {:.0} mm in z: the folded sheet swings about the pin line AB like a pendulum and its \
                 creases flex by some degrees about the rigid state; the payload does not pull it open (the \
                 sheet is free to turn about AB, so gravity swings it rather than unfolding it).",
                z.0,
                s.0,
                r.summary.final_time,
                z.1,
                z.2,
                s.1,
                s.2,
                travel(&y),
                travel(&x)
            ))
        },
    );
    section(
        "Third-party Miura-ori deploying under gravity",
        md,
        gravity.and_then(|r| {
            let (z, s) = (range_deg(&r, "zigzag")?, range_deg(&r, "straight")?);
            Ok(r.summary.rejected_steps == 0 && (z.0 - 80.0).abs() < 1e-6 && (s.0 + ORIPA_STRAIGHT_DEG).abs() < 1e-3)
        }),
    );
    let waterbomb = angle_scene(
        runner,
        md,
        "waterbomb-base.toml",
        "Waterbomb base folded by fold-to actuation (waterbombBase.fold)",
        "load factor",
        &|r| {
            let (pass, d, m) = waterbomb_ok(r)?;
            Ok(format!(
                "Every crease driven from flat to 90 % of `edges_foldAngle` (diagonals −162°, midlines +81°) \
                 by `fold-to`, statics with load factor = time. The figure shows the mean fold angle of the \
                 diagonals and of the midlines against the load factor: at λ = 1 {d:.2}° and {m:.2}° \
                 ({} within {WATERBOMB_TOLERANCE_DEG}° of the targets), {} rejected load levels. The \
                 symmetric vertex folds rigidly with the midlines at 77.93° when the diagonals stand at \
                 −162°, so the ramp's end is not a rigid state; the 0.5 mm sheet (D/k = 0.41 m, eight times \
                 the 50 mm diagonals) keeps its facets flat and the creases share the mismatch. On the \
                 seed's 0.127 mm sheet (D/k = 6.7 mm) the facets bend instead.",
                if pass { "both" } else { "NOT both" },
                r.summary.rejected_steps
            ))
        },
    );
    section("Waterbomb base", md, waterbomb.and_then(|r| waterbomb_ok(&r).map(|x| x.0)));
    let twist = angle_scene(
        runner,
        md,
        "square-twist-release.toml",
        "Square twist released from its folded form (squaretwist.fold)",
        "time (s)",
        &|r| {
            Ok(format!(
                "Hull's rigidly folded square twist is the plates' stress-free state, its creases rest flat \
                 (`fold-to` with fraction 0 from t = 0); released, it springs open. The figures show the mean \
                 fold angle of the mountains and the valleys, and the corner's motion; at {:.3} s mountains \
                 {:.1}°, valleys {:.1}°.",
                r.summary.final_time,
                last_deg(r, "mountains")?,
                last_deg(r, "valleys")?
            ))
        },
    );
    section("Square twist released", md, twist.map(|r| r.summary.rejected_steps == 0));
    md.include(&runner::root().join("validation").join("fold-notes.md"));
    ok
}

/// Heading of the first generated FOLD section: `--only fold` replaces docs/validation.md from
/// there (or from the hand-kept section the page had before these were generated) to its end.
const FIRST_HEADING: &str = "## Miura-ori 2×2 as a FOLD file (issue 12)";
const OLD_HEADING: &str = "## FOLD-pattern scenes (issue 12)";

/// `cargo xtask validate --only fold`: [`full`] alone, its sections put in place of the FOLD
/// sections of docs/validation.md (everything else on the page is kept); false when a check fails.
pub fn only(runner: &mut Runner, start: std::time::Instant) -> Result<bool, String> {
    std::fs::create_dir_all(figures_dir()).map_err(|e| e.to_string())?;
    if !plot::init_fonts() {
        eprintln!("warning: no DejaVuSans font: SVG figures only, without text");
    }
    let mut md = Md::default();
    let ok = full(runner, &mut md);
    md.line(&format!(
        "_FOLD sections regenerated by `cargo xtask validate --only fold` (commit `{}`, {}, machine: {}): {} runs, \
         {:.0} s of simulation wall time, {:.0} s in all._",
        runner::commit(),
        runner::today(),
        runner::machine(),
        runner.total_runs,
        runner.total_wall,
        start.elapsed().as_secs_f64()
    ));
    let path = runner::root().join("docs").join("validation.md");
    let page = std::fs::read_to_string(&path).unwrap_or_default();
    std::fs::write(&path, splice(&page, md.text())).map_err(|e| e.to_string())?;
    println!("wrote the FOLD sections of {} ({:.0} s)", path.display(), start.elapsed().as_secs_f64());
    Ok(ok)
}

/// `page` up to its first FOLD section heading (the whole page if it has none), then `sections`,
/// then what the full run writes after the FOLD sections (the rigid-payload section), if present.
fn splice(page: &str, sections: &str) -> String {
    let cut = [FIRST_HEADING, OLD_HEADING]
        .iter()
        .filter_map(|h| page.find(&format!("\n{h}\n")).map(|i| i + 1))
        .min()
        .unwrap_or(page.len());
    let after = format!("\n## {}\n", crate::payload_body::HEADING);
    let tail = page[cut..].find(&after).map_or("", |i| &page[cut + i + 1..]);
    let head = &page[..cut];
    let sep = if head.is_empty() || head.ends_with("\n\n") {
        ""
    } else if head.ends_with('\n') {
        "\n"
    } else {
        "\n\n"
    };
    let gap = if tail.is_empty() || sections.ends_with("\n\n") { "" } else { "\n" };
    format!("{head}{sep}{sections}{gap}{tail}")
}

/// One quick check: (case, what, value %, limit %).
pub type QuickCheck = (String, String, f64, f64);

/// The quick checks: the FOLD Miura-ori against its generator at 2 × 2 plates per facet over the
/// quick span (the generator run is the quick study's own), the waterbomb scene's acceptance.
pub fn quick(runner: &mut Runner) -> Result<Vec<QuickCheck>, String> {
    let mut checks = Vec::new();
    let (rg, rf, pct) = miura_pair(runner, 2, 0.02)?;
    let dof = if rg.summary.dof_free == rf.summary.dof_free { 0.0 } else { f64::INFINITY };
    checks.push((
        "miura-2x2-fold".into(),
        "FOLD vs generator, 2×2 per facet (max)".into(),
        pct + dof,
        SAME_AS_GENERATOR_PCT,
    ));
    let (base, _) = fold_scene("waterbomb-base.toml")?;
    let mut scene = base.clone();
    no_frames(&mut scene);
    let run = runner.run("waterbomb-base", &scene)?;
    let (_, d, m) = waterbomb_ok(&run)?;
    let rejected = if run.summary.rejected_steps == 0 { 0.0 } else { f64::INFINITY };
    // In % of the target: the tolerance in degrees over the midlines' 81°.
    let off = (d + 162.0).abs().max((m - 81.0).abs()) / 81.0 * 100.0 + rejected;
    checks.push((
        "waterbomb-base".into(),
        format!("90 %: diag {d:.1}°, mid {m:.1}°, 0 rejected"),
        off,
        WATERBOMB_TOLERANCE_DEG / 81.0 * 100.0,
    ));
    Ok(checks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_the_fold_sections_only() {
        let new = format!("{FIRST_HEADING}\nnew\n");
        let page =
            format!("# Validation\n\n## Simple fold\ntext\n\n{FIRST_HEADING}\nold\n\n## Waterbomb\nold\n_Total_\n");
        assert_eq!(splice(&page, &new), format!("# Validation\n\n## Simple fold\ntext\n\n{new}"));
        let hand_kept = format!("# Validation\n\n## Patch tests\nkept\n\n{OLD_HEADING}\nnotes\n");
        assert_eq!(splice(&hand_kept, &new), format!("# Validation\n\n## Patch tests\nkept\n\n{new}"));
        assert_eq!(splice("# Validation\ntext\n", &new), format!("# Validation\ntext\n\n{new}"));
        let payload = format!("## {}\nbody\n", crate::payload_body::HEADING);
        let with_payload = format!("# Validation\n\n{FIRST_HEADING}\nold\n\n{payload}");
        assert_eq!(splice(&with_payload, &new), format!("# Validation\n\n{new}\n{payload}"));
    }
}
