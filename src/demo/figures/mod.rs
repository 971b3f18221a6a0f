//! The demo's figures (plotters, SVG and PNG): the paper's Fig. 3 layout and a body-motion picture.
//!
//! Everything here works on plain data ([`ProblemPanel`], [`BodyPicture`]) so the figures can
//! be drawn (and tested) without running the solver.
//!
//! Overview figure, one column per problem:
//! 1. shape space (α₁, α₂) with the metric as a Tissot-style ellipse field (each ellipse is the
//!    set of shape velocities of unit cost rate, so large ellipses mark cheap shape change), the
//!    gaits in grey with direction arrows, every transition in red, and start markers (circle:
//!    converged within limits; cross: failed or violated a joint limit), and the touch points
//!    where a constrained transition meets a joint limit (orange discs);
//! 2. forward displacement x against time, a star where each transition ends;
//! 3. turning angle θ against time, likewise;
//! 4. accumulated cost against time.
//!
//! Time series are coloured by start phase (one colour scale shared by all panels, shown as a
//! colour bar); the transition segment of every time series is overdrawn in red.
//!
//! With more than two joints (a panel with a [`ShapeProjection`]) the shape panel shows the
//! gaits' principal plane instead: coordinates c = Pᵀ(r − m), the plane's directions and origin
//! named above the plot, the metric restricted to the plane as the ellipse field, and the
//! joint-limit box's section by the plane dashed. A joint-angle panel (one scenario's αⱼ against
//! time, the transition shaded) is then added below it; panels 2–4 follow unchanged.

use crate::demo::body::{link_frames, BaseFrame};
use crate::demo::figure_file::{e2s, write_png, write_svg};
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
const FONT_REGULAR: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
const FONT_BOLD: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans-Bold.ttf");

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
    /// Where the transition touches a joint limit (a constrained optimum's touch points, in
    /// the panel's coordinates; empty when it does not).
    pub touches: Vec<[f64; 2]>,
    /// The transition's shape path on each arc where its control rides its bound (a torque or
    /// acceleration limit; panel coordinates).
    pub bounded: Vec<Vec<[f64; 2]>>,
}

/// Colour of the touch points of constrained transitions on the joint limits.
pub const TOUCH: RGBColor = RGBColor(245, 165, 0);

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
    /// More than two joints: the plane the shape panel shows. `gaits`, `metric` (the metric
    /// restricted to the plane), the runs' `start` and `transition` and `window` are then in
    /// its coordinates, and `joint_limits` is not drawn as a box (see `limit_slice`). `None`: the
    /// panel's axes are the two joint angles themselves.
    pub projection: Option<ShapeProjection>,
    /// With a projection: the joint-limit box's section by the plane, a convex polygon in plane
    /// coordinates (empty when not drawn).
    pub limit_slice: Vec<[f64; 2]>,
    /// More than two joints: one scenario's joint angles against time, drawn in a panel of
    /// their own below the shape panel.
    pub joints: Option<JointSeries>,
}

/// One scenario's joint angles against time.
#[derive(Clone, Debug)]
pub struct JointSeries {
    /// The scenario's start phase t₀ (gait periods).
    pub start_phase: f64,
    /// Scenario time samples.
    pub t: Vec<f64>,
    /// The shape (all joint angles) at each sample.
    pub r: Vec<Vec<f64>>,
    /// Scenario times at which the transition starts and ends (None for a failed solve).
    pub transition_window: Option<(f64, f64)>,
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

/// The three parts of a scenario (the solver's playback type).
pub use gaitspline_solver::scenario::Segment;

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

/// Draw the overview figure into `dir/stem.svg` and `dir/stem.png` (atomically).
pub fn write_overview(
    dir: &Path,
    stem: &str,
    panels: &[ProblemPanel],
) -> Result<FigureFiles, CliError> {
    let (w, h) = overview_size(panels.len(), has_joint_row(panels));
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    register_fonts(&svg)?;
    write_svg(&svg, (w, h), |root| draw_overview(root, panels))?;
    write_png(&png, (w, h), |root| draw_overview(root, panels))?;
    Ok(FigureFiles { svg, png })
}

/// Draw the body-motion picture into `dir/stem.svg` and `dir/stem.png` (atomically).
pub fn write_body(dir: &Path, stem: &str, pic: &BodyPicture) -> Result<FigureFiles, CliError> {
    let (w, h) = (1800u32, 640u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    register_fonts(&svg)?;
    write_svg(&svg, (w, h), |root| draw_body(root, pic))?;
    write_png(&png, (w, h), |root| draw_body(root, pic))?;
    Ok(FigureFiles { svg, png })
}

mod body_motion;
mod joints;
mod legend;
mod overview;
pub mod projection;
#[cfg(test)]
pub(crate) mod synthetic;

use body_motion::*;
use joints::*;
use legend::*;
use overview::*;
pub use projection::ShapeProjection;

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

    /// Width and height from a PNG's IHDR chunk.
    fn png_size(p: &Path) -> (u32, u32) {
        let bytes = std::fs::read(p).unwrap();
        let be =
            |k: usize| u32::from_be_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn titles_name_the_link_count() {
        assert_eq!(
            overview_title(&synthetic::panels()),
            "Optimal gait transitions: forward gait → turning gait (three-link swimmers)"
        );
        let five = overview_title(&synthetic::projected_panels(4));
        assert!(five.contains("(five-link swimmers)"), "{five}");
        assert!(five.contains("principal plane"), "{five}");
        assert!(!has_joint_row(&synthetic::panels()));
        assert!(has_joint_row(&synthetic::projected_panels(4)));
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
        // Projected shape panels and the joint-angle row, for 3 and 5 joints.
        let three = write_overview(&dir, "overview_3", &synthetic::projected_panels(3)).unwrap();
        let five = write_overview(&dir, "overview_5", &synthetic::projected_panels(5)).unwrap();
        for f in [&three.png, &five.png] {
            let (w, h) = png_size(f);
            assert_eq!(
                (w, h),
                overview_size(3, true),
                "{}: a joint-angle row is added",
                f.display()
            );
        }
        for f in [
            &files.png, &files.svg, &body.png, &body.svg, &three.png, &five.svg,
        ] {
            let len = std::fs::metadata(f).unwrap().len();
            assert!(len > 20_000, "{} is only {len} bytes", f.display());
        }
        if std::env::var_os("GAITSPLINE_FIGURE_DIR").is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
