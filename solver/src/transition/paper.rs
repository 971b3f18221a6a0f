//! The paper's penalty formulation ([`Formulation::Paper`](crate::transition::Formulation)):
//! minimize `‖x(T) − φ_d(t_f)‖ + ‖v(T) − φ̇_d(t_f)‖ + J` over `(t_f, T, p₀, q₀)` within bounds,
//! started the way the paper would — from the best-ranked cubic-Hermite guess — and reported as reached:
//! its boundary error, its cost and where T went. The objective has no term that holds T back,
//! so T drifts toward its upper bound (J falls as T grows); this is the ill-posedness that the
//! well-posed default (`J + c T` with transversality conditions) removes.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::shoot::guess::ranked_starts;
use crate::shoot::newton::{Method, NewtonReport, Outcome};
use crate::shoot::paper::{minimize, PaperOptions, PaperStop};
use crate::shoot::System;
use crate::transition::attempts::Attempts;
use crate::transition::finish::rule::Rule;
use crate::transition::finish::spline::finish_spline;
use crate::transition::options::TransitionOptions;
use crate::transition::report::{
    FailureReason, SolveMethod, Strategy, Transition, TransitionError,
};
use crate::transition::setup::spline::{spline_kind, spline_setup};
use crate::transition::setup::MAX_DURATION_PERIODS;
use crate::transition::status::failure_of_eval;

/// BFGS iterations of the paper formulation.
const PAPER_ITERATIONS: usize = 200;

/// The transition by the paper's formulation, from the best-ranked Hermite guess, through the
/// splines' finish under [`Rule::Paper`] (its boundary error judged against
/// `finish::rule::PAPER_BOUNDARY_TOL`).
pub(crate) fn solve_paper<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let kind = spline_kind(opts)?;
    let (setup, sg, c_phys, lambda) = spline_setup(geom, kind, from, t0, to, opts)?;
    let sys = setup.system(&sg, setup.c, opts.fixed_duration);
    let scale = lambda.powf(opts.cost.scale_power());
    let mut lower = vec![f64::NEG_INFINITY; 2 * N + 2];
    let mut upper = vec![f64::INFINITY; 2 * N + 2];
    let (lo, hi) = match opts.fixed_duration {
        Some(t) => (t, t),
        None => (0.02 * to.period, MAX_DURATION_PERIODS * to.period),
    };
    lower[1] = lo;
    upper[1] = hi;
    let popts = PaperOptions {
        max_iterations: PAPER_ITERATIONS,
        f_tol: 1e-13,
        lower,
        upper,
    };
    // The paper's own initial guess: the best-ranked Hermite curve over the same free data.
    let starts = ranked_starts(
        &sg,
        kind,
        &setup.x0,
        &setup.v0,
        to,
        setup.c,
        opts.fixed_duration,
        opts.tf_starts,
        16,
        (0.05 * to.period, 3.0 * to.period),
    );
    let mut att = Attempts::new(to.period);
    let z0 = starts
        .first()
        .and_then(|st| setup.shootable_start::<_, M>(&sg, st.tf, st.t));
    let stop_reason;
    match z0 {
        None => stop_reason = Some(FailureReason::NonFinite),
        Some(z0) => {
            att.tried = 1;
            match minimize::<_, N, M>(&sys, scale, &z0, &popts) {
                Ok(rep) => {
                    stop_reason = match rep.stop {
                        PaperStop::SmallDecrease => None,
                        PaperStop::LineSearchFailed => Some(FailureReason::MinimizerStopped {
                            why: "no step along the BFGS direction decreased the objective".into(),
                        }),
                        PaperStop::IterationLimit => Some(FailureReason::MinimizerStopped {
                            why: format!("BFGS reached its limit of {PAPER_ITERATIONS} iterations"),
                        }),
                    };
                    let objective = rep.objective;
                    let n = NewtonReport {
                        z: rep.z,
                        residual: Vec::new(),
                        norm: f64::NAN,
                        iterations: rep.iterations,
                        outcome: Outcome::Converged,
                    };
                    let method = SolveMethod {
                        strategy: Strategy::PaperPenalty,
                        iteration: Method::Bfgs,
                        start: 0,
                    };
                    att.record(n, Some(objective), method);
                }
                Err(e) => stop_reason = Some(failure_of_eval(&e)),
            }
        }
    }
    let paper_objective = att.optima.first().map_or(f64::NAN, |f| f.objective);
    setup.add_evals(sys.rhs_evals());
    // The status by the one rule, the paper's test in place of the square system's residual
    // (the paper has no transversality rows): the minimizer's stop, the boundary error, the
    // duration and phase in range, and the enforced limits and `within_limits` as for every
    // other path.
    let rule = Rule::Paper { stop: stop_reason };
    let mut tr = finish_spline(geom, &sg, &setup, t0, att, c_phys, lambda, None, &rule)?;
    tr.objective = paper_objective;
    Ok(tr)
}
