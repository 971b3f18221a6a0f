//! Symbolic derivation of the local connection A(r) and the shape-space metric of a planar
//! N-link swimmer (`docs/physics.md`, sysplotter conventions).
//!
//! [`derive()`] builds, exactly (rational constants and π), for the joint-angle symbols
//! `a1 … a{N−1}`:
//!
//! 1. the full link Jacobians 𝒥ᵢ = [Ad_{gᵢ⁻¹} | Jᵢ] relative to the spec's base frame
//!    (module `kinematics`);
//! 2. the per-link body-frame matrices Kᵢ of the fluid model (module `fluid`);
//! 3. the pull-back 𝕂 = Σᵢ 𝒥ᵢᵀ Kᵢ 𝒥ᵢ (upper triangle only, mirrored);
//! 4. the reduction A = K_gg⁻¹ K_gr and metric = K_rr − K_grᵀ K_gg⁻¹ K_gr through
//!    [`SymMatrix::schur_complement`] (one shared 1/det K_gg).
//!
//! ```
//! use gaitspline_codegen::{cas::Ctx, physics, spec::Spec};
//! let spec = Spec::load(std::path::Path::new(concat!(
//!     env!("CARGO_MANIFEST_DIR"), "/../specs/three_link_viscous.toml"))).unwrap();
//! let (a, metric) = physics::evaluate(&spec, &[0.0, 0.0]).unwrap();
//! assert!((a[2][1] - 7.0 / 27.0).abs() < 1e-14);   // rotational row (−7/27, 7/27)
//! assert!((metric[0][1] - metric[1][0]).abs() < 1e-18);
//! ```

mod fluid;
mod kinematics;

use crate::cas::{CasError, Ctx, Expr, SymMatrix, Tape};
use crate::spec::{BaseFrame, Spec};

/// The derived physics of a swimmer, as expressions in one [`Ctx`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Physics {
    /// The joint-angle symbols `a1 … a{N−1}` (shape coordinates r).
    pub shape: Vec<Expr>,
    /// The local connection A(r), 3 × (N−1), rows (x, y, θ); base twist ξ = −A ṙ.
    pub connection: SymMatrix,
    /// The metric (viscous: drag metric D; perfect fluid: mass metric M), (N−1) × (N−1),
    /// structurally symmetric (entry (j, i) is the same expression as (i, j)).
    pub metric: SymMatrix,
}

