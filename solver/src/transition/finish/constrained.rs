//! Part of phase 4, **finish**, with `--constrained`: the best transition that stays inside the
//! joint limits, from the polished local optima by an active-set loop of touch-point shots
//! (`shoot::touch`, docs/solver.md §7).
//!
//! Every polished optimum (not only the best: a worse one may stay inside, or ride the limit
//! more cheaply) is checked on a dense sampling; where it leaves a bound, a touch point is
//! added at the sample that leaves it most, with multiplier 0, and the touch system is solved
//! by Newton from there. The loop repeats while the solution leaves a bound elsewhere, and
//! drops a touch whose multiplier comes out negative (the bound pulls instead of pushes: that
//! touch is not active). The lowest solution that is inside the limits at every check sample,
//! with non-negative multipliers and residuals below tolerance on the recomputed shot, is the
//! constrained optimum; its status says so, and otherwise why not.
//!
//! Only touch points are modelled: the bound is of second order for both splines, and on the
//! swimmers measured so far the independent collocation optimum meets it at one point. A
//! constrained optimum that needs a boundary arc (an interval on the bound) shows up as a
//! touch loop that does not converge, or as touches that crowd together, and is reported as
//! not converged, never as an optimum.

use crate::geometry::{Geometry, GeometryJet, Level};
use crate::problem::wrap::Scaled;
use crate::problem::{inner, mat_vec};
use crate::shoot::inexact::InexactJacobian;
use crate::shoot::newton::{self, Method, Outcome};
use crate::shoot::systems::{SplineKind, SplineSystem};
use crate::shoot::touch::{Touch, TouchSystem};
use crate::shoot::touch_multiple::TouchMultiple;
use crate::shoot::System;
use crate::transition::attempts::Attempts;
use crate::transition::candidate::{finest_segments, segments_for};
use crate::transition::finish::spline::describe;
use crate::transition::finish::verify::verifying;
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::options::{CostKind, TransitionOptions};
use crate::transition::report::{
    ConstrainedOptimum, ConstrainedStart, FailureReason, Status, TorqueArc, TouchPoint, Trajectory,
};
use crate::transition::setup::spline::SplineSetup;
use crate::transition::tolerances::LOOSE_RESIDUAL;
use std::cell::Cell;

/// Touch points at most per optimum (the loop adds one per round).
const MAX_TOUCHES: usize = 6;
/// Newton iterations allowed to one step of a homotopy (a bound moved by a fraction of the way
/// from a converged neighbour). A small enough step converges quadratically in a few; one that
/// does not is halved rather than handed to Levenberg–Marquardt, whose 60 further iterations
/// per failed step made most of the six-link constrained demo's time.
const STEP_ITERATIONS: usize = 12;
/// Samples per piece of the arc when looking for where the path leaves a bound.
const SEARCH_SAMPLES: usize = 400;
/// Samples in all of the reported solution's check.
pub const CHECK_SAMPLES: usize = 10_000;
/// A sample at most this far (rad) beyond a bound counts as on it: the touch conditions hold
/// to the residual tolerance, and the samples next to a touch point may lie that far out.
pub const BOUND_SLACK: f64 = 1e-8;

/// One candidate solution of the touch loop (scaled units).
struct Solved {
    z: Vec<f64>,
    touches: Vec<Touch>,
    value: f64,
}

/// The most-violated bound over the samples of `z`: `(excess, touch, s)`, excess > 0 outside.
fn worst_violation<G: Geometry<N>, const N: usize>(
    ts: &TouchSystem<'_, '_, G, N>,
    z: &[f64],
    limits: &[[f64; 2]; N],
    per_piece: usize,
) -> Option<(f64, Touch, f64)> {
    let samples = ts.sample_at(z, &ts.piece_times(z, per_piece)).ok()?;
    let mut worst: Option<(f64, Touch, f64)> = None;
    for (tau, y) in &samples {
        for (j, &[lo, hi]) in limits.iter().enumerate() {
            let x = y[0][j];
            let (excess, upper, limit) = if x - hi >= lo - x {
                (x - hi, true, hi)
            } else {
                (lo - x, false, lo)
            };
            // a NaN sample is not known to be inside: it is the worst
            let excess = if excess.is_nan() {
                f64::INFINITY
            } else {
                excess
            };
            if worst.as_ref().is_none_or(|w| excess > w.0) {
                worst = Some((
                    excess,
                    Touch {
                        joint: j,
                        upper,
                        limit,
                    },
                    *tau,
                ));
            }
        }
    }
    worst
}

