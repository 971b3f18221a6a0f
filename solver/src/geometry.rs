//! The geometry trait: what the solver needs to know about a shape space.
//!
//! Implemented by the generated swimmers (`gaitspline-generated`, the `swimmer!` macro, the
//! `build.rs` path) and by the closed-form test geometries in [`crate::testgeom`]. Everything is
//! generic over the [`Scalar`] so that dual numbers flow through the same code.
//!
//! Index conventions (Lee; see `docs/splines.md` §0):
//! - `christoffel[k][i][j]` = Γᵏᵢⱼ = ½ gᵏˡ(∂ᵢgⱼₗ + ∂ⱼgᵢₗ − ∂ₗgᵢⱼ);
//! - `riemann[l][i][j][k]` = R_ijkˡ with R(∂ᵢ,∂ⱼ)∂ₖ = R_ijkˡ ∂ₗ,
//!   R_ijkˡ = ∂ᵢΓˡⱼₖ − ∂ⱼΓˡᵢₖ + Γᵐⱼₖ Γˡᵢₘ − Γᵐᵢₖ Γˡⱼₘ;
//! - `h_inv[i][j]` = hⁱʲ, the inverse of the induced metric h = M g̃ M;
//! - `nabla_h_inv[k][i][j]` = (∇ₖh*)ⁱʲ = ∂ₖhⁱʲ + Γⁱₖₘ hᵐʲ + Γʲₖₘ hⁱᵐ.

use crate::scalar::Scalar;

/// An `N × N` matrix as nested arrays (row-major: `m[row][col]`).
pub type Mat<S, const N: usize> = [[S; N]; N];
/// A rank-3 array `t[a][b][c]`.
pub type Tensor3<S, const N: usize> = [[[S; N]; N]; N];
/// A rank-4 array `t[a][b][c][d]`.
pub type Tensor4<S, const N: usize> = [[[[S; N]; N]; N]; N];

// What an evaluation fills in, the fluid model and a system's static facts are defined once in
// `gaitspline-vocab`, shared with the code generator; `Level::stages` is the evaluation contract
// (its stages in order, and their checks) that every geometry of the code generator follows.
pub use gaitspline_vocab::{Fluid, Level, SystemInfo};

/// The geometry at one shape, to the requested [`Level`].
#[derive(Clone, Copy, Debug)]
pub struct GeometryJet<S, const N: usize> {
    /// The metric gᵢⱼ.
    pub g: Mat<S, N>,
    /// Its inverse gⁱʲ.
    pub g_inv: Mat<S, N>,
    /// `christoffel[k][i][j]` = Γᵏᵢⱼ.
    pub christoffel: Tensor3<S, N>,
    /// `riemann[l][i][j][k]` = R_ijkˡ.
    pub riemann: Tensor4<S, N>,
    /// `h_inv[i][j]` = hⁱʲ.
    pub h_inv: Mat<S, N>,
    /// `nabla_h_inv[k][i][j]` = (∇ₖh*)ⁱʲ.
    pub nabla_h_inv: Tensor3<S, N>,
}

impl<S: Scalar, const N: usize> GeometryJet<S, N> {
    /// Every entry zero, as a constant: the compiler materializes it as one fill of zeros,
    /// where a nested repeat of a run-time zero cost LLVM seconds per use at `N = 8`.
    pub const ZERO: Self = Self {
        g: [[S::ZERO; N]; N],
        g_inv: [[S::ZERO; N]; N],
        christoffel: [[[S::ZERO; N]; N]; N],
        riemann: [[[[S::ZERO; N]; N]; N]; N],
        h_inv: [[S::ZERO; N]; N],
        nabla_h_inv: [[[S::ZERO; N]; N]; N],
    };
}

impl<S: Scalar, const N: usize> Default for GeometryJet<S, N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// Why a geometry could not be evaluated.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// The metric (or the induced metric) is not positive definite at this shape: the
    /// `pivot`-th pivot of its factorization is `value`.
    #[error("{which} is not positive definite at the shape: pivot {pivot} is {value:e}")]
    NotPositiveDefinite {
        /// `"metric"` or `"induced metric"`.
        which: &'static str,
        /// Index of the failing pivot.
        pivot: usize,
        /// The pivot's value.
        value: f64,
    },
    /// A scalar type declared [`Scalar::LANES`] = `lanes`, the number of lanes of a type that
    /// this geometry was compiled for, but is not that type (a mistaken `Scalar` impl).
    #[error("the scalar type declares {lanes} derivative lanes but is not the type with that many that this geometry was compiled for")]
    ScalarType {
        /// The declared number of lanes.
        lanes: usize,
    },
    /// A non-finite number (NaN or infinity) appeared, e.g. from a non-finite shape.
    #[error("non-finite value in {quantity} at the shape")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
    },
}

impl From<gaitspline_vocab::CheckError> for GeometryError {
    /// A failed check of the evaluation contract ([`gaitspline_vocab::contract`]), with the
    /// same fields.
    fn from(e: gaitspline_vocab::CheckError) -> Self {
        match e {
            gaitspline_vocab::CheckError::NotPositiveDefinite {
                which,
                pivot,
                value,
            } => GeometryError::NotPositiveDefinite {
                which,
                pivot,
                value,
            },
            gaitspline_vocab::CheckError::NonFinite { quantity } => {
                GeometryError::NonFinite { quantity }
            }
        }
    }
}

/// A shape space with a Riemannian metric, its derived geometry and (for swimmers) a local
/// connection. `N` is the shape dimension (number of joints).
///
/// A geometry is an immutable description of a system, so it is `Sync`: the direct landscape
/// evaluates it from two threads at once (`transition::grid::sweep`).
pub trait Geometry<const N: usize>: Sync {
    /// Static facts about the system.
    fn info(&self) -> SystemInfo<N>;

    /// Fill `out` up to `level` at the shape `r`. Entries above `level` are left untouched.
    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError>;

    /// The local connection `A(r)` (3 × N, rows x, y, θ), with body twist ξ = −A(r) ṙ.
    /// Synthetic geometries return zeros.
    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3];
}

/// A geometry evaluation compiled for one scalar `T`: `Geometry::eval` without the receiver.
pub type EvalFn<T, const N: usize> =
    fn(&[T; N], Level, &mut GeometryJet<T, N>) -> Result<(), GeometryError>;

/// Evaluate with `f` (an [`EvalFn`], or any closure), a geometry evaluation compiled for the
/// scalar `T`, arguments given in `S`:
/// what an emitted geometry's `Geometry::eval` calls in its branch for a precompiled scalar
/// (`S::LANES == T::LANES`, a constant in every instantiation). `S` and `T` are the same type
/// there, and `Any` says so without `unsafe`; `None` when they are not (a `Scalar` impl that
/// claims another type's [`Scalar::LANES`]), which the emitted code reports as
/// [`GeometryError::ScalarType`].
#[inline]
pub fn eval_precompiled<S: Scalar, T: Scalar, const N: usize>(
    r: &[S; N],
    level: Level,
    jet: &mut GeometryJet<S, N>,
    f: impl FnOnce(&[T; N], Level, &mut GeometryJet<T, N>) -> Result<(), GeometryError>,
) -> Option<Result<(), GeometryError>> {
    use core::any::Any;
    let r = (r as &dyn Any).downcast_ref::<[T; N]>()?;
    let jet = (jet as &mut dyn Any).downcast_mut::<GeometryJet<T, N>>()?;
    Some(f(r, level, jet))
}
