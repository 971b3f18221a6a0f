//! Multiple shooting of the spline systems: the arc split into segments, each shot from its own
//! full state, with continuity rows joining them.
//!
//! The costate equations of the splines are unstable over long arcs: a single shot of the
//! square system in `(t_f, T, p₀, q₀)` amplifies errors in the initial costates exponentially
//! in `T`, so that from anything but an excellent guess it leaves the search box. Splitting
//! `τ ∈ [0, 1]` into `S` equal segments bounds that amplification by the segment length:
//!
//! ```text
//! unknowns  z = (t_f, T, p₀, q₀, y₁, …, y_{S−1})      y_s = (x, v, p, q) at τ_s = s / S
//! rows      y(τ_s⁻) − y_s = 0   (s = 1 … S − 1, weighted per block)
//!           the 2N + 2 rows of the single shot at the end state y(1⁻)
//! ```
//!
//! `2N + 2 + 4N (S − 1)` unknowns and rows; the Jacobian is exact by the same chunked dual
//! shots as every other system. A solution's leading `2N + 2` unknowns are the single shot's.

use super::systems::SplineSystem;
use super::{EvalError, System};
use crate::geometry::Geometry;
use crate::ode::Step;
use crate::problem::cubic;
use crate::scalar::Scalar;

/// The spline system shot over `segments` segments.
#[derive(Debug)]
pub struct MultipleShooting<'s, 'a, G, const N: usize> {
    /// The single-shot system: geometry, boundary data, weights, tolerances.
    pub single: &'s SplineSystem<'a, G, N>,
    /// Number of segments `S ≥ 1`.
    pub segments: usize,
    /// Weights of the continuity rows of the `x, v, p, q` blocks.
    pub w_blocks: [f64; 4],
}

impl<G: Geometry<N>, const N: usize> MultipleShooting<'_, '_, G, N> {
    /// The interior state `y_s` (s = 1 … S − 1) in `z`.
    fn interior<S: Scalar>(z: &[S], s: usize) -> cubic::State<S, N> {
        let base = 2 * N + 2 + 4 * N * (s - 1);
        let mut y = [[S::zero(); N]; cubic::BLOCKS];
        for (b, blk) in y.iter_mut().take(4).enumerate() {
            for (k, v) in blk.iter_mut().enumerate() {
                *v = z[base + b * N + k];
            }
        }
        y
    }

    /// The unknowns of a multiple shot: the single shot's `z` followed by interior states
    /// (each `[x, v, p, q]`, `4N` numbers).
    pub fn unknowns(z_single: &[f64], interior: &[[[f64; N]; 4]]) -> Vec<f64> {
        let mut z = z_single.to_vec();
        for y in interior {
            for blk in y {
                z.extend_from_slice(blk);
            }
        }
        z
    }
}

impl<G: Geometry<N>, const N: usize> System for MultipleShooting<'_, '_, G, N> {
    fn dim(&self) -> usize {
        2 * N + 2 + 4 * N * self.segments.saturating_sub(1)
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let sys = self.single;
        let (tf, t, p0, q0) = SplineSystem::<G, N>::split(z);
        sys.check_duration(t.re())?;
        let n_seg = self.segments.max(1);
        let mut y = [
            crate::problem::lift(&sys.x0),
            crate::problem::lift(&sys.v0),
            p0,
            q0,
            [S::zero(); N],
        ];
        let mut cost = S::zero();
        let mut row = 2 * N + 2;
        for s in 0..n_seg {
            let span = (s as f64 / n_seg as f64, (s + 1) as f64 / n_seg as f64);
            let (end, _) = sys.shoot_segment(t, y, span, |_: &Step<'_, cubic::State<S, N>>| {})?;
            cost += end[4][0];
            if s + 1 == n_seg {
                y = end;
                break;
            }
            let next = Self::interior(z, s + 1);
            for b in 0..4 {
                for k in 0..N {
                    out[row] = (end[b][k] - next[b][k]).scale(self.w_blocks[b]);
                    row += 1;
                }
            }
            y = next;
        }
        sys.last_cost.set(cost.re());
        sys.end_rows((tf, t), (&p0, &q0), &y, out)?;
        if out.iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }

    fn rhs_evals(&self) -> usize {
        self.single.rhs_evals()
    }
}