/// Whether the constrained problem of `opts` bounds its control: the torque cost with a
/// `torque_limit`, or the acceleration cost with an `acceleration_norm_limit`.
pub(crate) fn has_control_bound(opts: &TransitionOptions) -> bool {
    match opts.cost {
        CostKind::Torque => opts.torque_limit.is_some(),
        CostKind::Acceleration => opts.acceleration_norm_limit.is_some(),
        CostKind::Path => false,
    }
}

/// The control bound of the constrained problem in the geometry's units: `torque_limit / λ`
/// (the physical torque is λ times the scaled one), or `acceleration_norm_limit / √λ` (the
/// physical metric is λ times the scaled one).
fn scaled_control_bound<const N: usize>(setup: &SplineSetup<'_, N>, lambda: f64) -> Option<f64> {
    let o = setup.opts;
    match o.cost {
        CostKind::Torque => o.torque_limit.map(|t| t / lambda),
        CostKind::Acceleration => o.acceleration_norm_limit.map(|a| a / lambda.sqrt()),
        CostKind::Path => None,
    }
}

/// Whether the actuator cometric is the identity at the start shape, `h* = g⁻¹ g⁻¹` (the
/// clamped torque of `effort::bounded_torques` needs it).
fn identity_cometric<G: Geometry<N>, const N: usize>(sg: &Scaled<'_, G>, x: &[f64; N]) -> bool {
    let mut jet = GeometryJet::<f64, N>::default();
    if sg.eval(x, Level::Effort, &mut jet).is_err() {
        return false;
    }
    let (mut diff, mut size) = (0.0_f64, 0.0_f64);
    for i in 0..N {
        for j in 0..N {
            let gg: f64 = (0..N).map(|k| jet.g_inv[i][k] * jet.g_inv[k][j]).sum();
            diff = diff.max((gg - jet.h_inv[i][j]).abs());
            size = size.max(jet.h_inv[i][j].abs());
        }
    }
    diff <= 1e-10 * size
}

/// The largest value of the bounded quantity of the unbounded optimal control over the samples
/// of the single shot `z` (scaled units; NaN when it cannot be sampled): |fᵢ| of the torque
/// `g⁻¹E` for an effort spline, |a|_g for a cubic.
fn peak_control<G: Geometry<N>, const N: usize>(
    sys: &SplineSystem<'_, Scaled<'_, G>, N>,
    z: &[f64],
) -> f64 {
    let ts = TouchSystem {
        single: sys,
        touches: Vec::new(),
    };
    let Ok(states) = ts.sample_at(z, &ts.piece_times(z, SEARCH_SAMPLES)) else {
        return f64::NAN;
    };
    let mut jet = GeometryJet::<f64, N>::default();
    let mut peak = 0.0_f64;
    for (_, y) in &states {
        if sys.geom.eval(&y[0], Level::Metric, &mut jet).is_err() {
            return f64::NAN;
        }
        let values: Vec<f64> = match sys.kind {
            SplineKind::Effort => mat_vec(&jet.g_inv, &y[2]).to_vec(),
            SplineKind::Cubic => vec![inner(&jet.g, &y[2], &y[2]).sqrt()],
        };
        for f in values {
            peak = if f.is_nan() {
                f64::NAN
            } else {
                peak.max(f.abs())
            };
        }
    }
    peak
}

