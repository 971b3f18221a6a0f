//! The multiple shot of a polishing candidate that carries interior states: on
//! [`segments_for`] segments, refined to twice as many where Newton does not solve it, up to the
//! finest partition its states are on (docs/solver.md §2, "Refinement"). On each partition the
//! fixed-end problem at the candidate's `(t_f, T)` is solved first, and the free-boundary
//! problem from its solution (docs/solver.md §2, "The fixed-end problem first").

use crate::geometry::Geometry;
use crate::shoot::inexact::InexactJacobian;
use crate::shoot::multiple::MultipleShooting;
use crate::shoot::newton::{self, DimensionMismatch, Method, NewtonReport, Outcome};
use crate::shoot::System;
use crate::transition::candidate::{segments_for, Candidate};
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::report::TransitionError;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::tolerances::{Stage, LOOSE_RESIDUAL};

/// Newton iterations at most of a multiple shot. From the direct solutions of the demo's
/// spline cases the converging ones take 2–8 (12 for one five-link candidate); one that has
/// not converged by then stagnates (a five-link candidate spent 36 iterations and 0.7 million
/// right-hand sides failing).
const MULTIPLE_ITERATIONS: usize = 15;

/// Newton iterations at most of a multiple shot on a partition that can still be refined: a
/// start that has not converged by then is refined rather than iterated further.
const COARSE_ITERATIONS: usize = 6;

/// A multiple shot whose residual has not halved over this many Newton iterations stops
/// (`NewtonOptions::stall_window`). A start in the basin of a solution converges faster: on
/// the six-link perfect-fluid torque transition from t₀ = P/4 the converging shot's residual
/// went 6.4, 1.1, 0.35, 0.29, 0.063 …, while the three that failed sat at 1.16, 1.16, 1.16 … and
/// 0.32, 0.32, 0.30 … for their remaining 10 iterations and a Levenberg–Marquardt restart
/// (1.73 M right-hand sides for the transition; 1.17 M with the test). A window of 3 cut one
/// three-link acceleration-optimal candidate that converged slowly to a local optimum 16 %
/// above the best (the atlas case t₀ = 0.8425, c = 1); at 4 the whole atlas lists the same
/// optima as without the test.
const STALL_WINDOW: usize = 4;

/// The residual above which a multiple shot's rows are integrated at the node tolerances
/// (rtol 1e-6) rather than the loose ones (1e-8): a hundred times their noise
/// (`NODE_RESIDUAL`), so that Newton there never stalls on it.
const COARSE_ROWS_RESIDUAL: f64 = 1e-3;

/// Which problem a multiple shot solves.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ends {
    /// `t_f` and `T` fixed at the start point's: the fixed-end problem that the candidate's
    /// direct solution approximates (its transversality rows replaced by `t_f − t_f,0` and
    /// `(T − T₀)/T₀`).
    Fixed,
    /// The free-boundary problem (`T` fixed only where the options fix it).
    Free,
}

/// Solve a multiple shot on `segments` segments from the unknowns `z0` at the loose tolerances
/// (its report; the leading `2N + 2` unknowns of a converged `z` are the single shot's).
///
/// Its rows are integrated at the node tolerances (`Stage::Node`, rtol 1e-6) until the residual
/// is below [`COARSE_ROWS_RESIDUAL`], then at the loose ones (1e-8) to the loose residual; the
/// Jacobian always at the node tolerances ([`InexactJacobian`]; docs/solver.md §2, "The
/// Jacobian's integration"): the six-link demo's multiple shots took the same Newton iterations
/// with the exact Jacobian, for 9 % less CPU.
fn multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    z0: &[f64],
    segments: usize,
    last: bool,
    ends: Ends,
) -> Result<NewtonReport, TransitionError> {
    if let Some(rep) = setup.over_budget(&z0[..2 * N + 2]) {
        return Ok(rep);
    }
    let at = |stage: Stage| {
        let mut sys = setup.system(sg, setup.c, setup.opts.fixed_duration);
        if ends == Ends::Fixed {
            sys.fixed_phase = Some(z0[0]);
            sys.fixed_duration = Some(z0[1]);
        }
        sys.tol = stage.integration(&setup.opts.ode);
        sys
    };
    let (node, sys) = (at(Stage::Node), at(Stage::Loose));
    let w = sys.w_v;
    // x, v, p, q scale like amplitude × ω⁰…³ with ω ~ 1 / w_v
    let weights = [sys.w_x, w, w * w, w * w * w];
    let (ms_node, ms) = (
        MultipleShooting::new(&node, segments, weights),
        MultipleShooting::new(&sys, segments, weights),
    );
    let Some(shot) = InexactJacobian::new(&ms, &ms_node) else {
        return Err(DimensionMismatch {
            m: M,
            unknowns: ms.dim(),
        }
        .into());
    };
    let shot = shot.with_coarse_rows(COARSE_ROWS_RESIDUAL);
    let mut o = setup.nopts.clone();
    o.tol = setup.nopts.tol.max(LOOSE_RESIDUAL);
    o.stall_window = Some(STALL_WINDOW);
    o.max_iterations = o.max_iterations.min(if last {
        MULTIPLE_ITERATIONS
    } else {
        COARSE_ITERATIONS
    });
    // Levenberg–Marquardt after a failed Newton only for the free problem on the finest
    // partition: a coarser one that Newton cannot solve is refined instead
    let rep = if last && ends == Ends::Free {
        newton_then_lm::<_, M>(&shot, z0, &o)?.0
    } else {
        o.method = Method::Newton;
        // a fixed-end shot whose first step must be damped is refined instead
        o.full_first_step = ends == Ends::Fixed && !last;
        newton::solve::<_, M>(&shot, z0, &o)?
    };
    setup.add_evals(shot.rhs_evals());
    Ok(rep)
}

