//! The body-motion picture: outlines of the swimmer along one scenario.

use super::*;

pub(super) fn segment_colour(s: Segment) -> RGBColor {
    match s {
        Segment::Before => RGBColor(120, 120, 120),
        Segment::Transition => TRANSITION,
        Segment::After => RGBColor(30, 30, 30),
    }
}

pub(super) fn segment_name(s: Segment) -> &'static str {
    match s {
        Segment::Before => "last forward-gait cycle before the transition",
        Segment::Transition => "transition",
        Segment::After => "first turning-gait cycle",
    }
}

/// One closed polygon per link.
pub(super) type Outline = Vec<Vec<(f64, f64)>>;

/// World outlines (one closed polygon per link) of one snapshot.
pub(super) fn body_outlines(pic: &BodyPicture, snap: &BodySnapshot) -> Outline {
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

pub(super) struct Bounds {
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
pub(super) fn draw_body<DB: DrawingBackend>(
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
