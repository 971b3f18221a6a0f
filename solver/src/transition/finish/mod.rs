//! Phase 4 of the search, **finish**: the attempts turned into a reported
//! [`Transition`](crate::transition::Transition). Splines ([`spline`]) and geodesics
//! ([`geodesic`]) go through the same entry: every distinct optimum described and checked by
//! the one status rule on its own trajectory, the best one picked ([`choose`]), and the
//! transition's status decided by `status::decide_status` on the reported trajectory.
//!
//! [`verify`] picks the integration a spline solution is reported on, [`rule`] how its
//! residual is judged (square system or paper formulation), [`limits`] and [`sample`] what the
//! trajectory is checked against and how it is sampled.

pub(crate) mod choose;
pub(crate) mod constrained;
pub(crate) mod geodesic;
pub(crate) mod limits;
pub(crate) mod rule;
pub(crate) mod sample;
pub(crate) mod spline;
pub(crate) mod verify;
