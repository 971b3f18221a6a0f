//! Nanoseconds per evaluation of the generated geometry of every bundled swimmer (3–6 links,
//! both fluids), at each level (g + g⁻¹, Γ, R, h* and ∇h*), in `f64` and in the dual-number
//! widths the shooting solver uses: `Dual<N + 1>` (geodesic shooting) and `Dual<2N + 2>`
//! (spline shooting), plus `Dual<4>` for the three-link swimmers. One run measures them all,
//! so the dual/f64 ratios can be compared with the `1.5 (K + 1)` budget of a `K`-lane dual.
//!
//! `cargo bench -p gaitspline-generated --bench eval -- --warm-up-time 1 --measurement-time 2`
//!
//! Benchmark ids are `<system>/<level>/<scalar>` with `<scalar>` one of `f64`, `dual<K>`; the
//! `erased/<system>/…` group compares the effort level directly and behind the command line's
//! trait object.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use gaitspline_generated::*;
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use std::hint::black_box;

const LEVELS: [(&str, Level); 4] = [
    ("metric", Level::Metric),
    ("christoffel", Level::Christoffel),
    ("curvature", Level::Curvature),
    ("effort", Level::Effort),
];

/// A shape well inside every swimmer's joint limits, with distinct joint angles.
fn shape<const N: usize>() -> [f64; N] {
    core::array::from_fn(|k| 0.4 - 0.27 * k as f64)
}

/// Measure every level of `sys` with scalar `S` made from the f64 shape by `lift`.
fn levels<S: Scalar, G: Geometry<N>, const N: usize>(
    group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    sys: &G,
    scalar: &str,
    lift: impl Fn(usize, f64) -> S,
) {
    let r0 = shape::<N>();
    let r: [S; N] = core::array::from_fn(|k| lift(k, r0[k]));
    let mut jet = GeometryJet::<S, N>::default();
    for (name, level) in LEVELS {
        sys.eval(&r, level, &mut jet)
            .expect("shape inside the domain");
        group.bench_function(format!("{name}/{scalar}"), |b| {
            b.iter(|| sys.eval(black_box(&r), level, &mut jet))
        });
    }
}

/// One system: f64 and the dual widths `K1 = N + 1`, `K2 = 2N + 2` (spelled out at the call
/// site; stable Rust cannot compute them from `N`).
fn system<G: Geometry<N>, const N: usize, const K1: usize, const K2: usize>(
    c: &mut Criterion,
    sys: G,
) {
    let name = sys.info().name;
    let mut group = c.benchmark_group(name);
    levels::<f64, _, N>(&mut group, &sys, "f64", |_, x| x);
    levels::<Dual<K1>, _, N>(&mut group, &sys, &format!("dual{K1}"), |k, x| {
        Dual::variable(x, k)
    });
    levels::<Dual<K2>, _, N>(&mut group, &sys, &format!("dual{K2}"), |k, x| {
        Dual::variable(x, k)
    });
    if N == 2 {
        levels::<Dual<4>, _, N>(&mut group, &sys, "dual4", |k, x| Dual::variable(x, k));
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    system::<_, 2, 3, 6>(c, ThreeLinkViscous);
    system::<_, 2, 3, 6>(c, ThreeLinkPerfect);
    system::<_, 3, 4, 8>(c, FourLinkViscous);
    system::<_, 3, 4, 8>(c, FourLinkPerfect);
    system::<_, 4, 5, 10>(c, FiveLinkViscous);
    system::<_, 4, 5, 10>(c, FiveLinkPerfect);
    system::<_, 5, 6, 12>(c, SixLinkViscous);
    system::<_, 5, 6, 12>(c, SixLinkPerfect);
    let mut group = c.benchmark_group("three_link_perfect");
    let r = shape::<2>();
    group.bench_function("connection/f64", |b| {
        b.iter(|| ThreeLinkPerfect.connection(black_box(&r)))
    });
    group.finish();
    erased::<_, 2, 2, 6>(c, ThreeLinkPerfect);
    erased::<_, 5, 2, 12>(c, SixLinkPerfect);
}

/// The effort level directly and behind the command line's trait object
/// (`gaitspline_solver::Erased`: one indirect call, then the same compiled code), in `f64` and
/// at the splines' shooting width `K`: ids `erased/<system>/<scalar>/<direct|erased>`.
fn erased<G: Geometry<N>, const N: usize, const J: usize, const K: usize>(
    c: &mut Criterion,
    sys: G,
) {
    use gaitspline_solver::Erased;
    let mut group = c.benchmark_group(format!("erased/{}", sys.info().name));
    let view = Erased::<N, J>(&sys);
    fn one<S: Scalar, E: Geometry<N>, const N: usize>(
        group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
        id: String,
        geom: &E,
        r: [S; N],
    ) {
        let mut jet = GeometryJet::<S, N>::default();
        geom.eval(&r, Level::Effort, &mut jet).expect("inside");
        group.bench_function(id, |b| {
            b.iter(|| geom.eval(black_box(&r), Level::Effort, &mut jet))
        });
    }
    let r = shape::<N>();
    let rd: [Dual<K>; N] = core::array::from_fn(|k| Dual::variable(r[k], k));
    one(&mut group, "f64/direct".into(), &sys, r);
    one(&mut group, "f64/erased".into(), &view, r);
    one(&mut group, format!("dual{K}/direct"), &sys, rd);
    one(&mut group, format!("dual{K}/erased"), &view, rd);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
