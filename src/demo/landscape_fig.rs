//! The landscape figure: the value `V(t_f, T) = J* + c T` of one transition problem (or, from
//! the default direct search, its upper bound `J_K + c T`) over its free boundary data.
//!
//! The solved nodes are shaded by bilinear interpolation inside every cell whose four corners
//! were solved (a node without four solved neighbours fills its own half-cell), on a colour
//! scale logarithmic in the value above the best node, `ln(1 + (V − V_min) / δ)` with `δ` one
//! percent of `|V_min|`: basins within a percent of the best stay distinct and nothing above a
//! cut is saturated. Regions with no solved node are hatched grey. Contours are drawn at levels
//! evenly spaced on the same scale, the grid's nodes on request ([`LandscapePicture::show_nodes`]),
//! and a legend names the markers: the reported optimum (a filled triangle), the other local
//! optima (circles), those that leave the joint limits (crossed) and, when the limits are
//! respected, the constrained optimum (an orange disc, its value in the legend: the shading is
//! the unconstrained fixed-end problems' value). Geodesics have one free
//! datum: their figure is the curve `L(t_f)` with the same markers.
//!
//! Works on plain data ([`LandscapePicture`]), so it can be drawn and tested without a solve.

use crate::demo::figure_file::{e2s, write_png, write_svg};
use crate::demo::figures::{FigureFiles, TOUCH};
use crate::error::CliError;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

const FONT: &str = "sans-serif";

/// One local optimum drawn on the landscape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimumMark {
    /// Target phase.
    pub t_f: f64,
    /// Duration (ignored for geodesics).
    pub duration: f64,
    /// Its value.
    pub value: f64,
    /// It is the reported optimum.
    pub chosen: bool,
    /// It leaves the joint limits.
    pub leaves_joint_limits: bool,
}

/// Everything the figure shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LandscapePicture {
    /// Title line.
    pub title: String,
    /// What the value is (axis / colour-bar label).
    pub value_label: String,
    /// Target-phase columns.
    pub t_f: Vec<f64>,
    /// Duration rows (empty for a geodesic's `L(t_f)`).
    pub duration: Vec<f64>,
    /// `value[row][column]`, `NaN` where not solved (`null` in JSON).
    #[serde(deserialize_with = "de_grid")]
    pub value: Vec<Vec<f64>>,
    /// The target gait's period (the t_f axis spans one period).
    pub period: f64,
    /// The local optima.
    pub optima: Vec<OptimumMark>,
    /// Mark every solved node of the grid with a dot.
    #[serde(default)]
    pub show_nodes: bool,
    /// The constrained optimum (the answer when the joint limits or a control bound are
    /// respected), when it converged: its value is that of the constrained problem, which the
    /// shaded landscape of unconstrained fixed-end problems does not show.
    #[serde(default)]
    pub constrained: Option<OptimumMark>,
}

/// JSON writes NaN as `null`: read a grid's nulls back as NaN (for `demo --replot`).
fn de_grid<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let v: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// Draw `pic` into `dir/stem.svg` and `dir/stem.png` (atomically).
///
/// # Errors
/// [`CliError`] when a file cannot be written or the picture has no finite value.
pub fn write_landscape(
    dir: &Path,
    stem: &str,
    pic: &LandscapePicture,
) -> Result<FigureFiles, CliError> {
    if !pic.value.iter().flatten().any(|v| v.is_finite()) {
        return Err(CliError::Figure {
            path: dir.join(format!("{stem}.svg")),
            message: "the landscape has no solved node".into(),
        });
    }
    let (w, h) = (1100u32, 760u32);
    let svg = dir.join(format!("{stem}.svg"));
    crate::demo::figures::register_fonts(&svg)?;
    let png = dir.join(format!("{stem}.png"));
    write_svg(&svg, (w, h), |root| draw(root, pic))?;
    write_png(&png, (w, h), |root| draw(root, pic))?;
    Ok(FigureFiles { svg, png })
}

