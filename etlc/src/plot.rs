//! `etlc plot`: ρ(t) of each spec and of its predicates over the frames of a
//! trace, one panel per spec, as PNG or SVG.
//!
//! Each panel draws the spec's robustness (black), its predicates' (colours),
//! the zero line, the frames where the spec is violated (shaded red), and a
//! marker where each predicate first holds (a goal first reached). The font is
//! bundled (DejaVu Sans, subset; `assets/`), so a PNG looks the same on every
//! machine and nothing is looked up on the system.

use crate::report::SpecReport;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// DejaVu Sans, reduced to Latin-1, Greek and a few symbols (see `assets/`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");
const FAMILY: &str = "sans-serif";

/// What the picture looks like.
#[derive(Clone, Debug)]
pub struct PlotOptions {
    /// Width in pixels.
    pub width: u32,
    /// Height of one spec's panel in pixels.
    pub panel_height: u32,
    /// Frames per second, to label the time axis in seconds too.
    pub rate_hz: Option<f64>,
    /// A title over the panels.
    pub title: String,
}

impl Default for PlotOptions {
    fn default() -> PlotOptions {
        PlotOptions { width: 1000, panel_height: 260, rate_hz: None, title: String::new() }
    }
}

/// Draws `specs` into `path`: `.png` or `.svg`, chosen by the extension.
///
/// # Errors
/// A message for an unknown extension or a drawing/writing failure.
pub fn plot(specs: &[SpecReport], path: &Path, options: &PlotOptions) -> Result<(), String> {
    let svg = is_svg(path)?;
    register_font()?;
    if specs.is_empty() {
        return Err("the spec file has no spec to plot".into());
    }
    // A bitmap of width × height × 3 bytes is allocated at once: bound it.
    if !(200..=8192).contains(&options.width) {
        return Err(format!("--width is {}; it must be from 200 to 8192 pixels", options.width));
    }
    if !(100..=2048).contains(&options.panel_height) {
        return Err(format!("--panel-height is {}; it must be from 100 to 2048 pixels", options.panel_height));
    }
    let height = u64::from(options.panel_height) * specs.len() as u64;
    if height > 32_768 {
        return Err(format!(
            "{} panels of {} pixels make a picture {height} pixels high (at most 32768): plot fewer with --only",
            specs.len(),
            options.panel_height
        ));
    }
    let title_h = if options.title.is_empty() { 0 } else { 36 };
    let size = (options.width, title_h + options.panel_height * specs.len() as u32);
    let written = |e: DrawingAreaErrorKind<_>| format!("cannot write `{}`: {e}", path.display());
    if svg {
        let root = SVGBackend::new(path, size).into_drawing_area();
        draw(&root, specs, options, title_h)?;
        root.present().map_err(written)
    } else {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        draw(&root, specs, options, title_h)?;
        root.present().map_err(|e| format!("cannot write `{}`: {e}", path.display()))
    }
}

/// Refuses a picture path `plot` cannot write, before any work is done.
///
/// # Errors
/// A message for an extension other than `.png` or `.svg`.
pub fn check_path(path: &Path) -> Result<(), String> {
    is_svg(path).map(|_| ())
}

fn is_svg(path: &Path) -> Result<bool, String> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Ok(true),
        Some("png") => Ok(false),
        _ => Err(format!("`{}`: the picture must be a .png or an .svg", path.display())),
    }
}

fn register_font() -> Result<(), String> {
    static REGISTER: Once = Once::new();
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .map_err(|_| "the bundled font is not a valid TrueType font".to_string());
    });
    result
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    specs: &[SpecReport],
    options: &PlotOptions,
    title_h: u32,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("cannot draw: {e}");
    root.fill(&WHITE).map_err(err)?;
    let body = if title_h > 0 {
        let (top, body) = root.split_vertically(title_h);
        top.titled(&options.title, (FAMILY, 22)).map_err(err)?;
        body
    } else {
        root.clone()
    };
    let legend_w = (options.width / 4).clamp(160, 320);
    for (panel, spec) in body.split_evenly((specs.len(), 1)).iter().zip(specs) {
        let (chart, legend) = panel.split_horizontally(options.width.saturating_sub(legend_w));
        draw_panel(&chart, spec, options).map_err(err)?;
        draw_legend(&legend, spec).map_err(err)?;
    }
    Ok(())
}

