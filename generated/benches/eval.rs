//! Nanoseconds per evaluation of the generated geometry of the three-link perfect-fluid
//! swimmer: g (+ g⁻¹), Γ, R, h* and ∇h* by level, the connection, and the effort level in dual
//! numbers (what the shooting solver's sensitivities cost).
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_generated::{SixLinkPerfect, ThreeLinkPerfect};
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let r = [0.4, -0.7];
    let mut jet = GeometryJet::<f64, 2>::default();
    for (name, level) in [
        ("metric", Level::Metric),
        ("christoffel", Level::Christoffel),
        ("curvature", Level::Curvature),
        ("effort", Level::Effort),
    ] {
        c.bench_function(&format!("three_link_perfect/{name}"), |b| {
            b.iter(|| ThreeLinkPerfect.eval(black_box(&r), level, &mut jet))
        });
    }
    c.bench_function("three_link_perfect/connection", |b| {
        b.iter(|| ThreeLinkPerfect.connection(black_box(&r)))
    });
    let rd = [Dual::<4>::variable(0.4, 0), Dual::<4>::variable(-0.7, 1)];
    let mut jd = GeometryJet::<Dual<4>, 2>::default();
    c.bench_function("three_link_perfect/effort_dual4", |b| {
        b.iter(|| ThreeLinkPerfect.eval(black_box(&rd), Level::Effort, &mut jd))
    });
    let r6 = [0.4, -0.7, 0.2, 0.1, -0.3];
    let mut j6 = GeometryJet::<f64, 5>::default();
    c.bench_function("six_link_perfect/effort", |b| {
        b.iter(|| SixLinkPerfect.eval(black_box(&r6), Level::Effort, &mut j6))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
