//! `gaitspline transition …`: one optimal gait transition, printed as text or JSON.

use crate::cli::{CostKind, FormulationArg, LimitArgs, SearchArg, TransitionArgs};
use crate::error::CliError;
use crate::json::{write_json, JsonOut};
use crate::systems::{visit_selected, Bundled, SystemMeta, SystemVisitor};
use gaitspline_solver::scenario::transition_poses;
use gaitspline_solver::transition::{
    solve_transition_lanes, ConstrainedOptimum, ConstrainedStart, CostKind as SolverCost,
    FailureReason, Formulation, Landscape, LandscapeOptions, LocalOptimum, Search, SolveMethod,
    Status, TorqueArc, TouchPoint, Transition, TransitionError, TransitionOptions, MAX_SAMPLES,
    MAX_TF_STARTS,
};
use gaitspline_solver::{Gait, GaitLibrary, Geometry};
use serde::Serialize;
use std::borrow::Cow;

/// The solver's cost kind for the CLI's.
pub fn solver_cost(c: CostKind) -> SolverCost {
    match c {
        CostKind::Path => SolverCost::Path,
        CostKind::Acceleration => SolverCost::Acceleration,
        CostKind::Torque => SolverCost::Torque,
    }
}

/// The solver's formulation for the CLI's.
pub fn solver_formulation(f: FormulationArg) -> Formulation {
    match f {
        FormulationArg::WellPosed => Formulation::WellPosed,
        FormulationArg::Paper => Formulation::Paper,
    }
}

/// The solver's search for the CLI's.
pub fn solver_search(s: SearchArg) -> Search {
    match s {
        SearchArg::Ritz => Search::default(),
        SearchArg::Landscape => Search::Landscape(LandscapeOptions::default()),
        SearchArg::Multistart => Search::Multistart,
    }
}

/// How the joint limits entered a solve: the JSON's `limits`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitMode {
    /// No joint limits are in force (the system has none and none were given).
    None,
    /// `--ignore-limits`: the unconstrained optimum, flagged where it leaves the limits.
    Ignored,
    /// The path cost: the best local optimum that stays inside the limits is the answer.
    Selected,
    /// The spline costs: the constrained problem was solved; `constrained` is the answer.
    Constrained,
}

impl LimitMode {
    /// The JSON's word for it.
    pub fn word(self) -> &'static str {
        match self {
            LimitMode::None => "none",
            LimitMode::Ignored => "ignored",
            LimitMode::Selected => "selected",
            LimitMode::Constrained => "constrained",
        }
    }
}

/// The options for the joint limits of `limits` on a system of `N` joints whose own limits are
/// `own`: the limits in force (the override, else the system's) and how they are respected.
pub fn limit_options<const N: usize>(
    limits: &LimitArgs,
    cost: CostKind,
    own: Option<[[f64; 2]; N]>,
    mut opts: TransitionOptions,
) -> (TransitionOptions, LimitMode, Option<Vec<[f64; 2]>>) {
    let in_force = match limits.joint_limits {
        Some(l) => Some(vec![l; N]),
        None => own.map(|o| o.to_vec()),
    };
    if let Some(l) = &limits.joint_limits {
        opts = opts.with_joint_limits(vec![*l; N]);
    }
    if let Some(t) = limits.torque_limit {
        opts = opts.with_torque_limit(t);
    }
    if let Some(a) = limits.acceleration_limit {
        opts = opts.with_acceleration_norm_limit(a);
    }
    let bounded = (limits.torque_limit.is_some() && cost == CostKind::Torque)
        || (limits.acceleration_limit.is_some() && cost == CostKind::Acceleration);
    let mode = match (&in_force, limits.ignore_limits, cost) {
        (None, false, _) if bounded => {
            opts = opts.with_constrained(true);
            LimitMode::Constrained
        }
        (None, _, _) => LimitMode::None,
        (Some(_), true, _) => LimitMode::Ignored,
        (Some(_), false, CostKind::Path) => {
            opts = opts.with_within_limits(true);
            LimitMode::Selected
        }
        (Some(_), false, _) => {
            opts = opts.with_constrained(true);
            LimitMode::Constrained
        }
    };
    (opts, mode, in_force)
}

/// The version of the JSON formats, kept at this path for code written before it moved to
/// [`crate::json`].
pub use crate::json::SCHEMA_VERSION;

