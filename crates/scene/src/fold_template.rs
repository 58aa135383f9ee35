//! `origami new fold FILE.fold`: a documented scene for a FOLD file, filled into the CLI's
//! `templates/fold.toml` skeleton (sizes, sets, an element size that fits, gravity normal to the
//! sheet, a central face clamped).

use crate::error::{Result, SceneError};
use crate::spec::FoldReference;
use fold_format::{Fold, Frame};
use origami_patterns::fold_mesh::{self, FoldMeshError};
use std::path::Path;

/// Fill `skeleton` (placeholders `{{file}}`, `{{file_name}}`, `{{title}}`, `{{summary}}`,
/// `{{reference}}`, `{{element_size}}`, `{{elements}}`, `{{unit_line}}`, `{{support}}`,
/// `{{support_text}}`, `{{gravity}}`, `{{time_step}}`, `{{duration}}`) for the FOLD file `fold_file`
/// (frame 0). The scene names the file as given. A file without a length unit (`frame_unit`
/// absent or `"unit"`) gets `unit` from [`readable_unit`] (its sheet about 100 mm) with a CHECK
/// comment; the time step follows the sheet's size ([`time_step_ms`]). The reference is flat unless the file is a 3D folded form; the element size is
/// the sheet diagonal / 20 rounded to two digits, coarsened until the mesh fits [`crate::MAX_ELEMENTS`].
/// The result is checked with [`crate::parse_in`] from the current directory (where a relative
/// `fold_file` is).
pub fn fold_template(skeleton: &str, fold_file: &Path) -> Result<String> {
    let shown = fold_file.display().to_string();
    let io = |e: &dyn std::fmt::Display| SceneError::Io { path: shown.clone(), message: e.to_string() };
    let frame = Fold::from_path(fold_file).and_then(|f| f.frame(0)).map_err(|e| io(&e))?;
    let (unit, unit_line) = match frame.metres_per_unit() {
        Some(m) => (m, format!("# unit: the file's frame_unit \"{}\" ({m} m)", frame.unit().as_str())),
        None => {
            let extent = largest_extent(frame.vertices());
            let unit = readable_unit(extent);
            let text = format!("{} mm", short(unit * 1e3));
            let line = format!(
                "unit = {:<28}# CHECK: the file's frame_unit is \"{}\" (no length); assumed so that the sheet's \
                 largest extent, {} file units, is {} mm",
                format!("\"{text}\""),
                frame.unit().as_str(),
                short(extent),
                short(extent * unit * 1e3)
            );
            (unit, line)
        }
    };
    let (reference, positions) = match fold_mesh::flat_reference(&frame, &shown) {
        Ok(x) => (FoldReference::Flat, x),
        Err(FoldMeshError::NotFlat { .. }) => {
            (FoldReference::Folded, fold_mesh::folded_reference(&frame, &shown).map_err(|e| io(&e))?)
        }
        Err(e) => return Err(io(&e)),
    };
    let positions: Vec<[f64; 3]> = positions.iter().map(|p| p.map(|x| x * unit)).collect();
    let (size_mm, elements) = element_size(&frame, &positions, &shown, unit)?;
    let step_ms = time_step_ms(largest_extent(&positions));
    let support = central_face(&frame);
    let g = gravity(&frame, reference);
    let summary: String =
        frame.summary().to_string().lines().map(|l| format!("# {}\n", l.trim_start())).collect::<String>();
    let name = fold_file.file_name().map_or(shown.clone(), |n| n.to_string_lossy().into_owned());
    let title = frame.meta().title.clone().unwrap_or_else(|| name.clone()).replace(['"', '\\'], "");
    let fields = [
        ("{{file_name}}", name),
        ("{{file}}", toml_string(&shown)),
        ("{{title}}", title),
        ("{{summary}}", summary.trim_end().to_string()),
        ("{{reference}}", reference.as_str().to_string()),
        ("{{element_size}}", format!("{size_mm} mm")),
        ("{{elements}}", elements.to_string()),
        ("{{unit_line}}", unit_line),
        ("{{support}}", format!("face-{support}")),
        ("{{support_text}}", format!("its central face {support}")),
        ("{{gravity}}", format!("[{}]", g.join(", "))),
        ("{{time_step}}", format!("{} ms", short(step_ms))),
        ("{{duration}}", format!("{} s", short(STEPS * step_ms * 1e-3))),
    ];
    let mut text = skeleton.to_string();
    for (key, value) in fields {
        text = text.replace(key, &value);
    }
    // The template must describe a valid scene (the file as given: relative to the current directory).
    crate::parse_in(&text, Path::new(""))
        .map_err(|e| SceneError::Build(format!("the generated scene is invalid: {e}")))?;
    Ok(text)
}

