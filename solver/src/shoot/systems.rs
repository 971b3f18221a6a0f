//! The shooting residuals (docs/splines.md §4.3, §4.4), generic over the scalar.
//!
//! * [`GeodesicSystem`]: unknowns `z = (t_f, v₀)` (n + 1), T = 1 fixed (the speed gauge);
//!   residuals `x(1) − φ_d(t_f)` (n) and `g(v(1), φ̇_d(t_f))` (1).
//! * [`SplineSystem`]: unknowns `z = (t_f, T, p₀, q₀)` (2n + 2) with `(p, q) = (a, D_t a)` for the
//!   cubic or `(E, D_t E)` for the effort spline; residuals `x(T) − φ_d(t_f)`, `v(T) − φ̇_d(t_f)`,
//!   `2H + c` (H at t = 0) and `⟨E, a_d⟩ − ⟨P, v⟩` at T. With a fixed duration the third row is
//!   replaced by `(T − T_fixed)/T_fixed`, which keeps the system square; likewise a fixed
//!   target phase replaces the fourth row by `t_f − t_f,fixed`.
//!
//! Every row is multiplied by a constant weight (fixed when the system is built) so that rows are
//! of comparable size; the unweighted values are available from [`SplineSystem::end_report`].

use super::{EvalError, RhsError, System};
use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::ode::{integrate, OdeStats, Step, Tolerances};
use crate::problem::{self, cubic, effort, geodesic, inner, lift, RhsFlags};
use crate::scalar::Scalar;
use core::cell::Cell;

/// No search box: every coordinate unbounded.
pub fn unbounded<const N: usize>() -> [[f64; 2]; N] {
    [[f64::NEG_INFINITY, f64::INFINITY]; N]
}

#[inline]
fn in_box<S: Scalar, const N: usize>(b: &[[f64; 2]; N], x: &[S; N]) -> Result<(), RhsError> {
    for (k, (xk, [lo, hi])) in x.iter().zip(b).enumerate() {
        let v = xk.re();
        if v < *lo || v > *hi {
            return Err(RhsError::OutOfBox {
                coordinate: k,
                value: v,
            });
        }
    }
    Ok(())
}

/// Which spline problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SplineKind {
    /// The Riemannian cubic (acceleration-optimal), costates `(a, D_t a)`.
    Cubic,
    /// The effort (torque) spline, costates `(E, D_t E)`.
    Effort,
}

impl SplineKind {
    fn level(self) -> Level {
        match self {
            Self::Cubic => cubic::LEVEL,
            Self::Effort => effort::LEVEL,
        }
    }
}

/// The geodesic shooting system (T = 1).
#[derive(Debug)]
pub struct GeodesicSystem<'a, G, const N: usize> {
    /// The geometry.
    pub geom: &'a G,
    /// The start shape φ₀(t₀).
    pub x0: [f64; N],
    /// The target gait.
    pub target: &'a Gait<N>,
    /// Integrator tolerances.
    pub tol: Tolerances,
    /// Per-coordinate `[lo, hi]` search box; a shot leaving it fails (`±∞` for none).
    pub x_box: [[f64; 2]; N],
    /// Weight of the position rows.
    pub w_x: f64,
    /// Weight of the orthogonality row.
    pub w_o: f64,
    /// A fixed target phase replaces the orthogonality row by `t_f − t_f,fixed`.
    pub fixed_phase: Option<f64>,
    /// Right-hand-side evaluations so far.
    pub evals: Cell<usize>,
    /// The length (value part) of the last shot that [`System::residual`] integrated.
    pub last_length: Cell<f64>,
}

impl<G: Geometry<N>, const N: usize> GeodesicSystem<'_, G, N> {
    /// Integrate from `v0` over τ ∈ [0, 1] (f64 or dual), with an observer of accepted steps.
    ///
    /// # Errors
    /// [`EvalError::Integrator`] when the integration fails.
    pub fn shoot<S: Scalar, O: FnMut(&Step<'_, geodesic::State<S, N>>)>(
        &self,
        v0: [S; N],
        observer: O,
    ) -> Result<(geodesic::State<S, N>, OdeStats), EvalError> {
        let y0 = geodesic::initial_state(lift(&self.x0), v0);
        let mut jet = GeometryJet::<S, N>::default();
        let one = S::one();
        let out = integrate(
            |_t, y: &geodesic::State<S, N>, dy: &mut geodesic::State<S, N>| {
                in_box(&self.x_box, &y[0])?;
                geodesic::rhs(self.geom, one, y, dy, &mut jet).map_err(RhsError::from)
            },
            0.0,
            1.0,
            y0,
            &self.tol,
            observer,
        );
        let (y, stats) = out?;
        self.evals.set(self.evals.get() + stats.rhs_evals);
        Ok((y, stats))
    }
}

