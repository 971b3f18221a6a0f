//! Swimmer specs: the TOML description of a planar N-link swimmer, parsed with serde and
//! validated into a [`Spec`].
//!
//! The format is documented in `specs/README.md`. Every rejection is a [`SpecError`] naming the
//! file, the key and what was expected; no input makes this module panic.
//!
//! ```
//! use gaitspline_codegen::spec::{Spec, BaseFrame, FluidSpec};
//! let spec = Spec::from_toml_str(r#"
//!     name = "three_link_viscous"
//!     [body]
//!     links = 3
//!     total_length = 1.0
//!     aspect_ratio = 0.1
//!     [fluid]
//!     model = "viscous"
//!     drag_coefficient = 1.0
//!     drag_ratio = 2.0
//! "#, "inline.toml").unwrap();
//! assert_eq!(spec.shape_dim(), 2);
//! assert_eq!(spec.type_name(), "ThreeLinkViscous");
//! assert_eq!(spec.body.base_frame, BaseFrame::Center);
//! assert!(matches!(spec.fluid, FluidSpec::Viscous { .. }));
//! ```

mod error;
mod raw;
mod validate;

use std::path::Path;

pub use error::SpecError;

/// Largest number of links a spec may have (the symbolic derivation grows quickly with N).
pub const MAX_LINKS: usize = 16;

/// A validated swimmer description.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spec {
    /// `[A-Za-z][A-Za-z0-9_]*`, not a Rust keyword; used as module name (see [`Spec::type_name`]).
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Geometry of the chain.
    pub body: Body,
    /// The fluid model and its parameters.
    pub fluid: FluidSpec,
    /// Cometric and joint limits (defaults: identity, none).
    pub actuation: Actuation,
}

/// Geometry of the chain of `links` elliptical links.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Body {
    /// Number of links N >= 2; the shape space has N - 1 joint angles.
    pub links: usize,
    /// Absolute link lengths ℓ_i = L·w_i/Σw, summing to `total_length` (tail first).
    pub link_lengths: Vec<f64>,
    /// The relative lengths w_i exactly as written in the spec (all 1 by default). The exact
    /// derivation uses these, so that e.g. three equal links get ℓ = 1/3 exactly.
    pub link_weights: Vec<f64>,
    /// L, the sum of the link lengths.
    pub total_length: f64,
    /// ε = b/a of each elliptical link (semi-axes a = ℓ/2, b = ε a).
    pub aspect_ratio: f64,
    /// The body frame in which the connection is expressed.
    pub base_frame: BaseFrame,
}

// The base (body) frame and the fluid model's kind are the vocabulary shared with the solver
// (`gaitspline-vocab`); `BaseFrame::from_name` / `from_index` are what `body.base_frame` accepts.
pub use gaitspline_vocab::{BaseFrame, Fluid, SystemMeta};

/// The fluid model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum FluidSpec {
    /// Resistive force theory: K_i = c·diag(ℓ, kℓ, kℓ³/12).
    Viscous {
        /// c, longitudinal drag per unit length.
        drag_coefficient: f64,
        /// k, lateral / longitudinal drag.
        drag_ratio: f64,
    },
    /// Potential flow around isolated ellipses (Kirchhoff added mass) plus the body's inertia.
    Perfect {
        /// ρ_f.
        fluid_density: f64,
        /// ρ_b, areal density of the links.
        body_density: f64,
    },
}

impl FluidSpec {
    /// The fluid model, without its parameters.
    pub fn fluid(&self) -> Fluid {
        match self {
            FluidSpec::Viscous { .. } => Fluid::Viscous,
            FluidSpec::Perfect { .. } => Fluid::Perfect,
        }
    }

    /// `"viscous"` or `"perfect"`, as in the spec.
    pub fn model_name(&self) -> &'static str {
        self.fluid().name()
    }
}

/// Actuation data used by the torque costs and the solver.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Actuation {
    /// (N-1)×(N-1) symmetric positive definite cometric (identity by default).
    pub cometric: Vec<Vec<f64>>,
    /// One `[lo, hi]` per joint (expanded from a single pair), if limits were given.
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

impl Spec {
    /// Parse and validate a spec from TOML text; `origin` names the source in errors.
    pub fn from_toml_str(src: &str, origin: &str) -> Result<Spec, SpecError> {
        let raw = raw::parse(src, origin)?;
        validate::validate(raw, src, origin)
    }

    /// Read, parse and validate a spec file.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let origin = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        Spec::from_toml_str(&src, &origin)
    }

    /// Dimension of the shape space, N - 1.
    pub fn shape_dim(&self) -> usize {
        self.body.links.saturating_sub(1)
    }

    /// The name in UpperCamelCase, for generated types: `three_link_perfect` → `ThreeLinkPerfect`.
    pub fn type_name(&self) -> String {
        camel_case(&self.name)
    }

    /// The system's metadata, as the solver and the command line know it (and as the generated
    /// registry lists it for a bundled spec).
    pub fn meta(&self) -> SystemMeta {
        SystemMeta {
            name: self.name.clone(),
            links: self.body.links,
            fluid: self.fluid.fluid(),
            link_lengths: self.body.link_lengths.clone(),
            aspect_ratio: self.body.aspect_ratio,
            base_frame: self.body.base_frame,
            joint_limits: self.actuation.joint_limits.clone(),
        }
    }
}

/// `snake_ish_name` → `SnakeIshName` (each `_`-separated part gets an upper-case first letter).
pub(crate) fn camel_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for part in name.split('_') {
        let mut chars = part.chars();
        if let Some(first) = chars.next() {
            out.extend(first.to_uppercase());
            out.push_str(chars.as_str());
        }
    }
    out
}
