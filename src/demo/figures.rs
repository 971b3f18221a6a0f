//! The demo's figures (plotters, SVG and PNG): the paper's Fig. 3 layout and a body-motion picture.
//!
//! Everything here works on plain data ([`ProblemPanel`], [`BodyPicture`]) so the figures can
//! be drawn (and tested) without running the solver.
//!
//! Overview figure, one column per problem:
//! 1. shape space (α₁, α₂) with the metric as a Tissot-style ellipse field (each ellipse is the
//!    set of shape velocities of unit cost rate, so large ellipses mark cheap shape change), the
//!    gaits in grey with direction arrows, every transition in red, and start markers (circle:
//!    converged within limits; cross: failed or violated a joint limit);
//! 2. forward displacement x against time, a star where each transition ends;
//! 3. turning angle θ against time, likewise;
//! 4. accumulated cost against time.
//!
//! Time series are coloured by start phase (one colour scale shared by all panels, shown as a
//! colour bar); the transition segment of every time series is overdrawn in red.

use crate::atomic::produce_atomic;
use crate::demo::body::{link_frames, BaseFrame};
use crate::error::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Colour of transitions (red) everywhere.
pub const TRANSITION: RGBColor = RGBColor(200, 30, 30);
/// Colour of gaits (grey) in shape space.
pub const GAIT: RGBColor = RGBColor(110, 110, 110);
/// Colour of the metric ellipses.
pub const ELLIPSE: RGBColor = RGBColor(70, 120, 190);
/// Colour of markers for failed transitions.
pub const FAILED: RGBColor = RGBColor(0, 0, 0);

/// The font family every label uses; [`register_fonts`] binds it to the bundled DejaVu Sans
/// (plotters' own defaults, such as axis labels, ask for this family too).
const FONT: &str = "sans-serif";

/// DejaVu Sans (regular and bold), compiled into the binary so that drawing needs no system
/// font, fontconfig or freetype; see `assets/fonts/README.md` for provenance and license.
const FONT_REGULAR: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FONT_BOLD: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-Bold.ttf");

/// Register the bundled fonts with plotters' `ab_glyph` text backend under the family `sans-serif`, once per
/// process; later calls return the first call's outcome. An error names `figure`.
pub fn register_fonts(figure: &Path) -> Result<(), CliError> {
    static REGISTERED: std::sync::OnceLock<Result<(), &'static str>> = std::sync::OnceLock::new();
    let outcome = REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_REGULAR)
            .map_err(|_| "the bundled DejaVuSans.ttf is not a usable font")?;
        plotters::style::register_font(FONT, FontStyle::Bold, FONT_BOLD)
            .map_err(|_| "the bundled DejaVuSans-Bold.ttf is not a usable font")
    });
    outcome.map_err(|message| CliError::Figure {
        path: figure.to_path_buf(),
        message: message.to_string(),
    })
}

/// One gait drawn in shape space.
#[derive(Clone, Debug)]
pub struct GaitTrace {
    /// Its name (drawn next to the curve).
    pub name: String,
    /// Closed curve samples over one period, in time order (the arrows follow this order).
    pub points: Vec<[f64; 2]>,
}

/// One scenario (gait → transition → gait) of one problem.
#[derive(Clone, Debug)]
pub struct RunTrace {
    /// Start phase t₀ in gait periods, in [0, 1).
    pub start_phase: f64,
    /// Whether the transition converged and stayed within limits.
    pub ok: bool,
    /// The transition's start shape.
    pub start: [f64; 2],
    /// The transition's shape path (may be empty for a failed solve).
    pub transition: Vec<[f64; 2]>,
    /// Scenario time samples.
    pub t: Vec<f64>,
    /// Forward displacement x (body lengths) at each sample.
    pub x: Vec<f64>,
    /// Heading θ (rad) at each sample.
    pub theta: Vec<f64>,
    /// Accumulated cost at each sample.
    pub cost: Vec<f64>,
    /// Scenario times at which the transition starts and ends (None for a failed solve).
    pub transition_window: Option<(f64, f64)>,
}

/// A metric sample for the ellipse field.
#[derive(Clone, Copy, Debug)]
pub struct MetricGlyph {
    /// Where.
    pub at: [f64; 2],
    /// The metric there (symmetric positive definite).
    pub g: [[f64; 2]; 2],
}

/// One column of the overview figure.
#[derive(Clone, Debug)]
pub struct ProblemPanel {
    /// Column title, e.g. "viscous swimmer — path-optimal".
    pub title: String,
    /// Label of the accumulated-cost axis (with units).
    pub cost_label: String,
    /// The shape-space window (α₁ and α₂ range), e.g. (-2.5, 2.5).
    pub window: (f64, f64),
    /// Joint limits to draw as a dashed box, if any.
    pub joint_limits: Option<(f64, f64)>,
    /// Gaits.
    pub gaits: Vec<GaitTrace>,
    /// Metric samples on a grid.
    pub metric: Vec<MetricGlyph>,
    /// Scenarios.
    pub runs: Vec<RunTrace>,
}

