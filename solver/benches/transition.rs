//! One transition of each kind on the closed-form metric, with the default search (the direct
//! landscape for the splines, the shot scan for the geodesic), the shot landscape and the
//! legacy multistart in the same run, and the three right-hand sides (f64 and with the
//! Jacobian's `Dual<6>`).
//!
//! `cargo bench -p gaitspline-solver --bench transition -- --warm-up-time 1 --measurement-time 2`

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline_solver::problem::{cubic, effort, geodesic, RhsFlags};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, LandscapeOptions, Search, TransitionOptions,
};
use gaitspline_solver::{Dual, GeometryJet, Scalar};
use std::hint::black_box;

#[path = "../tests/support/reference_gaits.rs"]
mod reference_gaits;
use reference_gaits::reference_gaits as gaits;

fn transitions(c: &mut Criterion) {
    let (from, to) = gaits();
    let mut g = c.benchmark_group("transition");
    g.sample_size(10);
    for (name, cost) in [
        ("geodesic", CostKind::Path),
        ("cubic", CostKind::Acceleration),
        ("torque", CostKind::Torque),
    ] {
        let opts = TransitionOptions::new(cost)
            .with_time_penalty(1.0)
            .with_samples(21);
        g.bench_function(format!("{name}/default"), |b| {
            b.iter(|| solve_transition(&ClosedForm, &from, black_box(0.0), &to, &opts).unwrap())
        });
        if cost != CostKind::Path {
            let shot = opts
                .clone()
                .with_search(Search::Landscape(LandscapeOptions::default()));
            g.bench_function(format!("{name}/shot_landscape"), |b| {
                b.iter(|| solve_transition(&ClosedForm, &from, black_box(0.0), &to, &shot).unwrap())
            });
        }
        let legacy = opts.clone().with_search(Search::Multistart);
        g.bench_function(format!("{name}/multistart"), |b| {
            b.iter(|| solve_transition(&ClosedForm, &from, black_box(0.0), &to, &legacy).unwrap())
        });
    }
    g.finish();
}

fn state<S: Scalar, const B: usize>() -> [[S; 2]; B] {
    let mut y = [[S::zero(); 2]; B];
    for (b, row) in y.iter_mut().enumerate() {
        for (k, x) in row.iter_mut().enumerate() {
            *x = S::from_f64(0.3 * (b + 1) as f64 - 0.2 * k as f64);
        }
    }
    y
}

fn rhs_bench<S: Scalar>(c: &mut Criterion, label: &str) {
    let mut g = c.benchmark_group(format!("rhs_{label}"));
    let mut jet = GeometryJet::<S, 2>::default();
    let t = S::from_f64(2.0);
    let y3 = state::<S, 3>();
    let mut d3 = y3;
    g.bench_function("geodesic", |b| {
        b.iter(|| geodesic::rhs(&ClosedForm, t, black_box(&y3), &mut d3, &mut jet).unwrap())
    });
    let y5 = state::<S, 5>();
    let mut d5 = y5;
    g.bench_function("cubic", |b| {
        b.iter(|| {
            cubic::rhs(
                &ClosedForm,
                t,
                RhsFlags::default(),
                None,
                black_box(&y5),
                &mut d5,
                &mut jet,
            )
            .unwrap()
        })
    });
    g.bench_function("effort", |b| {
        b.iter(|| {
            effort::rhs(
                &ClosedForm,
                t,
                RhsFlags::default(),
                None,
                black_box(&y5),
                &mut d5,
                &mut jet,
            )
            .unwrap()
        })
    });
    g.finish();
}

fn rhs(c: &mut Criterion) {
    rhs_bench::<f64>(c, "f64");
    rhs_bench::<Dual<6>>(c, "dual6");
}

criterion_group!(benches, transitions, rhs);
criterion_main!(benches);
