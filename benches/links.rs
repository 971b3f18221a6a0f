//! Derivation and one path-optimal transition per link count, three to twelve links (issue 27's
//! table): for each `<n>_link` swimmer, the derivation of its perfect-fluid spec (the longest:
//! metric, Γ, R, h*, ∇h*) and one path-optimal transition of its viscous spec on the run-time
//! tapes (forward → turning of `specs/gaits/<n>_link.toml`, start phase ¼, joint limits not
//! imposed), as `transition --spec … --cost path --start-phase 0.25 --ignore-limits` solves it.
//!
//! `cargo bench --bench links -- --warm-up-time 1 --measurement-time 2` (ten samples of each;
//! several minutes in all). Before the measurements it prints each transition's status, largest
//! boundary residual and right-hand-side count once, for the table in BENCHMARKS.md.

use criterion::{criterion_group, Criterion};
use gaitspline::systems::{derive_spec, load_spec, spec_tapes};
use gaitspline::tape_geometry::TapeGeometry;
use gaitspline_codegen::spec::Spec;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::{FullWidths, GaitLibrary, ShootingWidths};
use std::hint::black_box;
use std::path::Path;

/// The spec of a system, from `specs/` (three to six links) or `specs/large/` (seven and more).
fn spec(name: &str, links: usize) -> Spec {
    let dir = if links <= 6 { "specs" } else { "specs/large" };
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(dir)
        .join(format!("{name}.toml"));
    load_spec(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The run-time geometry of a spec, as `--spec` builds it, without joint limits.
fn tapes<const N: usize>(spec: &Spec) -> TapeGeometry<N> {
    let derived = derive_spec(spec).expect("bundled spec derives");
    spec_tapes(spec, derived, None).expect("bundled tapes are well formed")
}

/// The derivation and the transition of the swimmers with `N + 1` links.
fn one<const N: usize>(c: &mut Criterion, word: &str)
where
    FullWidths: ShootingWidths<N>,
{
    let links = N + 1;
    let perfect = spec(&format!("{word}_link_perfect"), links);
    let viscous = spec(&format!("{word}_link_viscous"), links);
    let geom = tapes::<N>(&viscous);
    let lib = GaitLibrary::bundled(links).expect("bundled gaits");
    let (from, to) = (
        lib.get::<N>("forward").expect("forward gait"),
        lib.get::<N>("turning").expect("turning gait"),
    );
    let opts = TransitionOptions::new(CostKind::Path).with_samples(3);
    let t0 = 0.25 * from.period;
    let tr = solve_transition(&geom, &from, t0, &to, &opts).expect("valid options");
    let residual = tr.boundary_residual.iter().fold(0.0_f64, |m, r| {
        if m.is_nan() || r.is_nan() {
            f64::NAN
        } else {
            m.max(r.abs())
        }
    });
    eprintln!(
        "{links} links: path {:?}, largest boundary residual {residual:.1e}, {} right-hand sides",
        tr.status, tr.rhs_evals
    );
    let mut g = c.benchmark_group(format!("links_{links:02}"));
    g.sample_size(10);
    g.bench_function("derive_perfect", |b| {
        b.iter(|| derive_spec(black_box(&perfect)).expect("derives"))
    });
    g.bench_function("path_transition", |b| {
        b.iter(|| {
            let tr =
                solve_transition(&geom, &from, black_box(t0), &to, &opts).expect("valid options");
            assert_eq!(tr.status, Status::Converged, "{links} links");
        })
    });
    g.finish();
}

fn links(c: &mut Criterion) {
    one::<2>(c, "three");
    one::<3>(c, "four");
    one::<4>(c, "five");
    one::<5>(c, "six");
    one::<6>(c, "seven");
    one::<7>(c, "eight");
    one::<8>(c, "nine");
    one::<9>(c, "ten");
    one::<10>(c, "eleven");
    one::<11>(c, "twelve");
}

criterion_group!(benches, links);

/// `criterion_main!` on a thread with the solver's stack for eleven joints: its fixed-size jets
/// outgrow the main thread's stack there.
fn main() {
    std::thread::Builder::new()
        .stack_size(gaitspline_solver::worker_stack_bytes(11))
        .spawn(|| {
            benches();
            Criterion::default().configure_from_args().final_summary();
        })
        .expect("start the bench thread")
        .join()
        .expect("bench thread");
}
