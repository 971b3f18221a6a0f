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
//! # Search (the default, [`Search::Ritz`]), by phases
//! 1. **Grid**: the value `V(t_f, T) = J + c T` of the two-point problem with both ends fixed,
//!    minimized directly over a curve family (no costate is integrated) on a grid over the free
//!    data, each node warm-started from its solved neighbours, outward from short T; the short
//!    rows, whose basins are narrower than the columns, resolved further in t_f (geodesics: the
//!    direct scan of `L(t_f)`). The landscape is reported ([`Transition::landscape`]).
//! 2. **Refine**: the grid's best local minima refined between its nodes and re-solved on a
//!    richer family, turned into shooting unknowns (geodesics: none needed).
//! 3. **Polish**: the candidates solved on the square free-boundary system at full tolerance
//!    (splines: through a multiple shot first); every distinct optimum is kept
//!    ([`Transition::local_optima`]).
//! 4. **Finish**: every optimum checked by the one status rule below, and the best (or, with
//!    [`TransitionOptions::with_within_limits`], the best inside the joint limits) reported.
//!
//! If no candidate polishes, the legacy shot landscape ([`Search::Landscape`]) and the legacy
//! multistart with its continuations ([`Search::Multistart`]) run as fallbacks, within
//! [`RitzOptions::fallback_rhs_budget`]; each can also be asked for alone.
//!
//! # Status
//! One rule decides it for every cost, formulation and search: **converged** only when the
//! residual recomputed on the returned unknowns at the full tolerances is finite and below
//! tolerance and the duration and target phase are finite and in range; every other outcome is
//! [`Status::NotConverged`] with its own [`FailureReason`].
//!
//! # Layout (docs/solver.md, "Layout")
//! The files follow the phases: `grid/`, `refine/`, `polish/`, `finish/`, each importing only
//! earlier phases and the shared leaves (`options.rs`, `report.rs`, `status.rs`,
//! `attempts.rs`, `candidate.rs`, `landscape.rs`, `tolerances.rs`, `continuation.rs`,
//! `setup/`, …); `legacy/` holds the shot landscape and the multistart; `spline.rs`,
//! `geodesic.rs` and `paper.rs` run the phases. `solver/tests/transition_layout.rs` keeps the
//! imports explicit and free of cycles.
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

mod attempts;
mod candidate;
mod continuation;
mod finish;
mod geodesic;
mod grid;
mod landscape;
mod legacy;
mod newton_lm;
mod options;
mod pair;
mod paper;
mod polish;
mod refine;
mod report;
mod setup;
mod spline;
mod status;
mod tolerances;
mod vertex;

use crate::gait::Gait;
use crate::geometry::Geometry;
use geodesic::solve_geodesic;
use paper::solve_paper;
use spline::solve_spline;

pub use finish::constrained::{BOUND_SLACK, CHECK_SAMPLES};
pub use landscape::{BandRow, Landscape, Resolution};
pub use options::{
    CostKind, Formulation, LandscapeOptions, RitzOptions, Search, TransitionOptions,
    FALLBACK_RHS_BUDGET, MAX_SAMPLES, MAX_TF_STARTS,
};
pub use report::{
    ConstrainedOptimum, ConstrainedStart, FailureReason, LocalOptimum, SolveMethod, Status,
    Strategy, TorqueArc, TouchPoint, Trajectory, Transition, TransitionError,
};
pub use setup::mean_cost_rate;

/// Solve the optimal transition from `from` at phase `t0` to the gait `to`.
///
/// Non-convergence is data ([`Status::NotConverged`]); errors are invalid input.
///
/// This convenience entry solves with the full dual-number widths of `N` ([`FullWidths`]): each
/// call instantiates the solver once, for those widths only. Code that is itself generic over
/// many geometries, or wants narrower widths, calls [`solve_transition_lanes`] with the widths
/// spelled out.
///
/// # Errors
/// [`TransitionError`] for invalid options or a geometry that fails at the start shape.
pub fn solve_transition<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError>
where
    FullWidths: ShootingWidths<N>,
{
    FullWidths::solve(geom, from, t0, to, opts)
}

/// The shooting widths of [`solve_transition`]: `N + 1` lanes for the geodesic's unknowns and
/// `4N + 1` for the splines' (a multiple shot's segment inputs), for every shape dimension `N`
/// from 1 to 16 (the spec format's largest swimmer). Stable Rust cannot write `{ N + 1 }` as a
/// const argument, so each dimension's widths are an impl of [`ShootingWidths`]; an impl costs
/// nothing until it is used.
#[derive(Clone, Copy, Debug)]
pub enum FullWidths {}

/// Solving at the shooting widths chosen for shape dimension `N` ([`FullWidths`]).
pub trait ShootingWidths<const N: usize> {
    /// [`solve_transition_lanes`] at these widths.
    ///
    /// # Errors
    /// As [`solve_transition_lanes`].
    fn solve<G: Geometry<N>>(
        geom: &G,
        from: &Gait<N>,
        t0: f64,
        to: &Gait<N>,
        opts: &TransitionOptions,
    ) -> Result<Transition, TransitionError>;
}

macro_rules! full_widths {
    ($($n:literal),*) => {
        $(impl ShootingWidths<$n> for FullWidths {
            fn solve<G: Geometry<$n>>(
                geom: &G,
                from: &Gait<$n>,
                t0: f64,
                to: &Gait<$n>,
                opts: &TransitionOptions,
            ) -> Result<Transition, TransitionError> {
                solve_transition_lanes::<G, $n, { $n + 1 }, { 4 * $n + 1 }>(geom, from, t0, to, opts)
            }
        })*
    };
}
full_widths!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);

/// [`solve_transition`] with the dual-number widths given: `MG` derivative lanes for the
/// geodesic's `N + 1` unknowns `(t_f, v₀)` and `MS` for the splines: their `2N + 2` unknowns
/// `(t_f, T, p₀, q₀)`, and the `4N + 1` inputs of a multiple shot's segment (its duration and
/// start state). Each call instantiates the solver once per problem kind.
///
/// The full widths (`MG = N + 1`, `MS = 4N + 1`) give each Jacobian in one pass, so a segment's
/// right-hand sides take the geometry's shape Jacobian once, not once per chunk. Smaller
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
    if let Some(v) = opts.joint_limits.as_ref().filter(|v| v.len() != N) {
        return Err(TransitionError::InvalidOption {
            name: "joint_limits",
            value: v.len() as f64,
            requirement: "one [lo, hi] per shape coordinate (the value is how many were given)",
        });
    }
    if MG == 0 || MG > N + 1 || MS == 0 || MS > 4 * N + 1 {
        return Err(TransitionError::UnsupportedDimension(N));
    }
    match (opts.cost, opts.formulation) {
        (CostKind::Path, _) => solve_geodesic::<G, N, MG>(geom, from, t0, to, opts),
        (_, Formulation::WellPosed) => solve_spline::<G, N, MS>(geom, from, t0, to, opts),
        (_, Formulation::Paper) => solve_paper::<G, N, MS>(geom, from, t0, to, opts),
    }
}

/// Reject options out of range, and a start phase `t0` that is not finite.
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
    for (j, &[lo, hi]) in opts.joint_limits.iter().flatten().enumerate() {
        bad(
            "joint_limits",
            j as f64,
            lo.is_finite() && hi.is_finite() && lo < hi,
            "each joint's [lo, hi] must be finite with lo < hi (the value is the joint)",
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
