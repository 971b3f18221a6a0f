//! The systems the CLI can run: the bundled swimmers (generated code, const-N dispatch) and any
//! spec file (derived at run time into a [`TapeGeometry`]).
//!
//! [`Geometry`] has generic methods, so it is not object safe; a [`SystemVisitor`] is the
//! typed callback through which a command reaches a system with its concrete type and its
//! shape dimension `N` as a constant.

use crate::error::CliError;
use crate::tape_geometry::{EmittedF64, Interpreted, TapeGeometry};
use gaitspline_codegen::frontend::{self, CodegenError};
use gaitspline_codegen::geometry::DerivedGeometry;
use gaitspline_codegen::spec::{Spec, SpecError};
use gaitspline_generated::registry;
use gaitspline_solver::{CompiledGeometry, Erased, Geometry};
use std::path::Path;

pub use gaitspline_solver::{BaseFrame, SystemMeta};

/// Largest shape dimension the run-time dispatch instantiates: six links, or twelve with the
/// feature `large-systems`. The solver is generic over any dimension, and the command line
/// compiles it once per dimension up to this one. Dimensions 6 to 11 are opt-in because they
/// cost more build than all of 1 to 5: the binary alone took 45 s wall (83 s CPU) at 1 to 5 and
/// 115 s (212 s) at 1 to 11 (BENCHMARKS.md, "Twelve links in the command line"). That became
/// possible when the geometry jets were zeroed from a constant ([`gaitspline_solver::GeometryJet::ZERO`]):
/// before, a nested repeat of a run-time zero cost LLVM's stack-move optimization seconds per
/// use at eight links, and a dispatch up to dimension 11 did not finish compiling in 25 minutes.
#[cfg(feature = "large-systems")]
pub const MAX_DIM: usize = 11;
/// Largest shape dimension the run-time dispatch instantiates: six links, or twelve with the
/// feature `large-systems` (see that build's documentation).
#[cfg(not(feature = "large-systems"))]
pub const MAX_DIM: usize = 5;

/// Invoke the macro `$m` with the dimensions `1 ..= MAX_DIM` as literals.
#[cfg(feature = "large-systems")]
macro_rules! dimensions {
    ($m:ident) => {
        $m!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11)
    };
}
/// Invoke the macro `$m` with the dimensions `1 ..= MAX_DIM` as literals.
#[cfg(not(feature = "large-systems"))]
macro_rules! dimensions {
    ($m:ident) => {
        $m!(1, 2, 3, 4, 5)
    };
}

/// What an error says about a dimension above [`MAX_DIM`]: how to get it, if a build can.
fn dimension_hint(n: usize) -> &'static str {
    if n <= 11 && MAX_DIM < 11 {
        "; rebuild with `--features large-systems` for seven to twelve links"
    } else {
        ""
    }
}

/// A typed callback receiving a system's geometry with its dimension as a constant.
///
/// `MG` and `MS` are the dual-number widths of the shooting solver for the geodesic and the
/// splines ([`gaitspline_solver::solve_transition_lanes`], [`lanes`]); they are spelled out at
/// each concrete call site so that the solver is compiled once per problem kind, not once per
/// possible width. Every system arrives as [`Erased`], so a visitor is
/// compiled once per shape dimension.
pub trait SystemVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the concrete geometry.
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output;
}

fn spec_error(e: CodegenError) -> CliError {
    CliError::Spec {
        message: e.to_string(),
    }
}

/// Load and validate a spec file through the code generator's front end, so the command line
/// accepts and rejects exactly the files that `swimmer!`, `Builder` and `regen` do (errors name
/// the file and key; a file that cannot be read is [`CliError::Read`]).
pub fn load_spec(path: &Path) -> Result<Spec, CliError> {
    frontend::load(path).map_err(|e| match e {
        CodegenError::Spec(SpecError::Io { message, .. }) => CliError::Read {
            path: path.to_path_buf(),
            source: std::io::Error::other(message),
        },
        e => spec_error(e),
    })
}

