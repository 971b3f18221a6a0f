//! The overview figure's key: the legend of marks and lines, and the colour bar of start phases.

use super::*;

/// Which marks of constrained transitions the figure shows (each gets a legend entry).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Marks {
    /// Touch points on a joint limit.
    pub touches: bool,
    /// Arcs where the control rides its bound.
    pub bounded: bool,
}

/// The shared legend: one row of glyphs with their meaning.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    y: i32,
    projected: bool,
    marks: Marks,
) -> DrawResult<()> {
    let font: TextStyle<'_> = (FONT, 17).into_font().into();
    let (w, _) = area.dim_in_pixel();
    type Glyph<'a, DB> = Box<dyn Fn(&DrawingArea<DB, Shift>, i32, i32) -> DrawResult<()> + 'a>;
    let mut items: Vec<(Glyph<'_, DB>, &str)> = vec![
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
            if projected {
                "metric in the plane: velocities of unit cost rate (large = cheap)"
            } else {
                "metric: shape velocities of unit cost rate (large = cheap)"
            },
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
            if projected {
                "joint limits (in the plane)"
            } else {
                "joint limits"
            },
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
    if marks.bounded {
        items.push((
            Box::new(|a, x, y| {
                a.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    ShapeStyle::from(&TOUCH).stroke_width(7),
                ))
                .map_err(e2s)?;
                a.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    ShapeStyle::from(&TRANSITION).stroke_width(2),
                ))
                .map_err(e2s)
            }),
            "control on its bound",
        ));
    }
    if marks.touches {
        items.push((
            Box::new(|a, x, y| {
                a.draw(&Circle::new(
                    (x + 12, y),
                    6,
                    ShapeStyle::from(&TOUCH).filled(),
                ))
                .map_err(e2s)?;
                a.draw(&Circle::new((x + 12, y), 6, BLACK.stroke_width(1)))
                    .map_err(e2s)
            }),
            "touches a joint limit",
        ));
    }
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

pub(super) fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    projected: bool,
    marks: Marks,
) -> DrawResult<()> {
    draw_legend(area, 22, projected, marks)?;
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