impl<G: Geometry<N>, const N: usize> System for GeodesicSystem<'_, G, N> {
    fn dim(&self) -> usize {
        N + 1
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let tf = z[0];
        let v0: [S; N] = core::array::from_fn(|i| z[1 + i]);
        let (y, _) = self.shoot(v0, |_: &Step<'_, geodesic::State<S, N>>| {})?;
        self.last_length.set(y[2][0].re());
        let phi = self.target.eval(tf, 0);
        let phid = self.target.eval(tf, 1);
        let mut jet = GeometryJet::<S, N>::default();
        self.geom.eval(&y[0], Level::Metric, &mut jet)?;
        for k in 0..N {
            out[k] = (y[0][k] - phi[k]).scale(self.w_x);
        }
        out[N] = match self.fixed_phase {
            Some(p) => tf - S::from_f64(p),
            None => inner(&jet.g, &y[1], &phid).scale(self.w_o),
        };
        if out.iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }

    fn rhs_evals(&self) -> usize {
        self.evals.get()
    }
}

/// The spline (cubic or effort) shooting system.
#[derive(Debug)]
pub struct SplineSystem<'a, G, const N: usize> {
    /// The geometry.
    pub geom: &'a G,
    /// Cubic or effort spline.
    pub kind: SplineKind,
    /// Deliberately wrong equations (tests only).
    pub flags: RhsFlags,
    /// A bound on the control, in the geometry's units: for an effort spline `|Fᵢ| ≤ b` on
    /// every joint torque (`effort::rhs`; identity actuator cometric), for a cubic
    /// `|a|_g ≤ b` on the covariant acceleration (`cubic::rhs`); `None` unbounded.
    pub control_bound: Option<f64>,
    /// The start shape φ₀(t₀).
    pub x0: [f64; N],
    /// The start velocity φ̇₀(t₀).
    pub v0: [f64; N],
    /// The target gait.
    pub target: &'a Gait<N>,
    /// The time penalty c (in the geometry's units).
    pub c: f64,
    /// A fixed duration replaces the `2H + c` row by `(T − T_fixed)/T_fixed`.
    pub fixed_duration: Option<f64>,
    /// A fixed target phase replaces the t_f transversality row by `t_f − t_f,fixed`.
    pub fixed_phase: Option<f64>,
    /// Integrator tolerances.
    pub tol: Tolerances,
    /// Per-coordinate `[lo, hi]` search box; a shot leaving it fails (`±∞` for none).
    pub x_box: [[f64; 2]; N],
    /// Weight of the position rows.
    pub w_x: f64,
    /// Weight of the velocity rows.
    pub w_v: f64,
    /// Weight of the two transversality rows.
    pub w_h: f64,
    /// Durations above this are rejected ([`EvalError::DurationTooLong`]).
    pub t_max: f64,
    /// Right-hand-side evaluations so far.
    pub evals: Cell<usize>,
    /// The cost J (value part) of the last shot that [`System::residual`] integrated.
    pub last_cost: Cell<f64>,
}

/// The unweighted end-point quantities of one spline solution.
#[derive(Clone, Copy, Debug)]
pub struct SplineEnd<const N: usize> {
    /// `x(T) − φ_d(t_f)`.
    pub dx: [f64; N],
    /// `v(T) − φ̇_d(t_f)`.
    pub dv: [f64; N],
    /// H at t = 0.
    pub h0: f64,
    /// H at t = T.
    pub h1: f64,
    /// `⟨E, a_d⟩ − ⟨P, v⟩` at T.
    pub tf_condition: f64,
    /// The cost J.
    pub cost: f64,
    /// The final state.
    pub y1: cubic::State<f64, N>,
}

