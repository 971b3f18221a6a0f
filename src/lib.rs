//! gaitspline: optimal gait transitions for planar N-link swimmers.
//!
//! This umbrella crate re-exports the code generator, the solver, the generated swimmers and
//! the vocabulary the first two share (`gaitspline-vocab`), and holds the command line
//! (`gaitspline inspect | transition | demo | codegen-stats`).
//!
//! The command line and its dependencies (clap, plotters, indicatif, rayon, serde) sit behind
//! the default cargo feature `cli`. A crate that only needs [`swimmer!`], the solver and the
//! generated swimmers depends on `gaitspline` with `default-features = false`.

pub use gaitspline_codegen as codegen;
pub use gaitspline_generated as generated;
pub use gaitspline_macros::swimmer;
pub use gaitspline_solver as solver;
pub use gaitspline_vocab as vocab;

#[cfg(feature = "cli")]
pub mod atomic;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod codegen_stats;
#[cfg(feature = "cli")]
pub mod demo;
#[cfg(feature = "cli")]
pub mod error;
#[cfg(feature = "cli")]
pub mod inspect;
#[cfg(feature = "cli")]
pub mod json;
#[cfg(feature = "cli")]
pub mod landscape_cmd;
#[cfg(feature = "cli")]
pub mod systems;
pub mod tape_geometry;
#[cfg(feature = "cli")]
pub mod transition_cmd;

#[cfg(feature = "cli")]
use cli::{Cli, Command};
#[cfg(feature = "cli")]
use error::CliError;

/// Run a parsed command line, with the systems `B` compiled in (the binary's are
/// [`systems::Generated`]).
///
/// Generic so that the geometry × solver instantiations are compiled where `B` is named, once:
/// in the binary, not in this library or its tests (see [`systems::Bundled`]).
#[cfg(feature = "cli")]
pub fn run<B: systems::Bundled>(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Inspect(a) => inspect::run(&a),
        Command::Transition(a) => transition_cmd::run::<B>(&a),
        Command::Demo(a) => demo::run::<B>(&a),
        Command::CodegenStats(a) => codegen_stats::run(&a),
        Command::Landscape(a) => landscape_cmd::run::<B>(&a),
    }
}
