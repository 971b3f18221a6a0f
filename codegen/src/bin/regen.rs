//! Regenerate the committed `generated/` crate from `specs/*.toml`:
//! `cargo run -p gaitspline-codegen --bin regen`.
//!
//! Writes one module per spec, the registry of bundled systems (which the command line's
//! `--system`, the generated crate's tests and its benches read) and `lib.rs`; removes the
//! modules of specs that are gone. All the work is [`gaitspline_codegen::frontend::regen`].

use gaitspline_codegen::frontend;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    match frontend::regen(&root, &root) {
        Ok(report) => {
            for p in &report.removed {
                println!("removed {}", p.display());
            }
            for p in &report.unchanged {
                println!("unchanged {}", p.display());
            }
            for p in &report.written {
                println!("wrote {}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("regen: {e}");
            ExitCode::FAILURE
        }
    }
}
