//! Phase 3 of the search, **polish**: the candidates solved exactly on the square free-boundary
//! system and recorded as attempts — the splines' through a multiple shot where the candidate
//! carries interior states ([`spline`], [`multiple`]), the geodesics' by a single shot
//! ([`geodesic`]).

pub(crate) mod geodesic;
pub(crate) mod multiple;
pub(crate) mod spline;