/// The colour scale: logarithmic in the value above the lowest finite value `lo`, from `lo` to
/// the highest finite value (nothing saturates).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scale {
    lo: f64,
    hi: f64,
    /// The excess over `lo` at which the scale turns from linear to logarithmic.
    delta: f64,
}

impl Scale {
    /// The scale of the finite `values`; `None` when there is none.
    fn of(values: &[f64]) -> Option<Self> {
        let finite = values.iter().copied().filter(|x| x.is_finite());
        let lo = finite.clone().fold(f64::INFINITY, f64::min);
        let hi = finite.fold(f64::NEG_INFINITY, f64::max);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let delta = (0.01 * lo.abs()).max(1e-300);
        Some(Self {
            lo,
            hi: hi.max(lo + delta),
            delta,
        })
    }

    /// The position of `v` on the scale, in `[0, 1]`.
    fn position(&self, v: f64) -> f64 {
        let top = ((self.hi - self.lo) / self.delta).ln_1p();
        (((v - self.lo).max(0.0) / self.delta).ln_1p() / top).clamp(0.0, 1.0)
    }

    /// The value at position `s` (the inverse of [`Self::position`]).
    fn value(&self, s: f64) -> f64 {
        let top = ((self.hi - self.lo) / self.delta).ln_1p();
        self.lo + self.delta * (s * top).exp_m1()
    }
}

/// The viridis-like colour of `s ∈ [0, 1]` (dark blue → green → yellow).
fn colour(s: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let s = s.clamp(0.0, 1.0);
    let k = STOPS.iter().rposition(|(x, _)| *x <= s).unwrap_or(0).min(3);
    let (x0, c0) = STOPS[k];
    let (x1, c1) = STOPS[k + 1];
    let u = (s - x0) / (x1 - x0);
    let mix = |i: usize| (c0[i] + u * (c1[i] - c0[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

/// Contour segments of `value` at `level` (marching squares over cells with four finite
/// corners; saddle cells are split arbitrarily). Coordinates in (t_f, T).
fn contour(t_f: &[f64], t: &[f64], value: &[Vec<f64>], level: f64) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..t.len().saturating_sub(1) {
        for i in 0..t_f.len().saturating_sub(1) {
            let c = [
                (t_f[i], t[j], value[j][i]),
                (t_f[i + 1], t[j], value[j][i + 1]),
                (t_f[i + 1], t[j + 1], value[j + 1][i + 1]),
                (t_f[i], t[j + 1], value[j + 1][i]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                if (a.2 - level) * (b.2 - level) < 0.0 {
                    let u = (level - a.2) / (b.2 - a.2);
                    pts.push((a.0 + u * (b.0 - a.0), a.1 + u * (b.1 - a.1)));
                }
            }
            if pts.len() >= 2 {
                out.push([pts[0], pts[1]]);
            }
            if pts.len() == 4 {
                out.push([pts[2], pts[3]]);
            }
        }
    }
    out
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let (main, bar) = root.split_horizontally(960);
    if pic.duration.is_empty() {
        draw_curve(&main, pic)?;
    } else {
        draw_heat(&main, pic)?;
        draw_bar(&bar, pic)?;
    }
    Ok(())
}

/// The optima's markers, each kind with its legend entry (drawn by the caller's
/// `configure_series_labels`): the reported optimum, the other local optima, and a cross over
/// those that leave the joint limits, and the constrained optimum.
fn draw_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    pic: &LandscapePicture,
    y_of: &dyn Fn(&OptimumMark) -> f64,
) -> Result<(), String> {
    let at = |o: &OptimumMark| (o.t_f, y_of(o));
    // under the triangle: where the limits do not bind the two optima coincide, and the disc
    // shows as a ring around the triangle
    if let Some(c) = &pic.constrained {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(at(c))
                    + Circle::new((0, 0), 12, ShapeStyle::from(&TOUCH).filled())
                    + Circle::new((0, 0), 12, BLACK.stroke_width(2)),
            ))
            .map_err(e2s)?
            .label(format!("constrained optimum {:.6e} (the answer)", c.value))
            .legend(|(x, y)| {
                EmptyElement::at((x, y))
                    + Circle::new((0, 0), 7, ShapeStyle::from(&TOUCH).filled())
                    + Circle::new((0, 0), 7, BLACK.stroke_width(1))
            });
    }
    let others: Vec<_> = pic
        .optima
        .iter()
        .filter(|o| !o.chosen)
        .map(|o| Circle::new(at(o), 8, WHITE.stroke_width(3)))
        .collect();
    chart
        .draw_series(others)
        .map_err(e2s)?
        .label("other local optimum")
        .legend(|(x, y)| Circle::new((x, y), 6, BLACK.stroke_width(2)));
    let chosen: Vec<_> = pic
        .optima
        .iter()
        .filter(|o| o.chosen)
        .map(|o| TriangleMarker::new(at(o), 14, RED.filled()))
        .collect();
    chart
        .draw_series(chosen)
        .map_err(e2s)?
        .label(if pic.constrained.is_some() {
            "best unconstrained optimum"
        } else {
            "reported optimum"
        })
        .legend(|(x, y)| TriangleMarker::new((x, y), 9, RED.filled()));
    let outside: Vec<_> = pic
        .optima
        .iter()
        .filter(|o| o.leaves_joint_limits)
        .map(|o| Cross::new(at(o), 12, BLACK.stroke_width(3)))
        .collect();
    chart
        .draw_series(outside)
        .map_err(e2s)?
        .label("leaves the joint limits")
        .legend(|(x, y)| Cross::new((x, y), 7, BLACK.stroke_width(2)));
    Ok(())
}

/// The legend of the series drawn with labels ([`draw_markers`], the unsolved region, the nodes).
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 18))
        .draw()
        .map_err(e2s)
}

