//! The run-time tape geometry behind `--spec FILE` against the emitted code, per evaluation, for
//! every bundled swimmer (3–6 links, both fluids), each level in `f64`, both measured in one
//! criterion run so that the ratio is taken under the same machine load.
//!
//! `cargo bench --bench tape_vs_emitted -- --warm-up-time 1 --measurement-time 3`
//!
//! Benchmark ids are `<system>/<level>/<emitted|tape>` in `f64` (the emitted side is the
//! `eval_f64` the generated crate precompiles), and `<emitted|tape>_dual` in `Dual<N>` seeded
//! along the shape's coordinates: the shape Jacobian, which a `--spec` solve takes in one
//! interpretation and the emitted code through its chain rule from `Dual<J>`.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use gaitspline::generated::*;
use gaitspline::systems::{bundled_spec, derive_spec};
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

/// The run-time geometry of a bundled spec, built as `--spec FILE` builds it.
fn tape<const N: usize>(name: &str) -> TapeGeometry<N> {
    let spec = bundled_spec(name).expect("bundled spec");
    let meta = spec.meta();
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

/// A shape well inside every swimmer's joint limits, with distinct joint angles (the same as
/// the generated crate's `eval` bench).
fn shape<const N: usize>() -> [f64; N] {
    core::array::from_fn(|k| 0.4 - 0.27 * k as f64)
}

fn one<G: Geometry<N>, S: Scalar, const N: usize>(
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
        b.iter(|| geometry.eval(black_box(r), level, black_box(&mut jet)))
    });
}

fn system<G: Geometry<N>, const N: usize>(c: &mut Criterion, emitted: G) {
    let name = emitted.info().name;
    let tg = tape::<N>(name);
    let mut group = c.benchmark_group(name);
    let r = shape::<N>();
    // the shape seeded along its coordinates: the shape Jacobian a `--spec` solve takes in one
    // `Dual<N>` pass (and the emitted code through its chain rule from `Dual<J>`)
    let rd: [Dual<N>; N] = core::array::from_fn(|k| Dual::variable(r[k], k));
    for (level_name, level) in LEVELS {
        one(
            &mut group,
            &format!("{level_name}/emitted"),
            &emitted,
            &r,
            level,
        );
        one(&mut group, &format!("{level_name}/tape"), &tg, &r, level);
        one(
            &mut group,
            &format!("{level_name}/emitted_dual"),
            &emitted,
            &rd,
            level,
        );
        one(
            &mut group,
            &format!("{level_name}/tape_dual"),
            &tg,
            &rd,
            level,
        );
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    system::<_, 2>(c, ThreeLinkViscous);
    system::<_, 2>(c, ThreeLinkPerfect);
    system::<_, 3>(c, FourLinkViscous);
    system::<_, 3>(c, FourLinkPerfect);
    system::<_, 4>(c, FiveLinkViscous);
    system::<_, 4>(c, FiveLinkPerfect);
    system::<_, 5>(c, SixLinkViscous);
    system::<_, 5>(c, SixLinkPerfect);
}

criterion_group!(benches, bench);
criterion_main!(benches);
