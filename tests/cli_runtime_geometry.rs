//! The run-time geometry behind `--spec FILE` (the codegen tapes interpreted over any
//! `Scalar`) equals the emitted code of the generated crate for every bundled swimmer: bit for
//! bit in f64 at every level, to 1e-10 with dual numbers; and evaluating it allocates nothing
//! once warm.
//!
//! Runs without the test harness (`harness = false`) on the main thread only, so the
//! process-wide allocation counter sees nothing but the code under test.

use gaitspline::systems::{bundled_spec, derive_spec};
use gaitspline::tape_geometry::TapeGeometry;
use gaitspline_solver::shoot::newton::max_abs;
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn tape<const N: usize>(name: &str) -> TapeGeometry<N> {
    let spec = bundled_spec(name).unwrap();
    let meta = spec.meta();
    let limits = meta
        .joint_limits
        .as_ref()
        .and_then(|l| <[[f64; 2]; N]>::try_from(l.as_slice()).ok());
    TapeGeometry::new(
        derive_spec(&spec).unwrap(),
        &meta.name,
        meta.links,
        meta.fluid,
        limits,
        &spec.actuation.cometric,
    )
    .unwrap()
}

/// Every field of two jets (and the connections) agree to `tol` relative to the field's size.
fn compare<S: Scalar, const N: usize>(
    name: &str,
    a: &GeometryJet<S, N>,
    b: &GeometryJet<S, N>,
    ca: &[[S; N]; 3],
    cb: &[[S; N]; 3],
    parts: impl Fn(S) -> Vec<f64>,
) {
    let fields: [(&str, Vec<S>, Vec<S>); 7] = [
        (
            "g",
            a.g.as_flattened().to_vec(),
            b.g.as_flattened().to_vec(),
        ),
        (
            "g_inv",
            a.g_inv.as_flattened().to_vec(),
            b.g_inv.as_flattened().to_vec(),
        ),
        (
            "christoffel",
            a.christoffel.as_flattened().as_flattened().to_vec(),
            b.christoffel.as_flattened().as_flattened().to_vec(),
        ),
        (
            "riemann",
            a.riemann
                .as_flattened()
                .as_flattened()
                .as_flattened()
                .to_vec(),
            b.riemann
                .as_flattened()
                .as_flattened()
                .as_flattened()
                .to_vec(),
        ),
        (
            "h_inv",
            a.h_inv.as_flattened().to_vec(),
            b.h_inv.as_flattened().to_vec(),
        ),
        (
            "nabla_h_inv",
            a.nabla_h_inv.as_flattened().as_flattened().to_vec(),
            b.nabla_h_inv.as_flattened().as_flattened().to_vec(),
        ),
        (
            "connection",
            ca.as_flattened().to_vec(),
            cb.as_flattened().to_vec(),
        ),
    ];
    for (field, x, y) in fields {
        let xs: Vec<f64> = x.iter().flat_map(|&v| parts(v)).collect();
        let ys: Vec<f64> = y.iter().flat_map(|&v| parts(v)).collect();
        let scale = max_abs(ys.iter().copied()).max(1e-300);
        for (p, q) in xs.iter().zip(&ys) {
            assert!(
                (p - q).abs() <= 1e-10 * scale,
                "{name} {field}: interpreted {p} vs emitted {q} (scale {scale:e})"
            );
        }
    }
}

/// Every f64 entry of two jets is the same number, bit for bit.
fn identical<const N: usize>(
    name: &str,
    level: Level,
    a: &GeometryJet<f64, N>,
    b: &GeometryJet<f64, N>,
) {
    let fields: [(&str, &[f64], &[f64]); 6] = [
        ("g", a.g.as_flattened(), b.g.as_flattened()),
        ("g_inv", a.g_inv.as_flattened(), b.g_inv.as_flattened()),
        (
            "christoffel",
            a.christoffel.as_flattened().as_flattened(),
            b.christoffel.as_flattened().as_flattened(),
        ),
        (
            "riemann",
            a.riemann.as_flattened().as_flattened().as_flattened(),
            b.riemann.as_flattened().as_flattened().as_flattened(),
        ),
        ("h_inv", a.h_inv.as_flattened(), b.h_inv.as_flattened()),
        (
            "nabla_h_inv",
            a.nabla_h_inv.as_flattened().as_flattened(),
            b.nabla_h_inv.as_flattened().as_flattened(),
        ),
    ];
    for (field, x, y) in fields {
        for (k, (p, q)) in x.iter().zip(y).enumerate() {
            assert!(
                p.to_bits() == q.to_bits(),
                "{name} {level:?} {field}[{k}]: interpreted {p:e} vs emitted {q:e}"
            );
        }
    }
}

