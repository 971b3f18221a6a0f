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

/// How much of the geometry an evaluation must fill in.
///
/// Every level has `g`, `g_inv`; all but [`Level::Metric`] have Γ. Above that they branch:
/// the curvature needs the metric's second derivatives, the induced metric only its first, so
/// [`Level::Induced`] (h*, ∇h* without R) costs about as little as [`Level::Christoffel`].
/// Ask with [`Level::has_christoffel`], [`Level::has_curvature`] and [`Level::has_induced`];
/// levels are deliberately not ordered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Level {
    /// `g`, `g_inv`.
    Metric,
    /// … and Γ (geodesics; the direct cost of the Riemannian cubic).
    Christoffel,
    /// … and h*, ∇h*, but not R (the direct cost of the effort spline).
    Induced,
    /// … and R (the Riemannian cubic).
    Curvature,
    /// … and R, h*, ∇h* (the torque / effort spline).
    Effort,
}

impl Level {
    /// Γ is filled in (every level but [`Level::Metric`]).
    #[inline]
    pub const fn has_christoffel(self) -> bool {
        !matches!(self, Level::Metric)
    }
    /// R is filled in ([`Level::Curvature`], [`Level::Effort`]): the metric's second
    /// derivatives are needed.
    #[inline]
    pub const fn has_curvature(self) -> bool {
        matches!(self, Level::Curvature | Level::Effort)
    }
    /// h* and ∇h* are filled in ([`Level::Induced`], [`Level::Effort`]).
    #[inline]
    pub const fn has_induced(self) -> bool {
        matches!(self, Level::Induced | Level::Effort)
    }
}

/// The fluid model a system was derived for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fluid {
    /// Drag-dominated (resistive force theory): the metric is the drag metric D.
    Viscous,
    /// Inertia-dominated (potential flow): the metric is the reduced mass metric M.
    Perfect,
    /// A hand-written or closed-form test geometry.
    Synthetic,
}

/// Static facts about a system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SystemInfo<const N: usize> {
    /// The spec's name, e.g. `three_link_perfect`.
    pub name: &'static str,
    /// Number of links (`N + 1` for a swimmer; 0 for synthetic geometries).
    pub links: usize,
    /// Which fluid model.
    pub fluid: Fluid,
    /// Per-joint `[lo, hi]` limits, if the spec gives any.
    pub joint_limits: Option<[[f64; 2]; N]>,
}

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

impl<S: Scalar, const N: usize> Default for GeometryJet<S, N> {
    fn default() -> Self {
        let z = S::zero();
        Self {
            g: [[z; N]; N],
            g_inv: [[z; N]; N],
            christoffel: [[[z; N]; N]; N],
            riemann: [[[[z; N]; N]; N]; N],
            h_inv: [[z; N]; N],
            nabla_h_inv: [[[z; N]; N]; N],
        }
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
