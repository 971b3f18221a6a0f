//! gaitspline-codegen: a small exact computer algebra system, the symbolic derivation of planar
//! N-link swimmer physics and geometry, and the emitter of specialized allocation-free Rust.

pub mod atomic;
pub mod builder;
pub mod cas;
pub mod emit;
pub mod expand;
pub mod frontend;
pub mod geometry;
pub mod physics;
pub mod spec;

pub use builder::Builder;