/// Sub-cells per cell side of the interpolated shading.
const SUBCELLS: usize = 4;

/// The value at `(u, v) ∈ [0, 1]²` of the cell with corners `c = [v00, v10, v11, v01]`.
fn bilinear(c: [f64; 4], u: f64, v: f64) -> f64 {
    (1.0 - v) * ((1.0 - u) * c[0] + u * c[1]) + v * ((1.0 - u) * c[3] + u * c[2])
}

fn draw_heat<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    let scale = Scale::of(&pic.value.iter().flatten().copied().collect::<Vec<_>>())
        .ok_or("the landscape has no solved node")?;
    let n_tf = pic.t_f.len();
    let dtf = pic.period / n_tf.max(1) as f64;
    let t_hi = pic
        .duration
        .iter()
        .zip(&pic.value)
        .filter(|(_, row)| row.iter().any(|v| v.is_finite()))
        .map(|(t, _)| *t)
        .fold(0.0_f64, f64::max);
    let y_top = t_hi * 1.04;
    let mut chart = ChartBuilder::on(area)
        .caption(&pic.title, (FONT, 26))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..pic.period, 0.0..y_top)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("target phase t_f")
        .y_desc("duration T")
        .label_style((FONT, 20))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(e2s)?;
    // not solved: grey with diagonal hatching, under everything that was
    let grey = RGBColor(215, 215, 215);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (pic.period, y_top)],
            grey.filled(),
        )))
        .map_err(e2s)?
        .label("not solved")
        .legend(move |(x, y)| Rectangle::new([(x - 8, y - 8), (x + 8, y + 8)], grey.filled()));
    let hatch = 24;
    chart
        .draw_series((0..2 * hatch).map(|k| {
            let x0 = pic.period * (f64::from(k) / f64::from(hatch) - 1.0);
            PathElement::new(
                vec![(x0, 0.0), (x0 + pic.period, y_top)],
                RGBColor(185, 185, 185).stroke_width(1),
            )
        }))
        .map_err(e2s)?;
    let rows = pic.duration.len();
    let value = |j: usize, i: usize| pic.value[j][i % n_tf];
    let x_of = |i: usize| pic.t_f[i % n_tf] + if i >= n_tf { pic.period } else { 0.0 };
    // each node fills its half-cell flat (seen where a neighbour is missing); cells with four
    // solved corners are then shaded by interpolation over it
    for j in 0..rows {
        let t = pic.duration[j];
        let below = if j > 0 { pic.duration[j - 1] } else { t };
        let above = if j + 1 < rows { pic.duration[j + 1] } else { t };
        let (y0, y1) = (0.5 * (below + t), 0.5 * (t + above));
        for i in 0..n_tf {
            let v = value(j, i);
            if !v.is_finite() {
                continue;
            }
            let x0 = (pic.t_f[i] - 0.5 * dtf).max(0.0);
            let x1 = (pic.t_f[i] + 0.5 * dtf).min(pic.period);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    colour(scale.position(v)).filled(),
                )))
                .map_err(e2s)?;
        }
    }
    for j in 0..rows.saturating_sub(1) {
        let (ya, yb) = (pic.duration[j], pic.duration[j + 1]);
        for i in 0..n_tf {
            let c = [
                value(j, i),
                value(j, i + 1),
                value(j + 1, i + 1),
                value(j + 1, i),
            ];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let (xa, xb) = (x_of(i), x_of(i + 1));
            let k = SUBCELLS as f64;
            let mut cells = Vec::with_capacity(SUBCELLS * SUBCELLS);
            for a in 0..SUBCELLS {
                for b in 0..SUBCELLS {
                    let (u0, v0) = (a as f64 / k, b as f64 / k);
                    let val = bilinear(c, u0 + 0.5 / k, v0 + 0.5 / k);
                    let x0 = xa + (xb - xa) * u0;
                    let x1 = xa + (xb - xa) * (u0 + 1.0 / k);
                    if x0 >= pic.period {
                        continue;
                    }
                    cells.push(Rectangle::new(
                        [
                            (x0, ya + (yb - ya) * v0),
                            (x1.min(pic.period), ya + (yb - ya) * (v0 + 1.0 / k)),
                        ],
                        colour(scale.position(val)).filled(),
                    ));
                }
            }
            chart.draw_series(cells).map_err(e2s)?;
        }
    }
    // contours at levels evenly spaced on the colour scale
    let mut t_f = pic.t_f.clone();
    t_f.push(pic.period + pic.t_f.first().copied().unwrap_or(0.0));
    let wrapped: Vec<Vec<f64>> = pic
        .value
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.push(r.first().copied().unwrap_or(f64::NAN));
            r
        })
        .collect();
    for k in 1..12 {
        let level = scale.value(f64::from(k) / 12.0);
        let segs = contour(&t_f, &pic.duration, &wrapped, level);
        chart
            .draw_series(segs.into_iter().map(|[a, b]| {
                PathElement::new(
                    vec![(a.0.min(pic.period), a.1), (b.0.min(pic.period), b.1)],
                    WHITE.mix(0.7).stroke_width(1),
                )
            }))
            .map_err(e2s)?;
    }
    if pic.show_nodes {
        let nodes = (0..rows).flat_map(|j| {
            (0..n_tf)
                .filter(move |&i| pic.value[j][i].is_finite())
                .map(move |i| {
                    Circle::new((pic.t_f[i], pic.duration[j]), 2, BLACK.mix(0.6).filled())
                })
        });
        chart
            .draw_series(nodes)
            .map_err(e2s)?
            .label("grid node")
            .legend(|(x, y)| Circle::new((x, y), 3, BLACK.mix(0.6).filled()));
    }
    draw_markers(&mut chart, pic, &|o| o.duration)?;
    draw_legend(&mut chart)?;
    Ok(())
}

