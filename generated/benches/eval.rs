//! Nanoseconds per evaluation of the generated geometry of the three-link perfect-fluid
//! swimmer: g (+ g⁻¹), Γ, R, h* and ∇h* by level, the connection, and the effort level in dual
//! numbers (what the shooting solver's sensitivities cost); and the effort level in `f64` of
//! every bundled system (`effort_f64/<name>`, from the generated `for_each_system!`).
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_generated::*;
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
    macro_rules! effort_f64 {
        ($ty:ident, $spec:literal, $n:literal) => {
            let r: [f64; $n] = core::array::from_fn(|k| [0.4, -0.7, 0.2, 0.1, -0.3][k % 5]);
            let mut j = GeometryJet::<f64, $n>::default();
            c.bench_function(concat!("effort_f64/", $spec), |b| {
                b.iter(|| $ty.eval(black_box(&r), Level::Effort, &mut j))
            });
        };
    }
    for_each_system!(effort_f64);
}

criterion_group!(benches, bench);
criterion_main!(benches);
