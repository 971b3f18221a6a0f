//! The `gaitspline` command line. See `gaitspline --help` and the README's CLI reference.

use clap::Parser;
use gaitspline::cli::Cli;

fn main() {
    let cli = Cli::parse();
    match gaitspline::run::<gaitspline::systems::Generated>(cli) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.exit_code());
        }
    }
}