/// The y range: every finite value of the spec and its predicates, and zero.
fn y_range(spec: &SpecReport) -> (f32, f32) {
    let all = spec.values.iter().chain(spec.predicates.iter().flat_map(|p| p.values.iter()));
    let (lo, hi) = all.filter(|v| v.is_finite()).fold((0f32, 0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &SpecReport,
    options: &PlotOptions,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let n = spec.values.len().max(1);
    let (lo, hi) = y_range(spec);
    let rho0 = spec.values.first().copied().unwrap_or(f32::NAN);
    let verdict = if rho0 >= 0.0 { "satisfied" } else { "violated" };
    let caption = format!("{}: ρ(0) = {rho0:.4} ({verdict})", spec.name);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 17))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(56)
        .build_cartesian_2d(0f32..(n - 1).max(1) as f32, lo..hi)?;
    let x_desc = match options.rate_hz {
        Some(r) => format!("frame t ({r} Hz: {:.1} s in all)", n as f64 / r),
        None => "frame t".to_string(),
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("robustness ρ")
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{:.2}", if y.abs() < 1e-6 { 0.0 } else { *y }))
        .draw()?;

    // Violated frames of the spec, shaded.
    let shade = RGBColor(220, 40, 40).mix(0.12).filled();
    chart.draw_series(
        spec.violations().into_iter().map(|(s, e)| Rectangle::new([(s as f32 - 0.5, lo), (e as f32 - 0.5, hi)], shade)),
    )?;
    chart.draw_series(LineSeries::new([(0.0, 0.0), ((n - 1) as f32, 0.0)], BLACK.mix(0.6).stroke_width(1)))?;

    for (i, p) in spec.predicates.iter().enumerate() {
        let color = predicate_color(i);
        chart.draw_series(LineSeries::new(finite_points(&p.values), color.stroke_width(1)))?;
        if let Some(k) = p.first_holds {
            let at = (k as f32, p.values[k]);
            chart.draw_series([Circle::new(at, 5, color.filled())])?;
            chart.draw_series([PathElement::new(
                vec![(k as f32, lo), (k as f32, hi)],
                color.mix(0.5).stroke_width(1),
            )])?;
        }
    }
    chart.draw_series(LineSeries::new(finite_points(&spec.values), BLACK.stroke_width(2)))?;
    // The frame that decides the violation of ρ(0), on its predicate's line.
    if let Some(w) = &spec.witness
        && let Some(p) = spec.predicates.iter().find(|p| p.label == w.predicate)
        && let Some(&v) = p.values.get(w.frame)
    {
        let k = w.frame as f32;
        chart.draw_series([PathElement::new(vec![(k, lo), (k, hi)], VIOLATION.mix(0.7).stroke_width(1))])?;
        chart.draw_series([TriangleMarker::new((k, v.clamp(lo, hi)), 7, VIOLATION.filled())])?;
    }
    if let Some(t) = spec.first_violation() {
        chart.draw_series([Cross::new((t as f32, spec.values[t]), 6, VIOLATION.stroke_width(2))])?;
    }
    Ok(())
}

const VIOLATION: RGBColor = RGBColor(200, 0, 0);

/// Distinct on white and for the common colour blindnesses (Okabe–Ito).
fn predicate_color(i: usize) -> RGBColor {
    const COLORS: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(230, 159, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
        RGBColor(213, 94, 0),
        RGBColor(120, 120, 120),
    ];
    COLORS[i % COLORS.len()]
}

/// The legend beside the chart: what each line is, and when each goal is first reached.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &SpecReport,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = (FAMILY, 12).into_font();
    let small = (FAMILY, 11).into_font().color(&BLACK.mix(0.6));
    let mut y = 40;
    let mut entry = |line: ShapeStyle, label: String, note: Option<String>| {
        let r = area.draw(&PathElement::new(vec![(4, y), (26, y)], line));
        let r = r.and_then(|_| area.draw(&Text::new(label, (32, y - 7), text.clone())));
        let r = match note {
            Some(note) => r.and_then(|_| area.draw(&Text::new(note, (32, y + 7), small.clone()))),
            None => r,
        };
        y += 34;
        r
    };
    entry(
        BLACK.stroke_width(2),
        format!("{} (spec)", spec.name),
        spec.first_violation().map(|t| format!("first violated at t = {t} (×)")),
    )?;
    for (i, p) in spec.predicates.iter().enumerate() {
        let note = p.first_holds.map_or("never holds".to_string(), |k| format!("first holds at frame {k} (●)"));
        entry(predicate_color(i).stroke_width(2), p.label.clone(), Some(note))?;
    }
    if let Some(w) = &spec.witness {
        let not = if w.negated { "!" } else { "" };
        entry(
            VIOLATION.stroke_width(1),
            format!("ρ(0) < 0: {not}{}", w.predicate),
            Some(format!("at frame {} (red mark; etlc explain)", w.frame)),
        )?;
    }
    area.draw(&Rectangle::new([(4, y - 8), (26, y + 4)], RGBColor(220, 40, 40).mix(0.12).filled()))?;
    area.draw(&Text::new("spec violated (ρ(t) < 0)", (32, y - 8), text))?;
    Ok(())
}

