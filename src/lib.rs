//! gaitspline: optimal gait transitions for planar N-link swimmers.
//!
//! This umbrella crate re-exports the code generator, the solver and the generated swimmers,
//! and holds the command line (`gaitspline inspect | transition | demo | codegen-stats`).

pub use gaitspline_codegen as codegen;
pub use gaitspline_generated as generated;
pub use gaitspline_solver as solver;

pub mod atomic;
pub mod demo;
pub mod error;
pub mod tape_geometry;