/// The body-motion picture: one scenario in the world frame.
#[derive(Clone, Debug)]
pub struct BodyPicture {
    /// Title.
    pub title: String,
    /// Link lengths (sum = total length).
    pub link_lengths: Vec<f64>,
    /// Semi-minor / semi-major axis ratio of each link ellipse.
    pub aspect_ratio: f64,
    /// Base frame convention of the poses.
    pub base_frame: BaseFrame,
    /// Snapshots: (time, shape, base pose (x, y, θ), segment).
    pub snapshots: Vec<BodySnapshot>,
    /// The base frame's world path with the segment of each point.
    pub path: Vec<([f64; 2], Segment)>,
}

/// One drawn body.
#[derive(Clone, Debug)]
pub struct BodySnapshot {
    /// Scenario time.
    pub t: f64,
    /// Shape (joint angles).
    pub shape: Vec<f64>,
    /// Base-frame pose (x, y, θ).
    pub pose: [f64; 3],
    /// Which part of the scenario.
    pub segment: Segment,
}

/// The three parts of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// The current gait (forward), before the transition.
    Before,
    /// The transition.
    Transition,
    /// The target gait (turning), after the transition.
    After,
}

/// A figure's files.
#[derive(Clone, Debug)]
pub struct FigureFiles {
    /// The SVG file.
    pub svg: PathBuf,
    /// The PNG file.
    pub png: PathBuf,
}