/// Derive the full geometry (physics + Γ, R, h*, ∇h* stages) of a spec at run time: the front
/// end's derivation, without emission.
pub fn derive_spec(spec: &Spec) -> Result<DerivedGeometry, CliError> {
    frontend::derive(spec)
        .map(|d| d.geometry)
        .map_err(spec_error)
}

/// Visit `geom` behind a trait object ([`Erased`]), with the shooting widths of its dimension.
///
/// Every system of shape dimension `N`, bundled or derived at run time, reaches the visitor as
/// the same type `Erased<N, J>`: the visitors (and the whole solver under them) are compiled
/// once per dimension, not once per system, while each evaluation still runs the system's own
/// compiled `f64` or `Dual<J>` code (one indirect call) and the chain rule for the other widths,
/// exactly as the emitted `Geometry::eval` does.
fn visit_erased<
    V: SystemVisitor,
    const N: usize,
    const J: usize,
    const MG: usize,
    const MS: usize,
>(
    visitor: V,
    meta: &SystemMeta,
    geom: &dyn CompiledGeometry<N, J>,
) -> V::Output {
    visitor.visit::<N, MG, MS, _>(meta, &Erased(geom))
}

/// [`visit_erased`] with the widths of [`lanes`] for the literal dimension `$n`.
macro_rules! visit_erased {
    ($visitor:expr, $meta:expr, $geom:expr, $n:literal) => {
        visit_erased::<
            _,
            $n,
            { lanes::jacobian($n) },
            { lanes::geodesic($n) },
            { lanes::spline($n) },
        >($visitor, $meta, $geom)
    };
}

/// The run-time geometry of `spec` from its derivation, with the joint limits given (the
/// spec's own, `meta.joint_limits_array()`, or `None` to impose none).
pub fn spec_tapes<const N: usize>(
    spec: &Spec,
    derived: DerivedGeometry,
    joint_limits: Option<[[f64; 2]; N]>,
) -> Result<TapeGeometry<N>, CliError> {
    let meta = spec.meta();
    TapeGeometry::new(
        derived,
        &meta.name,
        meta.links,
        meta.fluid,
        joint_limits,
        &spec.actuation.cometric,
    )
    .map_err(|e| CliError::Spec {
        message: e.to_string(),
    })
}

/// Visit the run-time geometry of a spec file, dispatching its dimension to a constant.
pub fn visit_spec<V: SystemVisitor>(spec: &Spec, visitor: V) -> Result<V::Output, CliError> {
    let meta = spec.meta();
    let derived = derive_spec(spec)?;
    macro_rules! go {
        ($($n:literal),*) => {
            match meta.dim() {
                $($n => {
                    let g = spec_tapes::<$n>(spec, derived, meta.joint_limits_array::<$n>())?;
                    Ok(visit_erased!(visitor, &meta, &Interpreted(&g), $n))
                })*
                n => Err(CliError::Unsupported {
                    message: format!(
                        "{}: shape dimension {n} is above the supported maximum {MAX_DIM}{}",
                        meta.name,
                        dimension_hint(n)
                    ),
                }),
            }
        };
    }
    dimensions!(go)
}

/// The names of the bundled systems, from the generated registry (one per spec in `specs/`).
pub fn bundled_names() -> Vec<&'static str> {
    registry::NAMES.to_vec()
}

/// The specs of `specs/large/` (seven to twelve links) as (name, path, text): not emitted into
/// `gaitspline-generated`, compiled into the command line as text, and derived at run time
/// when named (`--system`, `demo --links`).
pub const LARGE_SPECS: [(&str, &str, &str); 12] = {
    macro_rules! large {
        ($($name:literal),*) => {
            [$(($name, concat!("specs/large/", $name, ".toml"),
                include_str!(concat!("../specs/large/", $name, ".toml")))),*]
        };
    }
    large!(
        "seven_link_perfect",
        "seven_link_viscous",
        "eight_link_perfect",
        "eight_link_viscous",
        "nine_link_perfect",
        "nine_link_viscous",
        "ten_link_perfect",
        "ten_link_viscous",
        "eleven_link_perfect",
        "eleven_link_viscous",
        "twelve_link_perfect",
        "twelve_link_viscous"
    )
};

