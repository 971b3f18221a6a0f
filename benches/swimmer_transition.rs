//! One transition of each cost on the bundled three-link swimmers (forward → turning, start
//! phase ¼, the demo's defaults), with the default search, the shot landscape (the previous
//! default) and the legacy multistart in the same run.
//!
//! `cargo bench --bench swimmer_transition -- --warm-up-time 1 --measurement-time 2`
//! (filter with e.g. `-- default` to run one search only).

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_generated::{ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::transition::{
    solve_transition_lanes, CostKind, LandscapeOptions, Search, Status, TransitionOptions,
};
use gaitspline_solver::{Gait, GaitLibrary, Geometry};
use std::hint::black_box;

fn run<G: Geometry<2>>(geom: &G, from: &Gait<2>, to: &Gait<2>, opts: &TransitionOptions) {
    let tr = solve_transition_lanes::<G, 2, 3, 6>(geom, from, black_box(0.25), to, opts)
        .expect("valid options");
    assert_eq!(tr.status, Status::Converged);
}

fn transitions(c: &mut Criterion) {
    let lib = GaitLibrary::bundled_three_link();
    let (from, to) = (
        lib.get("forward").expect("bundled gait"),
        lib.get("turning").expect("bundled gait"),
    );
    let mut g = c.benchmark_group("swimmer_transition");
    g.sample_size(10);
    let searches = [
        ("default", Search::default()),
        (
            "shot_landscape",
            Search::Landscape(LandscapeOptions::default()),
        ),
        ("multistart", Search::Multistart),
    ];
    for (name, cost) in [
        ("path", CostKind::Path),
        ("acceleration", CostKind::Acceleration),
        ("torque", CostKind::Torque),
    ] {
        for (search_name, search) in &searches {
            let opts = TransitionOptions::new(cost)
                .with_samples(21)
                .with_search(search.clone());
            g.bench_function(format!("{name}/{search_name}"), |b| {
                b.iter(|| match cost {
                    CostKind::Path => run(&ThreeLinkViscous, &from, &to, &opts),
                    _ => run(&ThreeLinkPerfect, &from, &to, &opts),
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, transitions);
criterion_main!(benches);
