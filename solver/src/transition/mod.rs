//! The public entry point: the optimal transition from one gait to another.
//!
//! ```text
//! let opts = TransitionOptions::new(CostKind::Torque).with_time_penalty(1.0);
//! let tr = solve_transition(&geometry, &forward, t0, &turning, &opts)?;
//! ```
//!
//! # What is solved (docs/splines.md §4)
//! * [`CostKind::Path`]: the shortest geodesic from φ₀(t₀) to the target gait, meeting it
//!   g-orthogonally (§4.4). It is shot with T = 1; the reported duration is `T = L / |φ̇₀(t₀)|_g`
//!   (T = L when the gait is at rest). No time penalty.
//! * [`CostKind::Acceleration`] / [`CostKind::Torque`]: minimize `J + c T` by the square system
//!   in `z = (t_f, T, p₀, q₀)` (§4.3). The time penalty c defaults to the target gait's own mean
//!   cost rate over one period. With [`TransitionOptions::with_fixed_duration`] T is fixed and
//!   only t_f is optimized. [`Formulation::Paper`] solves the paper's penalty formulation
//!   instead ([`paper`](self#formulations)).
//!
//! # Search (the default, [`Search::Landscape`])
//! 1. **Global phase** ([`landscape`](LandscapeOptions)): the value `V(t_f, T) = J* + c T` of the
//!    two-point problem with both ends fixed, on a grid over the free data, each node
//!    warm-started from its solved neighbours, outward from short T (geodesics: `L(t_f)`).
//! 2. **Polish**: the best local minima of the grid are solved on the square free-boundary
//!    system at full tolerance; every distinct optimum is kept ([`Transition::local_optima`]),
//!    and the best (or, with [`TransitionOptions::with_within_limits`], the best inside the joint
//!    limits) is reported.
//! 3. If no minimum polishes, the legacy multistart with its continuations runs as a fallback
//!    ([`Search::Multistart`] runs it alone).
//!
//! # Status
//! One rule decides it for every cost, formulation and search: **converged** only when the
//! residual recomputed on the returned unknowns at the full tolerances is finite and below
//! tolerance and the duration and target phase are finite and in range; every other outcome is
//! [`Status::NotConverged`] with its own [`FailureReason`].
//!
//! # Formulations
//! The paper's formulation minimizes `‖Δx‖ + ‖Δv‖ + J` by projected BFGS from the best Hermite
//! guess; it counts as converged only when BFGS met its stopping test and the boundary error is
//! below 1e-6.
//!
//! # Non-dimensionalization
//! Internally the metric is divided by λ = tr g(φ₀(t₀)) / n (or the value given by
//! [`TransitionOptions::with_metric_scale`]). Γ and R are unchanged, the cubic's cost scales by
//! 1/λ and the torque cost by 1/λ², and the time penalty is scaled by the same power, so the
//! optimal (t_f, T) is unchanged; every reported number is in physical units.

use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::ode::{Step, Tolerances};
use crate::problem::wrap::Scaled;
use crate::problem::{cubic, inner, mat_vec, RhsFlags};
use crate::shoot::guess::hermite_costates;
use crate::shoot::newton::{self, DimensionMismatch, Method, NewtonOptions, NewtonReport, Outcome};
use crate::shoot::systems::{cost_rate, GeodesicSystem, SplineKind, SplineSystem};
use crate::shoot::{EvalError, IntegratorFailure, System};
use core::cell::Cell;
use serde::Serialize;
mod continuation;
mod fine;
mod geodesic;
mod grid_sweep;
mod landscape;
mod node;
mod options;
mod pair;
mod paper;
mod polish;
mod reach;
mod report;
mod ritz_grid;
mod short_band;
mod spline;
mod spline_finish;

