//! gaitspline: optimal gait transitions for planar N-link swimmers.
pub use gaitspline_codegen as codegen;
pub use gaitspline_generated as generated;
pub use gaitspline_solver as solver;