/// A colour from a perceptually ordered scale (viridis-like) for `s` in [0, 1].
pub fn phase_colour(s: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 6] = [
        (68.0, 1.0, 84.0),
        (65.0, 68.0, 135.0),
        (42.0, 120.0, 142.0),
        (34.0, 168.0, 132.0),
        (122.0, 209.0, 81.0),
        (220.0, 200.0, 30.0),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = s * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let lerp = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

type DrawResult<T> = Result<T, String>;

fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Draw the overview figure into `dir/stem.svg` and `dir/stem.png` (atomically).
pub fn write_overview(
    dir: &Path,
    stem: &str,
    panels: &[ProblemPanel],
) -> Result<FigureFiles, CliError> {
    let (w, h) = overview_size(panels.len());
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    register_fonts(&svg)?;
    produce_atomic(&svg, |p| {
        let root = SVGBackend::new(p, (w, h)).into_drawing_area();
        draw_overview(&root, panels)?;
        root.present().map_err(e2s)
    })?;
    produce_atomic(&png, |p| {
        let root = BitMapBackend::new(p, (w, h)).into_drawing_area();
        draw_overview(&root, panels)?;
        root.present().map_err(e2s)
    })?;
    Ok(FigureFiles { svg, png })
}

/// Draw the body-motion picture into `dir/stem.svg` and `dir/stem.png` (atomically).
pub fn write_body(dir: &Path, stem: &str, pic: &BodyPicture) -> Result<FigureFiles, CliError> {
    let (w, h) = (1800u32, 640u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    register_fonts(&svg)?;
    produce_atomic(&svg, |p| {
        let root = SVGBackend::new(p, (w, h)).into_drawing_area();
        draw_body(&root, pic)?;
        root.present().map_err(e2s)
    })?;
    produce_atomic(&png, |p| {
        let root = BitMapBackend::new(p, (w, h)).into_drawing_area();
        draw_body(&root, pic)?;
        root.present().map_err(e2s)
    })?;
    Ok(FigureFiles { svg, png })
}

const COL_W: u32 = 620;
const SHAPE_H: u32 = 640;
const SERIES_H: u32 = 340;
const TITLE_H: u32 = 56;
const BAR_H: u32 = 130;

fn overview_size(columns: usize) -> (u32, u32) {
    let c = columns.max(1) as u32;
    (c * COL_W, TITLE_H + SHAPE_H + 3 * SERIES_H + BAR_H)
}

fn draw_overview<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[ProblemPanel],
) -> DrawResult<()> {
    root.fill(&WHITE).map_err(e2s)?;
    let (title, rest) = root.split_vertically(TITLE_H);
    title
        .titled(
            "Optimal gait transitions: forward gait → turning gait (three-link swimmers)",
            (FONT, 28).into_font().style(FontStyle::Bold),
        )
        .map_err(e2s)?;
    let (body, bar) = rest.split_vertically(SHAPE_H + 3 * SERIES_H);
    let columns = body.split_evenly((1, panels.len().max(1)));
    // Shared time range for all time-series panels.
    let t_max = panels
        .iter()
        .flat_map(|p| p.runs.iter())
        .filter_map(|r| r.t.last().copied())
        .fold(1.0f64, f64::max);
    for (col, panel) in columns.iter().zip(panels) {
        let (shape_area, series) = col.split_vertically(SHAPE_H);
        draw_shape_panel(&shape_area, panel)?;
        let rows = series.split_evenly((3, 1));
        draw_series_panel(
            &rows[0],
            panel,
            t_max,
            "forward displacement x (body lengths)",
            |r| &r.x,
        )?;
        draw_series_panel(&rows[1], panel, t_max, "turning angle θ (rad)", |r| {
            &r.theta
        })?;
        draw_series_panel(&rows[2], panel, t_max, &panel.cost_label, |r| &r.cost)?;
    }
    draw_colour_bar(&bar)?;
    Ok(())
}

/// Eigen-decomposition of a symmetric 2×2 matrix: (λ₁, λ₂, angle of the first eigenvector).
fn sym_eig2(g: [[f64; 2]; 2]) -> Option<(f64, f64, f64)> {
    let (a, b, c) = (g[0][0], 0.5 * (g[0][1] + g[1][0]), g[1][1]);
    let tr = a + c;
    let disc = ((a - c) * (a - c) * 0.25 + b * b).sqrt();
    let l1 = 0.5 * tr + disc;
    let l2 = 0.5 * tr - disc;
    if !(l1.is_finite() && l2.is_finite()) || l2 <= 0.0 {
        return None;
    }
    let angle = 0.5 * (2.0 * b).atan2(a - c);
    Some((l1, l2, angle))
}

fn draw_shape_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &ProblemPanel,
) -> DrawResult<()> {
    let (lo, hi) = panel.window;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 24))
        .margin(12)
        .margin_right(24)
        .x_label_area_size(50)
        .y_label_area_size(62)
        .build_cartesian_2d(lo..hi, lo..hi)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc("joint angle α₁ (rad)")
        .y_desc("joint angle α₂ (rad)")
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 19))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(e2s)?;

    // Tissot-style metric field: {v : vᵀ g v = s²}, semi-axes s/√λ along the eigenvectors,
    // one common scale s so that the largest ellipse fills 45 % of a grid cell.
    let eigs: Vec<_> = panel
        .metric
        .iter()
        .filter_map(|m| sym_eig2(m.g).map(|e| (m.at, e)))
        .collect();
    if !eigs.is_empty() {
        let cells = (panel.metric.len() as f64).sqrt().max(1.0);
        let cell = (hi - lo) / cells;
        let max_semi = eigs
            .iter()
            .map(|(_, (_, l2, _))| 1.0 / l2.sqrt())
            .fold(0.0f64, f64::max);
        let s = 0.45 * cell / max_semi;
        let style = ShapeStyle::from(&ELLIPSE.mix(0.35)).filled();
        let edge = ShapeStyle::from(&ELLIPSE.mix(0.8)).stroke_width(1);
        for (at, (l1, l2, ang)) in &eigs {
            let (ax, bx) = (s / l1.sqrt(), s / l2.sqrt());
            let (ca, sa) = (ang.cos(), ang.sin());
            let pts: Vec<(f64, f64)> = (0..40)
                .map(|k| {
                    let u = k as f64 / 40.0 * std::f64::consts::TAU;
                    let (p, q) = (ax * u.cos(), bx * u.sin());
                    (at[0] + ca * p - sa * q, at[1] + sa * p + ca * q)
                })
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), style)))
                .map_err(e2s)?;
            let mut closed = pts;
            closed.push(closed[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(closed, edge)))
                .map_err(e2s)?;
        }
    }

    if let Some((jl, jh)) = panel.joint_limits {
        let pts = vec![(jl, jl), (jh, jl), (jh, jh), (jl, jh), (jl, jl)];
        chart
            .draw_series(DashedLineSeries::new(
                pts,
                8,
                6,
                ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1),
            ))
            .map_err(e2s)?;
    }

    // Pixels per data unit, for arrows drawn in data coordinates.
    let (px, py) = chart.plotting_area().get_pixel_range();
    let kx = (px.end - px.start) as f64 / (hi - lo);
    let ky = (py.end - py.start) as f64 / (hi - lo);
    let gait_style = ShapeStyle::from(&GAIT).stroke_width(3);
    let centre = gaits_centre(&panel.gaits);
    for gait in &panel.gaits {
        let mut pts: Vec<(f64, f64)> = gait.points.iter().map(|p| (p[0], p[1])).collect();
        if let Some(first) = pts.first().copied() {
            pts.push(first);
        }
        chart
            .draw_series(LineSeries::new(pts, gait_style))
            .map_err(e2s)?;
        // Direction arrows at four points along the gait.
        let n = gait.points.len();
        if n >= 8 {
            for q in 0..4 {
                let i = q * n / 4 + n / 8;
                let a = gait.points[i % n];
                let b = gait.points[(i + 1) % n];
                let (dx, dy) = ((b[0] - a[0]) * kx, (b[1] - a[1]) * ky);
                let len = (dx * dx + dy * dy).sqrt();
                if len <= 0.0 {
                    continue;
                }
                let (ux, uy) = (dx / len, dy / len);
                let (l, w) = (16.0, 7.0);
                let tip = (a[0] + ux * l * 0.5 / kx, a[1] + uy * l * 0.5 / ky);
                let base = (a[0] - ux * l * 0.5 / kx, a[1] - uy * l * 0.5 / ky);
                let left = (base.0 - uy * w / kx, base.1 + ux * w / ky);
                let right = (base.0 + uy * w / kx, base.1 - ux * w / ky);
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        vec![tip, left, right],
                        ShapeStyle::from(&GAIT.mix(1.0)).filled(),
                    )))
                    .map_err(e2s)?;
            }
        }
        // Direct label: above the topmost point for a gait lying above the gaits' common
        // centre, below the lowest point otherwise; centred on that point, kept in the window.
        let m = gait.points.len().max(1) as f64;
        let gy = gait.points.iter().map(|p| p[1]).sum::<f64>() / m;
        let above = gy > centre[1];
        let pick = gait.points.iter().copied().reduce(|a, b| {
            if (above && b[1] > a[1]) || (!above && b[1] < a[1]) {
                b
            } else {
                a
            }
        });
        if let Some(p) = pick {
            let label = format!("{} gait", gait.name);
            let text_w = 9.5 * label.chars().count() as f64 / kx;
            let text_h = 20.0 / ky;
            let tx = (p[0] - 0.5 * text_w).clamp(lo + 0.01 * (hi - lo), hi - text_w);
            let ty = if above {
                (p[1] + 6.0 / ky + text_h).min(hi - 2.0 / ky)
            } else {
                (p[1] - 8.0 / ky).max(lo + text_h)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (tx, ty),
                    (FONT, 18).into_font().color(&BLACK.mix(0.8)),
                )))
                .map_err(e2s)?;
        }
    }

    let tr_style = ShapeStyle::from(&TRANSITION).stroke_width(2);
    for run in &panel.runs {
        if run.transition.len() < 2 {
            continue;
        }
        let pts: Vec<(f64, f64)> = run.transition.iter().map(|p| (p[0], p[1])).collect();
        let style = if run.ok {
            tr_style
        } else {
            ShapeStyle::from(&TRANSITION.mix(0.35)).stroke_width(1)
        };
        chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(e2s)?;
    }
    let ok: Vec<_> = panel.runs.iter().filter(|r| r.ok).collect();
    let bad: Vec<_> = panel.runs.iter().filter(|r| !r.ok).collect();
    chart
        .draw_series(ok.iter().map(|r| {
            EmptyElement::at((r.start[0], r.start[1]))
                + Circle::new((0, 0), 6, ShapeStyle::from(&WHITE).filled())
                + Circle::new((0, 0), 6, ShapeStyle::from(&TRANSITION).stroke_width(2))
        }))
        .map_err(e2s)?;
    chart
        .draw_series(bad.iter().map(|r| {
            EmptyElement::at((r.start[0], r.start[1]))
                + Cross::new((0, 0), 7, ShapeStyle::from(&FAILED).stroke_width(3))
        }))
        .map_err(e2s)?;
    Ok(())
}

