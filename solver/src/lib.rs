//! The gaitspline shooting solver: optimal gait transitions as geodesics, Riemannian cubics and
//! effort (torque) splines on a swimmer's shape space.
//!
//! The solver depends only on the [`geometry::Geometry`] trait, never on the code generator.

pub mod dual;
pub mod geometry;
pub mod scalar;

pub use dual::Dual;
pub use geometry::{Fluid, Geometry, GeometryError, GeometryJet, Level, SystemInfo};
pub use scalar::Scalar;
