//! The spline problem (acceleration- and torque-optimal transitions) as set up for one
//! transition: the scaled problem, its time penalty and row weights, the square system at each
//! stage's tolerances, Hermite starts, the budget of the fallbacks, and the one shot of the
//! square system every strategy uses ([`SplineSetup::run_with`]: loose, then full, then fine
//! where the full polish stalls).

use crate::gait::Gait;
use crate::geometry::{Geometry, Level};
use crate::problem::wrap::Scaled;
use crate::ritz::ConstantCometric;
use crate::shoot::guess::hermite_costates;
use crate::shoot::inexact::InexactJacobian;
use crate::shoot::newton::{self, DimensionMismatch, Method, NewtonOptions, NewtonReport, Outcome};
use crate::shoot::systems::{SplineKind, SplineSystem};
use crate::shoot::System;
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::options::TransitionOptions;
use crate::transition::report::TransitionError;
use crate::transition::setup::{mean_cost_rate, metric_scale, search_box, MAX_DURATION_PERIODS};
use crate::transition::tolerances::{Stage, LOOSE_RESIDUAL};
use core::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

/// How often a start's duration is shrunk until its shot can be integrated.
const START_SHRINKS: usize = 6;
/// Iterations of the loose phase (per method).
const LOOSE_ITERATIONS: usize = 40;
/// Iterations allowed to polish a loose solution.
const POLISH_ITERATIONS: usize = 12;

/// Everything shared by the spline strategies.
pub(crate) struct SplineSetup<'a, const N: usize> {
    pub(crate) kind: SplineKind,
    pub(crate) x0: [f64; N],
    pub(crate) v0: [f64; N],
    pub(crate) to: &'a Gait<N>,
    pub(crate) c: f64,
    pub(crate) opts: &'a TransitionOptions,
    pub(crate) nopts: NewtonOptions,
    pub(crate) w_v: f64,
    pub(crate) w_h: f64,
    pub(crate) x_box: [[f64; 2]; N],
    /// Right-hand-side evaluations so far (atomic: the polish may run two candidates at once).
    pub(crate) evals: AtomicUsize,
    /// `(evals, budget)`: no shot is started once [`Self::evals`] reaches `evals` (set when
    /// the fallback searches begin, with the budget they were given).
    pub(crate) limit: OnceLock<(usize, usize)>,
    /// The effort cost's actuator cometric when it is the same at the start and at three
    /// phases of the target gait (every spec's is constant): the direct problems then evaluate
    /// the (scaled) geometry to `Level::Christoffel` only ([`ConstantCometric`]). `None` for the
    /// cubic, or a cometric that varies.
    pub(crate) cometric: Option<ConstantCometric<N>>,
}