/// A five-pointed star polygon in pixel offsets.
fn star(r_out: f64) -> Vec<(i32, i32)> {
    let r_in = r_out * 0.45;
    (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { r_out } else { r_in };
            let a = -std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / 5.0;
            ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
        })
        .collect()
}

fn value_range(panel: &ProblemPanel, get: &dyn Fn(&RunTrace) -> &Vec<f64>) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for r in &panel.runs {
        for v in get(r).iter().copied().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 + 1e-6 * hi.abs());
    (lo - 0.06 * span, hi + 0.08 * span)
}

fn value_at(t: &[f64], v: &[f64], at: f64) -> Option<f64> {
    if t.is_empty() || t.len() != v.len() {
        return None;
    }
    let i = t.partition_point(|&s| s < at);
    if i == 0 {
        return v.first().copied();
    }
    if i >= t.len() {
        return v.last().copied();
    }
    let (t0, t1) = (t[i - 1], t[i]);
    let f = if t1 > t0 { (at - t0) / (t1 - t0) } else { 1.0 };
    Some(v[i - 1] + f * (v[i] - v[i - 1]))
}

fn draw_series_panel<DB: DrawingBackend, F>(
    area: &DrawingArea<DB, Shift>,
    panel: &ProblemPanel,
    t_max: f64,
    y_desc: &str,
    get: F,
) -> DrawResult<()>
where
    F: Fn(&RunTrace) -> &Vec<f64>,
{
    let (ylo, yhi) = value_range(panel, &get);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(46)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_max * 1.02, ylo..yhi)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc("time t (gait periods)")
        .y_desc(y_desc)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .y_label_formatter(&|v| format_tick(*v, ylo, yhi))
        .draw()
        .map_err(e2s)?;
    for run in &panel.runs {
        let ys = get(run);
        let colour = phase_colour(run.start_phase);
        let style = if run.ok {
            ShapeStyle::from(&colour).stroke_width(2)
        } else {
            ShapeStyle::from(&colour.mix(0.35)).stroke_width(1)
        };
        chart
            .draw_series(LineSeries::new(
                run.t.iter().copied().zip(ys.iter().copied()),
                style,
            ))
            .map_err(e2s)?;
    }
    for run in &panel.runs {
        let Some((a, b)) = run.transition_window else {
            continue;
        };
        let ys = get(run);
        let seg: Vec<(f64, f64)> = run
            .t
            .iter()
            .copied()
            .zip(ys.iter().copied())
            .filter(|(t, _)| *t >= a && *t <= b)
            .collect();
        chart
            .draw_series(LineSeries::new(
                seg,
                ShapeStyle::from(&TRANSITION).stroke_width(3),
            ))
            .map_err(e2s)?;
    }
    let stars: Vec<(f64, f64)> = panel
        .runs
        .iter()
        .filter_map(|r| {
            let (_, b) = r.transition_window?;
            Some((b, value_at(&r.t, get(r), b)?))
        })
        .collect();
    chart
        .draw_series(stars.iter().map(|&(t, y)| {
            EmptyElement::at((t, y))
                + Polygon::new(star(9.0), ShapeStyle::from(&TRANSITION).filled())
                + PathElement::new(
                    {
                        let mut s = star(9.0);
                        s.push(s[0]);
                        s
                    },
                    ShapeStyle::from(&BLACK).stroke_width(1),
                )
        }))
        .map_err(e2s)?;
    Ok(())
}

