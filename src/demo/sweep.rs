//! The demo's work: the scenario jobs, solving them in parallel, and each one's file: the record,
//! the transition's samples and the Fig. 3 protocol's time series (one cycle of the current gait
//! from phase 0, on to the start point, the transition, then one cycle of the target gait from
//! the target phase), played back by the solver's [`gaitspline_solver::scenario`].

use crate::cli::{CostKind, FormulationArg, LimitArgs};
use crate::demo::figures::Segment;
use crate::demo::landscape_fig::{LandscapePicture, OptimumMark};
use crate::systems::SystemMeta;
use crate::transition_cmd::{limit_options, solver_cost, solver_formulation, status_of, LimitMode};
use gaitspline_solver::scenario::{play, play_constrained, play_lead, Playback};
use gaitspline_solver::transition::{
    solve_transition_lanes, Formulation, RitzOptions, Search, Status, Transition,
    TransitionOptions, BOUND_SLACK,
};
use gaitspline_solver::{Gait, Geometry};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One transition to solve.
#[derive(Clone, Debug)]
pub struct Job {
    /// Position in the sweep (stable output order).
    pub index: usize,
    /// Index of the start point on the current gait (0..points).
    pub point: usize,
    /// Start phase in gait periods.
    pub start_phase: f64,
    /// The cost.
    pub cost: CostKind,
}

fn ignored() -> LimitMode {
    LimitMode::Ignored
}

fn nan() -> f64 {
    f64::NAN
}

/// JSON writes non-finite numbers as `null`; read them back as NaN.
fn de_f64<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`de_f64`] for fixed-size arrays.
fn de_arr<'de, D: serde::Deserializer<'de>, const K: usize>(d: D) -> Result<[f64; K], D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    let mut out = [f64::NAN; K];
    if v.len() != K {
        return Err(serde::de::Error::invalid_length(
            v.len(),
            &"a fixed-size array",
        ));
    }
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.unwrap_or(f64::NAN);
    }
    Ok(out)
}

/// [`de_f64`] for vectors.
fn de_vec<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// [`de_f64`] for vectors of vectors.
fn de_vec2<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let v: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// [`de_f64`] for vectors of poses.
fn de_poses<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 3]>, D::Error> {
    let v: Vec<[Option<f64>; 3]> = Deserialize::deserialize(d)?;
    Ok(v.into_iter()
        .map(|p| p.map(|x| x.unwrap_or(f64::NAN)))
        .collect())
}

