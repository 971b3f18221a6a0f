//! One transition of each cost on the bundled three-link swimmers (forward → turning, start
//! phase ¼, the demo's defaults), with the default search, the same with its grid on one thread
//! (`one_thread`), the shot landscape (the previous default) and the legacy multistart in the
//! same run; the three-link spline transitions at
//! all 12 demo start phases with the default search; and the four-link perfect-fluid
//! transitions with serpenoid gaits (`tests/data/gaits/four_link_serpenoid.toml`, start phase
//! ¼) with the default search; and the three-link perfect-fluid transitions from t₀ = P/2 at
//! joint limits ±2.3 rad, unconstrained and constrained, and torque- and acceleration-bounded
//! (`constrained_transition`).
//!
//! `cargo bench --bench swimmer_transition -- --warm-up-time 1 --measurement-time 2`
//! (filter with e.g. `-- default` to run one search only).

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_generated::{FourLinkPerfect, ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::transition::{
    solve_transition_lanes, CostKind, LandscapeOptions, RitzOptions, Search, Status,
    TransitionOptions,
};
use gaitspline_solver::{Gait, GaitLibrary, Geometry};
use std::hint::black_box;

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
            "one_thread",
            Search::Ritz(RitzOptions {
                parallel: false,
                ..RitzOptions::default()
            }),
        ),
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
                    CostKind::Path => {
                        converged::<_, 2, 2, 6>(&ThreeLinkViscous, &from, 0.25, &to, &opts)
                    }
                    _ => converged::<_, 2, 2, 6>(&ThreeLinkPerfect, &from, 0.25, &to, &opts),
                })
            });
        }
    }
    g.finish();
}

/// One transition with the given dual widths, which must converge.
fn converged<G: Geometry<N>, const N: usize, const MG: usize, const MS: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) {
    let tr = solve_transition_lanes::<G, N, MG, MS>(geom, from, black_box(t0), to, opts)
        .expect("valid options");
    assert_eq!(tr.status, Status::Converged);
}

/// The default search at every demo start phase k/12 (the spline costs).
fn sweep(c: &mut Criterion) {
    let lib = GaitLibrary::bundled_three_link();
    let (from, to) = (
        lib.get("forward").expect("bundled gait"),
        lib.get("turning").expect("bundled gait"),
    );
    let mut g = c.benchmark_group("swimmer_transition_phases");
    g.sample_size(10);
    for (name, cost) in [
        ("acceleration", CostKind::Acceleration),
        ("torque", CostKind::Torque),
    ] {
        let opts = TransitionOptions::new(cost).with_samples(21);
        for k in 0..12 {
            let t0 = k as f64 / 12.0 * from.period;
            g.bench_function(format!("{name}/t0_{k:02}_12"), |b| {
                b.iter(|| converged::<_, 2, 2, 6>(&ThreeLinkPerfect, &from, t0, &to, &opts))
            });
        }
    }
    g.finish();
}

/// The four-link perfect-fluid swimmer with serpenoid gaits, default search.
fn four_link(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/gaits/four_link_serpenoid.toml"
    );
    let lib = GaitLibrary::load(std::path::Path::new(path)).expect("gaits file");
    let (from, to): (Gait<3>, Gait<3>) = (
        lib.get("forward").expect("forward gait"),
        lib.get("turning").expect("turning gait"),
    );
    let mut g = c.benchmark_group("four_link_transition");
    g.sample_size(10);
    for (name, cost) in [
        ("acceleration", CostKind::Acceleration),
        ("torque", CostKind::Torque),
    ] {
        let opts = TransitionOptions::new(cost).with_samples(21);
        let t0 = 0.25 * from.period;
        g.bench_function(name, |b| {
            b.iter(|| converged::<_, 3, 4, 4>(&FourLinkPerfect, &from, t0, &to, &opts))
        });
    }
    g.finish();
}

/// The three-link perfect-fluid transitions from t₀ = P/2 with the joint limits at ±2.3 rad
/// (where the acceleration-optimal one touches +2.3 rad): unconstrained and `constrained`
/// in the same run.
fn constrained(c: &mut Criterion) {
    let lib = GaitLibrary::bundled_three_link();
    let (from, to) = (
        lib.get("forward").expect("bundled gait"),
        lib.get("turning").expect("bundled gait"),
    );
    let mut g = c.benchmark_group("constrained_transition");
    g.sample_size(10);
    for (name, cost) in [
        ("acceleration", CostKind::Acceleration),
        ("torque", CostKind::Torque),
    ] {
        for constrained in [false, true] {
            let opts = TransitionOptions::new(cost)
                .with_samples(21)
                .with_joint_limits(vec![[-2.3, 2.3]; 2])
                .with_constrained(constrained);
            let t0 = 0.5 * from.period;
            let id = if constrained {
                "constrained"
            } else {
                "unconstrained"
            };
            g.bench_function(format!("{name}/{id}"), |b| {
                b.iter(|| {
                    let tr = solve_transition_lanes::<_, 2, 2, 6>(
                        &ThreeLinkPerfect,
                        &from,
                        black_box(t0),
                        &to,
                        &opts,
                    )
                    .expect("valid options");
                    assert_eq!(tr.status, Status::Converged);
                    if constrained {
                        let c = tr.constrained.expect("a constrained optimum");
                        assert_eq!(c.status, Status::Converged);
                    }
                })
            });
        }
    }
    // the control bounds with the spec's joint limits, which do not bind here: |Fᵢ| ≤ 0.02
    // (the unconstrained optimum peaks at 0.0267), |a|_g ≤ 0.7 (it peaks at 0.83)
    let bounded = [
        (
            "torque/torque_bounded",
            TransitionOptions::new(CostKind::Torque).with_torque_limit(0.02),
        ),
        (
            "acceleration/acceleration_bounded",
            TransitionOptions::new(CostKind::Acceleration).with_acceleration_norm_limit(0.7),
        ),
    ];
    for (id, opts) in bounded {
        let opts = opts.with_samples(21).with_constrained(true);
        g.bench_function(id, |b| {
            b.iter(|| {
                let tr = solve_transition_lanes::<_, 2, 2, 6>(
                    &ThreeLinkPerfect,
                    &from,
                    black_box(0.5 * from.period),
                    &to,
                    &opts,
                )
                .expect("valid options");
                let c = tr.constrained.expect("a constrained optimum");
                assert_eq!(c.status, Status::Converged);
                let arcs = match opts.cost {
                    CostKind::Torque => c.torque_arcs.len(),
                    _ => c.acceleration_arcs.len(),
                };
                assert!(arcs > 0, "{id}: the bound must bind");
            })
        });
    }
    g.finish();
}

criterion_group!(benches, transitions, sweep, four_link, constrained);
criterion_main!(benches);