impl<G: Geometry<N>, const N: usize> SplineSystem<'_, G, N> {
    /// Integrate from `(p0, q0)` over τ ∈ [0, 1] with duration `t_scale`, with an observer.
    ///
    /// # Errors
    /// [`EvalError::Integrator`] when the integration fails.
    pub fn shoot<S: Scalar, O: FnMut(&Step<'_, cubic::State<S, N>>)>(
        &self,
        t_scale: S,
        p0: [S; N],
        q0: [S; N],
        observer: O,
    ) -> Result<(cubic::State<S, N>, OdeStats), EvalError> {
        let y0 = [lift(&self.x0), lift(&self.v0), p0, q0, [S::zero(); N]];
        self.shoot_segment(t_scale, y0, (0.0, 1.0), observer)
    }

    /// Integrate from the full state `y0` at `τ₀` to `τ₁` (`span = (τ₀, τ₁)`) with duration
    /// `t_scale`, with an observer: one segment of a multiple shot.
    ///
    /// # Errors
    /// [`EvalError::Integrator`] when the integration fails.
    pub fn shoot_segment<S: Scalar, O: FnMut(&Step<'_, cubic::State<S, N>>)>(
        &self,
        t_scale: S,
        y0: cubic::State<S, N>,
        span: (f64, f64),
        observer: O,
    ) -> Result<(cubic::State<S, N>, OdeStats), EvalError> {
        let mut jet = GeometryJet::<S, N>::default();
        let (kind, flags, bound) = (self.kind, self.flags, self.control_bound);
        let out = integrate(
            |_t, y: &cubic::State<S, N>, dy: &mut cubic::State<S, N>| {
                in_box(&self.x_box, &y[0])?;
                match kind {
                    SplineKind::Cubic => {
                        cubic::rhs(self.geom, t_scale, flags, bound, y, dy, &mut jet)
                    }
                    SplineKind::Effort => {
                        effort::rhs(self.geom, t_scale, flags, bound, y, dy, &mut jet)
                    }
                }
                .map_err(RhsError::from)
            },
            span.0,
            span.1,
            y0,
            &self.tol,
            observer,
        );
        let (y, stats) = out?;
        self.evals.set(self.evals.get() + stats.rhs_evals);
        Ok((y, stats))
    }

    /// H at a state `(x, v, p, q)`.
    ///
    /// # Errors
    /// The geometry's error at `x`.
    pub fn hamiltonian<S: Scalar>(
        &self,
        x: &[S; N],
        v: &[S; N],
        p: &[S; N],
        q: &[S; N],
    ) -> Result<S, EvalError> {
        let mut jet = GeometryJet::<S, N>::default();
        self.geom.eval(x, self.kind.level(), &mut jet)?;
        Ok(match (self.kind, self.control_bound) {
            (SplineKind::Cubic, None) => cubic::hamiltonian(&jet, v, p, q),
            (SplineKind::Cubic, Some(b)) => cubic::bounded_hamiltonian(&jet, v, p, q, b),
            (SplineKind::Effort, None) => effort::hamiltonian(&jet, v, p, q),
            (SplineKind::Effort, Some(b)) => effort::bounded_hamiltonian(&jet, v, p, q, b),
        })
    }

    /// `⟨E, a_d⟩ − ⟨P, v⟩` at the end state `y` for target phase `tf`.
    pub(crate) fn tf_condition<S: Scalar>(
        &self,
        y: &cubic::State<S, N>,
        tf: S,
    ) -> Result<S, EvalError> {
        let mut jet = GeometryJet::<S, N>::default();
        self.geom.eval(&y[0], Level::Christoffel, &mut jet)?;
        let a_d =
            cubic::covariant_acceleration(&jet, &self.target.eval(tf, 1), &self.target.eval(tf, 2));
        Ok(match self.kind {
            SplineKind::Cubic => cubic::tf_transversality(&jet, &y[1], &y[2], &y[3], &a_d),
            SplineKind::Effort => effort::tf_transversality(&y[1], &y[2], &y[3], &a_d),
        })
    }

    /// Split `z` into `(t_f, T, p₀, q₀)`.
    pub fn split<S: Scalar>(z: &[S]) -> (S, S, [S; N], [S; N]) {
        (
            z[0],
            z[1],
            core::array::from_fn(|i| z[2 + i]),
            core::array::from_fn(|i| z[2 + N + i]),
        )
    }

    /// The unweighted end-point quantities at a real `z`.
    ///
    /// # Errors
    /// [`EvalError`] when the integration or the geometry fails.
    pub fn end_report(&self, z: &[f64]) -> Result<SplineEnd<N>, EvalError> {
        let (tf, t, p0, q0) = Self::split(z);
        if t.is_nan() || t <= 0.0 {
            return Err(EvalError::NonPositiveDuration { duration: t });
        }
        let (y, _) = self.shoot(t, p0, q0, |_: &Step<'_, cubic::State<f64, N>>| {})?;
        let phi = self.target.eval(tf, 0);
        let phid = self.target.eval(tf, 1);
        Ok(SplineEnd {
            dx: core::array::from_fn(|k| y[0][k] - phi[k]),
            dv: core::array::from_fn(|k| y[1][k] - phid[k]),
            h0: self.hamiltonian(&self.x0, &self.v0, &p0, &q0)?,
            h1: self.hamiltonian(&y[0], &y[1], &y[2], &y[3])?,
            tf_condition: self.tf_condition(&y, tf)?,
            cost: y[4][0],
            y1: y,
        })
    }
}

