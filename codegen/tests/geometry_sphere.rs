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