fn draw_curve<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    let row = &pic.value[0];
    let finite: Vec<f64> = row.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.05 * (hi - lo).max(1e-12);
    let mut chart = ChartBuilder::on(area)
        .caption(&pic.title, (FONT, 26))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..pic.period, (lo - pad)..(hi + pad))
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc("target phase t_f")
        .y_desc(pic.value_label.as_str())
        .label_style((FONT, 20))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(e2s)?;
    // the curve, broken where a node is missing
    let mut piece: Vec<(f64, f64)> = Vec::new();
    let mut pieces = Vec::new();
    for (t, v) in pic.t_f.iter().zip(row) {
        if v.is_finite() {
            piece.push((*t, *v));
        } else if !piece.is_empty() {
            pieces.push(std::mem::take(&mut piece));
        }
    }
    pieces.push(piece);
    for p in pieces {
        chart
            .draw_series(std::iter::once(PathElement::new(p, BLUE.stroke_width(3))))
            .map_err(e2s)?;
    }
    draw_markers(&mut chart, pic, &|o| o.value)?;
    draw_legend(&mut chart)?;
    Ok(())
}

fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    let scale = Scale::of(&pic.value.iter().flatten().copied().collect::<Vec<_>>())
        .ok_or("the landscape has no solved node")?;
    // the bar's axis is the scale's position; its labels are the values there
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(72)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(e2s)?;
    let label = |s: &f64| format!("{:.3e}", scale.value(*s));
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(7)
        .y_desc(format!("{} (log scale above the best)", pic.value_label))
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .y_label_formatter(&label)
        .draw()
        .map_err(e2s)?;
    let steps = 100;
    for k in 0..steps {
        let a = f64::from(k) / f64::from(steps);
        let b = f64::from(k + 1) / f64::from(steps);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, a), (1.0, b)],
                colour(a).filled(),
            )))
            .map_err(e2s)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_of_a_plane_is_a_straight_line() {
        let t_f = [0.0, 1.0, 2.0];
        let t = [0.0, 1.0];
        let value = vec![vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 2.0]];
        let segs = contour(&t_f, &t, &value, 0.5);
        assert_eq!(segs.len(), 1);
        for p in segs[0] {
            assert!((p.0 - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn colour_scale_ends() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
    }

    #[test]
    fn scale_is_logarithmic_above_the_best_and_never_saturates() {
        let sc = Scale::of(&[1.0, 2.0, f64::NAN, 3.0, 100.0]).unwrap();
        assert_eq!((sc.lo, sc.hi), (1.0, 100.0));
        assert_eq!(sc.position(1.0), 0.0);
        assert_eq!(sc.position(100.0), 1.0);
        // a basin 1 % above the best is visibly apart from it (7.5 % of the scale, where a
        // linear scale over the same range would give it 0.01 %); 50 and 100 stay apart too
        assert!(sc.position(1.01) > 0.05, "{}", sc.position(1.01));
        assert!(sc.position(1.01) > 100.0 * (1.01 - 1.0) / (100.0 - 1.0));
        assert!(sc.position(100.0) - sc.position(50.0) > 0.05);
        for s in [0.0, 0.3, 0.77, 1.0] {
            assert!((sc.position(sc.value(s)) - s).abs() < 1e-12);
        }
        assert!(Scale::of(&[f64::NAN]).is_none());
    }

    #[test]
    fn bilinear_meets_the_corners() {
        let c = [1.0, 2.0, 4.0, 3.0];
        assert_eq!(bilinear(c, 0.0, 0.0), 1.0);
        assert_eq!(bilinear(c, 1.0, 0.0), 2.0);
        assert_eq!(bilinear(c, 1.0, 1.0), 4.0);
        assert_eq!(bilinear(c, 0.0, 1.0), 3.0);
        assert_eq!(bilinear(c, 0.5, 0.5), 2.5);
    }
}
