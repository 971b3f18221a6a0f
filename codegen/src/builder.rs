//! The `build.rs` way in (prost-build style): turn spec files into Rust files in `OUT_DIR`.
//!
//! ```no_run
//! // in build.rs's `fn main`:
//! if let Err(e) = gaitspline_codegen::Builder::new()
//!     .spec("specs/my_swimmer.toml")
//!     .compile()
//! {
//!     eprintln!("error: {e}");
//!     std::process::exit(1);
//! }
//! ```
//!
//! and in the crate, `include!(concat!(env!("OUT_DIR"), "/my_swimmer.rs"));` defines the type
//! `MySwimmer`, which implements `gaitspline_solver::Geometry`.
//!
//! Architecture invariant: the builder adds no validation of its own. Every spec goes through
//! [`crate::frontend::generate_from_path`], the front end that the `swimmer!` macro and the
//! committed `generated/` crate use too, so the three accept and reject exactly the same specs
//! with exactly the same messages. What the builder adds is file handling: relative spec paths
//! are taken relative to the current directory (a build script runs in its package's
//! directory), `cargo:rerun-if-changed=` lines, and atomic writes ([`crate::atomic`]: a
//! temporary sibling renamed over the target, skipped when the content is unchanged, so that
//! dependants are not rebuilt).

use crate::emit::EmitOptions;
use crate::frontend::{generate_from_path, CodegenError, Generated};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Configures and runs code generation from a `build.rs`; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    emit: EmitOptions,
    rerun_if_changed: bool,
}

impl Default for Builder {
    fn default() -> Self {
        Self::new()
    }
}

impl Builder {
    /// A builder with no specs, solver path `::gaitspline_solver`, output into `OUT_DIR`, and
    /// `cargo:rerun-if-changed=` lines on.
    pub fn new() -> Self {
        Self {
            specs: Vec::new(),
            out_dir: None,
            emit: EmitOptions::default(),
            rerun_if_changed: true,
        }
    }

    /// Add a spec file (relative paths are relative to the current directory, which for a
    /// build script is the package's directory).
    pub fn spec(mut self, path: impl AsRef<Path>) -> Self {
        self.specs.push(path.as_ref().to_path_buf());
        self
    }

    /// Add several spec files.
    pub fn specs<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        self.specs
            .extend(paths.into_iter().map(|p| p.as_ref().to_path_buf()));
        self
    }

    /// The path of the solver crate in the emitted code (default `::gaitspline_solver`; use
    /// `::gaitspline::solver` when the crate depends on the umbrella crate only).
    pub fn solver_path(mut self, path: impl Into<String>) -> Self {
        self.emit.solver_path = path.into();
        self
    }

    /// Write into `dir` instead of `OUT_DIR` (created if missing).
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Replace all emission options (the solver path included).
    pub fn emit_options(mut self, opts: EmitOptions) -> Self {
        self.emit = opts;
        self
    }

    /// Whether [`Builder::compile`] prints `cargo:rerun-if-changed=` for each spec (default
    /// `true`; turn it off outside build scripts).
    pub fn emit_rerun_if_changed(mut self, on: bool) -> Self {
        self.rerun_if_changed = on;
        self
    }

    /// The emission options in use.
    pub fn options(&self) -> &EmitOptions {
        &self.emit
    }

    /// Run the front end on every spec, in memory, in the order they were added. Stops at the
    /// first rejected spec; two specs with the same module name are an error.
    pub fn generate(&self) -> Result<Vec<Generated>, CodegenError> {
        let mut seen: BTreeMap<String, PathBuf> = BTreeMap::new();
        let mut out = Vec::with_capacity(self.specs.len());
        for path in &self.specs {
            let generated = generate_from_path(path, &self.emit)?;
            if let Some(first) = seen.insert(generated.module_name.clone(), path.clone()) {
                return Err(CodegenError::Io {
                    path: path.display().to_string(),
                    message: format!(
                        "spec name `{}` is already used by {}: both would be written to `{}.rs`",
                        generated.module_name,
                        first.display(),
                        generated.module_name
                    ),
                });
            }
            out.push(generated);
        }
        Ok(out)
    }

    /// Generate every spec and write `<module_name>.rs` for each into the output directory
    /// (`OUT_DIR` unless [`Builder::out_dir`] was given).
    ///
    /// `cargo:rerun-if-changed=` lines are printed before any spec is read, so that fixing a
    /// rejected spec re-runs the build script. Nothing is written unless every spec is accepted.
    pub fn compile(&self) -> Result<(), CodegenError> {
        if self.rerun_if_changed {
            for path in &self.specs {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| CodegenError::Io {
                    path: "$OUT_DIR".to_string(),
                    message: "not set: Builder::compile writes into OUT_DIR, which cargo sets \
                              only for build scripts; call Builder::out_dir outside build.rs"
                        .to_string(),
                })?,
        };
        for g in &self.generate()? {
            write_if_changed(
                &out_dir.join(format!("{}.rs", g.module_name)),
                g.code.as_bytes(),
            )?;
        }
        Ok(())
    }
}

