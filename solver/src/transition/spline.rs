//! Acceleration- and torque-optimal transitions: the set-up shared by every spline strategy and
//! the default search over it (the post-processing into a [`Transition`] is `spline_finish.rs`).

use super::fine::fine_tolerances;
use super::polish::polish_candidates;
use super::spline_finish::finish_spline;
use super::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------------
// Splines

/// Everything shared by the spline strategies.
pub(super) struct SplineSetup<'a, const N: usize> {
    pub(super) kind: SplineKind,
    pub(super) x0: [f64; N],
    pub(super) v0: [f64; N],
    pub(super) to: &'a Gait<N>,
    pub(super) c: f64,
    pub(super) opts: &'a TransitionOptions,
    pub(super) nopts: NewtonOptions,
    pub(super) w_v: f64,
    pub(super) w_h: f64,
    pub(super) x_box: [[f64; 2]; N],
    /// Right-hand-side evaluations so far (atomic: the polish may run two candidates at once).
    pub(super) evals: AtomicUsize,
    /// `(evals, budget)`: no shot is started once [`Self::evals`] reaches `evals` (set when
    /// the fallback searches begin, with the budget they were given).
    pub(super) limit: OnceLock<(usize, usize)>,
}

impl<const N: usize> SplineSetup<'_, N> {
    /// Right-hand-side evaluations so far.
    pub(super) fn rhs_evals(&self) -> usize {
        self.evals.load(Ordering::Relaxed)
    }

    /// Count `n` more right-hand-side evaluations.
    pub(super) fn add_evals(&self, n: usize) {
        self.evals.fetch_add(n, Ordering::Relaxed);
    }

    /// The budget of [`Self::limit`] once it is spent; `None` while it is not (or there is
    /// none).
    pub(super) fn spent(&self) -> Option<usize> {
        let &(at, budget) = self.limit.get()?;
        (self.rhs_evals() >= at).then_some(budget)
    }

    /// The report of a shot from `z0` that is not started because the budget in
    /// [`Self::limit`] is spent; `None` while it is not.
    pub(super) fn over_budget(&self, z0: &[f64]) -> Option<NewtonReport> {
        let budget = self.spent()?;
        Some(NewtonReport {
            z: z0.to_vec(),
            residual: Vec::new(),
            norm: f64::INFINITY,
            iterations: 0,
            outcome: Outcome::BudgetExhausted { budget },
        })
    }

    pub(super) fn system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        SplineSystem {
            geom,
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
    pub(super) fn run<Gm: Geometry<N>, const M: usize>(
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
    pub(super) fn run_with<Gm: Geometry<N>, const M: usize>(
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
        let mut sys = self.system(geom, c, fixed);
        sys.tol = loose_tolerances(&self.opts.ode);
        let mut loose = self.nopts.clone();
        loose.tol = self.nopts.tol.max(LOOSE_RESIDUAL);
        loose.max_iterations = loose.max_iterations.min(LOOSE_ITERATIONS);
        let (first, method) = newton_then_lm::<_, M>(&sys, z0, &loose)?;
        self.add_evals(sys.rhs_evals());
        if !polish || first.outcome != Outcome::Converged || loose.tol <= self.nopts.tol {
            return Ok((first, method));
        }
        let sys = self.system(geom, c, fixed);
        let mut polish = self.nopts.clone();
        polish.max_iterations = POLISH_ITERATIONS;
        let (mut rep, mut m2) = newton_then_lm::<_, M>(&sys, &first.z, &polish)?;
        self.add_evals(sys.rhs_evals());
        if rep.outcome != Outcome::Converged {
            // Stalled near a solution the loose phase found: the integration error at the
            // arc's end may exceed the residual tolerance (`fine_tolerances`). Once more at
            // tighter tolerances, from the better of the two.
            let fine = self.fine_system(geom, c, fixed);
            let start = if rep.norm < first.norm {
                &rep.z
            } else {
                &first.z
            };
            let (mut again, m3) = newton_then_lm::<_, M>(&fine, start, &polish)?;
            self.add_evals(fine.rhs_evals());
            again.iterations += rep.iterations;
            (rep, m2) = (again, m3);
        }
        rep.iterations += first.iterations;
        Ok((rep, if m2 == Method::Newton { method } else { m2 }))
    }

    /// [`Self::system`] at the tighter integration tolerances of a polish that stalled at the
    /// options' own ([`fine_tolerances`]).
    fn fine_system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        SplineSystem {
            tol: fine_tolerances(&self.opts.ode),
            ..self.system(geom, c, fixed)
        }
    }

    /// The spline system of the set-up's own penalty and duration at the options' integration
    /// tolerances, and the same at the tighter ones ([`Self::fine_system`]).
    pub(super) fn systems<'g, Gm: Geometry<N>>(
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
    pub(super) fn objective<Gm: Geometry<N>>(&self, geom: &Gm, z: &[f64]) -> Option<f64> {
        let sys = self.system(geom, self.c, self.opts.fixed_duration);
        let out = sys.end_report(z).ok().map(|e| e.cost + self.c * z[1]);
        self.add_evals(sys.rhs_evals());
        out
    }

    /// The Hermite start at `(tf, t)`, with T shrunk (×0.7, up to 6 times) until the shot from
    /// it can be integrated: long shots of the costate equations are unstable.
    pub(super) fn shootable_start<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        tf: f64,
        t: f64,
    ) -> Option<Vec<f64>> {
        if self.spent().is_some() {
            return None;
        }
        let mut sys = self.system(geom, self.c, self.opts.fixed_duration);
        sys.tol = loose_tolerances(&self.opts.ode);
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

    pub(super) fn hermite_z<Gm: Geometry<N>, const M: usize>(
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
pub(super) fn spline_setup<'a, G: Geometry<N>, const N: usize>(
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
    };
    Ok((setup, sg, c_phys, lambda))
}