/// `"converged"` or `"not_converged"`, and the reason in words.
pub fn status_of(t: &Transition) -> (&'static str, Option<String>) {
    match &t.status {
        Status::Converged => ("converged", None),
        Status::NotConverged { reason } => ("not_converged", Some(reason.to_string())),
    }
}

/// The structured failure reason, if any.
pub fn reason_of(t: &Transition) -> Option<FailureReason> {
    match &t.status {
        Status::Converged => None,
        Status::NotConverged { reason } => Some(reason.clone()),
    }
}

/// The JSON report of one transition.
#[derive(Clone, Debug, Serialize)]
pub struct TransitionReport {
    /// The format's version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The system's name.
    pub system: String,
    /// The cost kind.
    pub cost: CostKind,
    /// The formulation.
    pub formulation: FormulationArg,
    /// Current and target gait names.
    pub from: String,
    /// Target gait.
    pub to: String,
    /// `converged` / `not_converged`.
    pub status: &'static str,
    /// Why not converged, in words.
    pub reason: Option<String>,
    /// Why not converged, as data.
    pub failure: Option<FailureReason>,
    /// Start phase t₀ (time on the current gait).
    pub t0: f64,
    /// Target phase t_f.
    pub t_f: f64,
    /// Duration T.
    pub duration: f64,
    /// Cost J.
    pub cost_value: f64,
    /// Time penalty c.
    pub time_penalty: f64,
    /// Boundary residuals.
    pub residuals: Vec<f64>,
    /// Max-norm of the boundary residuals.
    pub boundary_error: f64,
    /// Relative tolerance of the integration the residuals and samples were computed with.
    pub integration_rtol: f64,
    /// Transversality residuals.
    pub transversality: [f64; 2],
    /// Leaves the joint limits.
    pub leaves_joint_limits: bool,
    /// How the joint limits were respected: `none`, `ignored`, `selected` (path cost: the
    /// best local optimum inside them is the answer) or `constrained` (spline costs: the
    /// `constrained` object is the answer).
    pub limits: LimitMode,
    /// The joint limits in force, one `[lo, hi]` per joint (null when there are none).
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// Newton / LM iterations.
    pub iterations: usize,
    /// RHS evaluations.
    pub rhs_evals: usize,
    /// The search and iteration that produced it.
    pub method: Option<SolveMethod>,
    /// Every distinct local optimum found, best first (`chosen` marks the reported one).
    pub local_optima: Vec<LocalOptimum>,
    /// The value landscape of the global phase.
    pub landscape: Option<Landscape>,
    /// The best transition inside the joint limits, the answer when `limits` is
    /// `constrained` (null for the path cost, with `--ignore-limits`, or when no limits are in
    /// force).
    pub constrained: Option<ConstrainedReport>,
    /// Samples along the transition.
    pub samples: Samples,
}

/// The constrained optimum of one transition (the answer when the limits are respected), see
/// docs/formats.md.
#[derive(Clone, Debug, Serialize)]
pub struct ConstrainedReport {
    /// `converged` / `not_converged`, by the rule of [`ConstrainedOptimum::status`].
    pub status: &'static str,
    /// Why not converged, in words.
    pub reason: Option<String>,
    /// Why not converged, as data.
    pub failure: Option<FailureReason>,
    /// J + cT.
    pub value: f64,
    /// J.
    pub cost_value: f64,
    /// Target phase t_f.
    pub t_f: f64,
    /// Duration T.
    pub duration: f64,
    /// Touch points on the limits, in time order.
    pub touches: Vec<TouchPoint>,
    /// Max-norm of the touch system's weighted residual, recomputed.
    pub residual_norm: f64,
    /// Largest excess of a joint angle over its limit at the check samples (rad).
    pub max_limit_excess: f64,
    /// Samples of that check.
    pub samples_checked: usize,
    /// J + cT of the unconstrained local optimum it was found from.
    pub unconstrained_value: f64,
    /// Unconstrained local optima the touch loop started from.
    pub optima_tried: usize,
    /// Whether the touch loop converged from every unconstrained optimum cheaper than this one
    /// (`false`: a better transition inside the limits may exist).
    pub every_cheaper_start_solved: bool,
    /// What the touch loop reached from each of them.
    pub starts: Vec<ConstrainedStart>,
    /// The bound on every joint torque it was solved with (`--torque-limit`, torque cost).
    pub torque_limit: Option<f64>,
    /// The intervals on which a joint torque rides the bound.
    pub torque_arcs: Vec<TorqueArc>,
    /// The bound on |a|_g it was solved with (`--acceleration-limit`, acceleration cost).
    pub acceleration_norm_limit: Option<f64>,
    /// The intervals `[entry, exit]` on which |a|_g rides that bound.
    pub acceleration_arcs: Vec<[f64; 2]>,
    /// The largest |Fᵢ| over its samples.
    pub max_torque: f64,
    /// Samples along the constrained transition (`--samples`; no body pose).
    pub samples: ConstrainedSamples,
}

