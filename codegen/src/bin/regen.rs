//! Regenerate the committed `generated/` crate from `specs/*.toml`:
//! `cargo run -p gaitspline-codegen --bin regen`.

use gaitspline_codegen::frontend;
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
        let same = std::fs::read_to_string(&p).is_ok_and(|old| old == f.contents);
        if same {
            println!("unchanged {}", f.path.display());
            continue;
        }
        if let Err(e) = std::fs::write(&p, &f.contents) {
            eprintln!("regen: cannot write {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
        println!("wrote {} ({} bytes)", f.path.display(), f.contents.len());
    }
    ExitCode::SUCCESS
}
