//! The systems the CLI can run: the bundled swimmers (generated code, const-N dispatch) and any
//! spec file (derived at run time into a [`TapeGeometry`]).
//!
//! [`Geometry`] has generic methods, so it is not object safe; a [`SystemVisitor`] is the
//! typed callback through which a command reaches a system with its concrete type and its
//! shape dimension `N` as a constant.

use crate::demo::body::BaseFrame;
use crate::error::CliError;
use crate::tape_geometry::TapeGeometry;
use gaitspline_codegen::cas::Ctx;
use gaitspline_codegen::geometry::{derive, DerivedGeometry, GeometryInput};
use gaitspline_codegen::physics;
use gaitspline_codegen::spec::{self as cspec, FluidSpec, Spec};
use gaitspline_solver::{Fluid, Geometry};
use std::path::Path;

/// Largest shape dimension the run-time dispatch instantiates (six links; the solver itself
/// supports up to 6).
pub const MAX_DIM: usize = 5;

/// What the CLI needs to know about a system besides its geometry.
#[derive(Clone, Debug)]
pub struct SystemMeta {
    /// The spec's name.
    pub name: String,
    /// Number of links.
    pub links: usize,
    /// Fluid model.
    pub fluid: Fluid,
    /// Link lengths (sum = total length).
    pub link_lengths: Vec<f64>,
    /// Semi-minor / semi-major axis ratio of the links.
    pub aspect_ratio: f64,
    /// Base frame of the connection.
    pub base_frame: BaseFrame,
    /// Per-joint limits, if any.
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

impl SystemMeta {
    /// Metadata of a validated spec.
    pub fn from_spec(spec: &Spec) -> Self {
        Self {
            name: spec.name.clone(),
            links: spec.body.links,
            fluid: match spec.fluid {
                FluidSpec::Viscous { .. } => Fluid::Viscous,
                FluidSpec::Perfect { .. } => Fluid::Perfect,
            },
            link_lengths: spec.body.link_lengths.clone(),
            aspect_ratio: spec.body.aspect_ratio,
            base_frame: match spec.body.base_frame {
                cspec::BaseFrame::Center => BaseFrame::Center,
                cspec::BaseFrame::Tail => BaseFrame::Tail,
                cspec::BaseFrame::Head => BaseFrame::Head,
                cspec::BaseFrame::ComMean => BaseFrame::ComMean,
                cspec::BaseFrame::Link(k) => BaseFrame::Link(k),
            },
            joint_limits: spec.actuation.joint_limits.clone(),
        }
    }

    /// Shape dimension N − 1.
    pub fn dim(&self) -> usize {
        self.links.saturating_sub(1)
    }
}

/// A typed callback receiving a system's geometry with its dimension as a constant.
///
/// `MG = N + 1` and `MS = 2N + 2` are the dual-number widths of the shooting solver
/// ([`gaitspline_solver::solve_transition_lanes`]); they are spelled out at each concrete call
/// site so that every geometry is compiled once per problem kind, not once per possible width.
pub trait SystemVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the concrete geometry.
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N> + Sync>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output;
}

