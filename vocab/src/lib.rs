//! gaitspline-vocab: the vocabulary that gaitspline's code generator (`gaitspline-codegen`)
//! and its solver (`gaitspline-solver`) share, defined once so that neither has to convert
//! between two copies — and the solver still never depends on the code generator.
//!
//! - [`contract`] — the evaluation contract: [`Level`] (what an evaluation fills in), the
//!   [`EvalStage`]s each level runs in order ([`Level::stages`]: metric, inverse through a
//!   pivoted factorization with positive pivots, Christoffel symbols, curvature, induced
//!   metric), and the checks between them ([`check_pivots`], [`check_finite`]) with the names
//!   their errors report. The emitted `Geometry::eval`, codegen's tape interpreter and the
//!   command line's run-time tape geometry all follow it.
//! - [`system`] — what a system is besides its geometry: [`Fluid`], [`BaseFrame`] (with the one
//!   parser of a spec's `base_frame`), [`SystemInfo`] (a geometry's fixed-dimension facts) and
//!   [`SystemMeta`] (name, links, fluid, lengths, frame, limits).
//! - [`diagnostics`] — the TOML diagnostics of the spec and gaits file parsers: dotted key
//!   paths and lines from byte spans ([`diagnostics::SourceIndex`]), and the translation of TOML
//!   and serde failures into [`diagnostics::TomlError`]s that name key, line and expectation.
//!
//! The crate depends on nothing but `thiserror`, `serde`, `toml` and `toml_edit`, which both of
//! its dependents use anyway.
//!
//! ```
//! use gaitspline_vocab::{check_pivots, BaseFrame, CheckError, EvalStage, Level};
//! assert_eq!(
//!     Level::Induced.stages(),
//!     [EvalStage::MetricD1, EvalStage::Inverse, EvalStage::Christoffel, EvalStage::Effort]
//! );
//! assert_eq!(
//!     check_pivots([2.0, -1.0]),
//!     Err(CheckError::NotPositiveDefinite { which: "metric", pivot: 1, value: -1.0 })
//! );
//! assert_eq!(BaseFrame::parse("com-mean", 3), Some(BaseFrame::ComMean));
//! assert_eq!(BaseFrame::parse("centre", 3), None);
//! ```

pub mod contract;
pub mod diagnostics;
pub mod system;

pub use contract::{check_finite, check_pivots, CheckError, EvalStage, Level};
pub use system::{BaseFrame, Fluid, SystemInfo, SystemMeta};