/// The spline problem of a spline cost (an error for [`CostKind::Path`]).
pub(super) fn spline_kind(opts: &TransitionOptions) -> Result<SplineKind, TransitionError> {
    opts.cost
        .spline()
        .ok_or(TransitionError::FormulationUnsupported {
            cost: opts.cost,
            formulation: opts.formulation,
        })
}

pub(super) fn solve_spline<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let kind = spline_kind(opts)?;
    if M == 0 || M > 2 * N + 2 {
        return Err(DimensionMismatch {
            m: M,
            unknowns: 2 * N + 2,
        }
        .into());
    }
    let (setup, sg, c_phys, lambda) = spline_setup(geom, kind, from, t0, to, opts)?;
    let mut att = Attempts::new(to.period);
    let mut landscape = match &opts.search {
        Search::Ritz(ro) => {
            // the direct Jacobians seed the N shape lanes only
            let (mut land, candidates, geometry_evals) =
                ritz_grid::spline_ritz::<_, N, N>(&sg, &setup, ro)?;
            att.geometry_evals += geometry_evals;
            polish_candidates::<_, N, M>(
                &sg,
                &setup,
                &candidates,
                ro.polish,
                &mut att,
                ro.parallel,
            )?;
            if att.optima.is_empty() {
                // nothing polished: the shot landscape (then the multistart), within budget
                let budget = ro.fallback_rhs_budget;
                // set once: this is the only place, reached once per transition
                let _ = setup
                    .limit
                    .set((setup.rhs_evals().saturating_add(budget), budget));
                let lo = LandscapeOptions::default();
                let shot = shot_landscape::<_, N, M>(&sg, &setup, &lo, &mut att)?;
                land.rhs_evals += shot.rhs_evals;
                att.budget_spent = setup.spent();
            }
            Some(land)
        }
        Search::Landscape(lo) => {
            let mut land = shot_landscape::<_, N, M>(&sg, &setup, lo, &mut att)?;
            hop::<_, N, M>(&sg, &setup, lo, &mut att, &mut land)?;
            Some(land)
        }
        Search::Multistart => {
            continuation::multistart::<_, N, M>(&sg, &setup, &mut att)?;
            None
        }
    };
    let scale = lambda.powf(opts.cost.scale_power());
    for v in landscape
        .iter_mut()
        .flat_map(|l| l.value.iter_mut().flatten())
    {
        *v *= scale;
    }
    let mut tr = finish_spline(
        geom,
        &sg,
        &setup,
        t0,
        att,
        c_phys,
        lambda,
        landscape,
        &super::spline_finish::Rule::Square,
    )?;
    if let Some(res) = tr.landscape.as_mut().and_then(|l| l.resolution.as_mut()) {
        if tr.duration.is_finite() && tr.duration > 0.0 {
            res.chosen_spacing = Some(res.spacing_near(tr.duration));
        }
    }
    Ok(tr)
}

/// The shot landscape with its polish, and the multistart when nothing polishes.
fn shot_landscape<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    lo: &LandscapeOptions,
    att: &mut Attempts,
) -> Result<Landscape, TransitionError> {
    let (land, candidates) = spline_landscape::<_, N, M>(sg, setup, lo)?;
    polish_candidates::<_, N, M>(sg, setup, &candidates, lo.polish, att, false)?;
    if att.optima.is_empty() {
        continuation::multistart::<_, N, M>(sg, setup, att)?;
    }
    Ok(land)
}