use geodesic::solve_geodesic;
use landscape::spline_landscape;
pub use landscape::{Landscape, LandscapeOptions};
pub use options::{CostKind, Formulation, Search, TransitionOptions};
use paper::solve_paper;
use report::{
    decide_status, enforced_violation, failure_of, failure_of_eval, newton_then_lm, Attempts,
    Checked, Found, Recomputed,
};
pub use report::{
    FailureReason, LocalOptimum, SolveMethod, Status, Strategy, Trajectory, Transition,
    TransitionError,
};
pub use ritz_grid::{RitzOptions, FALLBACK_RHS_BUDGET};
pub use short_band::{BandRow, Resolution};
use spline::solve_spline;
use spline::SplineSetup;

/// The mean cost rate of a gait over one period (the periodic trapezoid rule on 256 equal
/// intervals, spectrally accurate for a smooth periodic integrand): the default time penalty.
/// For [`CostKind::Path`] the mean metric speed.
///
/// # Errors
/// [`EvalError`] if the geometry fails along the gait.
pub fn mean_cost_rate<G: Geometry<N>, const N: usize>(
    geom: &G,
    gait: &Gait<N>,
    cost: CostKind,
) -> Result<f64, EvalError> {
    let m = 256;
    let h = gait.period / m as f64;
    let mut s = 0.0;
    for i in 0..m {
        // periodic: the trapezoid rule is spectrally accurate
        let t = h * i as f64;
        s += cost_rate(
            geom,
            cost.spline(),
            &gait.eval(t, 0),
            &gait.eval(t, 1),
            &gait.eval(t, 2),
        )?;
    }
    Ok(s / m as f64)
}

/// Solve the optimal transition from `from` at phase `t0` to the gait `to`.
///
/// Non-convergence is data ([`Status::NotConverged`]); errors are invalid input.
///
/// This convenience entry picks the dual-number widths from `N` at run time, which makes the
/// compiler instantiate the solver for every supported width (N = 1…6). Code that is itself
/// generic over many geometries should call [`solve_transition_lanes`] with the widths spelled
/// out, so that each geometry is compiled once per problem kind only.
///
/// # Errors
/// [`TransitionError`] for invalid options, an unsupported dimension (N > 6) or a geometry that
/// fails at the start shape.
pub fn solve_transition<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    macro_rules! dispatch {
        ($($n:literal),*) => {
            match N {
                $($n => solve_transition_lanes::<G, N, { $n + 1 }, { 2 * $n + 2 }>(
                    geom, from, t0, to, opts,
                ),)*
                n => Err(TransitionError::UnsupportedDimension(n)),
            }
        };
    }
    dispatch!(1, 2, 3, 4, 5, 6)
}

/// [`solve_transition`] with the dual-number widths given: `MG` derivative lanes for the
/// geodesic's `N + 1` unknowns `(t_f, v₀)` and `MS` for the splines' `2N + 2` unknowns
/// `(t_f, T, p₀, q₀)`. Each call instantiates the solver once per problem kind.
///
/// The full widths (`MG = N + 1`, `MS = 2N + 2`) give each Jacobian in one pass. Smaller
/// widths give the same Jacobian by chunked forward mode (`⌈unknowns / width⌉` passes):
/// `MG = MS = K` evaluates a generic geometry in the single dual type `Dual<K>` (and the
/// direct searches in `Dual<N>`, which seed the shape only). Emitted geometries with
/// precompiled scalars (the bundled swimmers) are compiled for one dual type whatever the
/// widths: they serve the others through their shape Jacobian
/// ([`crate::eval_by_jacobian`]), so the full widths cost them no compile time.
///
/// # Errors
/// As [`solve_transition`]; a width of 0 or above the full width is
/// [`TransitionError::UnsupportedDimension`].
pub fn solve_transition_lanes<G: Geometry<N>, const N: usize, const MG: usize, const MS: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    validate(opts, t0)?;
    if MG == 0 || MG > N + 1 || MS == 0 || MS > 2 * N + 2 {
        return Err(TransitionError::UnsupportedDimension(N));
    }
    match (opts.cost, opts.formulation) {
        (CostKind::Path, _) => solve_geodesic::<G, N, MG>(geom, from, t0, to, opts),
        (_, Formulation::WellPosed) => solve_spline::<G, N, MS>(geom, from, t0, to, opts),
        (_, Formulation::Paper) => solve_paper::<G, N, MS>(geom, from, t0, to, opts),
    }
}

