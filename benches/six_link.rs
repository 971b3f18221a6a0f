//! One torque- and one acceleration-optimal transition of the bundled six-link perfect-fluid
//! swimmer (forward → turning of `specs/gaits/six_link.toml`, start phase ¼, joint limits not
//! imposed) on the run-time tapes of its bundled spec, as the command line solves it
//! (`transition --system six_link_perfect --start-phase 0.25 --ignore-limits`).
//!
//! `cargo bench --bench six_link -- --warm-up-time 1 --measurement-time 2` (ten samples of
//! each, several minutes in all).

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline::systems::{bundled_spec, derive_spec, spec_tapes};
use gaitspline::tape_geometry::TapeGeometry;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::GaitLibrary;
use std::hint::black_box;

/// The run-time geometry of the bundled six-link perfect-fluid spec, as `--system` builds it.
fn six_link_perfect() -> TapeGeometry<5> {
    let spec = bundled_spec("six_link_perfect").expect("bundled spec");
    let derived = derive_spec(&spec).expect("bundled spec derives");
    spec_tapes(&spec, derived, None).expect("bundled tapes are well formed")
}

fn six_link(c: &mut Criterion) {
    let geom = six_link_perfect();
    let lib = GaitLibrary::bundled(6).expect("bundled six-link gaits");
    let (from, to) = (
        lib.get::<5>("forward").expect("forward gait"),
        lib.get::<5>("turning").expect("turning gait"),
    );
    let mut g = c.benchmark_group("six_link_transition");
    g.sample_size(10);
    for (name, cost) in [
        ("torque", CostKind::Torque),
        ("acceleration", CostKind::Acceleration),
    ] {
        let opts = TransitionOptions::new(cost).with_samples(3);
        let t0 = 0.25 * from.period;
        g.bench_function(name, |b| {
            b.iter(|| {
                let tr = solve_transition(&geom, &from, black_box(t0), &to, &opts)
                    .expect("valid options");
                assert_eq!(tr.status, Status::Converged, "{name}");
            })
        });
    }
    g.finish();
}

criterion_group!(benches, six_link);
criterion_main!(benches);
