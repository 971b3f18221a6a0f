//! The gaitspline shooting solver: optimal gait transitions as geodesics, Riemannian cubics and
//! effort (torque) splines on a swimmer's shape space.
//!
//! The solver depends only on the [`geometry::Geometry`] trait, never on the code generator.

pub mod chain_rule;
pub mod dual;
pub mod erased;
pub mod gait;
pub mod geometry;
pub mod jet;
pub mod ode;
pub mod problem;
pub mod ritz;
pub mod scalar;
pub mod scenario;
pub mod se2;
pub mod shoot;
pub mod stack;
pub mod system;
pub mod testgeom;
pub mod transition;

pub use chain_rule::eval_by_jacobian;
pub use dual::Dual;
pub use erased::{CompiledGeometry, Erased};
pub use gait::{DynGait, Gait, GaitError, GaitLibrary};
pub use geometry::{
    eval_precompiled, EvalFn, Fluid, Geometry, GeometryError, GeometryJet, Level, SystemInfo,
};
pub use jet::{jet_from_metric_derivatives, sym_inverse};
pub use ode::{integrate, OdeError, OdeStats, OdeVector, Step, Tolerances};
pub use scalar::Scalar;
pub use se2::{compose, exp_twist, inverse, reconstruct, relative, Pose};
pub use stack::worker_stack_bytes;
pub use system::{BaseFrame, SystemMeta};
pub use transition::{
    solve_transition, solve_transition_lanes, CostKind, Formulation, FullWidths, ShootingWidths,
    Status, Transition, TransitionError, TransitionOptions,
};
