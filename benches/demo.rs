//! The whole demo sweep (`gaitspline demo`: 36 transitions, both three-link swimmers, summary
//! files; figures off so the figure drawing does not dominate), as one criterion sample.
//!
//! `cargo bench --bench demo -- --warm-up-time 1 --measurement-time 2` (each sample takes
//! seconds; criterion extends the measurement time as needed for its 10 samples).
//! `GAITSPLINE_BENCH_LINKS=N` sweeps the N-link swimmers instead (`demo --links N`),
//! `GAITSPLINE_BENCH_POINTS=K` takes K start phases instead of 12.

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline::cli::{DemoArgs, FormulationArg};
use gaitspline::demo::run_demo;

fn demo_sweep(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("gaitspline-bench-demo-{}", std::process::id()));
    let points: usize = std::env::var("GAITSPLINE_BENCH_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12);
    let links: usize = std::env::var("GAITSPLINE_BENCH_LINKS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let mut group = c.benchmark_group("demo");
    group.sample_size(10);
    let id = if links == 3 {
        format!("sweep_{points}_points")
    } else {
        format!("sweep_{links}_links_{points}_points")
    };
    group.bench_function(id, |b| {
        b.iter(|| {
            let args = DemoArgs {
                links,
                out: Some(out.clone()),
                points,
                formulation: FormulationArg::WellPosed,
                jobs: None,
                tf_starts: None,
                no_figures: true,
                strict: false,
                replot: false,
                // the default: the spec's joint limits respected
                limits: Default::default(),
            };
            let summary = run_demo::<gaitspline::systems::Generated>(&args).expect("demo runs");
            assert_eq!(summary.transitions.len(), 3 * points);
            summary
        });
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, demo_sweep);
criterion_main!(benches);
