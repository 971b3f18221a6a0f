//! gaitspline: optimal gait transitions for planar N-link swimmers.
//!
//! This umbrella crate re-exports the code generator, the solver and the generated swimmers,
//! and holds the command line (`gaitspline inspect | transition | demo | codegen-stats`).

pub use gaitspline_codegen as codegen;
pub use gaitspline_generated as generated;
pub use gaitspline_macros::swimmer;
pub use gaitspline_solver as solver;

pub mod atomic;
pub mod cli;
pub mod codegen_stats;
pub mod demo;
pub mod error;
pub mod inspect;
pub mod landscape_cmd;
pub mod systems;
pub mod tape_geometry;
pub mod transition_cmd;

use cli::{Cli, Command};
use error::CliError;

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Inspect(a) => inspect::run(&a),
        Command::Transition(a) => transition_cmd::run(&a),
        Command::Demo(a) => demo::run(&a),
        Command::CodegenStats(a) => codegen_stats::run(&a),
        Command::Landscape(a) => landscape_cmd::run(&a),
    }
}
