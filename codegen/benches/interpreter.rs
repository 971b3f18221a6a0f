//! The `f64` tape interpreter ([`Linked::run_segment_f64`]) per instruction: its floor on
//! programs of independent instructions (no value waits for another, so nothing but the
//! interpreter's own loads, arithmetic and stores limits it), and on a tape shaped like a
//! swimmer metric with its derivatives (the CAS bench's `pipeline(3)`).
//!
//! Run: `cargo bench -p gaitspline-codegen --bench interpreter -- --warm-up-time 1 --measurement-time 2`
//!
//! Criterion reports each case's throughput in instructions per second (`elem/s`); its
//! inverse is the interpreter's time per instruction, which is what the run-time geometry's
//! cost against the emitted code comes down to (BENCHMARKS.md, "Run-time tapes vs emitted
//! code").

#[path = "../tests/cas_support/metric.rs"]
mod metric;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitspline_codegen::cas::{Ctx, Linked, Linker, Tape, F64_REGISTERS};
use std::hint::black_box;

/// `count` outputs `x_a · x_b + x_c` (or `x_a · x_b` without `fused`) over 64 inputs, each pair
/// `a < b` once, so that the CAS keeps every product and each is read once: one interpreter
/// instruction per output.
fn independent(count: usize, fused: bool) -> Tape {
    let mut c = Ctx::new();
    let xs: Vec<_> = (0..64).map(|i| c.symbol(&format!("x{i}"))).collect();
    let pairs = (0..64).flat_map(|a| (a + 1..64).map(move |b| (a, b)));
    let outs: Vec<_> = pairs
        .take(count)
        .enumerate()
        .map(|(k, (a, b))| {
            let p = c.mul(xs[a], xs[b]);
            if fused {
                c.add(p, xs[(a + b + k) % 64])
            } else {
                p
            }
        })
        .collect();
    Tape::lower(&c, &xs, &outs).expect("lowers")
}

fn link(tape: &Tape) -> (Linked, Vec<usize>, usize) {
    let mut lk = Linker::new();
    let inputs: Vec<_> = (0..tape.inputs.len()).map(|_| lk.input()).collect();
    lk.append(tape, &inputs).expect("links");
    lk.mark();
    let p = lk.finish();
    let at = inputs.iter().map(|&r| p.index(r)).collect();
    let n = p.f64_len().expect("an f64 form");
    (p, at, n)
}

fn bench(cr: &mut Criterion) {
    let mut registers: Box<[f64; F64_REGISTERS]> = vec![0.0; F64_REGISTERS]
        .into_boxed_slice()
        .try_into()
        .expect("fixed size");
    let mut g = cr.benchmark_group("interpreter");
    for (name, tape) in [
        ("independent_products", independent(1024, false)),
        ("independent_fused", independent(1024, true)),
        ("swimmer_metric_s3", metric::pipeline(3)),
    ] {
        let (p, inputs, n) = link(&tape);
        eprintln!("{name}: {n} interpreter instructions");
        p.load_constants_f64(&mut registers);
        for (k, &at) in inputs.iter().enumerate() {
            registers[at] = 0.3 + 0.01 * k as f64;
        }
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                p.run_segment_f64(0, black_box(&mut registers))
                    .expect("f64 form");
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
