//! The number type the geometry and the right-hand sides are generic over.
//!
//! Generated geometry code is written once, generic over [`Scalar`], and instantiated with
//! `f64` (plain evaluation) or [`crate::dual::Dual`] (forward-mode derivatives, which give the
//! shooting solver exact sensitivities through the very same straight-line code).

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number, or something that carries one (a dual number).
pub trait Scalar:
    Copy
    + Debug
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// The number of derivative lanes: `0` for `f64`, `M` for [`crate::Dual<M>`], and
    /// [`usize::MAX`] (the default) for any other scalar type.
    ///
    /// Emitted geometries compiled ahead of time for chosen scalars (the bundled swimmers of
    /// `gaitspline-generated`) branch on it: the comparison is a constant in every
    /// instantiation, so the compiler keeps only the branch that calls the precompiled
    /// function, and the generic code is instantiated only for the other types. A type that
    /// claims a value it does not have gets [`crate::GeometryError::ScalarType`] from them.
    const LANES: usize = usize::MAX;
    /// Zero, as a constant (what [`Scalar::zero`] returns).
    const ZERO: Self;
    /// A constant.
    fn from_f64(x: f64) -> Self;
    /// The real part (the value itself for `f64`).
    fn re(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Multiplication by a plain constant (cheaper than `* from_f64(c)` for duals).
    fn scale(self, c: f64) -> Self;
    /// `self * o`, for very long straight-line code (the big emitted stages): a wide dual
    /// multiplies in a function of its own rather than expanded in place, which keeps such code
    /// small enough for the instruction cache.
    #[inline]
    fn mul_outlined(self, o: Self) -> Self {
        self * o
    }
    /// `self + c` for a plain constant `c` (for duals only the value changes).
    #[inline]
    fn add_f64(self, c: f64) -> Self {
        self + Self::from_f64(c)
    }
    /// `c - self` for a plain constant `c`.
    #[inline]
    fn f64_sub(self, c: f64) -> Self {
        Self::from_f64(c) - self
    }
    /// `c / self` for a plain constant `c` (for duals no derivative of `c` is carried).
    #[inline]
    fn f64_div(self, c: f64) -> Self {
        Self::from_f64(c) / self
    }
    /// The chain rule through a map with value `value` and gradient `grad` in the coordinates
    /// `xs` (`grad.len() == xs.len()`): `value + Σᵢ grad[i] (xs[i] − xs[i].re())`, that is the
    /// value with the derivative lanes `Σᵢ grad[i] ∂xs[i]`.
    ///
    /// How an emitted geometry evaluates a dual width it was not compiled for
    /// ([`crate::eval_by_jacobian`]): from its Jacobian in the shape. The default is right for
    /// any first-order scalar (a dual number's lanes are linear); [`crate::Dual`] spells it out
    /// lane by lane.
    #[inline]
    fn compose(value: f64, grad: &[f64], xs: &[Self]) -> Self {
        let mut s = Self::from_f64(value);
        for (&g, &x) in grad.iter().zip(xs) {
            s += (x - Self::from_f64(x.re())).scale(g);
        }
        s
    }
    /// The derivative lanes as plain numbers, for a scalar that has them so ([`crate::Dual`]);
    /// `None`, the default, for any other. [`crate::eval_by_jacobian`] seeds a narrow scalar's
    /// own directions through them, and composes from the shape Jacobian otherwise.
    #[inline]
    fn lanes(&self) -> Option<&[f64]> {
        None
    }
    /// The derivative lanes to write, as [`Scalar::lanes`] reads them.
    #[inline]
    fn lanes_mut(&mut self) -> Option<&mut [f64]> {
        None
    }
    /// Zero.
    #[inline]
    fn zero() -> Self {
        Self::ZERO
    }
    /// One.
    #[inline]
    fn one() -> Self {
        Self::from_f64(1.0)
    }
}

impl Scalar for f64 {
    const LANES: usize = 0;
    const ZERO: Self = 0.0;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn re(self) -> f64 {
        self
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self * c
    }
    #[inline]
    fn add_f64(self, c: f64) -> Self {
        self + c
    }
    #[inline]
    fn f64_sub(self, c: f64) -> Self {
        c - self
    }
    #[inline]
    fn f64_div(self, c: f64) -> Self {
        c / self
    }
    #[inline]
    fn compose(value: f64, _grad: &[f64], _xs: &[Self]) -> Self {
        value
    }
}
