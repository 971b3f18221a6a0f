//! `gaitspline landscape …`: the value landscape of one transition problem over its free
//! boundary data, drawn as a figure (SVG + PNG) and written as JSON, with its local optima.

use crate::cli::LandscapeArgs;
use crate::demo::landscape_fig::{write_landscape, LandscapePicture, OptimumMark};
use crate::error::CliError;
use crate::json::{write_json, JsonOut, SCHEMA_VERSION};
use crate::systems::{visit_selected, Bundled, SystemMeta, SystemVisitor};
use crate::transition_cmd::{gait, gaits_for, load_gaits, solver_cost};
use crate::transition_cmd::{limit_options, ConstrainedReport, LimitMode};
use gaitspline_solver::transition::{
    solve_transition_lanes, Landscape, LocalOptimum, Status, Transition, TransitionOptions,
};
use gaitspline_solver::{GaitLibrary, Geometry};
use serde::Serialize;

/// The JSON written next to the figure.
#[derive(Clone, Debug, Serialize)]
pub struct LandscapeReport {
    /// The format's version.
    pub schema_version: u32,
    /// The system's name.
    pub system: String,
    /// The cost (`path`, `acceleration`, `torque`).
    pub cost: String,
    /// Start phase in periods of the current gait.
    pub start_phase: f64,
    /// The time penalty c used (0 for geodesics).
    pub time_penalty: f64,
    /// The landscape.
    pub landscape: Landscape,
    /// The distinct local optima, best first.
    pub local_optima: Vec<LocalOptimum>,
    /// How the joint limits were treated: `none`, `ignored`, `selected` (path cost) or
    /// `constrained` (spline costs: `constrained` is the answer), as in `transition`.
    pub limits: LimitMode,
    /// The joint limits in force (rad, one `[lo, hi]` per joint; null when there are none).
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// The constrained optimum, as in `transition` (null unless `limits` is `constrained`).
    pub constrained: Option<ConstrainedReport>,
}

/// The figure's data of a solved transition (None when it has no landscape).
pub fn picture_of(
    tr: &Transition,
    system: &str,
    cost: &str,
    period: f64,
) -> Option<LandscapePicture> {
    let land = tr.landscape.as_ref()?;
    // the direct landscape (the default search, which counts geometry evaluations) holds the
    // direct values J_K + c T, upper bounds of J* + c T, or the lengths of the direct curves;
    // the shot landscape J* + c T or the shot geodesics' lengths
    let value_label = if land.duration.is_empty() {
        if tr.geometry_evals > 0 {
            "path length L (direct curves)".to_string()
        } else {
            "path length L".to_string()
        }
    } else if tr.geometry_evals > 0 {
        "J_K + c T (direct, ≥ J* + c T)".to_string()
    } else {
        "J* + c T".to_string()
    };
    Some(LandscapePicture {
        title: format!(
            "{system}, {cost}-optimal, start phase {:.4}: {} local optima",
            tr.t0 / period,
            tr.local_optima.len()
        ),
        value_label,
        t_f: land.t_f.clone(),
        duration: land.duration.clone(),
        value: land.value.clone(),
        period,
        optima: tr
            .local_optima
            .iter()
            .map(|o| OptimumMark {
                t_f: o.t_f,
                duration: o.duration,
                value: o.value,
                chosen: o.chosen,
                leaves_joint_limits: o.leaves_joint_limits,
            })
            .collect(),
        show_nodes: false,
        constrained: tr
            .constrained
            .as_ref()
            .filter(|c| c.status == Status::Converged)
            .map(|c| OptimumMark {
                t_f: c.t_f,
                duration: c.duration,
                value: c.value,
                chosen: true,
                leaves_joint_limits: false,
            }),
    })
}

struct Draw<'a> {
    args: &'a LandscapeArgs,
    gaits: Option<&'a GaitLibrary>,
}

impl SystemVisitor for Draw<'_> {
    type Output = Result<(), CliError>;
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output {
        let a = self.args;
        let gaits = gaits_for(self.gaits, meta.links)?;
        let from = gait::<N>(&gaits, &a.from)?;
        let to = gait::<N>(&gaits, &a.to)?;
        let mut opts = TransitionOptions::new(solver_cost(a.cost)).with_samples(2);
        if let Some(c) = a.time_penalty {
            opts = opts.with_time_penalty(c);
        }
        let (opts, limits, joint_limits) =
            limit_options::<N>(&a.limits, a.cost, geom.info().joint_limits, opts);
        let t0 = a.start_phase * from.period;
        let tr = solve_transition_lanes::<G, N, MG, MS>(geom, &from, t0, &to, &opts)
            .map_err(crate::transition_cmd::cli_error)?;
        let cost = a.cost.name();
        let stem = format!("landscape_{}_{cost}_{:.4}", meta.name, a.start_phase);
        let mut pic =
            picture_of(&tr, &meta.name, cost, to.period).ok_or_else(|| CliError::Figure {
                path: a.out.join(format!("{stem}.svg")),
                message: "the solver returned no landscape".into(),
            })?;
        pic.show_nodes = a.show_nodes;
        let files = write_landscape(&a.out, &stem, &pic)?;
        let report = LandscapeReport {
            schema_version: SCHEMA_VERSION,
            system: meta.name.clone(),
            cost: cost.into(),
            start_phase: a.start_phase,
            time_penalty: tr.time_penalty,
            landscape: tr.landscape.clone().unwrap_or_default(),
            local_optima: tr.local_optima.clone(),
            limits,
            joint_limits,
            constrained: tr.constrained.as_ref().map(ConstrainedReport::from),
        };
        let json_path = a.out.join(format!("{stem}.json"));
        write_json(JsonOut::File(&json_path), "landscape", &report)?;
        println!(
            "{}: {} local optima; wrote {}, {}, {}",
            meta.name,
            tr.local_optima.len(),
            files.svg.display(),
            files.png.display(),
            json_path.display()
        );
        for o in &tr.local_optima {
            println!(
                "  {} value {:.10e}  t_f {:.6}  T {:.6}  {}",
                if o.chosen { "*" } else { " " },
                o.value,
                o.t_f,
                o.duration,
                if o.leaves_joint_limits {
                    "leaves joint limits"
                } else {
                    "inside joint limits"
                }
            );
        }
        if let Some(c) = &tr.constrained {
            match &c.status {
                Status::Converged => println!(
                    "  constrained optimum (the answer): value {:.10e}  t_f {:.6}  T {:.6}  {} touch points",
                    c.value,
                    c.t_f,
                    c.duration,
                    c.touches.len()
                ),
                Status::NotConverged { reason } => {
                    println!("  constrained optimum: not converged ({reason})")
                }
            }
        }
        Ok(())
    }
}

/// Run `gaitspline landscape`.
///
/// # Errors
/// [`CliError`] for bad input or an unwritable output.
pub fn run<B: Bundled>(args: &LandscapeArgs) -> Result<(), CliError> {
    if !(args.start_phase.is_finite() && (0.0..1.0).contains(&args.start_phase)) {
        return Err(CliError::InvalidValue {
            option: "--start-phase",
            message: format!("{} is not in [0, 1) (gait periods)", args.start_phase),
        });
    }
    crate::transition_cmd::check_time_penalty(args.time_penalty)?;
    let gaits = load_gaits(args.gaits.as_deref())?;
    let visitor = Draw {
        args,
        gaits: gaits.as_ref(),
    };
    visit_selected::<B, _, _>(args.system.as_deref(), args.spec.as_deref(), visitor)
}
