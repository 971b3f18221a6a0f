//! Dual-number cost of the emitted geometry relative to `f64`, for the three-link swimmers only
//! (so it compiles in a minute, unlike `eval`, which instantiates all eight systems).
//!
//! One run measures every level (g + g⁻¹, Γ, R, h* and ∇h*) of `three_link_viscous` and
//! `three_link_perfect` in `f64` and in the dual widths `Dual<1>`, `Dual<2>` and `Dual<6>`
//! (precompiled: the direct grid's and the spline shooting's widths), `Dual<3>` (N + 1) and
//! `Dual<4>` (the figure quoted in issue 10). The budget of a `K`-lane dual is `1.5 (K + 1)`
//! times the `f64` time of the same level.
//!
//! `cargo bench -p gaitspline-generated --bench dual_ratio -- --warm-up-time 1 --measurement-time 3`
//!
//! Benchmark ids are `<system>/<level>/<scalar>` with `<scalar>` one of `f64`, `dual<K>`.
//!
//! Hand-written (not generated): it measures the `@generated` code in `../src`, which only
//! `regen` writes.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use gaitspline_generated::{ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use std::hint::black_box;

const LEVELS: [(&str, Level); 4] = [
    ("metric", Level::Metric),
    ("christoffel", Level::Christoffel),
    ("curvature", Level::Curvature),
    ("effort", Level::Effort),
];

/// A shape well inside the joint limits, with distinct joint angles.
const SHAPE: [f64; 2] = [0.4, 0.13];

/// Every level of `sys` with scalar `S`; lane `k` of the duals seeds joint `k % 2` with a
/// distinct weight, so no derivative lane is identically zero.
fn levels<S: Scalar, G: Geometry<2>>(
    group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    sys: &G,
    scalar: &str,
    lift: impl Fn(usize, f64) -> S,
) {
    let r: [S; 2] = core::array::from_fn(|k| lift(k, SHAPE[k]));
    let mut jet = GeometryJet::<S, 2>::default();
    for (name, level) in LEVELS {
        sys.eval(&r, level, &mut jet)
            .expect("shape inside the domain");
        group.bench_function(format!("{name}/{scalar}"), |b| {
            b.iter(|| sys.eval(black_box(&r), level, &mut jet))
        });
    }
}

/// A `Dual<K>` joint angle: every lane carries a nonzero derivative.
fn seed<const K: usize>(joint: usize, x: f64) -> Dual<K> {
    Dual {
        re: x,
        du: core::array::from_fn(|l| if l % 2 == joint { 1.0 } else { 0.25 }),
    }
}

fn system<G: Geometry<2>>(c: &mut Criterion, sys: G) {
    let mut group = c.benchmark_group(sys.info().name);
    levels::<f64, _>(&mut group, &sys, "f64", |_, x| x);
    levels::<Dual<1>, _>(&mut group, &sys, "dual1", seed::<1>);
    levels::<Dual<2>, _>(&mut group, &sys, "dual2", seed::<2>);
    levels::<Dual<3>, _>(&mut group, &sys, "dual3", seed::<3>);
    levels::<Dual<4>, _>(&mut group, &sys, "dual4", seed::<4>);
    levels::<Dual<6>, _>(&mut group, &sys, "dual6", seed::<6>);
    group.finish();
}

fn bench(c: &mut Criterion) {
    system(c, ThreeLinkViscous);
    system(c, ThreeLinkPerfect);
}

criterion_group!(benches, bench);
criterion_main!(benches);