/// The per-transition record: one row of `summary.csv`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    /// The system's name.
    pub swimmer: String,
    /// The cost kind.
    pub cost_kind: CostKind,
    /// Index of the start point.
    pub point: usize,
    /// Start phase t₀ (gait periods).
    #[serde(deserialize_with = "de_f64")]
    pub start_phase: f64,
    /// `converged` / `not_converged` / `error`.
    pub status: String,
    /// Why not converged (empty when converged).
    pub reason: String,
    /// Target phase t_f (time on the target gait).
    #[serde(deserialize_with = "de_f64")]
    pub t_f: f64,
    /// Transition duration T.
    #[serde(deserialize_with = "de_f64")]
    pub duration: f64,
    /// The transition's cost J.
    #[serde(deserialize_with = "de_f64")]
    pub cost: f64,
    /// Time penalty c used.
    #[serde(deserialize_with = "de_f64")]
    pub time_penalty: f64,
    /// Boundary residuals `x(T) − φ_d(t_f)`, then `v(T) − φ̇_d(t_f)` (path: orthogonality).
    #[serde(deserialize_with = "de_vec")]
    pub residuals: Vec<f64>,
    /// Max-norm of the boundary residuals.
    #[serde(deserialize_with = "de_f64")]
    pub boundary_error: f64,
    /// Transversality residuals.
    #[serde(deserialize_with = "de_arr")]
    pub transversality: [f64; 2],
    /// The transition leaves the joint limits in force.
    pub leaves_joint_limits: bool,
    /// How the joint limits were respected (as `transition --json`'s `limits`; files written
    /// before it was recorded solved the unconstrained problem: `ignored`). With
    /// `constrained`, this record is the constrained optimum's: its status, t_f, T, cost, and
    /// as `boundary_error` the touch system's whole residual (`residuals` is then empty and
    /// `transversality` null: they are rows of that residual).
    #[serde(default = "ignored")]
    pub limits: LimitMode,
    /// Touch points of the constrained optimum on the limits (0 otherwise).
    #[serde(default)]
    pub touches: usize,
    /// J + cT of the best unconstrained optimum (the paper's answer), for comparison.
    #[serde(default = "nan", deserialize_with = "de_f64")]
    pub unconstrained_value: f64,
    /// Net displacement of the whole scenario: x (body lengths), y, θ (rad).
    #[serde(deserialize_with = "de_f64")]
    pub net_x: f64,
    /// Net y.
    #[serde(deserialize_with = "de_f64")]
    pub net_y: f64,
    /// Net θ.
    #[serde(deserialize_with = "de_f64")]
    pub net_theta: f64,
    /// Net displacement over the transition alone (x, y, θ in the frame at its start).
    #[serde(deserialize_with = "de_arr")]
    pub transition_displacement: [f64; 3],
    /// Newton / LM iterations.
    pub iterations: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// The method that produced the solution (search strategy, iteration, candidate), as in
    /// `transition --json`; `None` when nothing converged.
    pub method: Option<gaitspline_solver::transition::SolveMethod>,
    /// Wall time of this solve, seconds.
    #[serde(deserialize_with = "de_f64")]
    pub wall_seconds: f64,
}

impl Record {
    /// Converged and within the joint limits.
    pub fn ok(&self) -> bool {
        self.status == "converged" && !self.leaves_joint_limits
    }
}

/// Samples of the transition itself (transition-local time).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TransitionSamples {
    /// Time since the transition's start, 0..T.
    #[serde(deserialize_with = "de_vec")]
    pub t: Vec<f64>,
    /// Shape r.
    #[serde(deserialize_with = "de_vec2")]
    pub r: Vec<Vec<f64>>,
    /// Shape velocity ṙ.
    #[serde(deserialize_with = "de_vec2")]
    pub rdot: Vec<Vec<f64>>,
    /// Joint torque F = M a.
    #[serde(deserialize_with = "de_vec2")]
    pub torque: Vec<Vec<f64>>,
    /// Cost rate.
    #[serde(deserialize_with = "de_vec")]
    pub cost_rate: Vec<f64>,
}

/// The whole scenario's time series.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ScenarioSeries {
    /// Scenario time (0 at the start of the first forward cycle).
    #[serde(deserialize_with = "de_vec")]
    pub t: Vec<f64>,
    /// Which part each sample belongs to.
    pub segment: Vec<Segment>,
    /// Shape.
    #[serde(deserialize_with = "de_vec2")]
    pub r: Vec<Vec<f64>>,
    /// World pose of the base frame (x, y, θ).
    #[serde(deserialize_with = "de_poses")]
    pub pose: Vec<[f64; 3]>,
    /// Accumulated cost.
    #[serde(deserialize_with = "de_vec")]
    pub cost: Vec<f64>,
}

