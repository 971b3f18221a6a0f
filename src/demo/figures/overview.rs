//! The overview figure (the paper's Fig. 3 layout): shape space, displacement, turning and cost panels, legend and colour bar.

use super::*;

pub(super) const COL_W: u32 = 620;
pub(super) const SHAPE_H: u32 = 640;
pub(super) const SERIES_H: u32 = 340;
pub(super) const TITLE_H: u32 = 56;
pub(super) const BAR_H: u32 = 130;

/// The figure's size: `columns` columns, with a joint-angle row when `joint_row`.
pub(super) fn overview_size(columns: usize, joint_row: bool) -> (u32, u32) {
    let c = columns.max(1) as u32;
    let joints = if joint_row { SERIES_H } else { 0 };
    (c * COL_W, TITLE_H + SHAPE_H + joints + 3 * SERIES_H + BAR_H)
}

/// Whether any panel has a joint-angle series (then every column gets the joint-angle row).
pub(super) fn has_joint_row(panels: &[ProblemPanel]) -> bool {
    panels.iter().any(|p| p.joints.is_some())
}

/// The number of links as a word, for titles ("three-link").
fn links_word(links: usize) -> String {
    const WORDS: [&str; 9] = [
        "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    match links.checked_sub(1).and_then(|k| WORDS.get(k)) {
        Some(w) => format!("{w}-link"),
        None => format!("{links}-link"),
    }
}

/// The figure's title, naming the swimmers by their number of links (the panels' shape
/// dimension plus one; two joints when no panel is projected).
pub(super) fn overview_title(panels: &[ProblemPanel]) -> String {
    let n = panels
        .iter()
        .find_map(|p| p.projection.as_ref().map(ShapeProjection::dim))
        .unwrap_or(2);
    let base = format!(
        "Optimal gait transitions: forward gait → turning gait ({} swimmers)",
        links_word(n + 1)
    );
    if n > 2 {
        format!("{base}, shape space projected onto the gaits' principal plane")
    } else {
        base
    }
}

pub(super) fn draw_overview<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[ProblemPanel],
) -> DrawResult<()> {
    root.fill(&WHITE).map_err(e2s)?;
    let (title, rest) = root.split_vertically(TITLE_H);
    title
        .titled(
            &overview_title(panels),
            (FONT, 28).into_font().style(FontStyle::Bold),
        )
        .map_err(e2s)?;
    let joint_row = has_joint_row(panels);
    let joints_h = if joint_row { SERIES_H } else { 0 };
    let (body, bar) = rest.split_vertically(SHAPE_H + joints_h + 3 * SERIES_H);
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
        let series = if joint_row {
            let (joints, rest) = series.split_vertically(SERIES_H);
            draw_joint_panel(&joints, panel, t_max)?;
            rest
        } else {
            series
        };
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
    draw_colour_bar(
        &bar,
        panels.iter().any(|p| p.projection.is_some()),
        Marks {
            touches: panels
                .iter()
                .any(|p| p.runs.iter().any(|r| !r.touches.is_empty())),
            bounded: panels
                .iter()
                .any(|p| p.runs.iter().any(|r| !r.bounded.is_empty())),
        },
    )?;
    Ok(())
}