/// `(t, ρ)` for the finite values (`±inf` of `true`/`false` are left out).
fn finite_points(values: &[f32]) -> Vec<(f32, f32)> {
    values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(t, &v)| (t as f32, v)).collect()
}

/// Draws a planned path over the world's picture (`.png` only): the places and
/// hazards of [`etl_plan::tasks`], the path from its start (○) to its end (●).
///
/// # Errors
/// A message for an unreadable picture or an unwritable output.
pub fn plot_path(
    world: &etl_plan::world::GridWorld,
    path: &[etl_plan::world::Position],
    picture: &Path,
    out: &Path,
    title: &str,
) -> Result<(), String> {
    use etl_plan::tasks::{HAZARDS, PLACES, RADIUS};
    if is_svg(out)? {
        return Err("the path plot is a .png (it draws the world's picture pixel by pixel)".into());
    }
    register_font()?;
    let img = image::open(picture).map_err(|e| format!("cannot read `{}`: {e}", picture.display()))?.to_rgb8();
    let (w, h) = (world.size.0 as u32, world.size.1 as u32);
    let top = 34u32;
    let root = BitMapBackend::new(out, (w, h + top)).into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| format!("cannot draw: {e}");
    root.fill(&WHITE).map_err(err)?;
    root.draw(&Text::new(title.to_string(), (10, 8), (FAMILY, 18).into_font())).map_err(err)?;
    let area = root.margin(top, 0, 0, 0);
    let (sx, sy) = (img.width() as f32 / w as f32, img.height() as f32 / h as f32);
    for y in 0..h {
        for x in 0..w {
            let p = img.get_pixel(
                ((x as f32 * sx) as u32).min(img.width() - 1),
                ((y as f32 * sy) as u32).min(img.height() - 1),
            );
            // Faded, so the path stands out.
            let c = |v: u8| (v as f32 * 0.55 + 255.0 * 0.45) as u8;
            area.draw_pixel((x as i32, y as i32), &RGBColor(c(p[0]), c(p[1]), c(p[2]))).map_err(err)?;
        }
    }
    let at = |p: (f32, f32)| (p.0 as i32, p.1 as i32);
    for (name, p) in PLACES {
        area.draw(&Circle::new(at(p), RADIUS as i32, RGBColor(0, 114, 178).stroke_width(2))).map_err(err)?;
        area.draw(&Text::new(
            name.to_string(),
            (p.0 as i32 - 24, p.1 as i32 - RADIUS as i32 - 16),
            (FAMILY, 15).into_font(),
        ))
        .map_err(err)?;
    }
    for p in HAZARDS {
        area.draw(&Circle::new(at(p), RADIUS as i32, VIOLATION.mix(0.25).filled())).map_err(err)?;
        area.draw(&Cross::new(at(p), 6, VIOLATION.stroke_width(2))).map_err(err)?;
    }
    let points: Vec<(i32, i32)> = path.iter().map(|&p| at(p)).collect();
    // Segment by segment: a thick polyline's miter joins spike at sharp turns.
    for pair in points.windows(2) {
        area.draw(&PathElement::new(pair.to_vec(), BLACK.stroke_width(3))).map_err(err)?;
    }
    for &p in &points {
        area.draw(&Circle::new(p, 3, BLACK.filled())).map_err(err)?;
    }
    if let (Some(&first), Some(&last)) = (points.first(), points.last()) {
        area.draw(&Circle::new(first, 8, BLACK.stroke_width(3))).map_err(err)?;
        area.draw(&Circle::new(last, 8, BLACK.filled())).map_err(err)?;
    }
    root.present().map_err(|e| format!("cannot write `{}`: {e}", out.display()))
}