/// Load and validate a spec file (errors name the file and key).
pub fn load_spec(path: &Path) -> Result<Spec, CliError> {
    if !path.exists() {
        return Err(CliError::Read {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    Spec::load(path).map_err(|e| CliError::Spec {
        message: e.to_string(),
    })
}

/// Derive the full geometry (physics + Γ, R, h*, ∇h* stages) of a spec at run time.
pub fn derive_spec(spec: &Spec) -> Result<DerivedGeometry, CliError> {
    let mut ctx = Ctx::new();
    let phys = physics::derive(&mut ctx, spec).map_err(|e| CliError::Spec {
        message: e.to_string(),
    })?;
    derive(
        &mut ctx,
        &GeometryInput {
            shape: &phys.shape,
            metric: &phys.metric,
            connection: &phys.connection,
            cometric: &spec.actuation.cometric,
        },
    )
    .map_err(|e| CliError::Spec {
        message: format!("{}: {e}", spec.name),
    })
}

fn limits_array<const N: usize>(l: &Option<Vec<[f64; 2]>>) -> Option<[[f64; 2]; N]> {
    let v = l.as_ref()?;
    <[[f64; 2]; N]>::try_from(v.as_slice()).ok()
}

/// Visit the run-time geometry of a spec file, dispatching its dimension to a constant.
pub fn visit_spec<V: SystemVisitor>(spec: &Spec, visitor: V) -> Result<V::Output, CliError> {
    let meta = SystemMeta::from_spec(spec);
    let derived = derive_spec(spec)?;
    macro_rules! go {
        ($($n:literal),*) => {
            match meta.dim() {
                $($n => {
                    let g = TapeGeometry::<$n>::new(
                        derived,
                        &meta.name,
                        meta.links,
                        meta.fluid,
                        limits_array::<$n>(&meta.joint_limits),
                        &spec.actuation.cometric,
                    )
                    .map_err(|e| CliError::Spec { message: e.to_string() })?;
                    Ok(visitor.visit::<$n, { $n + 1 }, { 2 * $n + 2 }, _>(&meta, &g))
                })*
                n => Err(CliError::Unsupported {
                    message: format!(
                        "{}: shape dimension {n} is above the supported maximum {MAX_DIM}",
                        meta.name
                    ),
                }),
            }
        };
    }
    go!(1, 2, 3, 4, 5)
}

/// The bundled specs (name, TOML text), compiled into the binary.
pub const BUNDLED_SPECS: [(&str, &str); 8] = [
    (
        "three_link_viscous",
        include_str!("../specs/three_link_viscous.toml"),
    ),
    (
        "three_link_perfect",
        include_str!("../specs/three_link_perfect.toml"),
    ),
    (
        "four_link_viscous",
        include_str!("../specs/four_link_viscous.toml"),
    ),
    (
        "four_link_perfect",
        include_str!("../specs/four_link_perfect.toml"),
    ),
    (
        "five_link_viscous",
        include_str!("../specs/five_link_viscous.toml"),
    ),
    (
        "five_link_perfect",
        include_str!("../specs/five_link_perfect.toml"),
    ),
    (
        "six_link_viscous",
        include_str!("../specs/six_link_viscous.toml"),
    ),
    (
        "six_link_perfect",
        include_str!("../specs/six_link_perfect.toml"),
    ),
];

/// The names of the bundled systems.
pub fn bundled_names() -> Vec<&'static str> {
    BUNDLED_SPECS.iter().map(|(n, _)| *n).collect()
}

/// The validated spec of a bundled system.
pub fn bundled_spec(name: &str) -> Result<Spec, CliError> {
    let (n, text) = BUNDLED_SPECS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| CliError::UnknownSystem {
            name: name.to_string(),
            known: bundled_names().join(", "),
        })?;
    Spec::from_toml_str(text, &format!("specs/{n}.toml")).map_err(|e| CliError::Spec {
        message: e.to_string(),
    })
}

/// Visit a bundled system by name.
///
/// The paper's three-link swimmers run on their generated (emitted, allocation-free) code from
/// `gaitspline-generated`; the other bundled specs are derived at run time into a
/// [`TapeGeometry`] (a second or so for six links). This keeps the binary's compile time in
/// check: the solver instantiates every geometry with a dual-number type per shooting system,
/// and the emitted code of the larger swimmers is tens of thousands of lines.
pub fn visit_bundled<V: SystemVisitor>(name: &str, visitor: V) -> Result<V::Output, CliError> {
    use gaitspline_generated as g;
    let spec = bundled_spec(name)?;
    let meta = SystemMeta::from_spec(&spec);
    Ok(match name {
        "three_link_viscous" => visitor.visit::<2, 3, 6, _>(&meta, &g::ThreeLinkViscous),
        "three_link_perfect" => visitor.visit::<2, 3, 6, _>(&meta, &g::ThreeLinkPerfect),
        _ => return visit_spec(&spec, visitor),
    })
}
