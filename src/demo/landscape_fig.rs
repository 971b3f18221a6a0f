//! The landscape figure: the value `V(t_f, T) = J* + c T` of one transition problem (or, from
//! the default direct search, its upper bound `J_K + c T`) over its free boundary data, as a heat map with contours, with every local optimum marked — the reported
//! one as a large filled star, the others as circles, those that leave the joint limits crossed.
//! Geodesics have one free datum: their figure is the curve `L(t_f)` with the same markers.
//!
//! Works on plain data ([`LandscapePicture`]), so it can be drawn and tested without a solve.

use crate::atomic::produce_atomic;
use crate::demo::figures::FigureFiles;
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
}

/// JSON writes NaN as `null`: read a grid's nulls back as NaN (for `demo --replot`).
fn de_grid<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let v: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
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
    produce_atomic(&svg, |p| {
        let root = SVGBackend::new(p, (w, h)).into_drawing_area();
        draw(&root, pic)?;
        root.present().map_err(e2s)
    })?;
    produce_atomic(&png, |p| {
        let root = BitMapBackend::new(p, (w, h)).into_drawing_area();
        draw(&root, pic)?;
        root.present().map_err(e2s)
    })?;
    Ok(FigureFiles { svg, png })
}

/// Finite value range `(lo, hi)` shown by the colour scale: from the minimum up to the 60th
/// percentile, but within [1.5, 4] × the minimum, so the basins are resolved rather than washed
/// out by the huge values at very short T.
fn colour_range(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let lo = v[0];
    let p60 = v[(v.len() * 3 / 5).min(v.len() - 1)];
    let hi = p60
        .min(lo + 3.0 * lo.abs())
        .max(lo + 0.5 * lo.abs())
        .max(lo + 1e-12);
    (lo, hi)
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

fn draw_markers<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    pic: &LandscapePicture,
    y_of: &dyn Fn(&OptimumMark) -> f64,
) -> Result<(), String> {
    for o in &pic.optima {
        let p = (o.t_f, y_of(o));
        if o.chosen {
            chart
                .draw_series(std::iter::once(TriangleMarker::new(p, 14, RED.filled())))
                .map_err(e2s)?;
        } else {
            chart
                .draw_series(std::iter::once(Circle::new(p, 8, WHITE.stroke_width(3))))
                .map_err(e2s)?;
        }
        if o.leaves_joint_limits {
            chart
                .draw_series(std::iter::once(Cross::new(p, 12, BLACK.stroke_width(3))))
                .map_err(e2s)?;
        }
    }
    Ok(())
}

fn draw_heat<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    let (lo, hi) = colour_range(&pic.value.iter().flatten().copied().collect::<Vec<_>>());
    let n_tf = pic.t_f.len();
    let dtf = pic.period / n_tf.max(1) as f64;
    let t_hi = pic
        .duration
        .iter()
        .zip(&pic.value)
        .filter(|(_, row)| row.iter().any(|v| v.is_finite()))
        .map(|(t, _)| *t)
        .fold(0.0_f64, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(&pic.title, (FONT, 26))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..pic.period, 0.0..t_hi * 1.04)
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
    // cells: each node fills the rectangle halfway to its neighbours
    let rows = pic.duration.len();
    for (j, row) in pic.value.iter().enumerate() {
        let t = pic.duration[j];
        let below = if j > 0 { pic.duration[j - 1] } else { 0.0 };
        let above = if j + 1 < rows { pic.duration[j + 1] } else { t };
        let (y0, y1) = (0.5 * (below + t), 0.5 * (t + above).max(t));
        for (i, v) in row.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let x0 = (pic.t_f[i] - 0.5 * dtf).max(0.0);
            let x1 = (pic.t_f[i] + 0.5 * dtf).min(pic.period);
            let s = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, if j == 0 { t } else { y0 }), (x1, y1)],
                    colour(s).filled(),
                )))
                .map_err(e2s)?;
        }
    }
    // contours at 12 levels between lo and hi
    for k in 1..12 {
        let level = lo + (hi - lo) * f64::from(k) / 12.0;
        let segs = contour(&pic.t_f, &pic.duration, &pic.value, level);
        chart
            .draw_series(
                segs.into_iter()
                    .map(|[a, b]| PathElement::new(vec![a, b], WHITE.mix(0.8).stroke_width(1))),
            )
            .map_err(e2s)?;
    }
    draw_markers(&mut chart, pic, &|o| o.duration)?;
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
    Ok(())
}

fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &LandscapePicture,
) -> Result<(), String> {
    let (lo, hi) = colour_range(&pic.value.iter().flatten().copied().collect::<Vec<_>>());
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(72)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_desc(pic.value_label.as_str())
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .y_label_formatter(&|v| format!("{v:.3e}"))
        .draw()
        .map_err(e2s)?;
    let steps = 100;
    for k in 0..steps {
        let a = lo + (hi - lo) * f64::from(k) / f64::from(steps);
        let b = lo + (hi - lo) * f64::from(k + 1) / f64::from(steps);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, a), (1.0, b)],
                colour(f64::from(k) / f64::from(steps)).filled(),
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
        let (lo, hi) = colour_range(&[1.0, 2.0, f64::NAN, 3.0, 100.0]);
        assert_eq!(lo, 1.0);
        assert!(hi > lo);
    }
}