/// Every system a command can name: the bundled ones, then those of [`LARGE_SPECS`].
pub fn known_names() -> Vec<&'static str> {
    let mut v = bundled_names();
    v.extend(LARGE_SPECS.iter().map(|(n, _, _)| *n));
    v
}

/// The validated spec of a system of [`LARGE_SPECS`]; `None` for another name.
fn large_spec(name: &str) -> Option<Result<Spec, CliError>> {
    let (_, path, text) = LARGE_SPECS.iter().find(|(n, _, _)| *n == name)?;
    Some(frontend::parse(text, path).map_err(spec_error))
}

fn unknown_system(name: &str) -> CliError {
    CliError::UnknownSystem {
        name: name.to_string(),
        known: known_names().join(", "),
    }
}

/// The validated spec of a bundled system (its text is compiled into the binary), read
/// through the front end.
pub fn bundled_spec(name: &str) -> Result<Spec, CliError> {
    let (_, path, text) = registry::SPECS
        .iter()
        .find(|(n, _, _)| *n == name)
        .ok_or_else(|| unknown_system(name))?;
    frontend::parse(text, path).map_err(spec_error)
}

/// The systems compiled into a command line: a dispatch from a bundled name to its geometry.
///
/// The command line is generic over it, and only the binary names the concrete set
/// ([`Generated`]), so every geometry × solver instantiation is compiled once, in the binary:
/// neither this library nor its unit tests compile it again. A downstream crate can build its
/// own command line over its own emitted swimmers the same way.
pub trait Bundled {
    /// Call `visitor` with the geometry named `name`; `None` for a name not in the set, an
    /// error when a system of the set cannot be built (a spec that no longer derives).
    fn visit<V: SystemVisitor>(name: &str, visitor: V) -> Option<Result<V::Output, CliError>>;
}

/// Largest shape dimension whose bundled systems the command line runs wholly on their emitted
/// code; the larger ones run their `f64` evaluations on the emitted code and their dual numbers
/// on the run-time tapes of their bundled specs ([`EmittedF64`]).
///
/// Measured (BENCHMARKS.md, "Which systems the binary links" and "Emitted f64, tape duals"):
/// for the shape Jacobian the tape's one `Dual<N>` pass beats the emitted code's two or three
/// `Dual<2>` passes at five and six links, while the emitted `f64` evaluation is three times
/// faster than the interpreter's; the six-link torque transition from t₀ = ¼ took 25–30 % less
/// wall time on the pair than on the tapes alone. The generated crate compiles those modules'
/// `f64` code with its feature `large-f64`, which the command line asks for, and their dual
/// width only with `all-systems`, which it does not (26.6 s against 60.8 s of wall time for the
/// generated crate).
pub const EMITTED_MAX_DIM: usize = gaitspline_codegen::frontend::ALWAYS_COMPILED_MAX_DIM;

/// The bundled swimmers of `gaitspline-generated` (one per spec in `specs/`): those of at most
/// [`EMITTED_MAX_DIM`] joint angles on their emitted code, the others on their emitted `f64`
/// code and the run-time tapes of their bundled specs for the dual numbers ([`EmittedF64`]).
///
/// Each geometry runs its emitted `f64` and `Dual<J>` code (see [`lanes`]) or its tape behind a
/// trait object, so the solver is instantiated once per shape dimension, not once per system,
/// and its compile time is bounded whatever the number of systems or shooting unknowns.
pub enum Generated {}