/// Tick labels for an axis whose values span `[lo, hi]`: one format for the whole axis (plain
/// decimals with enough digits for the tick spacing, or scientific notation for very small or
/// large magnitudes), and exact zero for values that are zero up to round-off.
fn format_tick(v: f64, lo: f64, hi: f64) -> String {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let mag = lo.abs().max(hi.abs());
    if v.abs() < 1e-9 * span {
        return "0".to_string();
    }
    if !(1e-2..1e5).contains(&mag) {
        let e = mag.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        return format!("{m:.1}e{e}");
    }
    // Decimals: enough for a fifth of the span.
    let digits = (-(span / 5.0).log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.digits$}")
}

fn gaits_centre(gaits: &[GaitTrace]) -> [f64; 2] {
    let mut c = [0.0, 0.0];
    let mut n = 0.0;
    for g in gaits {
        let m = g.points.len().max(1) as f64;
        let (sx, sy) = g
            .points
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
        c[0] += sx / m;
        c[1] += sy / m;
        n += 1.0;
    }
    if n > 0.0 {
        c[0] /= n;
        c[1] /= n;
    }
    c
}

/// The shared legend: one row of glyphs with their meaning.
fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, y: i32) -> DrawResult<()> {
    let font: TextStyle<'_> = (FONT, 17).into_font().into();
    let (w, _) = area.dim_in_pixel();
    type Glyph<'a, DB> = Box<dyn Fn(&DrawingArea<DB, Shift>, i32, i32) -> DrawResult<()> + 'a>;
    let items: Vec<(Glyph<'_, DB>, &str)> = vec![
        (
            Box::new(|a, x, y| {
                let pts: Vec<(i32, i32)> = (0..24)
                    .map(|k| {
                        let u = k as f64 / 24.0 * std::f64::consts::TAU;
                        (x + 12 + (11.0 * u.cos()) as i32, y + (6.0 * u.sin()) as i32)
                    })
                    .collect();
                a.draw(&Polygon::new(
                    pts,
                    ShapeStyle::from(&ELLIPSE.mix(0.45)).filled(),
                ))
                .map_err(e2s)
            }),
            "metric: shape velocities of unit cost rate (large = cheap)",
        ),
        (
            Box::new(|a, x, y| {
                a.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    GAIT.stroke_width(3),
                ))
                .map_err(e2s)?;
                a.draw(&Polygon::new(
                    vec![(x + 18, y - 5), (x + 26, y), (x + 18, y + 5)],
                    ShapeStyle::from(&GAIT).filled(),
                ))
                .map_err(e2s)
            }),
            "gait and its direction",
        ),
        (
            Box::new(|a, x, y| {
                a.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    TRANSITION.stroke_width(3),
                ))
                .map_err(e2s)
            }),
            "transition",
        ),
        (
            Box::new(|a, x, y| {
                a.draw(&Circle::new((x + 12, y), 6, TRANSITION.stroke_width(2)))
                    .map_err(e2s)
            }),
            "start: converged",
        ),
        (
            Box::new(|a, x, y| {
                a.draw(&Cross::new((x + 12, y), 7, FAILED.stroke_width(3)))
                    .map_err(e2s)
            }),
            "start: failed or outside joint limits",
        ),
        (
            Box::new(|a, x, y| {
                a.draw(&plotters::element::DashedPathElement::new(
                    vec![(x, y), (x + 24, y)],
                    6,
                    4,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(e2s)
            }),
            "joint limits",
        ),
        (
            Box::new(|a, x, y| {
                let pts: Vec<(i32, i32)> = star(9.0)
                    .into_iter()
                    .map(|(p, q)| (x + 12 + p, y + q))
                    .collect();
                a.draw(&Polygon::new(pts, ShapeStyle::from(&TRANSITION).filled()))
                    .map_err(e2s)
            }),
            "transition end",
        ),
    ];
    // Measure, then centre the row.
    let widths: Vec<i32> = items
        .iter()
        .map(|(_, t)| {
            let tw = area
                .estimate_text_size(t, &font)
                .map(|s| s.0 as i32)
                .unwrap_or(8 * t.len() as i32);
            30 + tw + 28
        })
        .collect();
    let total: i32 = widths.iter().sum();
    let mut x = ((w as i32 - total) / 2).max(8);
    for ((glyph, text), wd) in items.iter().zip(&widths) {
        glyph(area, x, y)?;
        area.draw(&Text::new(text.to_string(), (x + 30, y - 9), font.clone()))
            .map_err(e2s)?;
        x += wd;
    }
    Ok(())
}

