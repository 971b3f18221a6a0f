//! Dual-number cost of the emitted geometry relative to `f64`, for every bundled system.
//!
//! One run measures every level (g + g⁻¹, Γ, R, h* and ∇h*) of each system in `f64` and in the
//! dual widths the solver uses: the precompiled width `J` (the direct grids' shape Jacobian
//! when `J = N`), the geodesic's `N + 1` and the splines' `2N + 2` (served from `Dual<J>`
//! through the shape Jacobian and the chain rule), plus `Dual<1>`, and `Dual<4>` for the
//! three-link swimmers (the figure quoted in issue 10). The budget of a `K`-lane dual is
//! `1.5 (K + 1)` times the `f64` time of the same level.
//!
//! `cargo bench -p gaitspline-generated --bench dual_ratio -- --warm-up-time 1 --measurement-time 2`
//!
//! Benchmark ids are `<system>/<level>/<scalar>` with `<scalar>` one of `f64`, `dual<K>`. The
//! geometry is compiled in the library (`f64` and `Dual<J>`), so this bench compiles quickly.
//!
//! Hand-written (not generated): it measures the `@generated` code in `../src`, which only
//! `regen` writes.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use gaitspline_generated::*;
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use std::hint::black_box;

type Group<'a> = BenchmarkGroup<'a, criterion::measurement::WallTime>;

const LEVELS: [(&str, Level); 4] = [
    ("metric", Level::Metric),
    ("christoffel", Level::Christoffel),
    ("curvature", Level::Curvature),
    ("effort", Level::Effort),
];

/// A shape well inside the joint limits, with distinct joint angles.
fn shape<const N: usize>() -> [f64; N] {
    core::array::from_fn(|k| 0.4 - 0.27 * k as f64)
}

/// Every level of `sys` with scalar `S`.
fn levels<S: Scalar, G: Geometry<N>, const N: usize>(
    group: &mut Group<'_>,
    sys: &G,
    scalar: &str,
    lift: impl Fn(usize, f64) -> S,
) {
    let x = shape::<N>();
    let r: [S; N] = core::array::from_fn(|k| lift(k, x[k]));
    let mut jet = GeometryJet::<S, N>::default();
    for (name, level) in LEVELS {
        sys.eval(&r, level, &mut jet)
            .expect("shape inside the domain");
        group.bench_function(format!("{name}/{scalar}"), |b| {
            b.iter(|| sys.eval(black_box(&r), level, &mut jet))
        });
    }
}

/// `Dual<K>` in every level: lane `l` seeds joint `l mod N` with 1 and the others with ¼, so no
/// derivative lane is identically zero.
fn dual<const K: usize, G: Geometry<N>, const N: usize>(group: &mut Group<'_>, sys: &G) {
    levels::<Dual<K>, _, N>(group, sys, &format!("dual{K}"), |joint, x| Dual {
        re: x,
        du: core::array::from_fn(|l| if l % N == joint { 1.0 } else { 0.25 }),
    });
}

fn bench(c: &mut Criterion) {
    macro_rules! system {
        ($ty:ident, $spec:literal, $n:literal) => {{
            let mut group = c.benchmark_group($spec);
            levels::<f64, _, $n>(&mut group, &$ty, "f64", |_, x| x);
            dual::<1, _, $n>(&mut group, &$ty);
            if $n == 2 {
                dual::<4, _, $n>(&mut group, &$ty);
            }
            dual::<{ $n + 1 }, _, $n>(&mut group, &$ty);
            dual::<{ 2 * $n + 2 }, _, $n>(&mut group, &$ty);
            group.finish();
        }};
    }
    for_each_system!(system);
    macro_rules! precompiled {
        ($ty:ident, $n:literal, $j:literal) => {{
            let mut group = c.benchmark_group($ty.info().name);
            dual::<$j, _, $n>(&mut group, &$ty);
            group.finish();
        }};
    }
    for_each_precompiled!(precompiled);
}

criterion_group!(benches, bench);
criterion_main!(benches);
