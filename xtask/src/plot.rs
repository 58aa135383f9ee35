//! Figures: line charts (linear or log-log) and deformed-shape snapshots, as SVG and PNG.

use crate::data::Frame;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Register the PNG font once; false when it is missing (then only SVG figures, without text).
pub fn init_fonts() -> bool {
    static INIT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *INIT.get_or_init(|| match std::fs::read(FONT) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
        }
        Err(_) => false,
    })
}

/// One curve of a chart.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Draw markers at the points (work-precision curves).
    pub markers: bool,
    /// Dashed/thin line for references.
    pub thin: bool,
}

impl Series {
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), points, markers: false, thin: false }
    }
    pub fn marked(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), points, markers: true, thin: false }
    }
}

/// A chart's texts and axes.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
    /// Horizontal guide lines (value, label), e.g. the 1 % and 0.1 % levels.
    pub guides: Vec<(f64, String)>,
}

fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// An axis label with at most three significant digits, without the binary rounding residue a
/// log axis' key points carry (`0.30000000000000004`); very small or large values in `1e-5` form.
fn tick_label(v: &f64) -> String {
    let v = *v;
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..=5).contains(&magnitude) {
        return format!("{v:.0e}");
    }
    let decimals = (2 - magnitude).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

fn bounds(series: &[Series], log_x: bool, log_y: bool) -> ((f64, f64), (f64, f64)) {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in &s.points {
            if ok(x, log_x) && ok(y, log_y) {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    let pad = |a: f64, b: f64, log: bool| {
        if !a.is_finite() {
            return if log { (0.1, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            let (a, b) = if b > a { (a, b) } else { (a / 2.0, b * 2.0) };
            (a / 1.5, b * 1.5)
        } else {
            let d = if b > a { 0.05 * (b - a) } else { 0.5 * a.abs().max(1e-12) };
            (a - d, b + d)
        }
    };
    (pad(x0, x1, log_x), pad(y0, y1, log_y))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    chart: &Chart,
    series: &[Series],
    text: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let ((x0, x1), (y0, y1)) = bounds(series, chart.log_x, chart.log_y);
    let mut b = ChartBuilder::on(&root);
    b.margin(15);
    if text {
        b.caption(chart.title, ("sans-serif", 22)).x_label_area_size(45).y_label_area_size(75);
    }
    macro_rules! body {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            {
                let mut mesh = ctx.configure_mesh();
                mesh.light_line_style(RGBColor(235, 235, 235));
                if text {
                    mesh.x_desc(chart.x_label)
                        .y_desc(chart.y_label)
                        .label_style(("sans-serif", 15))
                        .x_label_formatter(&tick_label)
                        .y_label_formatter(&tick_label)
                        .x_labels(8);
                } else {
                    mesh.disable_x_axis().disable_y_axis();
                }
                mesh.draw().map_err(|e| e.to_string())?;
            }
            for (g, label) in &chart.guides {
                let style = ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1);
                let a = ctx.draw_series(LineSeries::new(vec![(x0, *g), (x1, *g)], style)).map_err(|e| e.to_string())?;
                if text {
                    a.label(label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            for (i, s) in series.iter().enumerate() {
                let c = color(i);
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| {
                        x.is_finite() && y.is_finite() && (!chart.log_x || *x > 0.0) && (!chart.log_y || *y > 0.0)
                    })
                    .collect();
                let w = if s.thin { 1 } else { 2 };
                let style = ShapeStyle::from(&c).stroke_width(w);
                let a = ctx.draw_series(LineSeries::new(pts.clone(), style)).map_err(|e| e.to_string())?;
                if text {
                    a.label(s.name.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
                if s.markers {
                    ctx.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(|e| e.to_string())?;
                }
            }
            if text {
                ctx.configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
        }};
    }
    match (chart.log_x, chart.log_y) {
        (false, false) => body!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(|e| e.to_string())?),
        (true, true) => {
            body!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(|e| e.to_string())?)
        }
        (true, false) => body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(|e| e.to_string())?),
        (false, true) => body!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(|e| e.to_string())?),
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Write `<stem>.svg` and (with fonts) `<stem>.png`; returns the files written.
pub fn chart(stem: &Path, chart: &Chart, series: &[Series]) -> Result<Vec<String>, String> {
    let fonts = init_fonts();
    let mut written = Vec::new();
    let svg = stem.with_extension("svg");
    draw(SVGBackend::new(&svg, (900, 600)).into_drawing_area(), chart, series, fonts)?;
    written.push(svg.display().to_string());
    if fonts {
        let png = stem.with_extension("png");
        draw(BitMapBackend::new(&png, (900, 600)).into_drawing_area(), chart, series, true)?;
        written.push(png.display().to_string());
    }
    Ok(written)
}

/// A view direction for snapshots: azimuth and elevation (degrees) about the vertical axis.
#[derive(Clone, Copy)]
pub struct View {
    pub azimuth: f64,
    pub elevation: f64,
    /// Index of the vertical axis (0, 1, 2).
    pub up: usize,
}

fn project(p: [f64; 3], v: View) -> (f64, f64, f64) {
    // Permute so that the vertical axis is the third one.
    let (x, y, z) = match v.up {
        0 => (p[1], p[2], p[0]),
        1 => (p[2], p[0], p[1]),
        _ => (p[0], p[1], p[2]),
    };
    let (a, e) = (v.azimuth.to_radians(), v.elevation.to_radians());
    let u = x * a.cos() - y * a.sin();
    let depth_h = x * a.sin() + y * a.cos();
    let w = z * e.cos() - depth_h * e.sin();
    let depth = depth_h * e.cos() + z * e.sin();
    (u, w, depth)
}

/// (depth, projected corners, shade) of one element.
type Poly = (f64, Vec<(f64, f64)>, f64);

fn draw_snapshots<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    frames: &[Frame],
    view: View,
    text: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = if text { root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())? } else { root };
    // One common window for all frames (equal aspect).
    let (mut u0, mut u1, mut w0, mut w1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for f in frames {
        for p in &f.points {
            let (u, w, _) = project(*p, view);
            u0 = u0.min(u);
            u1 = u1.max(u);
            w0 = w0.min(w);
            w1 = w1.max(w);
        }
    }
    let cols = frames.len().clamp(1, 4);
    let rows = frames.len().div_ceil(cols).max(1);
    let panels = root.split_evenly((rows, cols));
    let (pw, ph) = panels.first().map(|p| p.dim_in_pixel()).unwrap_or((1, 1));
    let span = ((u1 - u0) / pw as f64).max((w1 - w0) / (ph as f64 - 30.0)).max(1e-12) * 1.08;
    let (uc, wc) = (0.5 * (u0 + u1), 0.5 * (w0 + w1));
    let light = {
        let l = [0.3_f64, -0.5, 0.8];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    for (f, panel) in frames.iter().zip(panels.iter()) {
        let (pw, ph) = panel.dim_in_pixel();
        let hu = 0.5 * span * pw as f64;
        let hw = 0.5 * span * (ph as f64 - if text { 25.0 } else { 0.0 });
        let mut b = ChartBuilder::on(panel);
        if text {
            b.caption(format!("t = {:.3} s", f.time), ("sans-serif", 16));
        }
        let mut ctx = b.build_cartesian_2d(uc - hu..uc + hu, wc - hw..wc + hw).map_err(|e| e.to_string())?;
        let mut polys: Vec<Poly> = f
            .cells
            .iter()
            .map(|c| {
                let pr: Vec<(f64, f64, f64)> = c.iter().map(|&n| project(f.points[n], view)).collect();
                let depth = pr.iter().map(|p| p.2).sum::<f64>() / 4.0;
                // Shade by the (projected-frame) normal.
                let a = [pr[2].0 - pr[0].0, pr[2].1 - pr[0].1, pr[2].2 - pr[0].2];
                let bb = [pr[3].0 - pr[1].0, pr[3].1 - pr[1].1, pr[3].2 - pr[1].2];
                let n = [a[1] * bb[2] - a[2] * bb[1], a[2] * bb[0] - a[0] * bb[2], a[0] * bb[1] - a[1] * bb[0]];
                let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-300);
                let shade = ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nn).abs();
                (depth, pr.iter().map(|p| (p.0, p.1)).collect(), shade)
            })
            .collect();
        polys.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        for (_, pts, shade) in polys {
            let s = 0.35 + 0.65 * shade;
            let fill = RGBColor((90.0 + 140.0 * s) as u8, (120.0 + 110.0 * s) as u8, (170.0 + 80.0 * s) as u8);
            ctx.draw_series(std::iter::once(Polygon::new(pts.clone(), fill.filled()))).map_err(|e| e.to_string())?;
            let mut outline = pts.clone();
            outline.push(pts[0]);
            ctx.draw_series(std::iter::once(PathElement::new(outline, RGBColor(40, 40, 60).stroke_width(1))))
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Deformed-shape snapshots (orthographic projection, painter's algorithm) as SVG and PNG.
pub fn snapshots(stem: &Path, title: &str, frames: &[Frame], view: View) -> Result<Vec<String>, String> {
    let fonts = init_fonts();
    let cols = frames.len().clamp(1, 4) as u32;
    let rows = frames.len().div_ceil(cols as usize).max(1) as u32;
    let size = (300 * cols, 300 * rows + 40);
    let mut written = Vec::new();
    let svg = stem.with_extension("svg");
    draw_snapshots(SVGBackend::new(&svg, size).into_drawing_area(), title, frames, view, fonts)?;
    written.push(svg.display().to_string());
    if fonts {
        let png = stem.with_extension("png");
        draw_snapshots(BitMapBackend::new(&png, size).into_drawing_area(), title, frames, view, true)?;
        written.push(png.display().to_string());
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_three_significant_digits_and_no_rounding_residue() {
        let cases = [
            (0.30000000000000004, "0.3"),
            (0.7000000000000001, "0.7"),
            (1.0, "1"),
            (2.5, "2.5"),
            (12.345, "12.3"),
            (1500.0, "1500"),
            (0.001, "0.001"),
            (0.00123456, "0.00123"),
            (1e-6, "1e-6"),
            (-0.25, "-0.25"),
            (0.0, "0"),
        ];
        for (v, want) in cases {
            assert_eq!(tick_label(&v), want, "{v}");
        }
    }

    #[test]
    fn figures_render_to_files() {
        let dir = std::env::temp_dir().join(format!("xtask-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s =
            vec![Series::marked("a", vec![(1.0, 2.0), (10.0, 0.5)]), Series::line("b", vec![(2.0, 1.0), (3.0, 0.1)])];
        let chart = Chart {
            title: "t",
            x_label: "x",
            y_label: "y",
            log_x: true,
            log_y: true,
            guides: vec![(1.0, "1 %".into())],
        };
        let files = super::chart(&dir.join("c"), &chart, &s).unwrap();
        assert!(files.iter().all(|f| std::fs::metadata(f).map(|m| m.len() > 100).unwrap_or(false)));
        let frame = Frame {
            time: 0.1,
            points: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.2],
                [0.0, 1.0, 0.2],
                [2.0, 0.0, -0.3],
                [2.0, 1.0, -0.3],
            ],
            cells: vec![[0, 1, 2, 3], [1, 4, 5, 2]],
        };
        let files =
            snapshots(&dir.join("s"), "snap", &[frame.clone(), frame], View { azimuth: 30.0, elevation: 20.0, up: 2 })
                .unwrap();
        assert!(!files.is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