/// The tapes of `name` against its emitted code `emitted` at five shapes: `f64` at every level,
/// and `Dual<M>` (a width the generated crate precompiles) at the effort level.
fn check_against<const N: usize, const M: usize, G: Geometry<N>>(name: &str, emitted: &G) -> usize {
    let tg = tape::<N>(name);
    let mut checked = 0;
    for s in 0..5 {
        let r: [f64; N] = std::array::from_fn(|k| 1.7 * ((s * 7 + k * 3) as f64 * 0.37).sin());
        // f64: every level, bit for bit (fresh jets, so entries above a level stay zero in both).
        for level in [
            Level::Metric,
            Level::Christoffel,
            Level::Curvature,
            Level::Effort,
        ] {
            let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
            tg.eval(&r, level, &mut a).unwrap();
            emitted.eval(&r, level, &mut b).unwrap();
            identical(name, level, &a, &b);
        }
        let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
        tg.eval(&r, Level::Effort, &mut a).unwrap();
        emitted.eval(&r, Level::Effort, &mut b).unwrap();
        compare(
            name,
            &a,
            &b,
            &tg.connection(&r),
            &emitted.connection(&r),
            |v| vec![v],
        );
        // Dual numbers along M directions, the last one mixing every joint.
        let rd: [Dual<M>; N] = std::array::from_fn(|k| {
            let mut d = Dual::<M>::variable(r[k], k % M);
            d.du[M - 1] += 0.5;
            d
        });
        let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
        tg.eval(&rd, Level::Effort, &mut a).unwrap();
        emitted.eval(&rd, Level::Effort, &mut b).unwrap();
        compare(
            name,
            &a,
            &b,
            &tg.connection(&rd),
            &emitted.connection(&rd),
            |v| std::iter::once(v.re).chain(v.du).collect(),
        );
        checked += 1;
    }
    checked
}

/// Allocations while evaluating `tg` 50 times at every level (f64 and `Dual<8>`), once warm.
fn allocations<const N: usize>(name: &str) -> usize {
    let tg = tape::<N>(name);
    let r: [f64; N] = std::array::from_fn(|k| 0.4 - 0.3 * k as f64);
    let rd: [Dual<8>; N] = std::array::from_fn(|k| Dual::variable(r[k], k));
    let mut jet = GeometryJet::<f64, N>::default();
    let mut jd = GeometryJet::<Dual<8>, N>::default();
    let levels = [
        Level::Metric,
        Level::Christoffel,
        Level::Curvature,
        Level::Effort,
    ];
    for level in levels {
        tg.eval(&r, level, &mut jet).unwrap();
        tg.eval(&rd, level, &mut jd).unwrap();
    }
    let _ = tg.connection(&r);
    let _ = tg.connection(&rd);
    let region = Region::new(GLOBAL);
    let mut acc = 0.0;
    for k in 0..50 {
        let mut x = r;
        x[0] += 1e-3 * k as f64;
        for level in levels {
            tg.eval(&x, level, &mut jet).unwrap();
            tg.eval(&rd, level, &mut jd).unwrap();
        }
        acc += jet.g[0][0] + tg.connection(&x)[2][0] + tg.connection(&rd)[0][0].re + jd.g[0][0].re;
    }
    let stats = region.change();
    assert!(acc.is_finite());
    stats.allocations + stats.reallocations
}

fn main() {
    use gaitspline_generated::*;
    let mut passed = 0;
    // 1. Interpreted tapes equal the emitted code, every bundled system in every dual width
    // its evaluation is precompiled for.
    macro_rules! against {
        ($ty:ident, $n:literal, $m:literal) => {
            assert_eq!(check_against::<$n, $m, _>($ty.info().name, &$ty), 5);
        };
    }
    for_each_precompiled!(against);
    passed += 1;

    // 2. No allocation once warm (the thread-local register files exist).
    for (name, n) in [
        ("three_link_perfect", allocations::<2>("three_link_perfect")),
        ("four_link_perfect", allocations::<3>("four_link_perfect")),
        ("six_link_viscous", allocations::<5>("six_link_viscous")),
    ] {
        assert_eq!(n, 0, "run-time geometry of {name} allocated {n} times");
    }
    passed += 1;
    println!("cli_runtime_geometry: {passed} passed, 0 failed");
}