/// Sampled constrained trajectory.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ConstrainedSamples {
    /// Time since the transition's start.
    pub t: Vec<f64>,
    /// Shape r.
    pub r: Vec<Vec<f64>>,
    /// Shape velocity ṙ.
    pub rdot: Vec<Vec<f64>>,
    /// Joint torque (effort) F = M a.
    pub effort: Vec<Vec<f64>>,
    /// Cost rate.
    pub cost_rate: Vec<f64>,
}

impl From<&ConstrainedOptimum> for ConstrainedReport {
    fn from(c: &ConstrainedOptimum) -> Self {
        let (status, reason, failure) = match &c.status {
            Status::Converged => ("converged", None, None),
            Status::NotConverged { reason } => (
                "not_converged",
                Some(reason.to_string()),
                Some(reason.clone()),
            ),
        };
        Self {
            status,
            reason,
            failure,
            value: c.value,
            cost_value: c.cost,
            t_f: c.t_f,
            duration: c.duration,
            touches: c.touches.clone(),
            residual_norm: c.residual_norm,
            max_limit_excess: c.max_limit_excess,
            samples_checked: c.samples_checked,
            unconstrained_value: c.unconstrained_value,
            optima_tried: c.optima_tried,
            every_cheaper_start_solved: c.every_cheaper_start_solved,
            starts: c.starts.clone(),
            torque_limit: c.torque_limit,
            torque_arcs: c.torque_arcs.clone(),
            acceleration_norm_limit: c.acceleration_norm_limit,
            acceleration_arcs: c.acceleration_arcs.clone(),
            max_torque: c.max_torque,
            samples: ConstrainedSamples {
                t: c.trajectory.t.clone(),
                r: c.trajectory.r.clone(),
                rdot: c.trajectory.rdot.clone(),
                effort: c.trajectory.torque.clone(),
                cost_rate: c.trajectory.cost_rate.clone(),
            },
        }
    }
}

/// Sampled trajectory of a transition, with the body pose (base frame, starting at identity).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Samples {
    /// Time since the transition's start.
    pub t: Vec<f64>,
    /// Shape r.
    pub r: Vec<Vec<f64>>,
    /// Shape velocity ṙ.
    pub rdot: Vec<Vec<f64>>,
    /// Joint torque (effort) F = M a.
    pub effort: Vec<Vec<f64>>,
    /// Cost rate.
    pub cost_rate: Vec<f64>,
    /// Body pose (x, y, θ) of the base frame.
    pub pose: Vec<[f64; 3]>,
}

/// Samples of a solved transition, with the pose reconstructed through the connection by the
/// solver's [`transition_poses`], the same integration as the demo's scenario playback
/// (no pose when the trajectory is empty or malformed).
pub fn samples_of<const N: usize, G: Geometry<N>>(geom: &G, tr: &Transition) -> Samples {
    let traj = &tr.trajectory;
    let pose = transition_poses::<G, N>(geom, tr)
        .map(|p| p.iter().map(|p| p.to_array()).collect())
        .unwrap_or_default();
    Samples {
        t: traj.t.clone(),
        r: traj.r.clone(),
        rdot: traj.rdot.clone(),
        effort: traj.torque.clone(),
        cost_rate: traj.cost_rate.clone(),
        pose,
    }
}