/// Write `bytes` to `path` with [`crate::atomic::write_if_changed`], as a [`CodegenError`].
pub(crate) fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<(), CodegenError> {
    crate::atomic::write_if_changed(path, bytes)
        .map(drop)
        .map_err(|e| CodegenError::Io {
            path: path.display().to_string(),
            message: format!("cannot write the generated code: {}", e.source),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gaitspline-builder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn bundled(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs")
            .join(name)
    }

    #[test]
    fn compile_writes_one_file_per_spec_named_after_the_module() {
        let dir = scratch("compile");
        Builder::new()
            .spec(bundled("three_link_perfect.toml"))
            .spec(bundled("three_link_viscous.toml"))
            .emit_rerun_if_changed(false)
            .out_dir(&dir)
            .compile()
            .unwrap();
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["three_link_perfect.rs", "three_link_viscous.rs"]);
        let code = std::fs::read_to_string(dir.join("three_link_perfect.rs")).unwrap();
        assert!(code.starts_with("// @generated"), "{}", &code[..80]);
        assert!(code.contains("pub struct ThreeLinkPerfect"));
        assert!(code.contains("::gaitspline_solver::Geometry<2>"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn solver_path_reaches_the_emitted_code() {
        let g = Builder::new()
            .spec(bundled("three_link_viscous.toml"))
            .solver_path("::gaitspline::solver")
            .generate()
            .unwrap();
        assert_eq!(g.len(), 1);
        assert!(g[0].code.contains("::gaitspline::solver::Geometry<2>"));
        assert!(!g[0].code.contains("gaitspline_solver"));
    }

    #[test]
    fn a_rejected_spec_writes_nothing() {
        let dir = scratch("rejected");
        let err = Builder::new()
            .spec(bundled("three_link_viscous.toml"))
            .spec("tests/bad_specs/links_one.toml")
            .emit_rerun_if_changed(false)
            .out_dir(&dir)
            .compile()
            .unwrap_err();
        assert!(matches!(err, CodegenError::Spec(_)), "{err}");
        assert!(err.to_string().contains("body.links"), "{err}");
        assert!(
            !dir.exists(),
            "nothing may be written when a spec is rejected"
        );
    }

    #[test]
    fn two_specs_with_one_name_are_rejected() {
        let p = bundled("three_link_viscous.toml");
        let err = Builder::new().spec(&p).spec(&p).generate().unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("`three_link_viscous` is already used")
                && msg.contains("three_link_viscous.rs"),
            "{msg}"
        );
    }

    #[test]
    fn without_out_dir_outside_a_build_script_is_an_error() {
        // Test binaries are not build scripts: cargo does not set OUT_DIR for them (codegen
        // has no build.rs).
        assert!(std::env::var_os("OUT_DIR").is_none());
        let err = Builder::new()
            .spec(bundled("three_link_viscous.toml"))
            .emit_rerun_if_changed(false)
            .compile()
            .unwrap_err();
        assert!(
            matches!(&err, CodegenError::Io { path, .. } if path == "$OUT_DIR"),
            "{err}"
        );
    }

    #[test]
    fn write_if_changed_creates_replaces_and_leaves_no_temporaries() {
        let dir = scratch("write");
        let path = dir.join("a.rs");
        write_if_changed(&path, b"one").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"one");
        write_if_changed(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.rs")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unchanged_content_is_not_rewritten() {
        let dir = scratch("unchanged");
        let path = dir.join("a.rs");
        write_if_changed(&path, b"same").unwrap();
        let before = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        write_if_changed(&path, b"same").unwrap();
        let after = std::fs::metadata(&path).unwrap().modified().unwrap();
        assert_eq!(before, after);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn write_into_a_file_instead_of_a_directory_is_an_error() {
        let dir = scratch("blocked");
        std::fs::create_dir_all(&dir).unwrap();
        let blocker = dir.join("blocker");
        std::fs::write(&blocker, b"x").unwrap();
        let err = write_if_changed(&blocker.join("a.rs"), b"y").unwrap_err();
        assert!(
            matches!(&err, CodegenError::Io { path, .. } if path.ends_with("blocker/a.rs")),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