/// Newton from `z` on `sys`, at most [`STEP_ITERATIONS`] iterations (one step of a homotopy,
/// or the single shot from a multiple shot's solution); the solution when it converged.
fn capped_newton<Sys: System, const N: usize, const M: usize>(
    sys: &Sys,
    z: &[f64],
    setup: &SplineSetup<'_, N>,
    tol: f64,
) -> Option<Vec<f64>> {
    let mut o = setup.nopts.clone();
    o.tol = tol;
    o.method = Method::Newton;
    o.max_iterations = o.max_iterations.min(STEP_ITERATIONS);
    let rep = newton::solve::<Sys, M>(sys, z, &o).ok()?;
    (rep.outcome == Outcome::Converged).then_some(rep.z)
}

/// Move the control bound from above the path's peak down to `bound` in adaptive steps
/// (one when Newton takes it at once), each solve of the bounded single shot starting from the
/// last; `None` when a step below 1/64 of the way fails.
fn lower_control_bound<G: Geometry<N>, const N: usize, const M: usize>(
    sys: &SplineSystem<'_, Scaled<'_, G>, N>,
    setup: &SplineSetup<'_, N>,
    bound: f64,
    z0: &[f64],
) -> Option<Vec<f64>> {
    let peak = peak_control(sys, z0);
    if !peak.is_finite() {
        return None;
    }
    if peak <= bound {
        return Some(z0.to_vec());
    }
    let (mut done, mut step, mut z) = (0.0_f64, 1.0_f64, z0.to_vec());
    while done < 1.0 {
        let theta = (done + step).min(1.0);
        let at = SplineSystem {
            // the last step lands on `bound` itself, not on a rounding of it
            control_bound: Some(if theta >= 1.0 {
                bound
            } else {
                peak + (bound - peak) * theta
            }),
            evals: Cell::new(0),
            last_cost: Cell::new(f64::NAN),
            ..*sys
        };
        let solved = capped_newton::<_, N, M>(&at, &z, setup, setup.nopts.tol);
        sys.evals.set(sys.evals.get() + at.rhs_evals());
        match solved {
            Some(next) => {
                z = next;
                done = theta;
                step *= 2.0;
            }
            None => {
                step *= 0.5;
                if step < 1.0 / 64.0 {
                    return None;
                }
            }
        }
    }
    Some(z)
}

/// The intervals `[entry, exit]` on which `excess > 0` over samples `(τ, excess)` in time
/// order, the crossings interpolated linearly between samples.
fn runs_above(samples: &[(f64, f64)]) -> Vec<[f64; 2]> {
    let cross = |k: usize| {
        let ((t0, a), (t1, c)) = (samples[k - 1], samples[k]);
        let w = if a != c { a / (a - c) } else { 0.0 };
        t0 + w * (t1 - t0)
    };
    let mut runs = Vec::new();
    let mut entry = None;
    for (k, &(tau, over)) in samples.iter().enumerate() {
        match (over > 0.0, entry) {
            (true, None) => entry = Some(if k == 0 { tau } else { cross(k) }),
            (false, Some(e)) => {
                runs.push([e, cross(k)]);
                entry = None;
            }
            _ => {}
        }
    }
    if let (Some(e), Some(last)) = (entry, samples.last()) {
        runs.push([e, last.0]);
    }
    runs
}

/// The shape jet at every sample of `z` (`None` when it cannot be sampled or evaluated), with
/// `value(jet, y)` evaluated there.
fn sampled_values<G: Geometry<N>, const N: usize, T>(
    ts: &TouchSystem<'_, '_, G, N>,
    z: &[f64],
    per_piece: usize,
    value: impl Fn(&GeometryJet<f64, N>, &crate::problem::cubic::State<f64, N>) -> T,
) -> Option<Vec<(f64, T)>> {
    let samples = ts.sample_at(z, &ts.piece_times(z, per_piece)).ok()?;
    let mut jet = GeometryJet::<f64, N>::default();
    samples
        .iter()
        .map(|(tau, y)| {
            ts.single.geom.eval(&y[0], Level::Metric, &mut jet).ok()?;
            Some((*tau, value(&jet, y)))
        })
        .collect()
}