fn draw_colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> DrawResult<()> {
    draw_legend(area, 22)?;
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let x0 = w / 4;
    let x1 = 3 * w / 4;
    let y0 = 56;
    let y1 = y0 + 20;
    let n = 200;
    for k in 0..n {
        let a = x0 + (x1 - x0) * k / n;
        let b = x0 + (x1 - x0) * (k + 1) / n;
        area.draw(&Rectangle::new(
            [(a, y0), (b + 1, y1)],
            ShapeStyle::from(&phase_colour(k as f64 / (n - 1) as f64)).filled(),
        ))
        .map_err(e2s)?;
    }
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
        .map_err(e2s)?;
    let font = (FONT, 17).into_font();
    for k in 0..=4 {
        let x = x0 + (x1 - x0) * k / 4;
        area.draw(&PathElement::new(
            vec![(x, y1), (x, y1 + 5)],
            BLACK.stroke_width(1),
        ))
        .map_err(e2s)?;
        area.draw(&Text::new(
            format!("{:.2}", k as f64 / 4.0),
            (x - 16, y1 + 8),
            font.clone(),
        ))
        .map_err(e2s)?;
    }
    area.draw(&Text::new(
        "time-series colour: start phase t₀ of the transition on the forward gait (gait periods)",
        (x0, y1 + 32),
        font,
    ))
    .map_err(e2s)?;
    let _ = h;
    Ok(())
}

fn segment_colour(s: Segment) -> RGBColor {
    match s {
        Segment::Before => RGBColor(120, 120, 120),
        Segment::Transition => TRANSITION,
        Segment::After => RGBColor(30, 30, 30),
    }
}

fn segment_name(s: Segment) -> &'static str {
    match s {
        Segment::Before => "last forward-gait cycle before the transition",
        Segment::Transition => "transition",
        Segment::After => "first turning-gait cycle",
    }
}

/// One closed polygon per link.
type Outline = Vec<Vec<(f64, f64)>>;

/// World outlines (one closed polygon per link) of one snapshot.
fn body_outlines(pic: &BodyPicture, snap: &BodySnapshot) -> Outline {
    let frames = link_frames(&pic.link_lengths, &snap.shape, pic.base_frame, snap.pose);
    frames
        .iter()
        .zip(&pic.link_lengths)
        .map(|(f, &l)| {
            let (a, b) = (0.5 * l, 0.5 * l * pic.aspect_ratio);
            let (c, s) = (f[2].cos(), f[2].sin());
            (0..32)
                .map(|k| {
                    let u = k as f64 / 32.0 * std::f64::consts::TAU;
                    let (p, q) = (a * u.cos(), b * u.sin());
                    (f[0] + c * p - s * q, f[1] + s * p + c * q)
                })
                .collect()
        })
        .collect()
}

