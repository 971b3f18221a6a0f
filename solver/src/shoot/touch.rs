//! The spline shooting system with **touch points** on the joint limits: the optimal transition
//! under a bound `σ αⱼ ≤ L` that the path reaches at isolated times (docs/splines.md §6).
//!
//! A joint angle is a shape coordinate, so the bound is a state constraint of order two for
//! both splines (the control, the covariant acceleration or the effort, enters its second
//! derivative). Where the optimal path touches the bound at time `τ` the first variation of
//! `J + cT + ν (σ αⱼ(γ(τ)) − L)` (docs/splines.md §1.1) leaves `x`, `v` and the first costate
//! continuous and makes the second costate jump:
//!
//! ```text
//! P⁺ = P⁻ − σ μ dαⱼ      (μ = ν / 2 ≥ 0, P = D_t E; for the cubic j⁺ = j⁻ − σ μ g⁻¹ dαⱼ)
//! αⱼ(τ) = σ L,  α̇ⱼ(τ) = 0
//! ```
//!
//! The Hamiltonian jumps by `−σ μ α̇ⱼ(τ) = 0`, so the transversality rows of the single shot
//! hold unchanged. Unknowns and rows, for touches `k = 1 … K` in increasing time:
//!
//! ```text
//! unknowns  z = (t_f, T, p₀, q₀, s₁ … s_K, μ₁ … μ_K)        s_k = τ_k / T ∈ (0, 1)
//! rows      the 2N + 2 rows of the single shot at the end state
//!           αⱼ(s_k) − σ L   (weighted like positions),  α̇ⱼ(s_k)   (weighted like velocities)
//! ```
//!
//! Square, `2N + 2 + 2K`; the arc is integrated piece by piece, each piece over its own
//! duration `T (s_k − s_{k−1})` (the equations are autonomous), so the touch times are
//! differentiable unknowns like `T`.

use super::systems::{SplineKind, SplineSystem};
use super::{EvalError, System};
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::ode::Step;
use crate::problem::{cubic, lift};
use crate::scalar::Scalar;

/// One touch point: joint `joint` reaches its `upper` (or lower) bound `limit`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Touch {
    /// The joint (shape coordinate).
    pub joint: usize,
    /// The upper bound (`σ = +1`) or the lower one (`σ = −1`).
    pub upper: bool,
    /// The bound's value (the limit itself, signed: `hi` or `lo`).
    pub limit: f64,
}

impl Touch {
    /// `σ`: `+1` for an upper bound, `−1` for a lower one.
    pub fn sign(&self) -> f64 {
        if self.upper {
            1.0
        } else {
            -1.0
        }
    }
}

/// The spline system with touch points (see the module documentation).
#[derive(Debug)]
pub struct TouchSystem<'s, 'a, G, const N: usize> {
    /// The single-shot system: geometry, boundary data, weights, tolerances.
    pub single: &'s SplineSystem<'a, G, N>,
    /// The touches, in the order of their times in `z`.
    pub touches: Vec<Touch>,
}

impl<G: Geometry<N>, const N: usize> TouchSystem<'_, '_, G, N> {
    /// The unknowns of a touch shot: the single shot's `z`, the touch times, the multipliers.
    pub fn unknowns(z_single: &[f64], times: &[f64], mu: &[f64]) -> Vec<f64> {
        let mut z = z_single.to_vec();
        z.extend_from_slice(times);
        z.extend_from_slice(mu);
        z
    }

    /// The touch times `s_k` and multipliers `μ_k` of `z`.
    pub fn touch_data<'z, S>(&self, z: &'z [S]) -> (&'z [S], &'z [S]) {
        let k = self.touches.len();
        let base = 2 * N + 2;
        (&z[base..base + k], &z[base + k..base + 2 * k])
    }

    /// Integrate the whole arc piece by piece, applying the jumps; `rows` receives the touch
    /// conditions (`2K` values, unweighted) and `each` every accepted step of every piece
    /// with the piece's span.
    ///
    /// # Errors
    /// [`EvalError`] when a piece's integration or the geometry fails, or the touch times are
    /// not increasing inside (0, 1) ([`EvalError::TouchOrder`]).
    pub fn shoot_pieces<S: Scalar>(
        &self,
        z: &[S],
        rows: &mut [S],
        mut each: impl FnMut((f64, f64), &Step<'_, cubic::State<S, N>>),
    ) -> Result<cubic::State<S, N>, EvalError> {
        let sys = self.single;
        let (_, t, p0, q0) = SplineSystem::<G, N>::split(z);
        sys.check_duration(t.re())?;
        let (times, mu) = self.touch_data(z);
        let k_touch = self.touches.len();
        let mut y = [lift(&sys.x0), lift(&sys.v0), p0, q0, [S::zero(); N]];
        let mut prev = S::zero();
        let mut jet = GeometryJet::<S, N>::default();
        for k in 0..=k_touch {
            let end = if k < k_touch { times[k] } else { S::one() };
            if !(end.re() > prev.re() && end.re() <= 1.0) || (k < k_touch && end.re() >= 1.0) {
                return Err(EvalError::TouchOrder {
                    index: k,
                    time: end.re(),
                });
            }
            let span = (prev.re(), end.re());
            let piece_t = t * (end - prev);
            let (y1, _) = sys.shoot_segment(piece_t, y, (0.0, 1.0), |st| {
                each(span, st);
            })?;
            y = y1;
            if k == k_touch {
                break;
            }
            let touch = self.touches[k];
            let j = touch.joint;
            rows[2 * k] = y[0][j] - S::from_f64(touch.limit);
            rows[2 * k + 1] = y[1][j];
            jump(sys, touch, mu[k], &mut y, &mut jet)?;
            prev = end;
        }
        Ok(y)
    }
}