/// The intervals (rescaled time) on which the bounded torque is clamped (`|fᵢ| > b` for the
/// unbounded optimal torque f = g⁻¹E), from the samples of `z`, per joint and sign, in time
/// order.
fn torque_arcs<G: Geometry<N>, const N: usize>(
    ts: &TouchSystem<'_, '_, G, N>,
    z: &[f64],
    b: f64,
    per_piece: usize,
) -> Vec<TorqueArc> {
    let Some(f) = sampled_values(ts, z, per_piece, |jet, y| mat_vec(&jet.g_inv, &y[2])) else {
        return Vec::new();
    };
    let mut arcs = Vec::new();
    for j in 0..N {
        for (sign, bound) in [(1.0, "upper"), (-1.0, "lower")] {
            let over: Vec<(f64, f64)> = f.iter().map(|(t, fi)| (*t, sign * fi[j] - b)).collect();
            arcs.extend(
                runs_above(&over)
                    .into_iter()
                    .map(|[entry, exit]| TorqueArc {
                        joint: j,
                        bound,
                        entry,
                        exit,
                    }),
            );
        }
    }
    arcs.sort_by(|a, c| a.entry.total_cmp(&c.entry));
    arcs
}

/// The intervals (rescaled time) on which a bounded cubic's acceleration rides its bound,
/// `|a|_g > b` for the state's unbounded a, from the samples of `z`.
fn norm_arcs<G: Geometry<N>, const N: usize>(
    ts: &TouchSystem<'_, '_, G, N>,
    z: &[f64],
    b: f64,
    per_piece: usize,
) -> Vec<[f64; 2]> {
    sampled_values(ts, z, per_piece, |jet, y| {
        inner(&jet.g, &y[2], &y[2]).sqrt() - b
    })
    .map(|over| runs_above(&over))
    .unwrap_or_default()
}

/// The touch loop from one polished optimum `z_single`, on the system with the control bound
/// `bound` (reached first by [`lower_control_bound`]); `None` when it does not reach a solution
/// inside the limits.
fn touch_loop<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    limits: &[[f64; 2]; N],
    bound: Option<f64>,
    z_single: &[f64],
) -> Option<Solved> {
    // the homotopy on the fine integration: the clamp's kinks make the default one's residual
    // too noisy for the line search near a change of the clamped set (measured: the branch of
    // the three-link t0 = P/4 case stalls at 7/8 of the way at the default tolerances)
    let free = setup.fine_system(sg, setup.c, setup.opts.fixed_duration);
    let z = match bound {
        Some(b) => lower_control_bound::<G, N, M>(&free, setup, b, z_single),
        None => Some(z_single.to_vec()),
    };
    setup.add_evals(free.rhs_evals());
    let sys = SplineSystem {
        control_bound: bound,
        ..setup.system(sg, setup.c, setup.opts.fixed_duration)
    };
    let loose = SplineSystem {
        control_bound: bound,
        ..setup.loose_system(sg, setup.c, setup.opts.fixed_duration)
    };
    let out = z.and_then(|z| touch_loop_on::<G, N, M>((&sys, &loose), setup, limits, &z));
    setup.add_evals(sys.rhs_evals() + loose.rhs_evals());
    out
}

/// The multiple shot of the touch system of `touches` on `sys` for a duration `t`: the
/// finest partition of the polish for that duration ([`finest_segments`] of [`segments_for`]),
/// spread evenly over the pieces (at least one segment each), with the polish's block weights.
fn touch_multiple<'t, 'a, G: Geometry<N>, const N: usize>(
    sys: &'t SplineSystem<'a, Scaled<'a, G>, N>,
    setup: &SplineSetup<'_, N>,
    touches: Vec<Touch>,
    t: f64,
) -> TouchMultiple<'t, 'a, Scaled<'a, G>, N> {
    let pieces = touches.len() + 1;
    TouchMultiple {
        single: sys,
        touches,
        segments: finest_segments(segments_for(t, setup.to.period)).div_ceil(pieces),
        w_blocks: block_weights(sys),
    }
}