impl Bundled for Generated {
    fn visit<V: SystemVisitor>(name: &str, visitor: V) -> Option<Result<V::Output, CliError>> {
        let meta = registry::meta(name)?;
        // above EMITTED_MAX_DIM: the emitted `f64` code (feature `large-f64`) with the tapes of
        // the bundled spec for the duals
        macro_rules! hybrid {
            ($ty:path, $n:literal) => {
                bundled_spec(name).and_then(|spec| {
                    let derived = derive_spec(&spec)?;
                    let g = spec_tapes::<$n>(&spec, derived, meta.joint_limits_array::<$n>())?;
                    let h = EmittedF64 {
                        emitted: &$ty,
                        tape: &g,
                    };
                    Ok(visit_erased!(visitor, &meta, &h, $n))
                })
            };
        }
        // the arms name only the dimensions of the bundled systems (1 to 3 wholly emitted, 4 and
        // 5 the pair); a path of another dimension is never expanded
        macro_rules! run {
            ($ty:path, 1) => {
                Ok(visit_erased!(visitor, &meta, &$ty, 1))
            };
            ($ty:path, 2) => {
                Ok(visit_erased!(visitor, &meta, &$ty, 2))
            };
            ($ty:path, 3) => {
                Ok(visit_erased!(visitor, &meta, &$ty, 3))
            };
            ($ty:path, 4) => {
                hybrid!($ty, 4)
            };
            ($ty:path, 5) => {
                hybrid!($ty, 5)
            };
            ($ty:path, $n:literal) => {
                Err(CliError::Unsupported {
                    message: format!(
                        "{name}: no emitted code above {EMITTED_MAX_DIM} joint angles"
                    ),
                })
            };
        }
        gaitspline_generated::dispatch_system!(name, run)
    }
}

/// Visit the system a command names: `--system NAME` (one of `B`) or `--spec FILE` (derived at
/// run time); an error when neither is given.
///
/// # Errors
/// [`CliError`] for an unknown system, an unreadable or invalid spec, or no system at all.
pub fn visit_selected<B: Bundled, T, V: SystemVisitor<Output = Result<T, CliError>>>(
    system: Option<&str>,
    spec: Option<&Path>,
    visitor: V,
) -> Result<T, CliError> {
    match (system, spec) {
        (Some(name), _) => visit_bundled::<B, V>(name, visitor)?,
        (None, Some(path)) => visit_spec(&load_spec(path)?, visitor)?,
        (None, None) => Err(CliError::InvalidValue {
            option: "--system",
            message: "give --system NAME or --spec FILE".into(),
        }),
    }
}

/// Visit a system by name: one of `B`, or one of [`LARGE_SPECS`] (derived at run time).
///
/// # Errors
/// [`CliError::UnknownSystem`] for a name in neither; a spec that does not derive (run on its
/// tapes) as [`CliError::Spec`].
pub fn visit_bundled<B: Bundled, V: SystemVisitor>(
    name: &str,
    visitor: V,
) -> Result<V::Output, CliError> {
    if let Some(spec) = large_spec(name) {
        return visit_spec(&spec?, visitor);
    }
    B::visit(name, visitor).ok_or_else(|| unknown_system(name))?
}

/// The dual-number widths: the one each bundled geometry is compiled with in
/// `gaitspline-generated`, and the full shooting widths the command line solves with (served
/// from it by the chain rule): see [`gaitspline_codegen::lanes`].
pub use gaitspline_codegen::lanes;

#[cfg(test)]
mod tests {
    use super::*;
    use gaitspline_codegen::emit::EmitOptions;

