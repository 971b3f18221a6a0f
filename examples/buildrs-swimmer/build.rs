//! Generates `$OUT_DIR/four_link_tapered.rs` from the example's own spec.

fn main() {
    let result = gaitspline_codegen::Builder::new()
        .spec("specs/four_link_tapered.toml")
        .solver_path("::gaitspline_solver")
        .compile();
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
