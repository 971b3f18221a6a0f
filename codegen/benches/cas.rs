//! Differentiate + lower an expression shaped like a swimmer metric: a symmetric
//! (3+s)×(3+s) matrix K of trig polynomials in `s` shape angles, its Schur complement
//! M = K_rr − K_grᵀ K_gg⁻¹ K_gr (and A = K_gg⁻¹ K_gr), all first and second derivatives of M
//! with respect to the shape angles, lowered to one tape.
//!
//! Run: `cargo bench -p gaitspline-codegen --bench cas -- --warm-up-time 1 --measurement-time 2`

#[path = "../tests/cas_support/metric.rs"]
mod metric;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use metric::pipeline;
use std::hint::black_box;

fn bench(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("swimmer_metric_diff_lower");
    g.sample_size(10);
    for s in [2usize, 3, 4] {
        let t = pipeline(s);
        let st = t.stats();
        eprintln!(
            "s={s}: {} instructions {:?}, {} temporaries, {} outputs",
            st.instructions, st.by_kind, st.temporaries, st.outputs
        );
        g.bench_with_input(BenchmarkId::from_parameter(s), &s, |b, &s| {
            b.iter(|| black_box(pipeline(black_box(s))))
        });
    }
    g.finish();
    // Interpreting the tape (the oracle for emitted code).
    let t = pipeline(3);
    let x = [0.3, -0.2, 0.5];
    let mut out = vec![0.0; t.outputs.len()];
    let mut scratch = Vec::new();
    cr.bench_function("tape_eval_s3", |b| {
        b.iter(|| {
            t.eval(black_box(&x), &mut out, &mut scratch);
            black_box(out[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
