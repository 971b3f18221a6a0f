//! Emission: derived stages → one formatted Rust file implementing the solver's `Geometry`.
//!
//! Architecture invariants: the output is a pure function of its inputs (same spec, same bytes);
//! emitted code is generic over `S: Scalar` (optionally with concrete entry points for chosen
//! scalars, [`EmitOptions::precompiled_lanes`]), allocation-free and panic-free; every tape becomes
//! straight-line SSA code, split into parts of at most [`EmitOptions::max_instructions_per_fn`]
//! instructions. The file contains no inner attributes, so it can be `include!`d.

/// The dual widths by shape dimension (defined outside the emitter, which the command line
/// does not compile; re-exported here, where it was).
pub use crate::lanes;
pub mod literal;
mod optimize;
pub mod registry;
pub mod stagefn;

use crate::geometry::{checked_fields, DerivedGeometry, Field};
use gaitspline_vocab::contract::METRIC;
use gaitspline_vocab::{EvalStage, Fluid, Level, SystemMeta};
use literal::float;
use proc_macro2::{Literal, TokenStream};
use quote::quote;
use stagefn::{emit_stage, StageEmitError};

/// Version written into the `@generated` header.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Options of the emitter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmitOptions {
    /// Path of the solver crate in the emitted code: `::gaitspline_solver` for the `generated`
    /// crate and `build.rs` users, `::gaitspline::solver` for users of the umbrella crate.
    pub solver_path: String,
    /// Upper bound on instructions in one emitted function (larger stages are split).
    pub max_instructions_per_fn: usize,
    /// How the spec is named in the header; `None`: the spec file's name.
    pub spec_label: Option<String>,
    /// Scalars whose geometry evaluation is compiled ahead of time, in the crate that holds the
    /// emitted code: `None` (the default) emits generic code only, which every crate that
    /// evaluates it compiles for its own scalars; `Some(lanes)` also emits `eval_f64` and one
    /// `eval_dual{m}` per dual width `m` in `lanes`, to which `Geometry::eval` dispatches at
    /// compile time on `Scalar::LANES`; every other dual width is evaluated from the shape
    /// Jacobian in one of them and the chain rule (`gaitspline_solver::eval_by_jacobian`).
    /// `regen` precompiles the width of [`lanes`] for the bundled swimmers, so the crates that
    /// link `gaitspline-generated` do not compile the evaluation again, whatever dual widths
    /// they solve with.
    pub precompiled_lanes: Option<Vec<usize>>,
    /// A cargo feature of the crate that holds the emitted code, without which the precompiled
    /// dual widths are not compiled: `eval_f64` always is, and without the feature
    /// `Geometry::eval` takes every other scalar to the generic code. `regen` gates the larger
    /// bundled swimmers' duals behind `all-systems`, so that the command line, which evaluates
    /// their duals on the run-time tapes, compiles only their `f64` code. `None`: no gate.
    pub dual_feature: Option<String>,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self {
            solver_path: "::gaitspline_solver".to_string(),
            max_instructions_per_fn: 1500,
            spec_label: None,
            precompiled_lanes: None,
            dual_feature: None,
        }
    }
}

impl EmitOptions {
    /// Options for code that names the solver as `path` (e.g. `"::gaitspline::solver"`).
    pub fn with_solver_path(mut self, path: impl Into<String>) -> Self {
        self.solver_path = path.into();
        self
    }
    /// Split functions above `n` instructions.
    pub fn with_max_instructions_per_fn(mut self, n: usize) -> Self {
        self.max_instructions_per_fn = n;
        self
    }
    /// Name the spec `label` in the header.
    pub fn with_spec_label(mut self, label: impl Into<String>) -> Self {
        self.spec_label = Some(label.into());
        self
    }
    /// Compile the evaluation in `f64` and in `Dual<m>` for each `m` of `lanes` ahead of time
    /// (see [`EmitOptions::precompiled_lanes`]); the widths are sorted and deduplicated.
    pub fn with_precompiled_lanes(mut self, lanes: impl IntoIterator<Item = usize>) -> Self {
        self.precompiled_lanes = Some(lanes::normalized(lanes));
        self
    }

    /// The same with the precompiled dual widths compiled only with the cargo feature `feature`
    /// ([`EmitOptions::dual_feature`]).
    #[must_use]
    pub fn with_dual_feature(mut self, feature: impl Into<String>) -> Self {
        self.dual_feature = Some(feature.into());
        self
    }
}