struct Bounds {
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn empty() -> Self {
        Self {
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }
    fn add(&mut self, p: (f64, f64)) {
        self.x = (self.x.0.min(p.0), self.x.1.max(p.0));
        self.y = (self.y.0.min(p.1), self.y.1.max(p.1));
    }
    fn valid(&self) -> bool {
        self.x.0.is_finite() && self.y.0.is_finite()
    }
}

/// The body-motion picture: one panel per scenario segment, in the world frame, all at the same
/// scale (body lengths per pixel); snapshots shade from light (early) to full colour (late).
fn draw_body<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pic: &BodyPicture,
) -> DrawResult<()> {
    area.fill(&WHITE).map_err(e2s)?;
    let (title, rest) = area.split_vertically(50);
    title
        .titled(&pic.title, (FONT, 24).into_font())
        .map_err(e2s)?;
    let (rest, foot) = rest.split_vertically(rest.dim_in_pixel().1.saturating_sub(34));
    let segs = [Segment::Before, Segment::Transition, Segment::After];
    let panels = rest.split_evenly((1, segs.len()));
    // Outlines and bounds per segment.
    let mut per_seg = Vec::new();
    for seg in segs {
        let snaps: Vec<&BodySnapshot> = pic.snapshots.iter().filter(|s| s.segment == seg).collect();
        let mut bounds = Bounds::empty();
        let outlines: Vec<(f64, Outline)> = snaps
            .iter()
            .enumerate()
            .map(|(i, snap)| {
                let o = body_outlines(pic, snap);
                for poly in &o {
                    for &p in poly {
                        bounds.add(p);
                    }
                }
                let shade = if snaps.len() > 1 {
                    i as f64 / (snaps.len() - 1) as f64
                } else {
                    1.0
                };
                (shade, o)
            })
            .collect();
        for (p, s) in &pic.path {
            if *s == seg {
                bounds.add((p[0], p[1]));
            }
        }
        per_seg.push((seg, outlines, bounds));
    }
    // Common scale: the largest span per pixel over the panels.
    let (pw, ph) = panels
        .first()
        .map(|p| p.dim_in_pixel())
        .unwrap_or((400, 400));
    let (left, bottom) = (70.0, 60.0);
    let plot_w = pw as f64 - left - 30.0;
    let plot_h = ph as f64 - bottom - 70.0;
    let mut per_px: f64 = 1e-9;
    for (_, _, b) in &per_seg {
        if b.valid() {
            per_px = per_px
                .max((b.x.1 - b.x.0) * 1.1 / plot_w)
                .max((b.y.1 - b.y.0) * 1.1 / plot_h);
        }
    }
    for (panel, (seg, outlines, b)) in panels.iter().zip(&per_seg) {
        let (cx, cy) = if b.valid() {
            (0.5 * (b.x.0 + b.x.1), 0.5 * (b.y.0 + b.y.1))
        } else {
            (0.0, 0.0)
        };
        let (hx, hy) = (0.5 * per_px * plot_w, 0.5 * per_px * plot_h);
        let (x0, x1, y0, y1) = (cx - hx, cx + hx, cy - hy, cy + hy);
        let mut chart = ChartBuilder::on(panel)
            .caption(segment_name(*seg), (FONT, 19))
            .margin(12)
            .x_label_area_size(bottom as u32)
            .y_label_area_size(left as u32)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .x_desc("world x (body lengths)")
            .y_desc("world y (body lengths)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| format_tick(*v, x0, x1))
            .y_label_formatter(&|v| format_tick(*v, y0, y1))
            .draw()
            .map_err(e2s)?;
        // The whole path for context, this segment's part bold.
        let all: Vec<(f64, f64)> = pic.path.iter().map(|(p, _)| (p[0], p[1])).collect();
        chart
            .draw_series(LineSeries::new(all, BLACK.mix(0.15).stroke_width(1)))
            .map_err(e2s)?;
        let mine: Vec<(f64, f64)> = pic
            .path
            .iter()
            .filter(|(_, s)| s == seg)
            .map(|(p, _)| (p[0], p[1]))
            .collect();
        let colour = segment_colour(*seg);
        chart
            .draw_series(LineSeries::new(mine, colour.stroke_width(2)))
            .map_err(e2s)?;
        for (shade, o) in outlines {
            let alpha = 0.25 + 0.75 * shade;
            for poly in o {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly.clone(),
                        ShapeStyle::from(&colour.mix(0.12 + 0.25 * shade)).filled(),
                    )))
                    .map_err(e2s)?;
                let mut closed = poly.clone();
                closed.push(poly[0]);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        closed,
                        ShapeStyle::from(&colour.mix(alpha)).stroke_width(1),
                    )))
                    .map_err(e2s)?;
            }
            // Head: the distal tip of the last link.
            if let Some(tip) = o.last().and_then(|l| l.first()) {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        *tip,
                        3,
                        ShapeStyle::from(&colour.mix(alpha)).filled(),
                    )))
                    .map_err(e2s)?;
            }
        }
    }
    let note = "links drawn as ellipses; dot = head; shading light → dark with time; \
                thin line: base-frame path over the whole scenario";
    foot.draw(&Text::new(
        note,
        (80, 6),
        (FONT, 16).into_font().color(&BLACK.mix(0.7)),
    ))
    .map_err(e2s)?;
    Ok(())
}

#[cfg(test)]
pub(crate) mod synthetic {
    //! Synthetic figure data (no solver): ellipse gaits, straight transitions, a made-up metric.
    use super::*;

    fn ellipse(c: f64, a: f64, b: f64, t: f64) -> [f64; 2] {
        let w = std::f64::consts::TAU * t;
        [c + a * w.cos() + b * w.sin(), c + a * w.cos() - b * w.sin()]
    }

