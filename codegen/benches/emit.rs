//! Time to derive (physics + geometry) and emit each bundled spec, N = 3…6 links.

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_codegen::emit::EmitOptions;
use gaitspline_codegen::frontend;
use gaitspline_codegen::spec::Spec;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut g = c.benchmark_group("derive_and_emit");
    g.sample_size(10);
    for name in [
        "three_link_perfect",
        "four_link_perfect",
        "five_link_perfect",
        "six_link_perfect",
        "three_link_viscous",
        "six_link_viscous",
    ] {
        let spec = match Spec::load(&specs.join(format!("{name}.toml"))) {
            Ok(s) => s,
            Err(e) => panic!("bundled spec {name}: {e}"),
        };
        let opts = EmitOptions::default();
        g.bench_function(format!("{name}/derive"), |b| {
            b.iter(|| frontend::derive(&spec).map(|d| d.geometry.n))
        });
        g.bench_function(format!("{name}/derive_emit"), |b| {
            b.iter(|| frontend::generate(&spec, &opts).map(|g| g.code.len()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