/// The touch loop's two integrations of one system: the options' (the single shot, reported and
/// checked) and the loose one of every first phase (the multiple shot's homotopy and solve, to
/// [`loose_tol`]; the single shot then polishes its head).
type Shots<'s, 'a, G, const N: usize> = (
    &'s SplineSystem<'a, Scaled<'a, G>, N>,
    &'s SplineSystem<'a, Scaled<'a, G>, N>,
);

/// The residual tolerance of the loose multiple shot: the loose first phase's
/// ([`LOOSE_RESIDUAL`]), or the options' own if that is looser.
fn loose_tol<const N: usize>(setup: &SplineSetup<'_, N>) -> f64 {
    setup.nopts.tol.max(LOOSE_RESIDUAL)
}

/// The continuity rows' weights of a multiple shot: `x, v, p, q` scale like amplitude × ω⁰…³
/// with ω ~ 1 / w_v (as the polish's).
fn block_weights<G, const N: usize>(sys: &SplineSystem<'_, G, N>) -> [f64; 4] {
    let w = sys.w_v;
    [sys.w_x, w, w * w, w * w * w]
}

/// Solve the touch system with touch `at` on its limit, from `z0` where that touch sits at the
/// path's `peak` with multiplier 0: on its multiple shot (its node states sampled on the single
/// shot of `z0`), the touch's bound moves from the peak to the limit in adaptive steps (one
/// step when Newton takes it at once), each solve starting from the last. The multiple shot's
/// unknowns at the limit and its segments per piece.
fn tighten<G: Geometry<N>, const N: usize, const M: usize>(
    loose: &SplineSystem<'_, Scaled<'_, G>, N>,
    setup: &SplineSetup<'_, N>,
    touches: &[Touch],
    at: usize,
    peak: f64,
    z0: &[f64],
) -> Option<(Vec<f64>, usize)> {
    let base = touch_multiple(loose, setup, touches.to_vec(), z0[1]);
    let mut z = base.unknowns_from(z0).ok()?;
    let target = touches[at].limit;
    let (mut done, mut step) = (0.0_f64, 1.0_f64);
    while done < 1.0 {
        let theta = (done + step).min(1.0);
        let mut moved = touches.to_vec();
        moved[at].limit = peak + (target - peak) * theta;
        let tm = TouchMultiple {
            touches: moved,
            ..base
        };
        if let Some(next) = capped_newton::<_, N, M>(&tm, &z, setup, loose_tol(setup)) {
            z = next;
            done = theta;
            step *= 2.0;
        } else {
            step *= 0.5;
            if step < 1.0 / 64.0 {
                return None;
            }
        }
    }
    Some((z, base.segments))
}

/// Solve the touch system of `touches` from the unknowns `zm` of its multiple shot on
/// `segments` segments per piece, then its single shot from the solution's head by Newton, on
/// the default integration and, where its residual's noise stops Newton above the tolerance,
/// on the fine one. The single shot's unknowns: the reported solution is always the single
/// shot's, as the check's.
fn solve_touches<G: Geometry<N>, const N: usize, const M: usize>(
    (sys, loose): Shots<'_, '_, G, N>,
    setup: &SplineSetup<'_, N>,
    touches: &[Touch],
    zm: &[f64],
    segments: usize,
) -> Option<Vec<f64>> {
    let tm = TouchMultiple {
        single: loose,
        touches: touches.to_vec(),
        segments,
        w_blocks: block_weights(loose),
    };
    let mut o = setup.nopts.clone();
    o.tol = loose_tol(setup);
    let (rep, _) = newton_then_lm::<_, M>(&tm, zm, &o).ok()?;
    if rep.outcome != Outcome::Converged {
        return None;
    }
    let head = &rep.z[..tm.touch_system().dim()];
    let single = |on: &SplineSystem<'_, Scaled<'_, G>, N>| {
        let ts = TouchSystem {
            single: on,
            touches: touches.to_vec(),
        };
        capped_newton::<_, N, M>(&ts, head, setup, setup.nopts.tol)
    };
    // on the options' integration with the loose one's Jacobian (as the polish's single
    // shot, docs/solver.md §2, "The Jacobian's integration")
    let (rows, derivative) = (
        TouchSystem {
            single: sys,
            touches: touches.to_vec(),
        },
        TouchSystem {
            single: loose,
            touches: touches.to_vec(),
        },
    );
    let inexact = InexactJacobian::new(&rows, &derivative)?;
    if let Some(z) = capped_newton::<_, N, M>(&inexact, head, setup, setup.nopts.tol) {
        return Some(z);
    }
    let fine = SplineSystem {
        control_bound: sys.control_bound,
        ..setup.fine_system(sys.geom, sys.c, sys.fixed_duration)
    };
    let out = single(&fine);
    setup.add_evals(fine.rhs_evals());
    out
}