/// The sheet diagonal / 20 rounded to two digits (mm), coarsened by 1.5 until the mesh fits
/// [`crate::MAX_ELEMENTS`]; with the element count.
fn element_size(frame: &Frame, positions: &[[f64; 3]], shown: &str, unit: f64) -> Result<(f64, usize)> {
    let io = |e: &dyn std::fmt::Display| SceneError::Io { path: shown.to_string(), message: e.to_string() };
    let mut size_mm = two_digits(frame.diagonal() * unit / 20.0 * 1e3);
    let mut elements = None;
    for _ in 0..40 {
        match fold_mesh::mesh_frame(frame, positions, size_mm * 1e-3, shown) {
            Ok(mesh) if mesh.quads.len() as u64 <= crate::MAX_ELEMENTS => {
                elements = Some(mesh.quads.len());
                break;
            }
            Ok(_) | Err(FoldMeshError::TooManyNodes { .. }) => size_mm = two_digits(size_mm * 1.5),
            Err(e) => return Err(io(&e)),
        }
    }
    let elements = elements.ok_or_else(|| io(&"no element size keeps the mesh within MAX_ELEMENTS"))?;
    Ok((size_mm, elements))
}

/// Sheet size the unit of a file without a length unit is chosen for (m).
pub const TARGET_SHEET_SIZE: f64 = 0.1;
/// Steps of the template's run.
const STEPS: f64 = 200.0;

/// Largest side of the bounding box of `points`.
fn largest_extent(points: &[[f64; 3]]) -> f64 {
    (0..3)
        .map(|k| {
            let (lo, hi) = points.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| (lo.min(p[k]), hi.max(p[k])));
            hi - lo
        })
        .fold(0.0, f64::max)
}

/// Metres per file unit for a sheet whose largest extent is `extent` file units: the value of
/// the 1–2–2.5–5 series nearest (in ratio) to the one that makes it [`TARGET_SHEET_SIZE`], so the
/// sheet comes out between 71 and 141 mm and the unit reads as "0.25 mm" or "100 mm".
pub fn readable_unit(extent: f64) -> f64 {
    if !(extent.is_finite() && extent > 0.0) {
        return 1e-3;
    }
    let ideal = TARGET_SHEET_SIZE / extent;
    let decade = 10f64.powi(ideal.log10().floor() as i32);
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .min_by(|a, b| (a / ideal).ln().abs().total_cmp(&(b / ideal).ln().abs()))
        .map_or(ideal, |u| format!("{u:.3e}").parse().unwrap_or(u))
}

/// Time step (ms) of the template for a sheet of largest extent `size` (m): 0.5 ms for 100 mm,
/// scaled with √size (the time a flap takes to swing under gravity goes as √(size / g)), two
/// significant digits. The run is [`STEPS`] steps.
fn time_step_ms(size: f64) -> f64 {
    two_digits(0.5 * (size / TARGET_SHEET_SIZE).sqrt())
}

/// Six significant digits, without float noise.
fn short(x: f64) -> String {
    format!("{x:.5e}").parse::<f64>().map_or_else(|_| x.to_string(), |v| v.to_string())
}

/// Gravity (9.81 m/s²) along the sheet normal, its largest component pointing down: the three
/// components as the template writes them.
fn gravity(frame: &Frame, reference: FoldReference) -> Vec<String> {
    let normal = match reference {
        // (The template never chooses fold-angles; face 0 of that reference keeps the flat plane.)
        FoldReference::Flat | FoldReference::FoldAngles => frame.sheet_plane().map_or([0.0, 0.0, 1.0], |p| p.normal),
        FoldReference::Folded => [0.0, 0.0, 1.0],
    };
    let big = (0..3).max_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs())).unwrap_or(2);
    let sign = if normal[big] < 0.0 { 1.0 } else { -1.0 };
    normal.iter().map(|n| format!("{:.4}", clean(sign * 9.81 * n))).collect()
}

fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out += "\\\"",
            '\\' => out += "\\\\",
            c if c.is_control() => out += &format!("\\u{:04X}", c as u32),
            c => out.push(c),
        }
    }
    out + "\""
}

fn clean(x: f64) -> f64 {
    if x.abs() < 5e-5 {
        0.0
    } else {
        x
    }
}

/// `x` rounded to two significant digits.
fn two_digits(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let scale = 10f64.powi(x.log10().floor() as i32 - 1);
    let r = (x / scale).round() * scale;
    // Without float noise in the printed value.
    format!("{r:.1e}").parse().unwrap_or(r)
}

/// The face whose vertex centroid is nearest the sheet's.
fn central_face(frame: &Frame) -> usize {
    let mean = |points: &[[f64; 3]]| {
        let n = points.len().max(1) as f64;
        points.iter().fold([0.0; 3], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n])
    };
    let c = mean(frame.vertices());
    let d = |f: usize| {
        let m = mean(&frame.face_points(f));
        (0..3).map(|k| (m[k] - c[k]).powi(2)).sum::<f64>()
    };
    (0..frame.faces().len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap_or(0)
}