/// Why the physics could not be derived or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// The computer algebra failed (e.g. a degenerate K_gg).
    #[error("deriving the physics of `{spec}` failed in the computer algebra: {source}")]
    Cas {
        /// The spec's name.
        spec: String,
        /// The CAS error.
        #[source]
        source: CasError,
    },
    /// A shape vector of the wrong length was given.
    #[error("swimmer `{spec}` has {expected} joint angles, but the shape has {got}")]
    ShapeLength {
        /// The spec's name.
        spec: String,
        /// N − 1.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A joint angle is NaN or infinite.
    #[error("joint angle a{index} = {value} of swimmer `{spec}` is not finite")]
    NonFiniteShape {
        /// The spec's name.
        spec: String,
        /// 1-based joint index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A hand-built [`Spec`] violates an invariant that [`Spec::load`] guarantees.
    #[error("swimmer `{spec}` is inconsistent: {reason}")]
    InconsistentSpec {
        /// The spec's name.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// The evaluated connection or metric is not finite (overflowing parameters).
    #[error("evaluating the {what} of swimmer `{spec}` gave a non-finite value")]
    NonFiniteResult {
        /// The spec's name.
        spec: String,
        /// `"connection"` or `"metric"`.
        what: &'static str,
    },
}

/// A dense row-major matrix of numbers, as returned by [`evaluate`].
pub type Matrix = Vec<Vec<f64>>;

/// The joint-angle symbols `a1 … a{m}` in `ctx`.
pub fn shape_symbols(ctx: &mut Ctx, m: usize) -> Vec<Expr> {
    (1..=m).map(|j| ctx.symbol(&format!("a{j}"))).collect()
}

/// Derive the connection and metric of `spec` symbolically in `ctx`.
pub fn derive(ctx: &mut Ctx, spec: &Spec) -> Result<Physics, PhysicsError> {
    check_consistent(spec)?;
    derive_inner(ctx, spec).map_err(|source| PhysicsError::Cas {
        spec: spec.name.clone(),
        source,
    })
}

/// The invariants of a loaded spec that the derivation relies on (a `Spec` can also be built
/// by hand).
fn check_consistent(spec: &Spec) -> Result<(), PhysicsError> {
    let b = &spec.body;
    let reason = if b.links < 2 {
        Some(format!("{} links (need at least 2)", b.links))
    } else if b.link_weights.len() != b.links {
        Some(format!(
            "{} link weights for {} links",
            b.link_weights.len(),
            b.links
        ))
    } else if let BaseFrame::Link(k) = b.base_frame {
        (!(1..=b.links).contains(&k)).then(|| format!("base frame link {k} of {} links", b.links))
    } else {
        None
    };
    match reason {
        Some(reason) => Err(PhysicsError::InconsistentSpec {
            spec: spec.name.clone(),
            reason,
        }),
        None => Ok(()),
    }
}

fn derive_inner(ctx: &mut Ctx, spec: &Spec) -> Result<Physics, CasError> {
    let n = spec.body.links;
    let m = n - 1;
    let shape = shape_symbols(ctx, m);
    // Exact link lengths ℓᵢ = L·wᵢ/Σw from the decimals written in the spec.
    let total = ctx.decimal(spec.body.total_length)?;
    let weights = spec
        .body
        .link_weights
        .iter()
        .map(|&w| ctx.decimal(w))
        .collect::<Result<Vec<_>, _>>()?;
    let weight_sum = ctx.sum(&weights);
    let scale = ctx.div(total, weight_sum)?;
    let lengths: Vec<Expr> = weights.iter().map(|&w| ctx.mul(scale, w)).collect();

    let jac = kinematics::link_jacobians(ctx, &lengths, &shape, spec.body.base_frame)?;
    let k_diag = lengths
        .iter()
        .map(|&l| fluid::link_matrix(ctx, spec, l))
        .collect::<Result<Vec<_>, _>>()?;

    // 𝕂 = Σᵢ 𝒥ᵢᵀ Kᵢ 𝒥ᵢ, upper triangle, mirrored.
    let dim = 3 + m;
    let mut big = SymMatrix::zeros(ctx, dim, dim);
    let mut terms = Vec::new();
    for p in 0..dim {
        for q in p..dim {
            terms.clear();
            for (ji, ki) in jac.iter().zip(&k_diag) {
                for (row, &k) in ji.rows.iter().zip(ki) {
                    let (u, v) = (row[p], row[q]);
                    if !ctx.is_zero(u) && !ctx.is_zero(v) {
                        terms.push(ctx.product(&[k, u, v]));
                    }
                }
            }
            let e = ctx.sum(&terms);
            big.set(p, q, e);
            big.set(q, p, e);
        }
    }
    let (mut metric, connection) = big.schur_complement(ctx, 3)?;
    for i in 0..m {
        for j in i + 1..m {
            let e = metric.get(i, j);
            metric.set(j, i, e);
        }
    }
    Ok(Physics {
        shape,
        connection,
        metric,
    })
}

/// Derive `spec`'s physics and evaluate it at `shape` (through a lowered [`Tape`]): returns
/// `(A, metric)` as row-major nested vectors, A being 3 × (N−1).
pub fn evaluate(spec: &Spec, shape: &[f64]) -> Result<(Matrix, Matrix), PhysicsError> {
    check_consistent(spec)?;
    let m = spec.shape_dim();
    if shape.len() != m {
        return Err(PhysicsError::ShapeLength {
            spec: spec.name.clone(),
            expected: m,
            got: shape.len(),
        });
    }
    if let Some((i, &v)) = shape.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(PhysicsError::NonFiniteShape {
            spec: spec.name.clone(),
            index: i + 1,
            value: v,
        });
    }
    let mut ctx = Ctx::new();
    let phys = derive(&mut ctx, spec)?;
    let tape = lower(&ctx, &phys).map_err(|source| PhysicsError::Cas {
        spec: spec.name.clone(),
        source,
    })?;
    let mut out = vec![0.0; tape.outputs.len()];
    tape.eval(shape, &mut out, &mut Vec::new());
    let (a, g) = out.split_at(3 * m);
    let to_rows =
        |v: &[f64], cols: usize| -> Vec<Vec<f64>> { v.chunks(cols).map(<[f64]>::to_vec).collect() };
    for (what, v) in [("connection", a), ("metric", g)] {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PhysicsError::NonFiniteResult {
                spec: spec.name.clone(),
                what,
            });
        }
    }
    Ok((to_rows(a, m), to_rows(g, m)))
}

/// Lower the connection (row-major, 3m entries) followed by the metric (row-major, m² entries)
/// to one tape with inputs `a1 … a{m}`.
pub fn lower(ctx: &Ctx, phys: &Physics) -> Result<Tape, CasError> {
    let outputs: Vec<Expr> = phys
        .connection
        .data
        .iter()
        .chain(&phys.metric.data)
        .copied()
        .collect();
    Tape::lower(ctx, &phys.shape, &outputs)
}
