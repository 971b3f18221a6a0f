//! The state-vector abstraction of the integrator.

use crate::scalar::Scalar;

/// A fixed-size state the integrator can combine.
///
/// Implemented for `[[S; N]; B]` (`S: Scalar`), so a problem's state is `B` blocks of `N`.
/// Step-size control looks at real parts only; the derivative parts of dual numbers ride along.
pub trait OdeVector: Copy {
    /// All zeros.
    fn zero() -> Self;
    /// `self += a · x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// Hairer's scaled RMS error norm of `err` using real parts only:
    /// `sqrt(mean((err_i / (atol + rtol·max(|y0_i|, |y1_i|)))²))`.
    fn error_norm(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64;
    /// Whether every real part is finite.
    fn is_finite(&self) -> bool;
}

impl<S: Scalar, const N: usize, const B: usize> OdeVector for [[S; N]; B] {
    #[inline]
    fn zero() -> Self {
        [[S::zero(); N]; B]
    }

    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        for (row, xrow) in self.iter_mut().zip(x) {
            for (s, &xi) in row.iter_mut().zip(xrow) {
                *s += xi.scale(a);
            }
        }
    }

    #[inline]
    fn error_norm(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        let count = N * B;
        if count == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for ((e, a), b) in err.iter().zip(y0).zip(y1) {
            for ((e, a), b) in e.iter().zip(a).zip(b) {
                let sk = atol + rtol * a.re().abs().max(b.re().abs());
                let q = e.re() / sk;
                sum += q * q;
            }
        }
        (sum / count as f64).sqrt()
    }

    #[inline]
    fn is_finite(&self) -> bool {
        self.iter().flatten().all(|s| s.re().is_finite())
    }
}