    /// Reports what a visit saw: the metadata, the geometry's own info, and its dimension.
    struct Probe;
    impl SystemVisitor for Probe {
        type Output = (SystemMeta, bool, usize);
        fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
            self,
            meta: &SystemMeta,
            geom: &G,
        ) -> Self::Output {
            assert_eq!((MG, MS), (lanes::geodesic(N), lanes::spline(N)));
            (meta.clone(), meta.describes(&geom.info()), N)
        }
    }

    #[test]
    fn every_registered_system_is_visited_with_its_own_metadata() {
        let names = bundled_names();
        assert_eq!(names.len(), registry::COUNT);
        let on_disk = frontend::bundled_specs(Path::new(env!("CARGO_MANIFEST_DIR")))
            .expect("specs/")
            .len();
        assert_eq!(names.len(), on_disk, "one registered system per spec file");
        for name in names {
            let spec = bundled_spec(name).expect("bundled spec validates");
            let meta = registry::meta(name).expect("registered");
            assert_eq!(meta, spec.meta(), "{name}");
            let (seen, describes, n) = visit_bundled::<Generated, _>(name, Probe).expect("visit");
            assert_eq!(seen, meta, "{name}");
            assert!(
                describes,
                "{name}: the geometry's info disagrees with the registry"
            );
            assert_eq!(n, spec.shape_dim(), "{name}");
        }
    }

    /// Every spec of `specs/large/` is compiled in, visited at its own dimension, and named
    /// with its file.
    #[test]
    fn every_large_spec_is_compiled_in_and_visited_at_its_dimension() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/large");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .expect("specs/large")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| p.file_stem().expect("stem").to_string_lossy().into_owned())
            .collect();
        on_disk.sort();
        let mut listed: Vec<String> = LARGE_SPECS.iter().map(|(n, _, _)| n.to_string()).collect();
        listed.sort();
        assert_eq!(listed, on_disk);
        for (name, path, text) in LARGE_SPECS {
            assert_eq!(
                std::fs::read_to_string(dir.join(format!("{name}.toml"))).expect(path),
                text
            );
            let spec = large_spec(name).expect("listed").expect("valid");
            if spec.shape_dim() > MAX_DIM {
                let e = visit_bundled::<Generated, _>(name, Probe).unwrap_err();
                let CliError::Unsupported { message } = &e else {
                    panic!("{name}: {e}");
                };
                let want = format!("above the supported maximum {MAX_DIM}");
                assert!(message.contains(&want), "{message}");
                continue;
            }
            let (seen, describes, n) = visit_bundled::<Generated, _>(name, Probe).expect(name);
            assert_eq!(seen.name, name);
            assert!(describes, "{name}");
            assert_eq!((n, n + 1), (spec.shape_dim(), seen.links), "{name}");
        }
    }

    #[test]
    fn unknown_systems_name_the_registered_ones() {
        for e in [
            visit_bundled::<Generated, _>("no_such_system", Probe).unwrap_err(),
            bundled_spec("no_such_system").unwrap_err(),
        ] {
            let CliError::UnknownSystem { name, known } = &e else {
                panic!("{e}");
            };
            assert_eq!(name, "no_such_system");
            assert!(known.starts_with(&registry::NAMES.join(", ")), "{known}");
            assert!(known.ends_with("twelve_link_viscous"), "{known}");
        }
    }

    /// Every spec the front end's tests use, good or bad: the command line loads and derives it
    /// exactly when the macro's and builder's path (`generate_from_path`) generates it, and
    /// rejects it with the front end's message.
    #[test]
    fn the_command_line_accepts_and_rejects_what_the_front_end_does() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut paths = Vec::new();
        for dir in [
            "codegen/tests/bad_specs",
            "macros/ui-tests/tests/ui/specs",
            "specs",
        ] {
            let mut v: Vec<_> = std::fs::read_dir(root.join(dir))
                .expect(dir)
                .map(|e| e.expect("entry").path())
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect();
            v.sort();
            assert!(!v.is_empty(), "{dir} holds specs");
            paths.extend(v);
        }
        paths.push(root.join("examples/buildrs-swimmer/specs/four_link_tapered.toml"));
        paths.push(root.join("no/such/spec.toml"));
        let (mut accepted, mut rejected) = (0, 0);
        for path in &paths {
            let front = frontend::generate_from_path(path, &EmitOptions::default());
            let cli = load_spec(path).and_then(|s| derive_spec(&s).map(|_| s));
            match (&front, &cli) {
                (Ok(g), Ok(s)) => {
                    assert_eq!(g.module_name, s.name);
                    accepted += 1;
                }
                (Err(f), Err(c)) => {
                    let f = f.to_string();
                    let c = c.to_string();
                    let io = path.ends_with("no/such/spec.toml");
                    assert!(
                        c.contains(&f) || (io && c.contains("cannot read")),
                        "{}: CLI says {c:?}, front end {f:?}",
                        path.display()
                    );
                    rejected += 1;
                }
                _ => panic!(
                    "{}: front end {:?}, CLI {:?}",
                    path.display(),
                    front.as_ref().map(|g| &g.module_name),
                    cli.as_ref().map(|s| &s.name)
                ),
            }
        }
        assert!(
            accepted >= 9 && rejected >= 40,
            "{accepted} accepted, {rejected} rejected"
        );
    }
}
