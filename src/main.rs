//! The `gaitspline` command line. See `gaitspline --help` and the README's CLI reference.

use clap::Parser;
use gaitspline::cli::Cli;
use gaitspline::systems::MAX_DIM;

fn main() {
    let cli = Cli::parse();
    // The solver keeps its geometry in fixed-size arrays that grow like N⁴ dual numbers of
    // 2N + 3 lanes: the command runs on a thread with the stack the solver's own threads get at
    // the largest dimension this build dispatches, rather than on whatever the main thread has.
    let worker = std::thread::Builder::new()
        .name("gaitspline".into())
        .stack_size(gaitspline::solver::worker_stack_bytes(MAX_DIM))
        .spawn(move || gaitspline::run::<gaitspline::systems::Generated>(cli));
    let outcome = match worker {
        Ok(handle) => match handle.join() {
            Ok(outcome) => outcome,
            Err(panic) => std::panic::resume_unwind(panic),
        },
        Err(e) => {
            eprintln!("error: cannot start the command's thread: {e}");
            std::process::exit(1);
        }
    };
    if let Err(e) = outcome {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