/// Most trajectory samples a solve accepts ([`TransitionOptions::samples`]): each holds six
/// vectors, and far fewer already resolve any transition.
pub const MAX_SAMPLES: usize = 100_000;
/// Most target-phase starts a solve accepts ([`TransitionOptions::tf_starts`]).
pub const MAX_TF_STARTS: usize = 10_000;

fn validate(opts: &TransitionOptions, t0: f64) -> Result<(), TransitionError> {
    let bad = |name, value: f64, ok: bool, requirement| {
        if ok {
            Ok(())
        } else {
            Err(TransitionError::InvalidOption {
                name,
                value,
                requirement,
            })
        }
    };
    bad("t0", t0, t0.is_finite(), "must be finite")?;
    if let Some(c) = opts.time_penalty {
        // docs/splines.md §4.1: with c = 0 the transversality in T has no finite solution
        bad(
            "time_penalty",
            c,
            c.is_finite() && c > 0.0,
            "must be finite and > 0",
        )?;
    }
    if let Some(t) = opts.fixed_duration {
        bad(
            "fixed_duration",
            t,
            t.is_finite() && t > 0.0,
            "must be finite and > 0",
        )?;
    }
    if let Some(l) = opts.metric_scale {
        bad(
            "metric_scale",
            l,
            l.is_finite() && l > 0.0,
            "must be finite and > 0",
        )?;
    }
    bad(
        "residual_tol",
        opts.residual_tol,
        opts.residual_tol > 0.0,
        "must be > 0",
    )?;
    bad(
        "samples",
        opts.samples as f64,
        (2..=MAX_SAMPLES).contains(&opts.samples),
        "must be in 2..=100000 (MAX_SAMPLES)",
    )?;
    bad(
        "tf_starts",
        opts.tf_starts as f64,
        (1..=MAX_TF_STARTS).contains(&opts.tf_starts),
        "must be in 1..=10000 (MAX_TF_STARTS)",
    )?;
    if opts.cost == CostKind::Path && opts.formulation == Formulation::Paper {
        return Err(TransitionError::FormulationUnsupported {
            cost: opts.cost,
            formulation: opts.formulation,
        });
    }
    Ok(())
}

/// λ = tr g(x0) / n unless given.
fn metric_scale<G: Geometry<N>, const N: usize>(
    geom: &G,
    x0: &[f64; N],
    opts: &TransitionOptions,
) -> Result<f64, TransitionError> {
    if let Some(l) = opts.metric_scale {
        return Ok(l);
    }
    let mut jet = GeometryJet::<f64, N>::default();
    geom.eval(x0, Level::Metric, &mut jet)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    let tr: f64 = (0..N).map(|i| jet.g[i][i]).sum::<f64>() / N.max(1) as f64;
    if tr.is_finite() && tr > 0.0 {
        Ok(tr)
    } else {
        Err(TransitionError::Geometry(format!("metric trace {tr}")))
    }
}

/// The residual tolerance of the loose first phase of every solve.
const LOOSE_RESIDUAL: f64 = 1e-6;
/// Step limit of the loose phase (a converging shot takes tens of steps; run-away shots are
/// abandoned early).
const LOOSE_MAX_STEPS: usize = 5_000;
/// How often a start's duration is shrunk until its shot can be integrated.
const START_SHRINKS: usize = 6;
/// Iterations of the loose phase (per method).
const LOOSE_ITERATIONS: usize = 40;
/// Iterations allowed to polish a loose solution.
const POLISH_ITERATIONS: usize = 12;
/// Durations beyond this many target periods are rejected during the iteration.
const MAX_DURATION_PERIODS: f64 = 8.0;

/// Margin (rad) of the search box around both gaits' ranges.
const BOX_MARGIN: f64 = core::f64::consts::TAU;