impl<const N: usize> SplineSetup<'_, N> {
    /// Right-hand-side evaluations so far.
    pub(crate) fn rhs_evals(&self) -> usize {
        self.evals.load(Ordering::Relaxed)
    }

    /// Count `n` more right-hand-side evaluations.
    pub(crate) fn add_evals(&self, n: usize) {
        self.evals.fetch_add(n, Ordering::Relaxed);
    }

    /// The budget of [`Self::limit`] once it is spent; `None` while it is not (or there is
    /// none).
    pub(crate) fn spent(&self) -> Option<usize> {
        let &(at, budget) = self.limit.get()?;
        (self.rhs_evals() >= at).then_some(budget)
    }

    /// The report of a shot from `z0` that is not started because the budget in
    /// [`Self::limit`] is spent; `None` while it is not.
    pub(crate) fn over_budget(&self, z0: &[f64]) -> Option<NewtonReport> {
        let budget = self.spent()?;
        Some(NewtonReport {
            z: z0.to_vec(),
            residual: Vec::new(),
            norm: f64::INFINITY,
            iterations: 0,
            outcome: Outcome::BudgetExhausted { budget },
        })
    }

    pub(crate) fn system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        SplineSystem {
            geom,
            control_bound: None,
            kind: self.kind,
            flags: self.opts.flags,
            x0: self.x0,
            v0: self.v0,
            target: self.to,
            c,
            fixed_duration: fixed,
            fixed_phase: None,
            tol: self.opts.ode,
            x_box: self.x_box,
            w_x: 1.0,
            w_v: self.w_v,
            w_h: self.w_h * if c > 0.0 { self.c / c } else { 1.0 },
            t_max: MAX_DURATION_PERIODS * self.to.period,
            evals: Cell::new(0),
            last_cost: Cell::new(f64::NAN),
        }
    }

    /// Newton (then LM) on `geom` with penalty `c` from `z0`; also counts evaluations.
    pub(crate) fn run<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        c: f64,
        fixed: Option<f64>,
        z0: &[f64],
    ) -> Result<(NewtonReport, Method), DimensionMismatch> {
        self.run_with::<Gm, M>(geom, c, fixed, z0, true)
    }

    /// [`Self::run`], polishing only when `polish` (intermediate continuation steps need only
    /// the loose phase).
    pub(crate) fn run_with<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        c: f64,
        fixed: Option<f64>,
        z0: &[f64],
        polish: bool,
    ) -> Result<(NewtonReport, Method), DimensionMismatch> {
        if let Some(rep) = self.over_budget(z0) {
            return Ok((rep, Method::Newton));
        }
        // Phase 1: loose integration tolerance to a loose residual; phase 2: polish.
        let sys = self.system_at(Stage::Loose, geom, c, fixed);
        let loose = self.loose_options();
        let (first, method) = newton_then_lm::<_, M>(&sys, z0, &loose)?;
        self.add_evals(sys.rhs_evals());
        if !polish || first.outcome != Outcome::Converged || loose.tol <= self.nopts.tol {
            return Ok((first, method));
        }
        let rows = self.system(geom, c, fixed);
        let deriv = self.system_at(Stage::Loose, geom, c, fixed);
        // the rows at the options' tolerances, the Jacobian at the loose phase's (docs/solver.md
        // §2, "The Jacobian's integration")
        let Some(sys) = InexactJacobian::new(&rows, &deriv) else {
            return Err(DimensionMismatch {
                m: M,
                unknowns: rows.dim(),
            });
        };
        let polish = self.polish_options();
        let (mut rep, mut m2) = newton_then_lm::<_, M>(&sys, &first.z, &polish)?;
        self.add_evals(sys.rhs_evals());
        if rep.outcome != Outcome::Converged {
            // Stalled near a solution the loose phase found: the integration error at the
            // arc's end may exceed the residual tolerance (`Stage::Fine`). Once more at
            // tighter tolerances, from the better of the two.
            let fine = self.fine_system(geom, c, fixed);
            let start = if rep.norm < first.norm {
                &rep.z
            } else {
                &first.z
            };
            // Newton only: where the fine integration's Newton does not converge either, the
            // residual's floor is the single shot's own (round-off in the initial costates
            // times their amplification over a long arc), and Levenberg–Marquardt on the
            // costliest integration did not get below it (measured: a six-link perfect-fluid
            // acceleration candidate of duration 1.06 from t₀ = P/3 stalled at 1.6·10⁻⁸ on
            // both integrations; LM on the fine one spent 1.1 million of the transition's
            // 1.8 million right-hand sides)
            let mut o = polish.clone();
            o.method = Method::Newton;
            let mut again = newton::solve::<_, M>(&fine, start, &o)?;
            let m3 = Method::Newton;
            self.add_evals(fine.rhs_evals());
            again.iterations += rep.iterations;
            (rep, m2) = (again, m3);
        }
        rep.iterations += first.iterations;
        Ok((rep, if m2 == Method::Newton { method } else { m2 }))
    }

    /// The Newton options of the loose first phase: the residual to [`LOOSE_RESIDUAL`], at most
    /// `LOOSE_ITERATIONS` iterations.
    pub(crate) fn loose_options(&self) -> NewtonOptions {
        let mut o = self.nopts.clone();
        o.tol = self.nopts.tol.max(LOOSE_RESIDUAL);
        o.max_iterations = o.max_iterations.min(LOOSE_ITERATIONS);
        o
    }

    /// The Newton options of the polish from a loose solution: the options' residual, at most
    /// `POLISH_ITERATIONS` iterations.
    pub(crate) fn polish_options(&self) -> NewtonOptions {
        let mut o = self.nopts.clone();
        o.max_iterations = POLISH_ITERATIONS;
        o
    }

    /// [`Self::system`] at the integration tolerances of `stage` (the loose first phase's
    /// abandons run-away shots after a few thousand steps).
    fn system_at<'g, Gm: Geometry<N>>(
        &'g self,
        stage: Stage,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        SplineSystem {
            tol: stage.integration(&self.opts.ode),
            ..self.system(geom, c, fixed)
        }
    }

    /// [`Self::system`] at the loose first phase's integration tolerances ([`Stage::Loose`]).
    pub(crate) fn loose_system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        self.system_at(Stage::Loose, geom, c, fixed)
    }

    /// [`Self::system`] at the tighter integration tolerances of a polish that stalled at the
    /// options' own ([`Stage::Fine`]).
    pub(crate) fn fine_system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        self.system_at(Stage::Fine, geom, c, fixed)
    }

    /// The spline system of the set-up's own penalty and duration at the options' integration
    /// tolerances, and the same at the tighter ones ([`Self::fine_system`]).
    pub(crate) fn systems<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
    ) -> [SplineSystem<'g, Gm, N>; 2] {
        let (c, fixed) = (self.c, self.opts.fixed_duration);
        [
            self.system(geom, c, fixed),
            self.fine_system(geom, c, fixed),
        ]
    }

    /// `J + cT` at a converged `z` on the true (scaled) geometry.
    pub(crate) fn objective<Gm: Geometry<N>>(&self, geom: &Gm, z: &[f64]) -> Option<f64> {
        let sys = self.system(geom, self.c, self.opts.fixed_duration);
        let out = sys.end_report(z).ok().map(|e| e.cost + self.c * z[1]);
        self.add_evals(sys.rhs_evals());
        out
    }

    /// The Hermite start at `(tf, t)`, with T shrunk (×0.7, up to 6 times) until the shot from
    /// it can be integrated: long shots of the costate equations are unstable.
    pub(crate) fn shootable_start<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        tf: f64,
        t: f64,
    ) -> Option<Vec<f64>> {
        if self.spent().is_some() {
            return None;
        }
        let sys = self.system_at(Stage::Loose, geom, self.c, self.opts.fixed_duration);
        let mut r = vec![0.0; 2 * N + 2];
        let mut t = t;
        let mut out = None;
        for _ in 0..=START_SHRINKS {
            let z = self.hermite_z::<_, M>(geom, tf, t)?;
            let ok = sys.residual(&z, &mut r).is_ok();
            out = Some(z);
            if ok || self.opts.fixed_duration.is_some() {
                break;
            }
            t *= 0.7;
        }
        self.add_evals(sys.rhs_evals());
        out
    }

    pub(crate) fn hermite_z<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        tf: f64,
        t: f64,
    ) -> Option<Vec<f64>> {
        let (p, q) =
            hermite_costates::<_, N, M>(geom, self.kind, &self.x0, &self.v0, self.to, tf, t)
                .ok()?;
        let mut z = vec![tf, t];
        z.extend_from_slice(&p);
        z.extend_from_slice(&q);
        Some(z)
    }
}