/// One transition's file: the record, the boundary data and the sampled trajectories.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TransitionFile {
    /// The format's version ([`crate::json::SCHEMA_VERSION`]; 0 when read from a file
    /// written before the version was recorded).
    #[serde(default)]
    pub schema_version: u32,
    /// The summary row.
    pub record: Record,
    /// The current and target gait names.
    pub gaits: [String; 2],
    /// Start time on the current gait (t₀ · period).
    #[serde(deserialize_with = "de_f64")]
    pub t0: f64,
    /// Relative tolerance of the integration the record's residuals and the samples were
    /// computed with (`Transition::integration_rtol`); `None` when no solve ran, or when read
    /// from a file written before it was recorded.
    #[serde(default)]
    pub integration_rtol: Option<f64>,
    /// Scenario time at which the transition starts and ends.
    pub transition_window: Option<[f64; 2]>,
    /// The transition's own samples.
    pub transition: TransitionSamples,
    /// The scenario.
    pub scenario: ScenarioSeries,
    /// Every distinct local optimum found, best first.
    #[serde(default)]
    pub local_optima: Vec<OptimumMark>,
    /// The value landscape of the global phase (figure data).
    #[serde(default)]
    pub landscape: Option<LandscapePicture>,
    /// The joint limits in force, one `[lo, hi]` per joint (None when there are none).
    #[serde(default)]
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// Where the reported (constrained) transition touches the limits.
    #[serde(default)]
    pub touch_points: Vec<TouchMark>,
    /// The intervals `[entry, exit]` (time since the transition's start, merged over the
    /// joints) on which the constrained transition's control rides its bound (`--torque-limit`
    /// or `--acceleration-limit`).
    #[serde(default)]
    pub control_arcs: Vec<[f64; 2]>,
}

/// A touch point of a constrained transition on a joint limit (figure data).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TouchMark {
    /// The joint, from 0.
    pub joint: usize,
    /// `upper` or `lower`.
    pub bound: String,
    /// The limit (rad).
    #[serde(deserialize_with = "de_f64")]
    pub limit: f64,
    /// Time since the transition's start.
    #[serde(deserialize_with = "de_f64")]
    pub time: f64,
    /// The multiplier ν ≥ 0.
    #[serde(deserialize_with = "de_f64")]
    pub multiplier: f64,
}

/// Solve-level settings shared by all jobs.
#[derive(Clone, Copy, Debug)]
pub struct SweepSettings {
    /// The formulation.
    pub formulation: FormulationArg,
    /// Samples per transition.
    pub samples: usize,
    /// Target-phase starts per transition (None: the solver's default).
    pub tf_starts: Option<usize>,
    /// Samples per gait period in the scenario series.
    pub gait_samples: usize,
    /// Solve the two halves of each landscape row, and the polish's candidates in pairs, on two
    /// threads each ([`RitzOptions::parallel`]; the same answers either way). The demo keeps it
    /// on even when it solves several transitions at once: while every worker is busy the
    /// extra threads only share the cores, and at the end of a system's sweep, when fewer
    /// transitions than workers are left, they keep both cores busy (the three-link sweep
    /// took about 5 % less wall time, BENCHMARKS.md, "The demo's last transitions").
    pub parallel_grid: bool,
    /// The joint limits in force and whether they are respected.
    pub limits: LimitArgs,
}

/// The demo's file image of a playback (the shape velocity is in the transition's own
/// samples; the scenario keeps shape, pose and cost).
fn series_of(pb: &Playback) -> ScenarioSeries {
    ScenarioSeries {
        t: pb.t.clone(),
        segment: pb.segment.clone(),
        r: pb.r.clone(),
        pose: pb.pose.iter().map(|p| p.to_array()).collect(),
        cost: pb.cost.clone(),
    }
}