/// [`touch_loop`] on one system (its right-hand sides are counted once, by the caller).
fn touch_loop_on<G: Geometry<N>, const N: usize, const M: usize>(
    (sys, loose): Shots<'_, '_, G, N>,
    setup: &SplineSetup<'_, N>,
    limits: &[[f64; 2]; N],
    z_single: &[f64],
) -> Option<Solved> {
    let mut touches: Vec<Touch> = Vec::new();
    let mut z = z_single.to_vec();
    let mut rounds = 0;
    loop {
        let ts = TouchSystem {
            single: sys,
            touches: touches.clone(),
        };
        let (excess, touch, s) = worst_violation(&ts, &z, limits, SEARCH_SAMPLES)?;
        if excess <= BOUND_SLACK {
            let mut out = vec![0.0; ts.dim()];
            ts.residual(&z, &mut out).ok()?;
            let value = sys.last_cost.get() + setup.c * z[1];
            return Some(Solved { z, touches, value });
        }
        rounds += 1;
        if touches.len() >= MAX_TOUCHES || rounds > 2 * MAX_TOUCHES {
            return None;
        }
        // insert the new touch in time order, with multiplier 0
        let k_old = touches.len();
        let (times, mu): (Vec<f64>, Vec<f64>) = {
            let base = 2 * N + 2;
            (z[base..base + k_old].to_vec(), z[base + k_old..].to_vec())
        };
        let at = times.partition_point(|&t| t < s);
        let mut new_times = times.clone();
        let mut new_mu = mu.clone();
        new_times.insert(at, s);
        new_mu.insert(at, 0.0);
        touches.insert(at, touch);
        let start = TouchSystem::<Scaled<'_, G>, N>::unknowns(&z[..2 * N + 2], &new_times, &new_mu);
        let peak = touch.limit + touch.sign() * excess;
        let (mut zm, mut segments) = tighten::<G, N, M>(loose, setup, &touches, at, peak, &start)?;
        loop {
            let zs = solve_touches::<G, N, M>((sys, loose), setup, &touches, &zm, segments)?;
            // a touch whose bound pulls (negative multiplier) is not active: drop the worst
            let k = touches.len();
            let mu = &zs[2 * N + 2 + k..];
            let most_negative = mu
                .iter()
                .enumerate()
                .filter(|(_, m)| **m < 0.0)
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, _)| i);
            match most_negative {
                None => {
                    z = zs;
                    break;
                }
                Some(i) => {
                    touches.remove(i);
                    let (times, mu) = (&zs[2 * N + 2..2 * N + 2 + k], &zs[2 * N + 2 + k..]);
                    let keep = |v: &[f64]| -> Vec<f64> {
                        v.iter()
                            .enumerate()
                            .filter(|(j, _)| *j != i)
                            .map(|(_, x)| *x)
                            .collect()
                    };
                    let z0 = TouchSystem::<Scaled<'_, G>, N>::unknowns(
                        &zs[..2 * N + 2],
                        &keep(times),
                        &keep(mu),
                    );
                    let tm = touch_multiple(loose, setup, touches.clone(), z0[1]);
                    zm = tm.unknowns_from(&z0).ok()?;
                    segments = tm.segments;
                    rounds += 1;
                    if rounds > 2 * MAX_TOUCHES {
                        return None;
                    }
                }
            }
        }
    }
}

