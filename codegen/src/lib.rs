//! gaitspline-codegen: a small exact computer algebra system, the symbolic derivation of planar
//! N-link swimmer physics and geometry, and the emitter of specialized allocation-free Rust.
//!
//! The emitter ([`emit`], [`builder`], [`expand`] and the front end's code generation) is the
//! feature `emit`, on by default. Without it the crate derives specs (what the command line
//! needs at run time) and does not compile syn, quote or prettyplease.

pub mod atomic;
#[cfg(feature = "emit")]
pub mod builder;
pub mod cas;
#[cfg(feature = "emit")]
pub mod emit;
#[cfg(feature = "emit")]
pub mod expand;
pub mod frontend;
pub mod geometry;
pub mod lanes;
pub mod physics;
pub mod spec;

#[cfg(feature = "emit")]
pub use builder::Builder;