/// Solve one job and assemble its file.
#[allow(clippy::too_many_arguments)]
pub fn run_job<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
    geom: &G,
    meta: &SystemMeta,
    from: &Gait<N>,
    to: &Gait<N>,
    time_penalty: Option<f64>,
    job: &Job,
    settings: SweepSettings,
) -> TransitionFile {
    let clock = Instant::now();
    // the formulation is the spline costs' choice: the path cost's geodesic has only one
    let formulation = match job.cost {
        CostKind::Path => Formulation::WellPosed,
        _ => solver_formulation(settings.formulation),
    };
    let mut opts = TransitionOptions::new(solver_cost(job.cost))
        .with_formulation(formulation)
        .with_samples(settings.samples);
    if let Some(n) = settings.tf_starts {
        opts = opts.with_tf_starts(n);
    }
    if let Some(c) = time_penalty {
        opts = opts.with_time_penalty(c);
    }
    if !settings.parallel_grid {
        opts = opts.with_search(Search::Ritz(RitzOptions {
            parallel: false,
            ..RitzOptions::default()
        }));
    }
    // a torque bound constrains the torque cost's transitions only, an acceleration bound the
    // acceleration cost's
    let mut job_limits = settings.limits;
    if job.cost != CostKind::Torque {
        job_limits.torque_limit = None;
    }
    if job.cost != CostKind::Acceleration {
        job_limits.acceleration_limit = None;
    }
    let (opts, limits, joint_limits) =
        limit_options::<N>(&job_limits, job.cost, geom.info().joint_limits, opts);
    let t0 = job.start_phase * from.period;
    let solved = solve_transition_lanes::<G, N, MG, MS>(geom, from, t0, to, &opts);
    let wall_seconds = clock.elapsed().as_secs_f64();
    let mut record = Record {
        swimmer: meta.name.clone(),
        cost_kind: job.cost,
        point: job.point,
        start_phase: job.start_phase,
        status: "error".into(),
        reason: String::new(),
        t_f: f64::NAN,
        duration: f64::NAN,
        cost: f64::NAN,
        time_penalty: f64::NAN,
        residuals: Vec::new(),
        boundary_error: f64::NAN,
        transversality: [f64::NAN; 2],
        leaves_joint_limits: false,
        limits,
        touches: 0,
        unconstrained_value: f64::NAN,
        net_x: f64::NAN,
        net_y: f64::NAN,
        net_theta: f64::NAN,
        transition_displacement: [f64::NAN; 3],
        iterations: 0,
        rhs_evals: 0,
        method: None,
        wall_seconds,
    };
    let mut touch_points = Vec::new();
    let mut control_arcs = Vec::new();
    let (tr, transition) = match solved {
        Ok(tr) => {
            let (status, reason) = status_of(&tr);
            record.status = status.to_string();
            record.reason = reason.unwrap_or_default();
            record.t_f = tr.t_f;
            record.duration = tr.duration;
            record.cost = tr.cost;
            record.time_penalty = tr.time_penalty;
            record.residuals = tr.boundary_residual.clone();
            record.boundary_error = tr.boundary_error;
            record.transversality = tr.transversality;
            record.leaves_joint_limits = tr.leaves_joint_limits;
            record.unconstrained_value = tr.objective;
            record.iterations = tr.iterations;
            record.rhs_evals = tr.rhs_evals;
            record.method = tr.method;
            let mut traj = &tr.trajectory;
            // with the limits respected the constrained optimum is the answer (when the
            // unconstrained search found something to start it from)
            if let (LimitMode::Constrained, Some(c)) = (limits, &tr.constrained) {
                (record.status, record.reason) = match &c.status {
                    Status::Converged => ("converged".into(), String::new()),
                    Status::NotConverged { reason } => {
                        ("not_converged".into(), format!("constrained: {reason}"))
                    }
                };
                record.t_f = c.t_f;
                record.duration = c.duration;
                record.cost = c.cost;
                record.residuals = Vec::new();
                record.boundary_error = c.residual_norm;
                record.transversality = [f64::NAN; 2];
                record.leaves_joint_limits =
                    c.max_limit_excess.is_nan() || c.max_limit_excess > BOUND_SLACK;
                record.touches = c.touches.len();
                touch_points = c
                    .touches
                    .iter()
                    .map(|t| TouchMark {
                        joint: t.joint,
                        bound: t.bound.to_string(),
                        limit: t.limit,
                        time: t.time,
                        multiplier: t.multiplier,
                    })
                    .collect();
                control_arcs = crate::demo::limits::merged_arcs(
                    c.torque_arcs
                        .iter()
                        .map(|a| [a.entry, a.exit])
                        .chain(c.acceleration_arcs.iter().copied()),
                );
                traj = &c.trajectory;
            }
            let samples = TransitionSamples {
                t: traj.t.clone(),
                r: traj.r.clone(),
                rdot: traj.rdot.clone(),
                torque: traj.torque.clone(),
                cost_rate: traj.cost_rate.clone(),
            };
            (Some(tr), samples)
        }
        Err(e) => {
            record.reason = e.to_string();
            (None, TransitionSamples::default())
        }
    };
    // The Fig. 3 protocol, played by the solver: a converged transition between its gaits, else
    // the current gait up to the start point only.
    let answer_is_constrained =
        |tr: &Transition| limits == LimitMode::Constrained && tr.constrained.is_some();
    let played = match tr.as_ref().filter(|_| record.status == "converged") {
        Some(tr) if answer_is_constrained(tr) => {
            play_constrained(geom, from, to, tr, settings.gait_samples)
        }
        Some(tr) => play(geom, from, to, tr, settings.gait_samples),
        None => play_lead(geom, from, t0, solver_cost(job.cost), settings.gait_samples),
    };
    let (series, window) = match played {
        Ok(pb) => {
            if pb.window.is_some() {
                if let Some(p) = pb.pose.last() {
                    record.net_x = p.x;
                    record.net_y = p.y;
                    record.net_theta = p.theta;
                }
                if let Some(d) = pb.transition_displacement() {
                    record.transition_displacement = d.to_array();
                }
            }
            (series_of(&pb), pb.window)
        }
        Err(e) => {
            let sep = if record.reason.is_empty() { "" } else { "; " };
            record.reason = format!("{}{sep}playback: {e}", record.reason);
            (ScenarioSeries::default(), None)
        }
    };
    let (local_optima, landscape) = match &tr {
        Some(tr) => (
            tr.local_optima
                .iter()
                .map(|o| OptimumMark {
                    t_f: o.t_f,
                    duration: o.duration,
                    value: o.value,
                    chosen: o.chosen,
                    leaves_joint_limits: o.leaves_joint_limits,
                })
                .collect(),
            crate::landscape_cmd::picture_of(tr, &meta.name, job.cost.name(), to.period),
        ),
        None => (Vec::new(), None),
    };
    TransitionFile {
        schema_version: crate::json::SCHEMA_VERSION,
        record,
        gaits: [from.name.clone(), to.name.clone()],
        t0,
        integration_rtol: tr.as_ref().map(|t| t.integration_rtol),
        transition_window: window,
        transition,
        scenario: series,
        local_optima,
        landscape,
        joint_limits,
        touch_points,
        control_arcs,
    }
}

