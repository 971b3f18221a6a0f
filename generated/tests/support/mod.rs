//! Shared helpers of the generated-code tests: the interpreter oracle, random shapes and
//! conversions between the solver's nested arrays and flat vectors. The list of bundled systems
//! is not here: it is the generated `gaitspline_generated::for_each_system!`.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.
#![allow(dead_code)]

use gaitspline_codegen::frontend::{self, Derivation};
use gaitspline_codegen::spec::Spec;
use gaitspline_solver::{GeometryJet, Scalar};
use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Derive a bundled spec with the CAS (the oracle side).
pub fn derive(spec_name: &str) -> Derivation {
    let path = root().join("specs").join(format!("{spec_name}.toml"));
    let spec = Spec::load(&path).expect("bundled spec loads");
    frontend::derive(&spec).expect("bundled spec derives")
}

/// A deterministic pseudo-random generator (64-bit LCG, top 53 bits).
pub struct Lcg(pub u64);
impl Lcg {
    /// Uniform in `[lo, hi)`.
    pub fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// A random shape.
    pub fn shape<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        core::array::from_fn(|_| self.next(lo, hi))
    }
}

/// Flatten the fields of a jet (row-major), in the order g, g_inv, Γ, R, h*, ∇h*.
pub fn flat<S: Scalar, const N: usize>(j: &GeometryJet<S, N>) -> [Vec<f64>; 6] {
    [
        j.g.iter().flatten().map(|x| x.re()).collect(),
        j.g_inv.iter().flatten().map(|x| x.re()).collect(),
        j.christoffel
            .iter()
            .flatten()
            .flatten()
            .map(|x| x.re())
            .collect(),
        j.riemann
            .iter()
            .flatten()
            .flatten()
            .flatten()
            .map(|x| x.re())
            .collect(),
        j.h_inv.iter().flatten().map(|x| x.re()).collect(),
        j.nabla_h_inv
            .iter()
            .flatten()
            .flatten()
            .map(|x| x.re())
            .collect(),
    ]
}

/// Names of the six fields of [`flat`].
pub const FIELDS: [&str; 6] = [
    "g",
    "g_inv",
    "christoffel",
    "riemann",
    "h_inv",
    "nabla_h_inv",
];

/// Largest absolute value, NaN when any entry is NaN (`f64::max` alone would skip it).
pub fn max_abs(v: &[f64]) -> f64 {
    gaitspline_solver::shoot::newton::max_abs(v.iter().copied())
}

/// Largest error of `a` against `b`, relative to `b`'s largest entry (a field-wise relative
/// error, meaningful also for entries that cancel to ~0).
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = max_abs(b).max(f64::MIN_POSITIVE);
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y) / scale).collect();
    max_abs(&d)
}