/// The constrained optimum over every polished optimum in `att`, checked on its own recomputed
/// shot (not converged, with NaN values, when the loop converged from none of them); `None`
/// when the attempts hold no converged optimum to start from.
pub(crate) fn constrain<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    limits: &[[f64; 2]; N],
    att: &Attempts,
    lambda: f64,
) -> Option<ConstrainedOptimum> {
    let scale = lambda.powf(setup.opts.cost.scale_power());
    let bound = scaled_control_bound(setup, lambda);
    if bound.is_some_and(|b| !(b.is_finite() && b > 0.0)) {
        return Some(ConstrainedOptimum::failed(
            FailureReason::ConstraintViolation {
                what: "a control bound must be a finite number > 0".into(),
            },
            0,
            Vec::new(),
        ));
    }
    let torque = setup.opts.cost == CostKind::Torque;
    if torque && bound.is_some() && !identity_cometric(sg, &setup.x0) {
        return Some(ConstrainedOptimum::failed(
            FailureReason::ConstraintViolation {
                what: "a torque bound is solved for the identity actuator cometric only".into(),
            },
            0,
            Vec::new(),
        ));
    }
    let mut best: Option<(Solved, f64)> = None;
    let mut tried = 0;
    let mut starts = Vec::new();
    for f in att.sorted() {
        // the starts come best first: one at least as costly as the best constrained
        // solution found cannot lead lower (constraints only raise a basin's value), so the
        // rest are not tried
        if best.as_ref().is_some_and(|b| f.objective >= b.0.value) {
            break;
        }
        tried += 1;
        let sol = touch_loop::<G, N, M>(sg, setup, limits, bound, &f.rep.z);
        starts.push(ConstrainedStart {
            unconstrained_value: f.objective * scale,
            value: sol.as_ref().map(|s| s.value * scale),
            touches: sol.as_ref().map_or(0, |s| s.touches.len()),
        });
        if let Some(sol) = sol {
            if best.as_ref().is_none_or(|b| sol.value < b.0.value) {
                best = Some((sol, f.objective));
            }
        }
    }
    let Some((sol, from)) = best else {
        // nothing to report as a solution, but the question was asked: say why not
        return (tried > 0).then(|| {
            ConstrainedOptimum::failed(
                FailureReason::ConstraintViolation {
                    what: format!(
                        "the touch loop converged from none of the {tried} unconstrained optima"
                    ),
                },
                tried,
                starts,
            )
        });
    };
    // the reported solution is the best one found; it is the best there is only if the loop
    // converged from every start that could lead lower (every cheaper unconstrained optimum)
    let every_cheaper_start_solved = starts
        .iter()
        .all(|s| s.value.is_some() || s.unconstrained_value >= sol.value * scale);
    // the check on the recomputed shot: residual (default or fine integration), the path
    // inside the limits at CHECK_SAMPLES samples, multipliers non-negative
    let systems = setup.systems(sg).map(|s| SplineSystem {
        control_bound: bound,
        ..s
    });
    let pair = [
        TouchSystem {
            single: &systems[0],
            touches: sol.touches.clone(),
        },
        TouchSystem {
            single: &systems[1],
            touches: sol.touches.clone(),
        },
    ];
    let (ts, residual) = verifying(&pair, &sol.z, setup.opts.residual_tol);
    let per_piece = CHECK_SAMPLES / (sol.touches.len() + 1);
    let excess = worst_violation(ts, &sol.z, limits, per_piece).map_or(f64::NAN, |w| w.0);
    let (t_dur, k) = (sol.z[1], sol.touches.len());
    let clamped: Vec<TorqueArc> = bound
        .filter(|_| torque)
        .map(|b| torque_arcs(ts, &sol.z, b, per_piece))
        .unwrap_or_default()
        .into_iter()
        .map(|a| TorqueArc {
            entry: a.entry * t_dur,
            exit: a.exit * t_dur,
            ..a
        })
        .collect();
    let times = &sol.z[2 * N + 2..2 * N + 2 + k];
    let mu = &sol.z[2 * N + 2 + k..];
    let touches: Vec<TouchPoint> = sol
        .touches
        .iter()
        .zip(times.iter().zip(mu))
        .map(|(t, (s, m))| TouchPoint {
            joint: t.joint,
            bound: if t.upper { "upper" } else { "lower" },
            limit: t.limit,
            time: s * t_dur,
            multiplier: 2.0 * m * scale,
        })
        .collect();
    let failure = match &residual {
        Err(r) => Some(r.clone()),
        Ok(n) if n.is_nan() || *n >= setup.opts.residual_tol => {
            Some(FailureReason::ResidualAboveTolerance {
                norm: *n,
                tol: setup.opts.residual_tol,
            })
        }
        Ok(_) if excess.is_nan() || excess > BOUND_SLACK => {
            Some(FailureReason::ConstraintViolation {
                what: format!("a joint angle is {excess:e} rad beyond its limit"),
            })
        }
        Ok(_) if mu.iter().any(|m| m.is_nan() || *m < 0.0) => {
            Some(FailureReason::ConstraintViolation {
                what: "a touch point's multiplier is negative".into(),
            })
        }
        Ok(_) => None,
    };
    let cost = sol.value - setup.c * t_dur;
    let samples = setup.opts.samples.max(2);
    let taus: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples - 1) as f64)
        .collect();
    let states = ts.sample_at(&sol.z, &taus).unwrap_or_default();
    let (trajectory, _) = describe(sg, setup, lambda, t_dur, &states, bound);
    Some(ConstrainedOptimum {
        status: match failure {
            None => Status::Converged,
            Some(reason) => Status::NotConverged { reason },
        },
        value: sol.value * scale,
        cost: cost * scale,
        t_f: sol.z[0].rem_euclid(setup.to.period),
        duration: t_dur,
        touches,
        residual_norm: residual.unwrap_or(f64::NAN),
        max_limit_excess: excess,
        samples_checked: CHECK_SAMPLES,
        torque_limit: bound.filter(|_| torque).map(|b| b * lambda),
        acceleration_norm_limit: bound.filter(|_| !torque).map(|b| b * lambda.sqrt()),
        acceleration_arcs: match bound {
            Some(b) if !torque => norm_arcs(ts, &sol.z, b, per_piece)
                .into_iter()
                .map(|[e, x]| [e * t_dur, x * t_dur])
                .collect(),
            _ => Vec::new(),
        },
        torque_arcs: clamped,
        max_torque: crate::shoot::newton::max_abs(trajectory.torque.iter().flatten().copied()),
        unconstrained_value: from * scale,
        optima_tried: tried,
        every_cheaper_start_solved,
        starts,
        trajectory,
    })
}

impl ConstrainedOptimum {
    /// A constrained problem that produced no solution: `reason`, NaN values, the starts tried.
    fn failed(reason: FailureReason, tried: usize, starts: Vec<ConstrainedStart>) -> Self {
        ConstrainedOptimum {
            status: Status::NotConverged { reason },
            value: f64::NAN,
            cost: f64::NAN,
            t_f: f64::NAN,
            duration: f64::NAN,
            touches: Vec::new(),
            residual_norm: f64::NAN,
            max_limit_excess: f64::NAN,
            samples_checked: 0,
            unconstrained_value: f64::NAN,
            optima_tried: tried,
            every_cheaper_start_solved: false,
            starts,
            torque_limit: None,
            acceleration_norm_limit: None,
            acceleration_arcs: Vec::new(),
            torque_arcs: Vec::new(),
            max_torque: f64::NAN,
            trajectory: Trajectory::default(),
        }
    }
}
