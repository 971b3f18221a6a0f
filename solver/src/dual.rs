//! Forward-mode dual numbers with `M` derivative directions.

use crate::scalar::Scalar;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// `re + Σ du[k] ε_k` with ε_k ε_l = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const M: usize> {
    /// The value.
    pub re: f64,
    /// The derivatives along each of the `M` seeded directions.
    pub du: [f64; M],
}

impl<const M: usize> Default for Dual<M> {
    #[inline]
    fn default() -> Self {
        Self::constant(0.0)
    }
}

// The arithmetic below is written as plain index loops over the `M` lanes: with `M` a
// constant they unroll completely and vectorize, also inside the very large emitted stage
// functions (iterator adaptors over arrays by value, such as `zip(array)`, would copy the
// arrays into iterator state first and do not always optimize away there). Every operation
// is `#[inline]` so that the emitted straight-line code becomes straight-line lane
// arithmetic without call overhead. The value part of each result is computed exactly as the
// `f64` operation would compute it, so a dual evaluation's `re` equals the `f64` evaluation.
#[allow(clippy::needless_range_loop)] // lane loops read best (and optimize best) with indices
impl<const M: usize> Dual<M> {
    /// A constant (all derivatives zero).
    #[inline]
    pub const fn constant(re: f64) -> Self {
        Self { re, du: [0.0; M] }
    }
    /// The `k`-th independent variable with value `re` (derivative 1 along direction `k`).
    /// A `k >= M` gives a constant.
    #[inline]
    pub fn variable(re: f64, k: usize) -> Self {
        let mut d = Self::constant(re);
        if let Some(slot) = d.du.get_mut(k) {
            *slot = 1.0;
        }
        d
    }
    /// `f + df · du`: the chain rule with the value `f` and the derivative `df` of a scalar
    /// function at `re` already computed in `f64`.
    #[inline]
    fn chain(&self, f: f64, df: f64) -> Self {
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = self.du[i] * df;
        }
        Self { re: f, du }
    }
    /// Multiplication by a plain constant: `M + 1` products, no dual constant materialized.
    #[inline]
    pub fn mul_f64(&self, c: f64) -> Self {
        self.chain(self.re * c, c)
    }
    /// Addition of a plain constant: only the value changes.
    #[inline]
    pub fn add_f64(&self, c: f64) -> Self {
        Self {
            re: self.re + c,
            du: self.du,
        }
    }
}

#[allow(clippy::needless_range_loop)]
impl<const M: usize> Add for Dual<M> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = self.du[i] + o.du[i];
        }
        Self {
            re: self.re + o.re,
            du,
        }
    }
}
impl<const M: usize> AddAssign for Dual<M> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
#[allow(clippy::needless_range_loop)]
impl<const M: usize> Sub for Dual<M> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = self.du[i] - o.du[i];
        }
        Self {
            re: self.re - o.re,
            du,
        }
    }
}
impl<const M: usize> SubAssign for Dual<M> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
#[allow(clippy::needless_range_loop)]
impl<const M: usize> Mul for Dual<M> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = self.du[i] * o.re + self.re * o.du[i];
        }
        Self {
            re: self.re * o.re,
            du,
        }
    }
}
impl<const M: usize> MulAssign for Dual<M> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
#[allow(clippy::needless_range_loop)]
impl<const M: usize> Div for Dual<M> {
    type Output = Self;
    /// One reciprocal of the denominator, then products: `(a/b)' = (a' − (a/b) b') / b`.
    #[inline]
    fn div(self, o: Self) -> Self {
        let q = self.re / o.re;
        let inv = 1.0 / o.re;
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = (self.du[i] - q * o.du[i]) * inv;
        }
        Self { re: q, du }
    }
}
#[allow(clippy::needless_range_loop)]
impl<const M: usize> Neg for Dual<M> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut du = [0.0; M];
        for i in 0..M {
            du[i] = -self.du[i];
        }
        Self { re: -self.re, du }
    }
}

impl<const M: usize> Scalar for Dual<M> {
    #[inline]
    fn from_f64(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.chain(s, 0.5 / s)
    }
    /// `xⁿ` with the chain rule applied once: the value and `n xⁿ⁻¹` come from `f64`, then
    /// `M` products (squares and cubes by plain multiplication).
    #[inline]
    fn powi(self, n: i32) -> Self {
        let x = self.re;
        match n {
            0 => Self::constant(1.0),
            1 => self,
            2 => self.chain(x * x, 2.0 * x),
            3 => {
                let x2 = x * x;
                self.chain(x2 * x, 3.0 * x2)
            }
            _ => self.chain(x.powi(n), f64::from(n) * x.powi(n - 1)),
        }
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self.mul_f64(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sin() / (S::one() + x.powi(3)) + y.sqrt().cos().scale(2.0) - x
    }

    #[test]
    fn derivatives_match_central_differences() {
        let (x0, y0) = (0.7, 1.3);
        let d = f(Dual::<2>::variable(x0, 0), Dual::<2>::variable(y0, 1));
        assert!((d.re - f(x0, y0)).abs() < 1e-15);
        let h = 1e-6;
        let fx = (f(x0 + h, y0) - f(x0 - h, y0)) / (2.0 * h);
        let fy = (f(x0, y0 + h) - f(x0, y0 - h)) / (2.0 * h);
        assert!((d.du[0] - fx).abs() < 1e-8, "{} vs {fx}", d.du[0]);
        assert!((d.du[1] - fy).abs() < 1e-8, "{} vs {fy}", d.du[1]);
    }
}
