//! One torque- and one acceleration-optimal transition of the bundled six-link perfect-fluid
//! swimmer (forward → turning of `specs/gaits/six_link.toml`, start phase ¼, joint limits not
//! imposed) on the run-time tapes of its bundled spec, as the command line solves it
//! (`transition --system six_link_perfect --start-phase 0.25 --ignore-limits`), and the torque
//! transition with the spec's joint limits respected (the command line's default, without
//! `--ignore-limits`: its unconstrained optimum leaves them, the constrained one touches joint 0).
//!
//! `cargo bench --bench six_link -- --warm-up-time 1 --measurement-time 2` (ten samples of
//! each, several minutes in all).

use criterion::{criterion_group, criterion_main, Criterion};
use gaitspline::systems::{bundled_spec, derive_spec, spec_tapes};
use gaitspline::tape_geometry::TapeGeometry;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::GaitLibrary;
use std::hint::black_box;

/// The run-time geometry of the bundled six-link perfect-fluid spec, as `--system` builds it
/// (with the spec's joint limits, which only the constrained case imposes).
fn six_link_perfect() -> TapeGeometry<5> {
    let spec = bundled_spec("six_link_perfect").expect("bundled spec");
    let derived = derive_spec(&spec).expect("bundled spec derives");
    let limits = spec.meta().joint_limits_array::<5>();
    spec_tapes(&spec, derived, limits).expect("bundled tapes are well formed")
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
    for (name, cost, constrained) in [
        ("torque", CostKind::Torque, false),
        ("acceleration", CostKind::Acceleration, false),
        ("torque_constrained", CostKind::Torque, true),
    ] {
        let opts = TransitionOptions::new(cost)
            .with_samples(3)
            .with_constrained(constrained);
        let t0 = 0.25 * from.period;
        g.bench_function(name, |b| {
            b.iter(|| {
                let tr = solve_transition(&geom, &from, black_box(t0), &to, &opts)
                    .expect("valid options");
                assert_eq!(tr.status, Status::Converged, "{name}");
                if constrained {
                    let c = tr.constrained.as_ref().expect("a constrained answer");
                    assert_eq!(c.status, Status::Converged, "{name}");
                    assert_eq!(c.touches.len(), 1, "{name}");
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, six_link);
criterion_main!(benches);