/// The costate jump of touch `touch` with multiplier `mu` applied to the state `y` at the touch
/// time: `P⁺ = P⁻ − σ μ dαⱼ` (effort), `j⁺ = j⁻ − σ μ g⁻¹ dαⱼ` (cubic).
///
/// # Errors
/// The geometry's error at the touch shape (cubic).
pub(super) fn jump<G: Geometry<N>, S: Scalar, const N: usize>(
    sys: &SplineSystem<'_, G, N>,
    touch: Touch,
    mu: S,
    y: &mut cubic::State<S, N>,
    jet: &mut GeometryJet<S, N>,
) -> Result<(), EvalError> {
    let (j, step) = (touch.joint, mu.scale(touch.sign()));
    match sys.kind {
        SplineKind::Cubic => {
            sys.geom.eval(&y[0], Level::Metric, jet)?;
            for (i, p) in y[3].iter_mut().enumerate() {
                *p -= step * jet.g_inv[i][j];
            }
        }
        SplineKind::Effort => y[3][j] -= step,
    }
    Ok(())
}

impl<G: Geometry<N>, const N: usize> TouchSystem<'_, '_, G, N> {
    /// `per_piece + 1` equispaced rescaled times on each piece of the arc at `z` (both ends of
    /// each; a touch time twice), for [`Self::sample_at`].
    pub fn piece_times(&self, z: &[f64], per_piece: usize) -> Vec<f64> {
        let (times, _) = self.touch_data(z);
        let per = per_piece.max(1);
        let ends: Vec<f64> = core::iter::once(0.0)
            .chain(times.iter().copied())
            .chain(core::iter::once(1.0))
            .collect();
        ends.windows(2)
            .flat_map(|w| (0..=per).map(move |i| w[0] + (w[1] - w[0]) * i as f64 / per as f64))
            .collect()
    }

    /// The states at the rescaled times `taus` (increasing, in [0, 1]) of the arc at a real
    /// `z`; at a touch time the state before the jump.
    ///
    /// # Errors
    /// As [`Self::shoot_pieces`].
    pub fn sample_at(
        &self,
        z: &[f64],
        taus: &[f64],
    ) -> Result<Vec<(f64, cubic::State<f64, N>)>, EvalError> {
        let mut rows = vec![0.0; 2 * self.touches.len()];
        let mut out: Vec<(f64, cubic::State<f64, N>)> = Vec::with_capacity(taus.len());
        self.shoot_pieces(z, &mut rows, |(s0, s1), st| {
            let width = s1 - s0;
            for &tau in &taus[out.len()..] {
                let local = (tau - s0) / width;
                if local <= st.t1 + 1e-14 {
                    out.push((tau, st.interpolate(local.clamp(0.0, st.t1))));
                } else {
                    break;
                }
            }
        })?;
        Ok(out)
    }
}

impl<G: Geometry<N>, const N: usize> System for TouchSystem<'_, '_, G, N> {
    fn dim(&self) -> usize {
        2 * N + 2 + 2 * self.touches.len()
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let sys = self.single;
        let (tf, t, p0, q0) = SplineSystem::<G, N>::split(z);
        let base = 2 * N + 2;
        let (head, rows) = out.split_at_mut(base);
        let y = self.shoot_pieces(z, rows, |_, _| {})?;
        for (k, r) in rows.iter_mut().enumerate() {
            *r = r.scale(if k % 2 == 0 { sys.w_x } else { sys.w_v });
        }
        sys.last_cost.set(y[4][0].re());
        sys.end_rows((tf, t), (&p0, &q0), &y, head)?;
        if out.iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }

    fn rhs_evals(&self) -> usize {
        self.single.rhs_evals()
    }
}
