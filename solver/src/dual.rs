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
    fn default() -> Self {
        Self::constant(0.0)
    }
}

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
    /// `f(re) + f'(re) · du`.
    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut du = self.du;
        for d in &mut du {
            *d *= df;
        }
        Self { re: f, du }
    }
}

impl<const M: usize> Add for Dual<M> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self += o;
        self
    }
}
impl<const M: usize> AddAssign for Dual<M> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.re += o.re;
        for (a, b) in self.du.iter_mut().zip(o.du) {
            *a += b;
        }
    }
}
impl<const M: usize> Sub for Dual<M> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        self -= o;
        self
    }
}
impl<const M: usize> SubAssign for Dual<M> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        self.re -= o.re;
        for (a, b) in self.du.iter_mut().zip(o.du) {
            *a -= b;
        }
    }
}
/// The product rule.
#[inline(always)]
fn product<const M: usize>(x: Dual<M>, o: Dual<M>) -> Dual<M> {
    let mut du = [0.0; M];
    for ((d, a), b) in du.iter_mut().zip(x.du).zip(o.du) {
        *d = a * o.re + x.re * b;
    }
    Dual {
        re: x.re * o.re,
        du,
    }
}

/// [`product`] as a function of its own (see [`Scalar::mul_outlined`]).
#[inline(never)]
fn product_outlined<const M: usize>(x: Dual<M>, o: Dual<M>) -> Dual<M> {
    product(x, o)
}

impl<const M: usize> Mul for Dual<M> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        product(self, o)
    }
}
impl<const M: usize> MulAssign for Dual<M> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<const M: usize> Div for Dual<M> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        let mut du = [0.0; M];
        for ((d, a), b) in du.iter_mut().zip(self.du).zip(o.du) {
            *d = (a - q * b) * inv;
        }
        Self { re: q, du }
    }
}
impl<const M: usize> Neg for Dual<M> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.chain(-self.re, -1.0)
    }
}

impl<const M: usize> Scalar for Dual<M> {
    const LANES: usize = M;
    const ZERO: Self = Self {
        re: 0.0,
        du: [0.0; M],
    };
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
    #[inline]
    fn powi(self, n: i32) -> Self {
        match n {
            0 => Self::constant(1.0),
            1 => self,
            // (x²)' = 2x x', one multiplication per lane instead of the product rule's two
            2 => self.chain(self.re * self.re, 2.0 * self.re),
            _ => self.chain(self.re.powi(n), f64::from(n) * self.re.powi(n - 1)),
        }
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self.chain(self.re * c, c)
    }
    #[inline]
    fn mul_outlined(self, o: Self) -> Self {
        // An even number of lanes is computed and stored in whole 16-byte pairs, so the
        // caller's reads of the result are forwarded from those stores; an odd one leaves a
        // lane pair split across two stores, and the stall costs more than the call saves.
        if M >= 4 && M % 2 == 0 {
            product_outlined(self, o)
        } else {
            product(self, o)
        }
    }
    #[inline]
    fn add_f64(mut self, c: f64) -> Self {
        self.re += c;
        self
    }
    #[inline]
    fn f64_sub(self, c: f64) -> Self {
        self.chain(c - self.re, -1.0)
    }
    #[inline]
    fn lanes(&self) -> Option<&[f64]> {
        Some(&self.du)
    }
    #[inline]
    fn lanes_mut(&mut self) -> Option<&mut [f64]> {
        Some(&mut self.du)
    }
    #[inline]
    fn compose(value: f64, grad: &[f64], xs: &[Self]) -> Self {
        let mut du = [0.0; M];
        for (&g, x) in grad.iter().zip(xs) {
            for (d, &e) in du.iter_mut().zip(&x.du) {
                *d += g * e;
            }
        }
        Self { re: value, du }
    }
    #[inline]
    fn f64_div(self, c: f64) -> Self {
        // (c / x)' = −(c / x) x' / x, rounded exactly as the full division `from_f64(c) / x`
        let inv = 1.0 / self.re;
        let q = c * inv;
        let mut du = self.du;
        for d in &mut du {
            *d = (0.0 - q * *d) * inv;
        }
        Self { re: q, du }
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

    /// The constant forms agree with their spelled-out equivalents, values and derivatives.
    #[test]
    fn constant_forms_match_full_operations() {
        let x = Dual::<3> {
            re: 0.7,
            du: [1.0, -0.25, 3.0],
        };
        let c = Dual::<3>::constant(1.3);
        let close = |a: Dual<3>, b: Dual<3>| {
            (a.re - b.re).abs() <= 1e-15
                && a.du.iter().zip(b.du).all(|(p, q)| (p - q).abs() <= 1e-14)
        };
        assert!(close(x.add_f64(1.3), x + c));
        assert!(close(x.f64_sub(1.3), c - x));
        assert!(close(x.f64_div(1.3), c / x));
        // bit for bit, so the shooting Jacobians do not move
        assert_eq!(x.f64_div(1.3), c / x);
        assert!(close(x.powi(2), x * x));
        assert!(close(x.powi(-1), Dual::constant(1.0) / x));
        assert_eq!(x.add_f64(1.3).du, x.du);
    }
}