impl<G: Geometry<N>, const N: usize> SplineSystem<'_, G, N> {
    /// A duration the shot can use: positive, finite and at most [`Self::t_max`].
    ///
    /// # Errors
    /// [`EvalError::NonPositiveDuration`] or [`EvalError::DurationTooLong`].
    pub(crate) fn check_duration(&self, t: f64) -> Result<(), EvalError> {
        if t.is_nan() || t <= 0.0 {
            return Err(EvalError::NonPositiveDuration { duration: t });
        }
        if t > self.t_max {
            return Err(EvalError::DurationTooLong {
                duration: t,
                limit: self.t_max,
            });
        }
        Ok(())
    }

    /// The `2N + 2` rows of the square system for unknowns `(t_f, T, p₀, q₀)` whose shot ends
    /// at `y`: position and velocity mismatch, then the T and t_f rows.
    ///
    /// # Errors
    /// The geometry's error at either end; [`EvalError::NonFinite`] for a non-finite row.
    pub(crate) fn end_rows<S: Scalar>(
        &self,
        (tf, t): (S, S),
        (p0, q0): (&[S; N], &[S; N]),
        y: &cubic::State<S, N>,
        out: &mut [S],
    ) -> Result<(), EvalError> {
        let phi = self.target.eval(tf, 0);
        let phid = self.target.eval(tf, 1);
        for k in 0..N {
            out[k] = (y[0][k] - phi[k]).scale(self.w_x);
            out[N + k] = (y[1][k] - phid[k]).scale(self.w_v);
        }
        out[2 * N] = match self.fixed_duration {
            Some(tfix) => (t - S::from_f64(tfix)).scale(1.0 / tfix),
            None => {
                let h0 = self.hamiltonian(&lift(&self.x0), &lift(&self.v0), p0, q0)?;
                (h0.scale(2.0) + S::from_f64(self.c)).scale(self.w_h)
            }
        };
        out[2 * N + 1] = match self.fixed_phase {
            Some(p) => tf - S::from_f64(p),
            None => self.tf_condition(y, tf)?.scale(self.w_h),
        };
        if out[..2 * N + 2].iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }
}

impl<G: Geometry<N>, const N: usize> System for SplineSystem<'_, G, N> {
    fn dim(&self) -> usize {
        2 * N + 2
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let (tf, t, p0, q0) = Self::split(z);
        self.check_duration(t.re())?;
        let (y, _) = self.shoot(t, p0, q0, |_: &Step<'_, cubic::State<S, N>>| {})?;
        self.last_cost.set(y[4][0].re());
        self.end_rows((tf, t), (&p0, &q0), &y, out)
    }

    fn rhs_evals(&self) -> usize {
        self.evals.get()
    }
}

/// The cost rate of a coordinate curve at one point: `g(a, a)` (cubic) or `h(a, a)` (effort),
/// with the covariant acceleration `a = ẍ + Γ(ẋ, ẋ)`; `|ẋ|_g` when `kind` is `None` (path).
///
/// # Errors
/// The geometry's error at `x`.
pub fn cost_rate<G: Geometry<N>, const N: usize>(
    geom: &G,
    kind: Option<SplineKind>,
    x: &[f64; N],
    xd: &[f64; N],
    xdd: &[f64; N],
) -> Result<f64, EvalError> {
    let mut jet = GeometryJet::<f64, N>::default();
    let level = kind.map_or(Level::Metric, SplineKind::level);
    geom.eval(x, level, &mut jet)?;
    Ok(match kind {
        None => inner(&jet.g, xd, xd).sqrt(),
        Some(k) => {
            let a = cubic::covariant_acceleration(&jet, xd, xdd);
            match k {
                SplineKind::Cubic => inner(&jet.g, &a, &a),
                SplineKind::Effort => {
                    let e = problem::spd_solve(&jet.h_inv, &a, "induced metric")?;
                    problem::pair(&e, &a)
                }
            }
        }
    })
}