/// Load the gaits of `--gaits FILE`; `None` without one, when each system takes the bundled
/// gaits of its number of links ([`gaits_for`]).
pub fn load_gaits(path: Option<&std::path::Path>) -> Result<Option<GaitLibrary>, CliError> {
    let Some(p) = path else {
        return Ok(None);
    };
    if !p.exists() {
        return Err(CliError::Read {
            path: p.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    GaitLibrary::load(p).map(Some).map_err(|e| CliError::Gaits {
        message: e.to_string(),
    })
}

/// The gaits a command uses on a swimmer of `links` links: those of `--gaits FILE` when given,
/// else the bundled `specs/gaits/<links>_link.toml` (three to ten links).
pub fn gaits_for(
    loaded: Option<&GaitLibrary>,
    links: usize,
) -> Result<Cow<'_, GaitLibrary>, CliError> {
    match loaded {
        Some(lib) => Ok(Cow::Borrowed(lib)),
        None => GaitLibrary::bundled(links)
            .map(Cow::Owned)
            .ok_or_else(|| CliError::Gaits {
                message: format!(
                    "no bundled gaits for a swimmer of {links} links (there are for 3 to 12); give --gaits FILE"
                ),
            }),
    }
}

/// Fetch a gait of dimension `N`, with a clear error on name or dimension mismatch.
pub fn gait<const N: usize>(lib: &GaitLibrary, name: &str) -> Result<Gait<N>, CliError> {
    lib.get::<N>(name).map_err(|e| CliError::Gaits {
        message: e.to_string(),
    })
}

/// The command line's error for a solver error: invalid options (named as the command line
/// names them) and an unsupported cost or dimension are bad input (exit 2); a geometry that
/// fails at the start shape and a default time penalty that cannot be computed are a failed
/// computation (exit 1).
pub fn cli_error(e: TransitionError) -> CliError {
    match e {
        TransitionError::InvalidOption {
            name,
            value,
            requirement,
        } => CliError::InvalidValue {
            option: match name {
                "t0" => "--start-phase",
                "time_penalty" => "--time-penalty",
                "fixed_duration" => "--duration",
                "samples" => "--samples",
                "tf_starts" => "--tf-starts",
                other => other,
            },
            message: format!("{value} {requirement}"),
        },
        e @ TransitionError::FormulationUnsupported { .. } => CliError::InvalidValue {
            option: "--formulation",
            message: e.to_string(),
        },
        e @ TransitionError::UnsupportedDimension(_) => CliError::Unsupported {
            message: e.to_string(),
        },
        TransitionError::Geometry(message) => CliError::Geometry { message },
        e @ (TransitionError::TimePenalty(_) | TransitionError::Dimension(_)) => {
            CliError::Computation {
                message: e.to_string(),
            }
        }
    }
}

/// `--samples` within `2..=MAX_SAMPLES` and `--tf-starts` within `1..=MAX_TF_STARTS`: both
/// size allocations, so an unbounded value could exhaust memory.
pub fn check_counts(samples: Option<usize>, tf_starts: Option<usize>) -> Result<(), CliError> {
    if let Some(n) = tf_starts {
        if !(1..=MAX_TF_STARTS).contains(&n) {
            return Err(CliError::InvalidValue {
                option: "--tf-starts",
                message: format!("{n} is not in 1..={MAX_TF_STARTS}"),
            });
        }
    }
    if let Some(n) = samples {
        if !(2..=MAX_SAMPLES).contains(&n) {
            return Err(CliError::InvalidValue {
                option: "--samples",
                message: format!("{n} is not in 2..={MAX_SAMPLES}"),
            });
        }
    }
    Ok(())
}

/// `--time-penalty` finite and > 0 (docs/splines.md §4.1: with c = 0 the transversality in T
/// has no finite solution).
pub fn check_time_penalty(c: Option<f64>) -> Result<(), CliError> {
    match c {
        Some(c) if !(c.is_finite() && c > 0.0) => Err(CliError::InvalidValue {
            option: "--time-penalty",
            message: format!("{c} is not a finite number > 0"),
        }),
        _ => Ok(()),
    }
}

struct Solve<'a> {
    args: &'a TransitionArgs,
    gaits: Option<&'a GaitLibrary>,
}

impl SystemVisitor for Solve<'_> {
    type Output = Result<TransitionReport, CliError>;
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output {
        let a = self.args;
        let gaits = gaits_for(self.gaits, meta.links)?;
        let from = gait::<N>(&gaits, &a.from)?;
        let to = gait::<N>(&gaits, &a.to)?;
        let mut opts = TransitionOptions::new(solver_cost(a.cost))
            .with_formulation(solver_formulation(a.formulation))
            .with_samples(a.samples);
        if let Some(c) = a.time_penalty {
            opts = opts.with_time_penalty(c);
        }
        if let Some(t) = a.duration {
            opts = opts.with_fixed_duration(t);
        }
        if let Some(n) = a.tf_starts {
            opts = opts.with_tf_starts(n);
        }
        opts = opts
            .with_search(solver_search(a.search))
            .with_within_limits(a.within_limits);
        let (opts, limits, joint_limits) =
            limit_options::<N>(&a.limits, a.cost, geom.info().joint_limits, opts);
        let t0 = a.start_phase * from.period;
        let tr = solve_transition_lanes::<G, N, MG, MS>(geom, &from, t0, &to, &opts)
            .map_err(cli_error)?;
        let (status, reason) = status_of(&tr);
        Ok(TransitionReport {
            schema_version: SCHEMA_VERSION,
            failure: reason_of(&tr),
            local_optima: tr.local_optima.clone(),
            landscape: tr.landscape.clone(),
            constrained: tr.constrained.as_ref().map(ConstrainedReport::from),
            system: meta.name.clone(),
            cost: a.cost,
            formulation: a.formulation,
            from: a.from.clone(),
            to: a.to.clone(),
            status,
            reason,
            t0,
            t_f: tr.t_f,
            duration: tr.duration,
            cost_value: tr.cost,
            time_penalty: tr.time_penalty,
            residuals: tr.boundary_residual.clone(),
            boundary_error: tr.boundary_error,
            integration_rtol: tr.integration_rtol,
            transversality: tr.transversality,
            leaves_joint_limits: tr.leaves_joint_limits,
            limits,
            joint_limits,
            iterations: tr.iterations,
            rhs_evals: tr.rhs_evals,
            method: tr.method,
            samples: samples_of(geom, &tr),
        })
    }
}