/// Eigen-decomposition of a symmetric 2×2 matrix: (λ₁, λ₂, angle of the first eigenvector).
pub(super) fn sym_eig2(g: [[f64; 2]; 2]) -> Option<(f64, f64, f64)> {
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

pub(super) fn draw_shape_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &ProblemPanel,
) -> DrawResult<()> {
    let (lo, hi) = panel.window;
    let (x_desc, y_desc, area) = match &panel.projection {
        None => (
            "joint angle α₁ (rad)".to_string(),
            "joint angle α₂ (rad)".to_string(),
            area.clone(),
        ),
        Some(p) => {
            let font: TextStyle<'_> = (FONT, NOTE_FONT).into_font().into();
            let measure = |t: &str| {
                area.estimate_text_size(t, &font)
                    .map(|s| s.0 as i32)
                    .unwrap_or(9 * t.chars().count() as i32)
            };
            let width = area.dim_in_pixel().0 as i32 - 24;
            let lines = plane_note_lines(p, width, &measure);
            let (caption, rest) = area.split_vertically(plane_note_height(lines.len()));
            draw_plane_note(&caption, &panel.title, &lines)?;
            let share =
                |k: usize| format!("{:.0} % of the gaits' variance", 100.0 * p.explained[k]);
            (
                format!("c₁ = p₁·(r − m) (rad), {}", share(0)),
                format!("c₂ = p₂·(r − m) (rad), {}", share(1)),
                rest,
            )
        }
    };
    let mut builder = ChartBuilder::on(&area);
    if panel.projection.is_none() {
        builder.caption(&panel.title, (FONT, 24));
    }
    let mut chart = builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(50)
        .y_label_area_size(62)
        .build_cartesian_2d(lo..hi, lo..hi)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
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

    if panel.projection.is_some() {
        // The section's edges inside the window (those on its border are the window's).
        let slice = &panel.limit_slice;
        let tol = 1e-9 * (hi - lo);
        let on_border = |v: f64| (v - lo).abs() <= tol || (v - hi).abs() <= tol;
        for k in 0..slice.len() {
            let (a, b) = (slice[k], slice[(k + 1) % slice.len()]);
            let along_border = (on_border(a[0]) && (a[0] - b[0]).abs() <= tol)
                || (on_border(a[1]) && (a[1] - b[1]).abs() <= tol);
            if along_border {
                continue;
            }
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(a[0], a[1]), (b[0], b[1])],
                    8,
                    6,
                    ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1),
                ))
                .map_err(e2s)?;
        }
    }
    if let Some((jl, jh)) = panel.joint_limits.filter(|_| panel.projection.is_none()) {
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

    // under the transitions: an orange halo where a control rides its bound
    for arc in panel.runs.iter().flat_map(|r| &r.bounded) {
        let pts: Vec<(f64, f64)> = arc.iter().map(|p| (p[0], p[1])).collect();
        chart
            .draw_series(LineSeries::new(
                pts,
                ShapeStyle::from(&TOUCH).stroke_width(7),
            ))
            .map_err(e2s)?;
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
    // the constrained transitions' touch points on the joint limits
    chart
        .draw_series(panel.runs.iter().flat_map(|r| &r.touches).map(|p| {
            EmptyElement::at((p[0], p[1]))
                + Circle::new((0, 0), 6, ShapeStyle::from(&TOUCH).filled())
                + Circle::new((0, 0), 6, ShapeStyle::from(&BLACK).stroke_width(1))
        }))
        .map_err(e2s)?;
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

/// The lines naming a projected panel's plane (its directions p₁, p₂ and origin m), joined
/// two to a line where they fit in `width` pixels by `measure`.
pub(super) fn plane_note_lines(
    p: &ShapeProjection,
    width: i32,
    measure: &dyn Fn(&str) -> i32,
) -> Vec<String> {
    let vector = |v: &[f64]| {
        let entries: Vec<String> = v.iter().map(|x| format_signed(*x)).collect();
        format!("({})", entries.join(", "))
    };
    let parts = [
        format!("p₁ = {}", vector(&p.directions[0])),
        format!("p₂ = {}", vector(&p.directions[1])),
        format!("gaits' mean shape m = {}", vector(&p.mean)),
    ];
    let mut lines: Vec<String> = Vec::new();
    for part in parts {
        match lines.last_mut() {
            Some(last) if measure(&format!("{last}    {part}")) <= width => {
                last.push_str("    ");
                last.push_str(&part);
            }
            _ => lines.push(part),
        }
    }
    lines
}

/// Height of the strip above a projected shape panel of `lines` note lines.
pub(super) fn plane_note_height(lines: usize) -> u32 {
    40 + 20 * lines as u32 + 6
}

/// Font size of the plane note.
const NOTE_FONT: u32 = 16;

/// The strip above a projected shape panel: the panel's title, then the plane's directions.
pub(super) fn draw_plane_note<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[String],
) -> DrawResult<()> {
    let (w, _) = area.dim_in_pixel();
    let centred = |text: &str, size: u32, y: i32| -> DrawResult<()> {
        let font: TextStyle<'_> = (FONT, size).into_font().into();
        let tw = area
            .estimate_text_size(text, &font)
            .map(|s| s.0 as i32)
            .unwrap_or(9 * text.chars().count() as i32);
        area.draw(&Text::new(text.to_string(), ((w as i32 - tw) / 2, y), font))
            .map_err(e2s)
    };
    centred(title, 24, 10)?;
    for (k, line) in lines.iter().enumerate() {
        centred(line, NOTE_FONT, 42 + 20 * k as i32)?;
    }
    Ok(())
}

/// A direction's entry with two decimals and an explicit sign (a true minus sign), zero unsigned.
fn format_signed(x: f64) -> String {
    let t = format!("{:.2}", x.abs());
    if t == "0.00" {
        t
    } else if x < 0.0 {
        format!("−{t}")
    } else {
        format!("+{t}")
    }
}

/// Colours of the joint-angle curves (no red: red marks the transition).
pub(super) const JOINT_COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// A five-pointed star polygon in pixel offsets.
pub(super) fn star(r_out: f64) -> Vec<(i32, i32)> {
    let r_in = r_out * 0.45;
    (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { r_out } else { r_in };
            let a = -std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / 5.0;
            ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
        })
        .collect()
}

pub(super) fn value_range(
    panel: &ProblemPanel,
    get: &dyn Fn(&RunTrace) -> &Vec<f64>,
) -> (f64, f64) {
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

pub(super) fn value_at(t: &[f64], v: &[f64], at: f64) -> Option<f64> {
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

pub(super) fn draw_series_panel<DB: DrawingBackend, F>(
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
pub(super) fn format_tick(v: f64, lo: f64, hi: f64) -> String {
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

pub(super) fn gaits_centre(gaits: &[GaitTrace]) -> [f64; 2] {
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