/// Basin hopping from the best optimum found: sweep the row of its duration in t_f
/// ([`reach::row_minima`]), polish the row's minima that are lower, and repeat from a new
/// best optimum, at most [`HOPS`] times. Fixed-duration problems have no row to sweep.
fn hop<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    lo: &LandscapeOptions,
    att: &mut Attempts,
    land: &mut Landscape,
) -> Result<(), TransitionError> {
    if setup.opts.fixed_duration.is_some() {
        return Ok(());
    }
    let mut swept: Vec<(f64, f64)> = Vec::new();
    for _ in 0..HOPS {
        let Some(best) = att
            .optima
            .iter()
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
        else {
            return Ok(());
        };
        let z = best.rep.z.clone();
        let (tf, t) = (z[0], z[1]);
        if swept
            .iter()
            .any(|&(a, b)| (a - tf).abs() < 1e-9 && (b - t).abs() < 1e-9)
        {
            return Ok(());
        }
        swept.push((tf, t));
        let (cands, evals) = reach::row_minima::<_, N, M>(sg, setup, lo.tf_points, t, tf, &z)?;
        setup.add_evals(evals);
        land.rhs_evals += evals;
        if cands.is_empty() {
            return Ok(());
        }
        polish_candidates::<_, N, M>(sg, setup, &cands, lo.polish, att, false)?;
    }
    Ok(())
}

/// Basin hops at most ([`hop`]).
const HOPS: usize = 3;

/// Shoot `z` at the full tolerances and sample it at `samples` points.
pub(super) fn sampled<G: Geometry<N>, const N: usize>(
    sys: &SplineSystem<'_, G, N>,
    z: &[f64],
    samples: usize,
) -> Vec<(f64, cubic::State<f64, N>)> {
    let (_, t_dur, p0, q0) = SplineSystem::<G, N>::split(z);
    let mut states = Vec::new();
    let taus: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples - 1) as f64)
        .collect();
    if t_dur > 0.0 && t_dur.is_finite() {
        let _ = sys.shoot(t_dur, p0, q0, |st: &Step<'_, cubic::State<f64, N>>| {
            collect_samples(&taus, st, &mut states);
        });
    }
    states
}

/// The recomputed max-norm of the weighted residual of `sys` at `z`.
pub(super) fn recomputed_norm<Sys: System>(sys: &Sys, z: &[f64]) -> Result<f64, FailureReason> {
    let mut r = vec![0.0; z.len()];
    sys.residual(z, &mut r).map_err(|e| failure_of_eval(&e))?;
    Ok(crate::shoot::newton::max_abs(r))
}

/// Samples used to decide whether a local optimum leaves the joint limits.
pub(super) const LIMIT_SAMPLES: usize = 101;

/// Whether sampled shapes leave the joint limits of `geom`.
pub(super) fn leaves_limits<G: Geometry<N>, const N: usize>(
    geom: &G,
    shapes: impl IntoIterator<Item = [f64; N]>,
) -> bool {
    let Some(lim) = geom.info().joint_limits else {
        return false;
    };
    shapes
        .into_iter()
        .any(|r| r.iter().zip(&lim).any(|(x, b)| outside(*x, *b)))
}

/// The optimum to report, marked `chosen` in `optima` (sorted like `found`, `checked` its
/// checks): the best converged one by the one status rule, or with `within_limits` the best
/// converged one inside the joint limits. When there is none, the best that is a solution but
/// breaks a limit, with [`FailureReason::NoOptimumWithinLimits`] (with `within_limits`, when it
/// leaves the joint limits) or the limit it breaks; when nothing is a solution, the best
/// failure (`n` unknowns) with its reason, or [`FailureReason::BudgetExhausted`] when the
/// search stopped on its budget.
pub(super) fn pick(
    found: &[Found],
    optima: &mut [LocalOptimum],
    checked: &[Checked],
    att: &mut Attempts,
    n: usize,
    opts: &TransitionOptions,
) -> (NewtonReport, Option<SolveMethod>, Option<FailureReason>) {
    let inside = |k: usize| !(opts.within_limits && optima[k].leaves_joint_limits);
    let best = (0..optima.len()).find(|&k| optima[k].converged && inside(k));
    let fallback = (0..optima.len()).find(|&k| checked[k].solved());
    match (best, fallback) {
        (Some(k), _) | (None, Some(k)) => {
            let failure = match (best, checked[k].status()) {
                (Some(_), _) => None,
                (None, _) if !inside(k) => Some(FailureReason::NoOptimumWithinLimits),
                (None, Status::NotConverged { reason }) => Some(reason),
                (None, Status::Converged) => Some(FailureReason::NoOptimumWithinLimits),
            };
            optima[k].chosen = true;
            (found[k].rep.clone(), Some(found[k].method), failure)
        }
        // nothing is a solution, and no attempt failed outright: the best found (the paper
        // formulation's one minimizer result) with the reason its own check gives
        (None, None) if att.failed.is_none() && !found.is_empty() => {
            optima[0].chosen = true;
            let reason = match checked[0].status() {
                Status::NotConverged { reason } => reason,
                Status::Converged => FailureReason::NonFinite,
            };
            (found[0].rep.clone(), Some(found[0].method), Some(reason))
        }
        (None, None) => {
            let spent = att.budget_spent;
            let rep = att.failure_report(n);
            let reason = spent.map_or_else(
                || failure_of(&rep, opts.residual_tol),
                |budget| FailureReason::BudgetExhausted { budget },
            );
            (rep, None, Some(reason))
        }
    }
}