/// The method that produced a solution, as plain words: `search/iteration/candidate k`.
pub fn method_label(m: gaitspline_solver::transition::SolveMethod) -> String {
    use gaitspline_solver::shoot::newton::Method;
    use gaitspline_solver::transition::Strategy;
    let search = match m.strategy {
        Strategy::Landscape => "landscape",
        Strategy::Direct => "multistart",
        Strategy::FixedDuration => "fixed-duration",
        Strategy::PenaltyContinuation => "penalty-continuation",
        Strategy::MetricHomotopy => "metric-homotopy",
        Strategy::CostHomotopy => "cost-homotopy",
        Strategy::PaperPenalty => "paper",
    };
    let iteration = match m.iteration {
        Method::Newton => "newton",
        Method::LevenbergMarquardt => "levenberg-marquardt",
        Method::Bfgs => "bfgs",
    };
    format!("{search}/{iteration}/candidate {}", m.start)
}

/// Solve `jobs` on one system in parallel; `done` is called (from worker threads) after each.
#[allow(clippy::too_many_arguments)]
pub fn run_jobs<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
    geom: &G,
    meta: &SystemMeta,
    from: &Gait<N>,
    to: &Gait<N>,
    time_penalty: Option<f64>,
    jobs: &[Job],
    settings: SweepSettings,
    done: &(dyn Fn(&TransitionFile) + Sync),
) -> Vec<TransitionFile> {
    jobs.par_iter()
        .map(|job| {
            let f = run_job::<N, MG, MS, G>(geom, meta, from, to, time_penalty, job, settings);
            done(&f);
            f
        })
        .collect()
}
