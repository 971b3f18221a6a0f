//! The one front end shared by the `swimmer!` macro, the `build.rs` builder, the `regen` binary
//! and the CLI: parse → validate → derive the physics → derive the geometry → emit. All entry
//! points accept and reject exactly the same specs.

use crate::cas::{Ctx, TapeStats};
use crate::emit::registry::{emit_registry, RegistryEntry};
use crate::emit::{self, EmitError, EmitMeta, EmitOptions};
use crate::geometry::{self, DeriveError, DerivedGeometry, GeometryInput};
use crate::physics::{self, Physics, PhysicsError};
use crate::spec::{Spec, SpecError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One system's generated code and its statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated {
    /// The formatted Rust source (starts with the `@generated` header).
    pub code: String,
    /// The emitted type, e.g. `ThreeLinkPerfect`.
    pub type_name: String,
    /// The module name, e.g. `three_link_perfect` (the spec's name).
    pub module_name: String,
    /// Instruction statistics per derived quantity (`metric`, `metric_d1`, `metric_d2`,
    /// `inverse`, `christoffel`, `curvature`, `effort`, `connection`).
    pub stats: BTreeMap<String, TapeStats>,
}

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

fn meta(spec: &Spec, label: String) -> EmitMeta {
    EmitMeta {
        system: spec.meta(),
        type_name: spec.type_name(),
        description: spec.description.clone(),
        spec_label: label,
    }
}

fn generate_labelled(
    spec: &Spec,
    opts: &EmitOptions,
    label: String,
) -> Result<Generated, CodegenError> {
    let d = derive(spec)?;
    let meta = meta(spec, label);
    let code =
        emit::emit_system(&meta, &d.geometry, opts).map_err(|source| CodegenError::Emit {
            spec: spec.name.clone(),
            source,
        })?;
    Ok(Generated {
        code,
        type_name: meta.type_name,
        module_name: spec.name.clone(),
        stats: d.geometry.stats(),
    })
}

/// Generate the code of a validated spec. The header names `opts.spec_label`, or
/// `<name>.toml` when unset.
pub fn generate(spec: &Spec, opts: &EmitOptions) -> Result<Generated, CodegenError> {
    let label = opts
        .spec_label
        .clone()
        .unwrap_or_else(|| format!("{}.toml", spec.name));
    generate_labelled(spec, opts, label)
}

/// Load, validate and generate a spec file. The header names `opts.spec_label`, or the file's
/// name when unset (never an absolute path, so the output does not depend on the checkout).
pub fn generate_from_path(path: &Path, opts: &EmitOptions) -> Result<Generated, CodegenError> {
    let spec = load(path)?;
    let label = opts.spec_label.clone().unwrap_or_else(|| {
        path.file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("{}.toml", spec.name))
    });
    generate_labelled(&spec, opts, label)
}

/// One file of the committed `generated` crate.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleFile {
    /// Path relative to the workspace root (`generated/src/three_link_perfect.rs`).
    pub path: PathBuf,
    /// Contents.
    pub contents: String,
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

/// Largest shape dimension whose emitted module the generated crate always compiles. The larger
/// systems' modules are compiled only with its feature [`ALL_SYSTEMS_FEATURE`] (on by default):
/// the command line runs them on the run-time tapes, which were measured as fast or faster there
/// (BENCHMARKS.md, "Which systems the binary links"), so a first build of the command line does not
/// compile code it never calls. `build.rs` and `swimmer!` users are unaffected: they emit their own.
pub const ALWAYS_COMPILED_MAX_DIM: usize = 3;

/// The generated crate's feature that compiles every bundled module (see
/// [`ALWAYS_COMPILED_MAX_DIM`]).
pub const ALL_SYSTEMS_FEATURE: &str = "all-systems";

/// Module names that the generated crate uses for files of its own.
pub const RESERVED_MODULES: [&str; 2] = ["lib", "registry"];