/// The multiple shot on `segments` segments from `z0`: the fixed-end problem at `z0`'s
/// `(t_f, T)`, then the free-boundary problem from its solution (the fixed-end report where
/// that failed). Newton iterations of a fixed-end shot that converged are added to `iterations`.
fn fixed_then_free<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    z0: &[f64],
    segments: usize,
    last: bool,
    iterations: &mut usize,
) -> Result<NewtonReport, TransitionError> {
    let fixed = multiple_shot::<G, N, M>(sg, setup, z0, segments, last, Ends::Fixed)?;
    if fixed.outcome != Outcome::Converged {
        return Ok(fixed);
    }
    *iterations += fixed.iterations;
    multiple_shot::<G, N, M>(sg, setup, &fixed.z, segments, last, Ends::Free)
}

/// What a candidate's multiple shots found: the leading `2N + 2` unknowns of the first that
/// converged, and the duration of one segment of the last partition tried.
pub(crate) struct Ladder {
    /// The single shot's start: the converged multiple shot's leading unknowns, or the
    /// candidate's own where no multiple shot could even be evaluated; `None` when every one
    /// iterated and failed.
    pub(crate) start: Option<Vec<f64>>,
    /// The duration of one segment of the last partition tried (`T / segments`); `None` when
    /// none was evaluated.
    pub(crate) segment: Option<f64>,
}

/// The candidate's multiple shot on [`segments_for`] segments, and where that fails on twice
/// as many, up to the finest partition its interior states are on. With `longest = Some(ℓ)`
/// (segments of duration ℓ were needed by an earlier candidate of the same transition, or failed
/// even there), partitions with longer segments are skipped. The leading `2N + 2` unknowns of
/// the first that converges start the single shot (their iterations are added to `iterations`
/// when they fail).
///
/// On each partition the fixed-end problem at the candidate's `(t_f, T)` is solved first
/// ([`fixed_then_free`]): the direct solution approximates that problem, not the free one,
/// whose transversality rows it can violate by far (on the six-link perfect-fluid torque
/// transition from t₀ = P/4 the first two candidates' end rows started at 25, their free shots
/// on 20 segments made no progress, and the fixed-end shot from the same states converged in 9
/// iterations; the free shot from its solution then converged in 4, to an optimum 0.7 % below
/// the one found before).
///
/// A longer segment amplifies the error of the direct solution's costates more: on the
/// six-link perfect-fluid swimmer at a fixed duration of 0.15 P, the two-segment shot from the
/// direct solution stalls with continuity residuals of 10²–10³, the four-segment one converges
/// in 4 iterations; on the five-link one's torque transition at t₀ = P / 6 the five-segment
/// shot stalls at residual 3, the ten-segment one converges in 6. Where none could even be
/// evaluated at its start (a segment left the search box), the single shot from the direct
/// costates is tried instead, as before refinement.
pub(crate) fn refined_multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    states: &[[[f64; N]; 4]],
    longest: Option<f64>,
    iterations: &mut usize,
) -> Result<Ladder, TransitionError> {
    let finest = states.len() + 1;
    let t = cand.z[1];
    let mut first = segments_for(t, setup.to.period).min(finest);
    if let Some(l) = longest {
        // the coarsest doubling whose segments are no longer than ℓ (or the finest)
        while 2 * first <= finest
            && finest % (2 * first) == 0
            && t / first as f64 > l * (1.0 + 1e-9)
        {
            first *= 2;
        }
    }
    // the first partition and its doublings; each divides the finest (see `finest_segments`)
    let partitions = core::iter::successors(Some(first), |&s| (2 * s <= finest).then_some(2 * s))
        .take_while(|&s| finest % s == 0);
    let mut evaluated = false;
    let mut segment = None;
    for segments in partitions {
        let stride = finest / segments;
        let interior: Vec<[[f64; N]; 4]> = (1..segments).map(|s| states[s * stride - 1]).collect();
        let z0 = MultipleShooting::<G, N>::unknowns(&cand.z, &interior);
        let last = 2 * segments > finest;
        let rep = fixed_then_free::<G, N, M>(sg, setup, &z0, segments, last, iterations)?;
        match rep.outcome {
            Outcome::Converged => {
                return Ok(Ladder {
                    start: Some(rep.z[..2 * N + 2].to_vec()),
                    segment: Some(t / segments as f64),
                })
            }
            Outcome::BudgetExhausted { .. } => {
                return Ok(Ladder {
                    start: None,
                    segment,
                })
            }
            Outcome::Eval(_) if rep.iterations == 0 => {}
            _ => {
                evaluated = true;
                segment = Some(t / segments as f64);
            }
        }
        *iterations += rep.iterations;
    }
    // one that iterated and failed: the multiple shot is the better conditioned problem, so a
    // single shot from the same data fails too (the three-link demo's one such candidate took
    // 24 more iterations to say so)
    Ok(Ladder {
        start: (!evaluated).then(|| cand.z.clone()),
        segment,
    })
}