/// The shared set-up of the spline solvers: scaled geometry, time penalty, weights.
#[allow(clippy::type_complexity)]
pub(crate) fn spline_setup<'a, G: Geometry<N>, const N: usize>(
    geom: &'a G,
    kind: SplineKind,
    from: &Gait<N>,
    t0: f64,
    to: &'a Gait<N>,
    opts: &'a TransitionOptions,
) -> Result<(SplineSetup<'a, N>, Scaled<'a, G>, f64, f64), TransitionError> {
    let x0 = from.eval(t0, 0);
    let v0 = from.eval(t0, 1);
    let lambda = metric_scale(geom, &x0, opts)?;
    let sg = Scaled {
        inner: geom,
        lambda,
    };
    let p = opts.cost.scale_power();
    let c_phys = match opts.time_penalty {
        Some(c) => c,
        None => {
            let c = mean_cost_rate(geom, to, opts.cost)
                .map_err(|e| TransitionError::Geometry(e.to_string()))?;
            if !(c.is_finite() && c > 0.0) {
                return Err(TransitionError::TimePenalty(c));
            }
            c
        }
    };
    let c = c_phys / lambda.powf(p);
    let mut nopts = NewtonOptions::new(Method::Newton);
    nopts.tol = opts.residual_tol;
    nopts.max_iterations = opts.max_iterations;
    nopts.max_step = vec![to.period / 8.0];
    nopts.positive = vec![1];
    // g h* g is invariant under the scaling (g / λ, h* λ²); checked where the direct
    // problems will be: the start and the target gait
    let cometric = match kind {
        SplineKind::Effort => {
            let p = to.period;
            let shapes = [
                x0,
                to.eval(0.0, 0),
                to.eval(p / 3.0, 0),
                to.eval(2.0 * p / 3.0, 0),
            ];
            ConstantCometric::of(&sg, &shapes)
        }
        SplineKind::Cubic => None,
    };
    let setup = SplineSetup {
        kind,
        x0,
        v0,
        to,
        c,
        opts,
        nopts,
        w_v: 1.0 / to.omega(),
        w_h: if c > 0.0 { 1.0 / c } else { 1.0 },
        x_box: search_box(from, to),
        evals: AtomicUsize::new(0),
        limit: OnceLock::new(),
        cometric,
    };
    Ok((setup, sg, c_phys, lambda))
}

/// The spline problem of a spline cost (an error for [`CostKind::Path`](crate::transition::CostKind::Path)).
pub(crate) fn spline_kind(opts: &TransitionOptions) -> Result<SplineKind, TransitionError> {
    opts.cost
        .spline()
        .ok_or(TransitionError::FormulationUnsupported {
            cost: opts.cost,
            formulation: opts.formulation,
        })
}

impl<const N: usize> SplineSetup<'_, N> {
    /// The geometry level the cost's equations need.
    pub(crate) fn kind_level(&self) -> Level {
        match self.kind {
            SplineKind::Cubic => Level::Curvature,
            SplineKind::Effort => Level::Effort,
        }
    }
}