/// Everything `regen` writes into `generated/src/` for the specs in `workspace_root/specs`: one
/// module per spec, the registry of bundled systems (`registry.rs`) and `lib.rs`. Paths are
/// relative to the workspace root. The drift test calls this too, so what is committed is
/// exactly what this returns.
pub fn bundle(workspace_root: &Path) -> Result<Vec<BundleFile>, CodegenError> {
    let opts = EmitOptions::default().with_solver_path("::gaitspline_solver");
    let mut files = Vec::new();
    let mut lib = String::new();
    lib.push_str(&format!(
        "// @generated by gaitspline-codegen {} from specs/*.toml — do not edit; run `cargo run -p gaitspline-codegen --bin regen`\n",
        emit::VERSION
    ));
    lib.push_str("//! Committed generated geometry of gaitspline's bundled swimmers.\n//!\n");
    lib.push_str(
        "//! Every module is emitted by `gaitspline-codegen` from the spec of the same name in\n",
    );
    lib.push_str("//! `specs/`; each type implements `gaitspline_solver::Geometry<N>`. [`registry`] lists them\n");
    lib.push_str("//! all. Never edit these files: run `cargo run -p gaitspline-codegen --bin regen` after\n");
    lib.push_str("//! changing, adding or removing a spec, or changing the generator.\n//!\n");
    lib.push_str(&format!(
        "//! The modules of systems with more than {ALWAYS_COMPILED_MAX_DIM} joint angles are compiled only with the\n//! feature `{ALL_SYSTEMS_FEATURE}` (default); without it, [`registry`] still lists every system and its spec.\n\n"
    ));
    lib.push_str(
        "#[rustfmt::skip] // written by regen, guarded by the drift test\npub mod registry;\n\n",
    );
    let mut reexports = String::new();
    let mut seen: BTreeMap<String, String> = RESERVED_MODULES
        .iter()
        .map(|m| (m.to_string(), format!("generated/src/{m}.rs")))
        .collect();
    let mut entries = Vec::new();
    for path in bundled_specs(workspace_root)? {
        let file = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let spec_path = format!("specs/{file}");
        let spec = load(&path)?;
        if let Some(other) = seen.insert(spec.name.clone(), spec_path.clone()) {
            return Err(CodegenError::NameClash {
                path: spec_path,
                name: spec.name,
                other,
            });
        }
        let opts = opts
            .clone()
            .with_precompiled_lanes(emit::lanes::precompiled(spec.shape_dim()));
        let g = generate_labelled(&spec, &opts, spec_path.clone())?;
        let gate = if spec.shape_dim() > ALWAYS_COMPILED_MAX_DIM {
            format!("#[cfg(feature = \"{ALL_SYSTEMS_FEATURE}\")]\n")
        } else {
            String::new()
        };
        lib.push_str(&format!(
            "/// `{}`: {} links, {} fluid, {} joint angles (from `{}`).\n{gate}#[rustfmt::skip] // prettyplease output, guarded by the drift test\npub mod {};\n",
            spec.name,
            spec.body.links,
            spec.fluid.model_name(),
            spec.shape_dim(),
            spec_path,
            g.module_name
        ));
        reexports.push_str(&format!(
            "{gate}pub use {}::{};\n",
            g.module_name, g.type_name
        ));
        files.push(BundleFile {
            path: PathBuf::from("generated/src").join(format!("{}.rs", g.module_name)),
            contents: g.code,
        });
        entries.push(RegistryEntry {
            spec,
            spec_path,
            precompiled_lanes: opts.precompiled_lanes.unwrap_or_default(),
        });
    }
    lib.push('\n');
    lib.push_str(&reexports);
    entries
        .sort_by(|a, b| (a.spec.body.links, &a.spec.name).cmp(&(b.spec.body.links, &b.spec.name)));
    let registry = emit_registry(&entries).map_err(|source| CodegenError::Emit {
        spec: "specs/*.toml (registry)".to_string(),
        source,
    })?;
    files.push(BundleFile {
        path: PathBuf::from("generated/src/registry.rs"),
        contents: registry,
    });
    files.push(BundleFile {
        path: PathBuf::from("generated/src/lib.rs"),
        contents: lib,
    });
    Ok(files)
}

/// What [`regen`] did to each file, by path relative to the output root.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RegenReport {
    /// Files written because they were new or differed.
    pub written: Vec<PathBuf>,
    /// Files that already held exactly the generated bytes.
    pub unchanged: Vec<PathBuf>,
    /// Stale `.rs` files in `generated/src` (a spec deleted or renamed), removed.
    pub removed: Vec<PathBuf>,
}

/// Regenerate the bundled crate: run [`bundle`] on the specs of `workspace_root` and write the
/// files under `out_root` (the same directory for `regen`; a scratch directory in tests).
/// Every file is written through a temporary and a rename, and only if it changed; `.rs` files
/// in `out_root/generated/src` that are no longer generated are removed. Nothing is written
/// unless every spec is accepted.
pub fn regen(workspace_root: &Path, out_root: &Path) -> Result<RegenReport, CodegenError> {
    let files = bundle(workspace_root)?;
    let mut report = RegenReport::default();
    let src = out_root.join("generated/src");
    if let Ok(entries) = std::fs::read_dir(&src) {
        for entry in entries.flatten() {
            let p = entry.path();
            let keep = files.iter().any(|f| out_root.join(&f.path) == p);
            if !keep && p.extension().is_some_and(|e| e == "rs") {
                std::fs::remove_file(&p).map_err(|e| CodegenError::Io {
                    path: p.display().to_string(),
                    message: format!("cannot remove the stale generated file: {e}"),
                })?;
                report
                    .removed
                    .push(p.strip_prefix(out_root).unwrap_or(&p).to_path_buf());
            }
        }
    }
    for f in &files {
        let p = out_root.join(&f.path);
        if std::fs::read(&p).is_ok_and(|old| old == f.contents.as_bytes()) {
            report.unchanged.push(f.path.clone());
        } else {
            crate::builder::write_if_changed(&p, f.contents.as_bytes())?;
            report.written.push(f.path.clone());
        }
    }
    Ok(report)
}
