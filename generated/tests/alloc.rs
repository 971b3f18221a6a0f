//! Evaluating every generated quantity allocates nothing: all levels, `f64`, the precompiled
//! dual width and the full shooting widths served from it by the chain rule, and the local
//! connection, for every bundled system, directly and behind the command line's trait object
//! (`Erased`).
//!
//! Runs without the test harness (`harness = false`) on the main thread only, so the
//! process-wide counter of `stats_alloc` sees nothing but the code under test.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

use gaitspline_generated::*;
use gaitspline_solver::{Dual, Erased, Geometry, GeometryJet, Level, Scalar};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Allocations (including reallocations) made while running `f`.
fn allocations(f: impl FnOnce()) -> usize {
    let region = Region::new(GLOBAL);
    f();
    let s = region.change();
    s.allocations + s.reallocations
}

fn exercise<S: Scalar, G: Geometry<N>, const N: usize>(sys: &G, r: [S; N]) -> usize {
    let mut jet = GeometryJet::<S, N>::default();
    allocations(|| {
        for level in [
            Level::Metric,
            Level::Christoffel,
            Level::Curvature,
            Level::Effort,
        ] {
            black_box(sys.eval(black_box(&r), level, &mut jet)).expect("eval");
        }
        black_box(sys.connection(black_box(&r)));
        black_box(&jet);
    })
}

/// Allocations of `sys` in `f64` and in `Dual<M>`, or a message naming them.
fn check<G: Geometry<N>, const N: usize, const M: usize>(sys: &G) -> Result<(), String> {
    let r: [f64; N] = core::array::from_fn(|k| 0.3 - 0.2 * k as f64);
    let rd: [Dual<M>; N] = core::array::from_fn(|k| Dual::variable(r[k], k % M));
    let a = exercise(sys, r);
    let b = exercise(sys, rd);
    let name = sys.info().name;
    if a + b == 0 {
        println!("{name}: no allocations (f64 and Dual<{M}>)");
        Ok(())
    } else {
        Err(format!("{name}: {a} allocations in f64, {b} in Dual<{M}>"))
    }
}

fn main() {
    // warm up anything lazily initialized by the runtime (stdout) before counting
    println!("counting allocations of generated geometry evaluation");
    let mut failures: Vec<String> = Vec::new();
    // Every precompiled scalar of every system (what the command line runs) ...
    macro_rules! check_precompiled {
        ($ty:ident, $n:literal, $m:literal) => {
            if let Err(e) = check::<_, $n, $m>(&$ty) {
                failures.push(e);
            }
            // ... and the same behind the command line's trait object, at the shooting widths
            for e in [
                check::<_, $n, { $n + 1 }>(&Erased::<$n, $m>(&$ty)),
                check::<_, $n, { 2 * $n + 2 }>(&Erased::<$n, $m>(&$ty)),
            ]
            .into_iter()
            .filter_map(Result::err)
            {
                failures.push(format!("{e} (erased)"));
            }
        };
    }
    for_each_precompiled!(check_precompiled);
    // ... and the full shooting widths of the geodesic and the splines, which reach the
    // precompiled code through the shape Jacobian and the chain rule.
    macro_rules! check_chained {
        ($ty:ident, $spec:literal, $n:literal) => {
            for e in [
                check::<_, $n, { $n + 1 }>(&$ty),
                check::<_, $n, { 2 * $n + 2 }>(&$ty),
            ]
            .into_iter()
            .filter_map(Result::err)
            {
                failures.push(format!("{e} (chain rule)"));
            }
        };
    }
    for_each_system!(check_chained);
    if !failures.is_empty() {
        eprintln!("{}", failures.join("\n"));
        std::process::exit(1);
    }
}