/// `--torque-limit` and `--acceleration-limit`: finite and > 0, each only for its own cost (the
/// bound is a constraint of that spline; no other cost solves it).
pub fn check_torque_limit(limits: &LimitArgs, cost: CostKind) -> Result<(), CliError> {
    for (option, value, own) in [
        ("--torque-limit", limits.torque_limit, CostKind::Torque),
        (
            "--acceleration-limit",
            limits.acceleration_limit,
            CostKind::Acceleration,
        ),
    ] {
        let Some(t) = value else {
            continue;
        };
        if !(t.is_finite() && t > 0.0) {
            return Err(CliError::InvalidValue {
                option,
                message: format!("{t} is not a finite number > 0"),
            });
        }
        if cost != own {
            return Err(CliError::InvalidValue {
                option,
                message: format!(
                    "the bound is a constraint of the {} cost only, not of {}",
                    own.name(),
                    cost.name()
                ),
            });
        }
    }
    Ok(())
}

fn check_args(a: &TransitionArgs) -> Result<(), CliError> {
    if !(a.start_phase.is_finite() && (0.0..1.0).contains(&a.start_phase)) {
        return Err(CliError::InvalidValue {
            option: "--start-phase",
            message: format!("{} is not in [0, 1) (gait periods)", a.start_phase),
        });
    }
    check_time_penalty(a.time_penalty)?;
    if let Some(t) = a.duration {
        if !(t.is_finite() && t > 0.0) {
            return Err(CliError::InvalidValue {
                option: "--duration",
                message: format!("{t} is not a finite number > 0"),
            });
        }
    }
    check_counts(Some(a.samples), a.tf_starts)?;
    check_torque_limit(&a.limits, a.cost)?;
    if a.cost == CostKind::Path && a.formulation == FormulationArg::Paper {
        return Err(CliError::InvalidValue {
            option: "--formulation",
            message: "paper is defined for the acceleration and torque costs only: the path cost's geodesic has no penalty formulation".into(),
        });
    }
    Ok(())
}

/// Solve the transition described by `args`, on a system of `B` or a spec file.
pub fn solve<B: Bundled>(args: &TransitionArgs) -> Result<TransitionReport, CliError> {
    check_args(args)?;
    let gaits = load_gaits(args.gaits.as_deref())?;
    let visitor = Solve {
        args,
        gaits: gaits.as_ref(),
    };
    visit_selected::<B, _, _>(args.system.as_deref(), args.spec.as_deref(), visitor)
}

