//! The joint-angle panel of the overview figure: joint angles against time for one scenario, the
//! transition shaded, the joint limits dashed.

use super::*;

/// The joint-angle panel: every joint angle of one scenario against time, its transition
/// shaded, the joint limits dashed, a key above the plot.
pub(super) fn draw_joint_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &ProblemPanel,
    t_max: f64,
) -> DrawResult<()> {
    let Some(js) = &panel.joints else {
        return Ok(());
    };
    let (key, plot) = area.split_vertically(34);
    let n = js.r.iter().map(Vec::len).max().unwrap_or(0);
    let (mut lo, mut hi) = panel
        .joint_limits
        .unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
    for v in js.r.iter().flatten().copied().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        (lo, hi) = (-1.0, 1.0);
    }
    let pad = 0.06 * (hi - lo);
    let (ylo, yhi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(&plot)
        .margin(12)
        .margin_top(4)
        .margin_right(24)
        .x_label_area_size(46)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_max * 1.02, ylo..yhi)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc("time t (gait periods)")
        .y_desc("joint angles αⱼ (rad)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .y_labels(7)
        .y_label_formatter(&|v| format_tick(*v, ylo, yhi))
        .draw()
        .map_err(e2s)?;
    if let Some((a, b)) = js.transition_window {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, ylo), (b, yhi)],
                ShapeStyle::from(&TRANSITION.mix(0.12)).filled(),
            )))
            .map_err(e2s)?;
    }
    if let Some((jl, jh)) = panel.joint_limits {
        for y in [jl, jh] {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, y), (t_max * 1.02, y)],
                    8,
                    6,
                    ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1),
                ))
                .map_err(e2s)?;
        }
    }
    for j in 0..n {
        let colour = JOINT_COLOURS[j % JOINT_COLOURS.len()];
        let pts =
            js.t.iter()
                .zip(&js.r)
                .filter_map(|(t, r)| r.get(j).map(|v| (*t, *v)));
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(e2s)?;
    }
    // The key: what the panel shows, then one swatch per joint and the transition's shading.
    let font: TextStyle<'_> = (FONT, 16).into_font().into();
    let width = |t: &str| {
        key.estimate_text_size(t, &font)
            .map(|s| s.0 as i32)
            .unwrap_or(8 * t.chars().count() as i32)
    };
    let names: Vec<String> = (1..=n).map(|j| format!("α{}", subscript(j))).collect();
    let total_with = |lead: &str| {
        width(lead)
            + names.iter().map(|t| 12 + 26 + width(t)).sum::<i32>()
            + 12
            + 26
            + width("transition")
    };
    let (w, _) = key.dim_in_pixel();
    let mut lead = format!("joint angles, start phase t₀ = {:.3}:", js.start_phase);
    if total_with(&lead) > w as i32 - 16 {
        lead = format!("start phase t₀ = {:.3}:", js.start_phase);
    }
    let total = total_with(&lead);
    let mut x = ((w as i32 - total) / 2).max(8);
    let y = 20;
    key.draw(&Text::new(lead.clone(), (x, y - 9), font.clone()))
        .map_err(e2s)?;
    x += width(&lead) + 12;
    for (j, name) in names.iter().enumerate() {
        let colour = JOINT_COLOURS[j % JOINT_COLOURS.len()];
        key.draw(&PathElement::new(
            vec![(x, y), (x + 22, y)],
            colour.stroke_width(3),
        ))
        .map_err(e2s)?;
        key.draw(&Text::new(name.clone(), (x + 26, y - 9), font.clone()))
            .map_err(e2s)?;
        x += 26 + width(name) + 12;
    }
    key.draw(&Rectangle::new(
        [(x, y - 8), (x + 22, y + 8)],
        ShapeStyle::from(&TRANSITION.mix(0.25)).filled(),
    ))
    .map_err(e2s)?;
    key.draw(&Text::new("transition", (x + 26, y - 9), font))
        .map_err(e2s)?;
    Ok(())
}

/// `k` in Unicode subscript digits.
fn subscript(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|c| {
            c.to_digit(10)
                .and_then(|d| char::from_u32(0x2080 + d))
                .unwrap_or(c)
        })
        .collect()
}
