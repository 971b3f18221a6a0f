//! The direct (Ritz) approximation of the fixed-end spline problems: the global phase's cheap,
//! well-conditioned map of the value landscape.
//!
//! Shooting the fixed-end problem integrates the costate equations, which are unstable over
//! long arcs; minimizing the cost directly over a family of curves that meet the boundary data
//! (the cubic Hermite curve plus polynomial bubble modes, [`Basis`]) needs only the metric and
//! Christoffel symbols (the effort spline: the induced metric) at quadrature nodes, is well
//! conditioned for every duration, and converges spectrally in the number of modes for smooth
//! optima. Its minima rank the basins; [`crate::transition`] polishes them exactly by shooting,
//! from the costates of the direct solution ([`FixedEnds::start_derivatives`]).
//!
//! The geodesics' fixed-end problem is minimized the same way ([`GeodesicEnds`]: the energy on
//! the straight segment plus end-vanishing modes), where shooting the initial velocity stalls
//! at a fold of the geodesic branch.

mod basis;
mod fixed_ends;
mod gauss_newton;
mod geodesic;
mod quadrature;

pub use basis::{bubble, hermite_weights, Basis};
pub use fixed_ends::{ConstantCometric, FixedEnds, RitzError};
pub use gauss_newton::Workspace;
pub use geodesic::{end_mode, GeodesicBasis, GeodesicEnds};
pub use quadrature::gauss_legendre;