/// Interior states stored flat (`4N` per state) back as `[x, v, p, q]` blocks.
pub(crate) fn decode<const N: usize>(flat: &[f64]) -> Vec<[[f64; N]; 4]> {
    flat.chunks_exact(4 * N)
        .map(|c| core::array::from_fn(|b| core::array::from_fn(|k| c[b * N + k])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{fixed_then_free, multiple_shot, Ends};
    use crate::gait::Gait;
    use crate::shoot::multiple::MultipleShooting;
    use crate::shoot::newton::Outcome;
    use crate::shoot::systems::SplineKind;
    use crate::testgeom::FlatCartesian;
    use crate::transition::options::{CostKind, TransitionOptions};
    use crate::transition::setup::spline::spline_setup;

    fn circle(centre: [f64; 2], radius: f64) -> Gait<2> {
        Gait {
            name: "circle".into(),
            period: 1.0,
            offset: centre,
            cos: vec![[radius, 0.0]],
            sin: vec![[0.0, radius]],
        }
    }

    /// The fixed-end shot keeps the start's `(t_f, T)`, where the free problem's transversality
    /// rows are not zero; the free shot from its solution then moves them and converges.
    #[test]
    fn the_fixed_end_shot_keeps_tf_and_t_and_the_free_shot_from_it_converges() {
        let (from, to) = (circle([0.0, 0.0], 1.0), circle([0.3, 0.0], 0.7));
        let opts = TransitionOptions::new(CostKind::Acceleration);
        let geom = FlatCartesian::<2>;
        let (setup, sg, _, _) =
            spline_setup(&geom, SplineKind::Cubic, &from, 0.1, &to, &opts).expect("set-up");
        // a start off the optimum: (t_f, T) = (0.4, 0.5), zero costates, one interior state
        // on the straight line between the ends
        let (tf, t) = (0.4, 0.5);
        let (x0, x1) = (from.eval(0.1, 0), to.eval(tf, 0));
        let mid: [f64; 2] = core::array::from_fn(|k| 0.5 * (x0[k] + x1[k]));
        let z = [tf, t, 0.0, 0.0, 0.0, 0.0];
        let z0 = MultipleShooting::<FlatCartesian<2>, 2>::unknowns(
            &z,
            &[[mid, [0.0; 2], [0.0; 2], [0.0; 2]]],
        );
        let fixed =
            multiple_shot::<_, 2, 4>(&sg, &setup, &z0, 2, true, Ends::Fixed).expect("fixed");
        assert_eq!(fixed.outcome, Outcome::Converged, "{fixed:?}");
        assert!(
            (fixed.z[0] - tf).abs() < 1e-12 && (fixed.z[1] - t).abs() < 1e-12,
            "{:?}",
            &fixed.z[..2]
        );
        let mut iterations = 0;
        let free =
            fixed_then_free::<_, 2, 4>(&sg, &setup, &z0, 2, true, &mut iterations).expect("free");
        assert_eq!(free.outcome, Outcome::Converged, "{free:?}");
        assert_eq!(iterations, fixed.iterations);
        let moved = (free.z[0] - tf).abs().max((free.z[1] - t).abs());
        assert!(
            moved > 1e-3,
            "the free shot did not move (t_f, T): {:?}",
            &free.z[..2]
        );
    }
}
