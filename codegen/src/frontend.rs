//! The one front end shared by the `swimmer!` macro, the `build.rs` builder, the `regen` binary
//! and the CLI: parse → validate → derive the physics → derive the geometry → emit. All entry
//! points accept and reject exactly the same specs.
//!
//! Reading and deriving need only the computer algebra; generating code ([`generate`],
//! [`bundle`], [`regen`], in `frontend/generate.rs`) needs the feature `emit` (on by default),
//! which brings syn, quote and prettyplease. The command line derives specs at run time
//! without it.

use crate::cas::Ctx;
#[cfg(feature = "emit")]
use crate::emit::EmitError;
use crate::geometry::{self, DeriveError, DerivedGeometry, GeometryInput};
use crate::physics::{self, Physics, PhysicsError};
use crate::spec::{Spec, SpecError};
use std::path::{Path, PathBuf};

#[cfg(feature = "emit")]
mod generate;
#[cfg(feature = "emit")]
pub use generate::{
    bundle, generate, generate_from_path, regen, BundleFile, Generated, RegenReport,
};

/// Why code generation failed. Each variant names the spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CodegenError {
    /// The spec was rejected.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The physics could not be derived.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// The geometry could not be derived.
    #[error("deriving the geometry of `{spec}` failed: {source}")]
    Geometry {
        /// The spec's name.
        spec: String,
        /// Why.
        #[source]
        source: DeriveError,
    },
    /// The code could not be emitted.
    #[cfg(feature = "emit")]
    #[error("emitting code for `{spec}` failed: {source}")]
    Emit {
        /// The spec's name.
        spec: String,
        /// Why.
        #[source]
        source: EmitError,
    },
    /// Two bundled specs, or a spec and a file of the generated crate, would be written to the
    /// same module.
    #[error("{path}: spec name `{name}` is already used by {other}: both would be `generated/src/{name}.rs`")]
    NameClash {
        /// The later spec file.
        path: String,
        /// The clashing name.
        name: String,
        /// The earlier spec file, or the generated file of that name.
        other: String,
    },
    /// A file or directory could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

/// The symbolic physics and derived geometry of a spec, with the context holding them.
pub struct Derivation {
    /// The expression arena of the physics.
    pub ctx: Ctx,
    /// Connection and metric.
    pub physics: Physics,
    /// Every derived stage.
    pub geometry: DerivedGeometry,
}

/// Load and validate a spec file: how every entry point (macro, builder, `regen`, the command
/// line) reads a spec, so they reject the same files with the same messages.
pub fn load(path: &Path) -> Result<Spec, CodegenError> {
    Ok(Spec::load(path)?)
}

/// Parse and validate spec text; `origin` names the source in error messages.
pub fn parse(text: &str, origin: &str) -> Result<Spec, CodegenError> {
    Ok(Spec::from_toml_str(text, origin)?)
}

/// Derive physics and geometry (no emission): for statistics, `inspect`, the command line's
/// run-time geometry and tests.
pub fn derive(spec: &Spec) -> Result<Derivation, CodegenError> {
    let mut ctx = Ctx::new();
    let physics = physics::derive(&mut ctx, spec)?;
    let input = GeometryInput {
        shape: &physics.shape,
        metric: &physics.metric,
        connection: &physics.connection,
        cometric: &spec.actuation.cometric,
    };
    let geometry = geometry::derive(&mut ctx, &input).map_err(|source| CodegenError::Geometry {
        spec: spec.name.clone(),
        source,
    })?;
    Ok(Derivation {
        ctx,
        physics,
        geometry,
    })
}

/// The bundled specs (`specs/*.toml`), sorted by file name.
pub fn bundled_specs(workspace_root: &Path) -> Result<Vec<PathBuf>, CodegenError> {
    let dir = workspace_root.join("specs");
    let io = |e: std::io::Error| CodegenError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    let mut v = Vec::new();
    for entry in std::fs::read_dir(&dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.extension().is_some_and(|e| e == "toml") && p.is_file() {
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}

/// Largest shape dimension whose emitted module the generated crate always compiles whole. The
/// larger systems' modules are compiled with its feature [`LARGE_F64_FEATURE`] (their `f64`
/// evaluation only) and [`ALL_SYSTEMS_FEATURE`] (on by default; also their precompiled dual
/// width): the command line evaluates their dual numbers on the run-time tapes, whose one
/// `Dual<N>` pass was measured faster there than the emitted code's `Dual<2>` passes, and their
/// `f64` on the emitted code, three times faster than the interpreter (BENCHMARKS.md, "Which
/// systems the binary links", "Emitted f64, tape duals"); so a first build of the command line
/// does not compile code it never calls. `build.rs` and `swimmer!` users are unaffected: they
/// emit their own.
pub const ALWAYS_COMPILED_MAX_DIM: usize = 3;

/// The generated crate's feature that compiles every bundled module whole (see
/// [`ALWAYS_COMPILED_MAX_DIM`]); it implies [`LARGE_F64_FEATURE`].
pub const ALL_SYSTEMS_FEATURE: &str = "all-systems";

/// The generated crate's feature that compiles the larger bundled modules with their `f64`
/// evaluation only (see [`ALWAYS_COMPILED_MAX_DIM`]): what the command line asks for.
pub const LARGE_F64_FEATURE: &str = "large-f64";

/// Module names that the generated crate uses for files of its own.
pub const RESERVED_MODULES: [&str; 2] = ["lib", "registry"];