/// Run: print the result; a non-converged transition is printed and then reported as exit 1.
pub fn run<B: Bundled>(args: &TransitionArgs) -> Result<(), CliError> {
    let rep = solve::<B>(args)?;
    if args.json {
        write_json(JsonOut::Stdout, "transition", &rep)?;
    } else {
        println!(
            "{} {} transition {} -> {} from phase {:.4}: {}{}",
            rep.system,
            rep.cost.name(),
            rep.from,
            rep.to,
            args.start_phase,
            rep.status,
            rep.reason
                .as_ref()
                .map(|r| format!(" ({r})"))
                .unwrap_or_default()
        );
        println!("  t_f      = {:.10}", rep.t_f);
        println!("  T        = {:.10}", rep.duration);
        println!("  cost     = {:.10e}", rep.cost_value);
        println!("  penalty  = {:.6e}", rep.time_penalty);
        println!(
            "  boundary residual (max) = {:.3e} (integration rtol {:.0e})",
            rep.boundary_error, rep.integration_rtol
        );
        println!(
            "  transversality = [{:.3e}, {:.3e}]",
            rep.transversality[0], rep.transversality[1]
        );
        if let Some(p) = rep.samples.pose.last() {
            println!(
                "  net body motion over the transition: x {:.6}, y {:.6}, θ {:.6}",
                p[0], p[1], p[2]
            );
        }
        println!(
            "  joint limits: {} ({})",
            if rep.leaves_joint_limits {
                "LEFT ✕"
            } else {
                "inside"
            },
            match rep.limits {
                LimitMode::None => "none in force",
                LimitMode::Ignored => "ignored",
                LimitMode::Selected => "the best optimum inside them is chosen",
                LimitMode::Constrained => "respected: the answer is the constrained optimum below",
            }
        );
        println!(
            "  iterations {}, rhs evaluations {}, method {}",
            rep.iterations,
            rep.rhs_evals,
            rep.method
                .map(|m| format!(
                    "{:?} ({:?}, candidate {})",
                    m.strategy, m.iteration, m.start
                ))
                .unwrap_or_else(|| "-".into())
        );
        println!("  local optima found: {}", rep.local_optima.len());
        for o in &rep.local_optima {
            println!(
                "    {} value {:.10e}  t_f {:.6}  T {:.6}  {}{}",
                if o.chosen { "*" } else { " " },
                o.value,
                o.t_f,
                o.duration,
                if o.leaves_joint_limits {
                    "leaves joint limits"
                } else {
                    "inside joint limits"
                },
                if o.converged { "" } else { ", not converged" }
            );
        }
        if let Some(c) = &rep.constrained {
            println!(
                "  inside the joint limits: {} value {:.10e}  t_f {:.6}  T {:.6}{}",
                c.status,
                c.value,
                c.t_f,
                c.duration,
                c.reason
                    .as_ref()
                    .map(|r| format!(" ({r})"))
                    .unwrap_or_default()
            );
            for t in &c.touches {
                println!(
                    "    touches joint {} at its {} limit {} at t = {:.6}, multiplier {:.6e}",
                    t.joint, t.bound, t.limit, t.time, t.multiplier
                );
            }
            if let Some(l) = c.acceleration_norm_limit {
                println!("    covariant acceleration bounded by |a|_g ≤ {l}");
                for [e, x] in &c.acceleration_arcs {
                    println!("    on the bound from t = {e:.6} to {x:.6}");
                }
            }
            if let Some(t) = c.torque_limit {
                println!(
                    "    every joint torque bounded by {t}: max |F| = {:.6e}",
                    c.max_torque
                );
                for a in &c.torque_arcs {
                    println!(
                        "    joint {} torque on its {} bound from t = {:.6} to {:.6}",
                        a.joint, a.bound, a.entry, a.exit
                    );
                }
            }
            if !c.every_cheaper_start_solved {
                println!(
                    "    not known to be the best: the touch loop did not converge from a cheaper unconstrained optimum"
                );
            }
        }
    }
    if rep.status != "converged" {
        return Err(CliError::NotConverged {
            reason: rep.reason.unwrap_or_else(|| "unknown".into()),
        });
    }
    // with the limits respected the answer is the constrained optimum: it must converge too
    if rep.limits == LimitMode::Constrained {
        let c = rep.constrained.as_ref();
        if c.is_none_or(|c| c.status != "converged") {
            return Err(CliError::NotConverged {
                reason: c
                    .and_then(|c| c.reason.clone())
                    .map(|r| format!("the constrained optimum: {r}"))
                    .unwrap_or_else(|| "no constrained optimum".into()),
            });
        }
    }
    Ok(())
}