/// The fluid model, as emitted into `SystemInfo`: the shared [`Fluid`] (this name is kept for
/// code written against the emitter's former copy of it).
pub use gaitspline_vocab::Fluid as FluidKind;

/// What the emitter needs to know about a system besides its geometry: the system's metadata
/// (the one [`SystemMeta`] the solver and the command line use; `Geometry::info` is emitted
/// from its name, links, fluid and joint limits) and how the emitted code names and documents
/// it.
#[derive(Clone, Debug, PartialEq)]
pub struct EmitMeta {
    /// The system (name, links, fluid, joint limits, …).
    pub system: SystemMeta,
    /// The Rust type name (`ThreeLinkPerfect`).
    pub type_name: String,
    /// The spec's description, if any.
    pub description: Option<String>,
    /// What the header names as the source.
    pub spec_label: String,
}

/// Why emission failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A stage could not be emitted.
    #[error(transparent)]
    Stage(#[from] StageEmitError),
    /// The solver path is not a Rust path.
    #[error("emit option solver_path `{path}` is not a Rust path: {message}")]
    SolverPath {
        /// The option's value.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A name is not a Rust identifier.
    #[error("`{name}` is not a valid Rust identifier for the {what}")]
    Ident {
        /// The name.
        name: String,
        /// What it names.
        what: &'static str,
    },
    /// A precompiled dual width is zero (`f64` is always precompiled with the duals).
    #[error("precompiled dual width {lanes} is not at least 1")]
    Lanes {
        /// The width.
        lanes: usize,
    },
    /// A joint limit is not finite.
    #[error("joint limit {value} of joint {joint} is not finite")]
    JointLimit {
        /// The joint.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// Wrong number of joint limits.
    #[error("{got} joint limits for {expected} joints")]
    JointLimitCount {
        /// Joints.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// A constant written into the registry of bundled systems is not finite.
    #[error("the {what} {value} is not finite")]
    Constant {
        /// Which constant (`"link length"`, `"joint limit"`, `"aspect ratio"`).
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The emitted tokens did not parse as a file (a bug in the emitter).
    #[error("internal error: emitted code does not parse: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
}

fn ident(name: &str, what: &'static str) -> Result<proc_macro2::Ident, EmitError> {
    syn::parse_str::<proc_macro2::Ident>(name).map_err(|_| EmitError::Ident {
        name: name.to_string(),
        what,
    })
}

/// Emit the whole file for one system.
pub fn emit_system(
    meta: &EmitMeta,
    geo: &DerivedGeometry,
    opts: &EmitOptions,
) -> Result<String, EmitError> {
    let solver: TokenStream = syn::parse_str::<syn::Path>(&opts.solver_path)
        .map(|p| quote!(#p))
        .map_err(|e| EmitError::SolverPath {
            path: opts.solver_path.clone(),
            message: e.to_string(),
        })?;
    let n = geo.n;
    let cx = stagefn::Ctx {
        solver: &solver,
        n,
        max_instructions: opts.max_instructions_per_fn,
    };
    let ty = ident(&meta.type_name, "type name")?;
    let nl = Literal::usize_unsuffixed(n);

    let mut items = Vec::new();
    let mut calls = std::collections::BTreeMap::new();
    for st in geo.stages() {
        let e = emit_stage(st, &cx)?;
        items.extend(e.items);
        calls.insert(st.name, e.call);
    }
    let call = |k: &str| calls.get(k).cloned().unwrap_or_default();
    let c_conn = call("connection");
    let body = eval_body(&solver, |s| call(s.name()));
    let ndg = Literal::usize_unsuffixed(Field::Dg.len(n));
    let nddg = Literal::usize_unsuffixed(Field::Ddg.len(n));

    let system = &meta.system;
    let name = &system.name;
    let links = Literal::usize_unsuffixed(system.links);
    let fluid = match system.fluid {
        Fluid::Viscous => quote!(#solver::Fluid::Viscous),
        Fluid::Perfect => quote!(#solver::Fluid::Perfect),
        Fluid::Synthetic => quote!(#solver::Fluid::Synthetic),
    };
    let limits = match &system.joint_limits {
        None => quote!(::core::option::Option::None),
        Some(l) => {
            if l.len() != n {
                return Err(EmitError::JointLimitCount {
                    expected: n,
                    got: l.len(),
                });
            }
            let mut pairs = Vec::new();
            for (joint, [lo, hi]) in l.iter().enumerate() {
                let f =
                    |value: f64| float(value).map_err(|_| EmitError::JointLimit { joint, value });
                let (lo, hi) = (f(*lo)?, f(*hi)?);
                pairs.push(quote!([#lo, #hi]));
            }
            quote!(::core::option::Option::Some([#(#pairs),*]))
        }
    };

    let stats = geo.stats();
    let total: usize = stats.values().map(|s| s.instructions).sum();
    let fluid_text = match system.fluid {
        Fluid::Viscous => "a viscous fluid (drag metric)",
        Fluid::Perfect => "a perfect fluid (mass metric)",
        Fluid::Synthetic => "a synthetic geometry",
    };
    let mut docs = vec![
        format!(
            " Shape-space geometry of the `{}` swimmer: {} links in {}, {} joint angles.",
            name, system.links, fluid_text, n
        ),
        String::new(),
    ];
    if let Some(d) = &meta.description {
        docs.push(format!(" {}", d.trim()));
        docs.push(String::new());
    }
    docs.push(format!(
        " Generated from `{}` by gaitspline-codegen {}; metric inverse by {:?}; {} instructions in all:",
        meta.spec_label, VERSION, geo.inverse_method, total
    ));
    for (k, s) in &stats {
        docs.push(format!(" - `{}`: {}", k, s.instructions));
    }
    let docs: Vec<TokenStream> = docs.iter().map(|d| quote!(#[doc = #d])).collect();

    let (dispatch, precompiled) = precompiled_eval(
        opts.precompiled_lanes.as_deref(),
        opts.dual_feature.as_deref(),
        &solver,
        n,
        &nl,
    )?;

    let file = quote! {
        #(#docs)*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct #ty;

        #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_variables, unused_mut)]
        impl #ty {
            /// `true` if every value is finite.
            #[inline]
            fn all_finite<S: #solver::Scalar>(xs: &[S]) -> bool {
                xs.iter().all(|x| x.re().is_finite())
            }

            #(#items)*

            /// `Geometry::eval` for any scalar.
            fn eval_generic<S: #solver::Scalar>(
                r: &[S; #nl],
                level: #solver::Level,
                jet: &mut #solver::GeometryJet<S, #nl>,
            ) -> ::core::result::Result<(), #solver::GeometryError> {
                let mut dg = [S::zero(); #ndg];
                let mut ddg = [S::zero(); #nddg];
                let mut pivot = [S::zero(); #nl];
                #body
                ::core::result::Result::Ok(())
            }


            #precompiled
        }

        #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_variables, unused_mut)]
        impl #solver::Geometry<#nl> for #ty {
            fn info(&self) -> #solver::SystemInfo<#nl> {
                #solver::SystemInfo {
                    name: #name,
                    links: #links,
                    fluid: #fluid,
                    joint_limits: #limits,
                }
            }

            fn eval<S: #solver::Scalar>(
                &self,
                r: &[S; #nl],
                level: #solver::Level,
                jet: &mut #solver::GeometryJet<S, #nl>,
            ) -> ::core::result::Result<(), #solver::GeometryError> {
                #dispatch
            }

            fn connection<S: #solver::Scalar>(&self, r: &[S; #nl]) -> [[S; #nl]; 3] {
                let mut a = [[S::zero(); #nl]; 3];
                #c_conn;
                a
            }
        }
    };
    let parsed: syn::File = syn::parse2(file).map_err(|e| EmitError::Parse {
        message: e.to_string(),
    })?;
    let body = prettyplease::unparse(&parsed);
    Ok(format!("{}\n{}", header(&meta.spec_label), body))
}

/// `eval_generic`'s body up to its `Ok(())`: the evaluation contract
/// ([`gaitspline_vocab::contract`]) written out for every level at once — a `match` on the
/// level for its shape stage ([`Level::shape_stage`]), then every other stage of
/// [`EvalStage::ALL`], unconditionally when every level runs it and under its
/// [`EvalStage::level_predicate`] otherwise, each followed by the contract's checks (the pivots
/// after the inverse, then [`checked_fields`] finite) returning the solver's `GeometryError`
/// with the contract's names. `call` gives a stage's call tokens.
fn eval_body(solver: &TokenStream, call: impl Fn(EvalStage) -> TokenStream) -> TokenStream {
    let err =
        |e: TokenStream| quote!(return ::core::result::Result::Err(#solver::GeometryError::#e););
    let checks = |stage: EvalStage| {
        let mut out = TokenStream::new();
        if stage.checks_pivots() {
            let nan = err(quote!(NonFinite { quantity: #METRIC }));
            let npd = err(quote!(NotPositiveDefinite {
                which: #METRIC,
                pivot: k,
                value,
            }));
            out.extend(quote! {
                for (k, p) in pivot.iter().enumerate() {
                    let value = p.re();
                    if value.is_nan() {
                        #nan
                    }
                    if value <= 0.0 {
                        #npd
                    }
                }
            });
        }
        let finite: Vec<TokenStream> = checked_fields(stage)
            .iter()
            .map(|&f| {
                let values = jet_values(f);
                quote!(Self::all_finite(#values))
            })
            .collect();
        let all = match finite.as_slice() {
            [one] => quote!(!#one),
            many => quote!(!(#(#many)&&*)),
        };
        let quantity = stage.quantity();
        let fail = err(quote!(NonFinite { quantity: #quantity }));
        out.extend(quote! {
            if #all {
                #fail
            }
        });
        out
    };

    // the shape stage, chosen per level (arms in the order of `Level::ALL`)
    let mut arms: Vec<(EvalStage, Vec<Level>)> = Vec::new();
    for level in Level::ALL {
        let shape = level.shape_stage();
        match arms.iter_mut().find(|(s, _)| *s == shape) {
            Some((_, levels)) => levels.push(level),
            None => arms.push((shape, vec![level])),
        }
    }
    let arm_tokens = arms.iter().map(|(shape, levels)| {
        let pats = levels.iter().map(|l| {
            let l = quote::format_ident!("{l:?}");
            quote!(#solver::Level::#l)
        });
        let c = call(*shape);
        quote!(#(#pats)|* => #c,)
    });
    let mut body = quote! {
        match level {
            #(#arm_tokens)*
        }
    };
    // Every shape stage has the same checks (g, ∂g, ∂²g, the latter zeros when not computed),
    // so they follow the `match` once.
    if let Some((shape, _)) = arms.first() {
        body.extend(checks(*shape));
    }
    for stage in EvalStage::ALL.into_iter().filter(|s| !s.is_shape_stage()) {
        let c = call(stage);
        let step = {
            let ch = checks(stage);
            quote! {
                #c;
                #ch
            }
        };
        if Level::ALL.iter().all(|l| l.runs(stage)) {
            body.extend(step);
        } else if let Some(p) = stage.level_predicate() {
            let p = quote::format_ident!("{p}");
            body.extend(quote! {
                if level.#p() {
                    #step
                }
            });
        }
    }
    body
}

/// The emitted expression of the values of `f` that a check reads: a flat slice of the jet's
/// field, or of the local derivative buffers `dg`, `ddg` (`pivot` for the pivots).
fn jet_values(f: Field) -> TokenStream {
    match f {
        Field::G => quote!(jet.g.as_flattened()),
        Field::GInv => quote!(jet.g_inv.as_flattened()),
        Field::Christoffel => quote!(jet.christoffel.as_flattened().as_flattened()),
        Field::Riemann => quote!(jet.riemann.as_flattened().as_flattened().as_flattened()),
        Field::HInv => quote!(jet.h_inv.as_flattened()),
        Field::NablaHInv => quote!(jet.nabla_h_inv.as_flattened().as_flattened()),
        Field::Dg => quote!(&dg),
        Field::Ddg => quote!(&ddg),
        Field::Pivot => quote!(&pivot),
        Field::Shape => quote!(r),
        Field::Connection => quote!(a.as_flattened()),
    }
}

/// `Geometry::eval`'s body and the precompiled entry points (see
/// [`EmitOptions::precompiled_lanes`]). With lanes, each precompiled scalar gets a branch on
/// `S::LANES`, a constant in every instantiation, so the compiler keeps the one branch that calls
/// the function compiled here (through the solver's `eval_precompiled`, which reaches the
/// concrete type); every other dual width (a scalar with a finite `S::LANES`) is evaluated
/// from the shape Jacobian in one precompiled width and the chain rule (the solver's
/// `eval_by_jacobian`), so `eval_generic` is instantiated only for scalars that are not duals.
/// A scalar that is not the type it claims gets `GeometryError::ScalarType`.
fn precompiled_eval(
    lanes: Option<&[usize]>,
    dual_feature: Option<&str>,
    solver: &TokenStream,
    n: usize,
    nl: &Literal,
) -> Result<(TokenStream, TokenStream), EmitError> {
    let generic = quote!(Self::eval_generic(r, level, jet));
    let Some(lanes) = lanes else {
        return Ok((generic, TokenStream::new()));
    };
    if let Some(&lanes) = lanes.iter().find(|&&m| m == 0) {
        return Err(EmitError::Lanes { lanes });
    }
    let scalars: Vec<(usize, TokenStream, proc_macro2::Ident, String)> = std::iter::once((
        0,
        quote!(f64),
        quote::format_ident!("eval_f64"),
        "`f64`".to_string(),
    ))
    .chain(lanes.iter().map(|&m| {
        let ml = Literal::usize_unsuffixed(m);
        (
            m,
            quote!(#solver::Dual<#ml>),
            quote::format_ident!("eval_dual{}", m),
            format!("`Dual<{m}>`"),
        )
    }))
    .collect();
    let mut fns = Vec::new();
    let mut branches = Vec::new();
    // the outer attribute of a dual entry point: its feature gate, if any
    let gate = match dual_feature {
        Some(f) => quote!(#[cfg(feature = #f)]),
        None => TokenStream::new(),
    };
    let mut f64_branch = TokenStream::new();
    for (m, ty, name, label) in &scalars {
        let doc = format!(
            " `Geometry::eval` in {label}, compiled once in the crate that holds this code."
        );
        let gated = if *m == 0 {
            TokenStream::new()
        } else {
            gate.clone()
        };
        fns.push(quote! {
            #[doc = #doc]
            #gated
            pub fn #name(
                r: &[#ty; #nl],
                level: #solver::Level,
                jet: &mut #solver::GeometryJet<#ty, #nl>,
            ) -> ::core::result::Result<(), #solver::GeometryError> {
                Self::eval_generic(r, level, jet)
            }
        });
        let ml = Literal::usize_unsuffixed(*m);
        let branch = quote! {
            if S::LANES == #ml {
                #solver::eval_precompiled::<S, #ty, #nl>(r, level, jet, Self::#name).unwrap_or(
                    ::core::result::Result::Err(#solver::GeometryError::ScalarType { lanes: S::LANES }),
                )
            }
        };
        if *m == 0 {
            f64_branch = branch.clone();
        }
        branches.push(branch);
    }
    // Any other dual width: the shape Jacobian in the precompiled width that covers the
    // shape's `n` directions in the fewest evaluations (the widest up to `n`; the narrowest
    // above it, if all are wider), then the chain rule.
    let within = lanes.iter().copied().filter(|&m| m <= n).max();
    if let Some(m) = within.or_else(|| lanes.iter().copied().min()) {
        let ml = Literal::usize_unsuffixed(m);
        let name = quote::format_ident!("eval_dual{}", m);
        branches.push(quote! {
            if S::LANES != ::core::primitive::usize::MAX {
                #solver::eval_by_jacobian::<S, #ml, #nl>(r, level, jet, Self::#name)
            }
        });
    }
    let count = Literal::usize_unsuffixed(lanes.len());
    let list = lanes.iter().map(|&m| Literal::usize_unsuffixed(m));
    let fns = quote! {
        /// The dual widths whose evaluation is compiled ahead of time, besides `f64`.
        pub const PRECOMPILED_LANES: [usize; #count] = [#(#list),*];
        #(#fns)*
    };
    let dispatch = match dual_feature {
        None => quote! {
            #(#branches else)* { #generic }
        },
        // without the feature only `f64` is precompiled; every other scalar takes the generic
        // code (instantiated only by a crate that evaluates it)
        Some(f) => quote! {
            #[cfg(feature = #f)]
            let done = #(#branches else)* { #generic };
            #[cfg(not(feature = #f))]
            let done = #f64_branch else { #generic };
            done
        },
    };
    Ok((dispatch, fns))
}

/// The `@generated` header line.
pub fn header(spec_label: &str) -> String {
    format!("// @generated by gaitspline-codegen {VERSION} from {spec_label} — do not edit")
}

/// The snake-case module name and a sanity check of an identifier (used by the front end).
pub fn module_ident(name: &str) -> Result<proc_macro2::Ident, EmitError> {
    ident(name, "module name")
}
