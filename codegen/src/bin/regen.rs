//! Regenerate the committed `generated/` crate from `specs/*.toml`:
//! `cargo run -p gaitspline-codegen --bin regen`.
//!
//! Each file is written atomically (a temporary sibling renamed over it) and only when its
//! content changed, so an interrupted run never leaves a half-written module.

use gaitspline_codegen::{atomic, frontend};
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let files = match frontend::bundle(&root) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("regen: {e}");
            return ExitCode::FAILURE;
        }
    };
    let src = root.join("generated/src");
    // remove stale modules (a spec that was deleted or renamed)
    if let Ok(entries) = std::fs::read_dir(&src) {
        for entry in entries.flatten() {
            let p = entry.path();
            let keep = files.iter().any(|f| root.join(&f.path) == p);
            if !keep && p.extension().is_some_and(|e| e == "rs") {
                if let Err(e) = std::fs::remove_file(&p) {
                    eprintln!("regen: cannot remove stale {}: {e}", p.display());
                    return ExitCode::FAILURE;
                }
                println!("removed {}", p.display());
            }
        }
    }
    for f in &files {
        let p = root.join(&f.path);
        match atomic::write_if_changed(&p, f.contents.as_bytes()) {
            Ok(false) => println!("unchanged {}", f.path.display()),
            Ok(true) => println!("wrote {} ({} bytes)", f.path.display(), f.contents.len()),
            Err(e) => {
                eprintln!("regen: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