    pub fn panels() -> Vec<ProblemPanel> {
        let fwd = |t: f64| ellipse(0.0, 1.0468, 0.89477, t);
        let turn = |t: f64| ellipse(1.44, 0.53033, 0.62933, t);
        let gaits = vec![
            GaitTrace {
                name: "forward".into(),
                points: (0..200).map(|k| fwd(k as f64 / 200.0)).collect(),
            },
            GaitTrace {
                name: "turning".into(),
                points: (0..200).map(|k| turn(k as f64 / 200.0)).collect(),
            },
        ];
        let mut metric = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                let a = -2.5 + 5.0 * (i as f64 + 0.5) / 11.0;
                let b = -2.5 + 5.0 * (j as f64 + 0.5) / 11.0;
                let g = [
                    [2.0 + b.cos(), 0.5 + 0.25 * (a + b).cos()],
                    [0.5 + 0.25 * (a + b).cos(), 2.0 + a.cos()],
                ];
                metric.push(MetricGlyph { at: [a, b], g });
            }
        }
        [
            "viscous — path-optimal",
            "perfect — acceleration",
            "perfect — torque",
        ]
        .iter()
        .enumerate()
        .map(|(p, title)| {
            let runs = (0..12)
                .map(|k| {
                    let t0 = k as f64 / 12.0;
                    let start = fwd(t0);
                    let end = turn(0.3 + 0.02 * k as f64);
                    let dur = 0.6 + 0.05 * p as f64;
                    let transition: Vec<[f64; 2]> = (0..=30)
                        .map(|s| {
                            let f = s as f64 / 30.0;
                            let bow = 0.3 * (std::f64::consts::PI * f).sin();
                            [
                                start[0] + f * (end[0] - start[0]) + bow,
                                start[1] + f * (end[1] - start[1]) - bow,
                            ]
                        })
                        .collect();
                    let ts = 1.0 + t0;
                    let te = ts + dur;
                    let tend = te + 1.0;
                    let t: Vec<f64> = (0..=400).map(|s| s as f64 / 400.0 * tend).collect();
                    let x = t
                        .iter()
                        .map(|&s| 0.36 * s.min(te) + 0.1 * (s - te).max(0.0))
                        .collect();
                    let theta = t.iter().map(|&s| 0.8 * (s - te).max(0.0)).collect();
                    let cost = t
                        .iter()
                        .map(|&s| 0.2 * s + 0.05 * (s - ts).clamp(0.0, dur))
                        .collect();
                    RunTrace {
                        start_phase: t0,
                        ok: k != 5,
                        start,
                        transition: if k == 5 { vec![] } else { transition },
                        t,
                        x,
                        theta,
                        cost,
                        transition_window: if k == 5 { None } else { Some((ts, te)) },
                    }
                })
                .collect();
            ProblemPanel {
                title: title.to_string(),
                cost_label: "accumulated cost (–)".into(),
                window: (-2.5, 2.5),
                joint_limits: Some((-2.5, 2.5)),
                gaits: gaits.clone(),
                metric: metric.clone(),
                runs,
            }
        })
        .collect()
    }

    pub fn body() -> BodyPicture {
        let mut snapshots = Vec::new();
        let mut path = Vec::new();
        for k in 0..=300 {
            let t = k as f64 / 100.0;
            let seg = if t < 1.2 {
                Segment::Before
            } else if t < 1.8 {
                Segment::Transition
            } else {
                Segment::After
            };
            let th = 0.5 * (t - 1.8).max(0.0);
            let pose = [0.3 * t, 0.2 * (t - 1.8).max(0.0).powi(2), th];
            path.push(([pose[0], pose[1]], seg));
            if k % 20 == 0 {
                let w = std::f64::consts::TAU * t;
                snapshots.push(BodySnapshot {
                    t,
                    shape: vec![1.0 * w.cos() + 0.9 * w.sin(), 1.0 * w.cos() - 0.9 * w.sin()],
                    pose,
                    segment: seg,
                });
            }
        }
        BodyPicture {
            title: "synthetic body motion".into(),
            link_lengths: vec![1.0 / 3.0; 3],
            aspect_ratio: 0.1,
            base_frame: BaseFrame::Center,
            snapshots,
            path,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_scale_is_ordered_and_clamped() {
        assert_eq!(phase_colour(-1.0), phase_colour(0.0));
        assert_eq!(phase_colour(2.0), phase_colour(1.0));
        assert_ne!(phase_colour(0.0), phase_colour(0.5));
        assert_eq!(phase_colour(f64::NAN), phase_colour(0.0));
    }

    #[test]
    fn eig2_matches_definition() {
        let g = [[3.0, 1.0], [1.0, 2.0]];
        let (l1, l2, a) = sym_eig2(g).unwrap();
        let v = [a.cos(), a.sin()];
        let gv = [
            g[0][0] * v[0] + g[0][1] * v[1],
            g[1][0] * v[0] + g[1][1] * v[1],
        ];
        assert!((gv[0] - l1 * v[0]).abs() < 1e-12 && (gv[1] - l1 * v[1]).abs() < 1e-12);
        assert!((l1 * l2 - 5.0).abs() < 1e-12);
        assert!(sym_eig2([[1.0, 2.0], [2.0, 1.0]]).is_none());
    }

    #[test]
    fn draws_synthetic_figures() {
        let dir = std::env::var_os("GAITSPLINE_FIGURE_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                std::env::temp_dir().join(format!("gaitspline-fig-{}", std::process::id()))
            });
        let files = write_overview(&dir, "overview", &synthetic::panels()).unwrap();
        let body = write_body(&dir, "body", &synthetic::body()).unwrap();
        for f in [&files.png, &files.svg, &body.png, &body.svg] {
            let len = std::fs::metadata(f).unwrap().len();
            assert!(len > 20_000, "{} is only {len} bytes", f.display());
        }
        if std::env::var_os("GAITSPLINE_FIGURE_DIR").is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