/// The per-coordinate range of both gaits, widened by [`BOX_MARGIN`]: shots that leave it have
/// run away and are abandoned early.
fn search_box<const N: usize>(from: &Gait<N>, to: &Gait<N>) -> [[f64; 2]; N] {
    let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; N];
    for g in [from, to] {
        for i in 0..64 {
            let x = g.eval(g.period * f64::from(i) / 64.0, 0);
            for (bk, xk) in b.iter_mut().zip(x) {
                bk[0] = bk[0].min(xk - BOX_MARGIN);
                bk[1] = bk[1].max(xk + BOX_MARGIN);
            }
        }
    }
    b
}

/// Integration tolerances of the loose phase: at most 1e-8 relative, few steps allowed.
fn loose_tolerances(tight: &Tolerances) -> Tolerances {
    Tolerances {
        rtol: tight.rtol.max(1e-8),
        atol: tight.atol.max(1e-10),
        max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
        ..*tight
    }
}

fn wrap_phase(tf: f64, period: f64) -> f64 {
    let w = tf.rem_euclid(period);
    if w >= period {
        0.0
    } else {
        w
    }
}

fn row(x: &[f64]) -> Vec<f64> {
    x.to_vec()
}

/// Push the samples at `taus` that fall in this step.
pub(super) fn collect_samples<Y: crate::ode::OdeVector>(
    taus: &[f64],
    st: &Step<'_, Y>,
    out: &mut Vec<(f64, Y)>,
) {
    let n = out.len();
    for &tau in taus.iter().skip(n) {
        if tau <= st.t1 + 1e-14 {
            out.push((tau, st.interpolate(tau.min(st.t1))));
        } else {
            break;
        }
    }
}

/// (joint limits left, torque limit exceeded, acceleration limit exceeded).
pub(super) fn limit_flags<G: Geometry<N>, const N: usize>(
    geom: &G,
    traj: &Trajectory,
    opts: &TransitionOptions,
) -> (bool, bool, bool) {
    let joints = geom.info().joint_limits.is_some_and(|lim| {
        traj.r
            .iter()
            .any(|r| r.iter().zip(&lim).any(|(x, b)| outside(*x, *b)))
    });
    // a NaN sample is not known to be within a limit: it counts as exceeding it
    let maxabs =
        |rows: &Vec<Vec<f64>>| crate::shoot::newton::max_abs(rows.iter().flatten().copied());
    let torque = opts
        .torque_limit
        .is_some_and(|l| above(maxabs(&traj.torque), l));
    let acc = opts
        .acceleration_limit
        .is_some_and(|l| above(maxabs(&traj.acceleration), l));
    (joints, torque, acc)
}

/// Whether `x` exceeds `limit`; a NaN does (it is not known to be within).
fn above(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}

/// Whether `x` is outside `[lo, hi]`; a NaN is (it is not known to be inside).
fn outside(x: f64, [lo, hi]: [f64; 2]) -> bool {
    !(lo <= x && x <= hi)
}

#[cfg(test)]
mod tests {
    use super::{limit_flags, CostKind, Trajectory, TransitionOptions};
    use crate::testgeom::FlatCartesian;

    #[test]
    fn a_nan_sample_exceeds_every_limit() {
        let opts = TransitionOptions::new(CostKind::Torque)
            .with_torque_limit(1.0)
            .with_acceleration_limit(1.0);
        let traj = |x: f64| Trajectory {
            r: vec![vec![0.0, 0.0], vec![x, 0.0]],
            torque: vec![vec![0.5, 0.0], vec![x, 0.0]],
            acceleration: vec![vec![0.5, 0.0], vec![x, 0.0]],
            ..Trajectory::default()
        };
        assert_eq!(
            limit_flags(&FlatCartesian::<2>, &traj(0.5), &opts),
            (false, false, false)
        );
        let (_, torque, acc) = limit_flags(&FlatCartesian::<2>, &traj(f64::NAN), &opts);
        assert!(
            torque && acc,
            "a NaN torque or acceleration is not within a limit"
        );
    }
}
