//! The run-time tape geometry behind `--spec FILE` against the emitted code, per evaluation,
//! for every bundled swimmer (3–6 links, both fluids), in one criterion run: each level in
//! `f64`, and the effort level in `Dual<N + 1>` (the geodesic shooting width; the generated
//! crate's `eval` bench has every width of the emitted code).
//!
//! `cargo bench --bench tape_vs_emitted -- --warm-up-time 1 --measurement-time 2`
//!
//! Benchmark ids are `<system>/<level>/<scalar>/<emitted|tape>`.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use gaitspline::generated::*;
use gaitspline::systems::{bundled_spec, derive_spec, meta_of_spec};
use gaitspline::tape_geometry::TapeGeometry;
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use std::hint::black_box;

type Group<'a> = BenchmarkGroup<'a, criterion::measurement::WallTime>;

const LEVELS: [(&str, Level); 4] = [
    ("metric", Level::Metric),
    ("christoffel", Level::Christoffel),
    ("curvature", Level::Curvature),
    ("effort", Level::Effort),
];

/// The run-time geometry of a bundled spec, built exactly as `--spec FILE` builds it.
fn tape<const N: usize>(name: &str) -> TapeGeometry<N> {
    let spec = bundled_spec(name).expect("bundled spec");
    let meta = meta_of_spec(&spec);
    let limits = meta
        .joint_limits
        .as_ref()
        .and_then(|l| <[[f64; 2]; N]>::try_from(l.as_slice()).ok());
    TapeGeometry::new(
        derive_spec(&spec).expect("bundled spec derives"),
        &meta.name,
        meta.links,
        meta.fluid,
        limits,
        &spec.actuation.cometric,
    )
    .expect("bundled tapes are well formed")
}

/// A shape well inside every swimmer's joint limits, with distinct joint angles.
fn shape<const N: usize>() -> [f64; N] {
    core::array::from_fn(|k| 0.4 - 0.27 * k as f64)
}

fn one<S: Scalar, G: Geometry<N>, const N: usize>(
    group: &mut Group<'_>,
    id: &str,
    geometry: &G,
    r: &[S; N],
    level: Level,
) {
    let mut jet = GeometryJet::<S, N>::default();
    geometry
        .eval(r, level, &mut jet)
        .expect("shape inside the domain");
    group.bench_function(id, |b| {
        b.iter(|| geometry.eval(black_box(r), level, &mut jet))
    });
}

fn both<S: Scalar, G: Geometry<N>, const N: usize>(
    group: &mut Group<'_>,
    id: &str,
    emitted: &G,
    tape: &TapeGeometry<N>,
    r: &[S; N],
    level: Level,
) {
    one(group, &format!("{id}/emitted"), emitted, r, level);
    one(group, &format!("{id}/tape"), tape, r, level);
}

/// One system: `K1 = N + 1` (stable Rust cannot compute it from `N`).
fn system<G: Geometry<N>, const N: usize, const K1: usize>(c: &mut Criterion, emitted: G) {
    let name = emitted.info().name;
    let tg = tape::<N>(name);
    let mut group = c.benchmark_group(name);
    let r = shape::<N>();
    for (level_name, level) in LEVELS {
        both(
            &mut group,
            &format!("{level_name}/f64"),
            &emitted,
            &tg,
            &r,
            level,
        );
    }
    let r1: [Dual<K1>; N] = core::array::from_fn(|k| Dual::variable(r[k], k));
    both(
        &mut group,
        &format!("effort/dual{K1}"),
        &emitted,
        &tg,
        &r1,
        Level::Effort,
    );
    group.finish();
}

fn bench(c: &mut Criterion) {
    system::<_, 2, 3>(c, ThreeLinkViscous);
    system::<_, 2, 3>(c, ThreeLinkPerfect);
    system::<_, 3, 4>(c, FourLinkViscous);
    system::<_, 3, 4>(c, FourLinkPerfect);
    system::<_, 4, 5>(c, FiveLinkViscous);
    system::<_, 4, 5>(c, FiveLinkPerfect);
    system::<_, 5, 6>(c, SixLinkViscous);
    system::<_, 5, 6>(c, SixLinkPerfect);
}

criterion_group!(benches, bench);
criterion_main!(benches);
