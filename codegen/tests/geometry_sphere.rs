//! Sectional curvature of constant-curvature spaces, through the interpreter.

mod geometry_support;
use geometry_support::*;

fn sectional(store: &gaitspline_codegen::geometry::Store, n: usize, x: &[f64], y: &[f64]) -> f64 {
    let g = |i: usize, j: usize| at(store, n, gaitspline_codegen::geometry::Field::G, &[i, j]);
    let mut num = 0.0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for l in 0..n {
                    num += rm(store, n, i, j, k, l) * x[i] * y[j] * y[k] * x[l];
                }
            }
        }
    }
    let dot = |a: &[f64], b: &[f64]| -> f64 {
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| g(i, j) * a[i] * b[j])
            .sum()
    };
    num / (dot(x, x) * dot(y, y) - dot(x, y).powi(2))
}

fn check_constant(mut sys: System, k_expected: f64, lo: f64, hi: f64) {
    let n = sys.n();
    let geo = sys.derive(&identity(n));
    let mut rng = Lcg(7);
    for _ in 0..20 {
        let r = rng.point(n, lo, hi);
        let store = eval(&geo, &r);
        let x = rng.point(n, -1.0, 1.0);
        let y = rng.point(n, -1.0, 1.0);
        let k = sectional(&store, n, &x, &y);
        assert!(
            (k - k_expected).abs() < 1e-10,
            "K = {k} at {r:?}, expected {k_expected}"
        );
    }
}

#[test]
fn unit_two_sphere_has_sectional_curvature_plus_one() {
    check_constant(sphere2(), 1.0, 0.3, 2.8);
}

#[test]
fn unit_three_sphere_has_sectional_curvature_plus_one_in_every_plane() {
    check_constant(sphere3(), 1.0, 0.3, 2.8);
}

#[test]
fn hyperbolic_plane_has_sectional_curvature_minus_one() {
    check_constant(hyperbolic(), -1.0, 0.2, 3.0);
}

#[test]
fn indefinite_metric_reports_the_failing_pivot() {
    use gaitspline_codegen::cas::{Ctx, SymMatrix};
    use gaitspline_codegen::geometry::{self, GeometryInput, InterpretError, Level};
    // g = diag(1, cos a1): positive definite for |a1| < π/2 only
    let mut ctx = Ctx::new();
    let shape = vec![ctx.symbol("a1"), ctx.symbol("a2")];
    let c = ctx.cos(shape[0]);
    let (z, one) = (ctx.zero(), ctx.one());
    let metric = SymMatrix {
        rows: 2,
        cols: 2,
        data: vec![one, z, z, c],
    };
    let connection = SymMatrix::zeros(&mut ctx, 3, 2);
    let input = GeometryInput {
        shape: &shape,
        metric: &metric,
        connection: &connection,
        cometric: &identity(2),
    };
    let geo = geometry::derive(&mut ctx, &input).expect("derives");
    assert!(geo.interpret(&[0.5, 0.0], Level::Effort).is_ok());
    match geo.interpret(&[2.0, 0.0], Level::Metric) {
        Err(InterpretError::NotPositiveDefinite { pivot: 1, value }) => {
            assert!((value - 2.0f64.cos()).abs() < 1e-15, "pivot value {value}")
        }
        other => panic!("expected a failing pivot 1, got {other:?}"),
    }
}

/// Each level runs exactly the stages of `Level::stages` (the evaluation contract): the jet
/// fields their checks read are those of the full evaluation, every other one stays zero — the
/// induced level in particular has h*, ∇h* without R.
#[test]
fn every_level_fills_exactly_the_fields_of_its_stages() {
    use gaitspline_codegen::geometry::{checked_fields, Field, Level};
    let mut sys = sphere3();
    let n = sys.n();
    let geo = sys.derive(&identity(n));
    let r = [0.7, 1.1, 0.4];
    let full = geo.interpret(&r, Level::Effort).expect("interpretation");
    for level in Level::ALL {
        let st = geo.interpret(&r, level).expect("interpretation");
        for f in [
            Field::G,
            Field::GInv,
            Field::Christoffel,
            Field::Riemann,
            Field::HInv,
            Field::NablaHInv,
        ] {
            let filled = level
                .stages()
                .iter()
                .any(|&s| checked_fields(s).contains(&f));
            if filled {
                assert_eq!(st.field(f), full.field(f), "{level:?}: {f:?}");
            } else {
                assert!(st.field(f).iter().all(|&x| x == 0.0), "{level:?}: {f:?}");
            }
        }
    }
    let filled = |level: Level, f: Field| {
        level
            .stages()
            .iter()
            .any(|&s| checked_fields(s).contains(&f))
    };
    assert!(filled(Level::Induced, Field::NablaHInv) && !filled(Level::Induced, Field::Riemann));
}
