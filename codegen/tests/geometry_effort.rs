//! The effort geometry with a non-identity cometric: h* = (g g̃ g)⁻¹ and
//! ∇h* = −h*(∇h)h* with ∂h by finite differences, through the interpreter.

#![allow(clippy::needless_range_loop)]

mod geometry_support;
use gaitspline_codegen::geometry::{
    self, effort::CometricError, DeriveError, Field, GeometryInput, Level,
};
use geometry_support::*;

fn mat(n: usize, f: impl Fn(usize, usize) -> f64) -> Vec<Vec<f64>> {
    (0..n).map(|i| (0..n).map(|j| f(i, j)).collect()).collect()
}

fn mul(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    mat(n, |i, j| (0..n).map(|k| a[i][k] * b[k][j]).sum())
}

#[test]
fn effort_metric_with_a_general_cometric() {
    for n in 2..=4 {
        // SPD cometric with off-diagonal coupling and non-terminating decimals
        let cometric = mat(n, |i, j| {
            if i == j {
                1.5 + 0.1 * i as f64
            } else {
                0.3 / (1.0 + (i + j) as f64)
            }
        });
        let mut sys = dense(n);
        let geo = sys.derive(&cometric);
        let mut rng = Lcg(90 + n as u64);
        for _ in 0..5 {
            let r = rng.point(n, -0.8, 0.8);
            let st = geo.interpret(&r, Level::Effort).expect("interpretation");
            let g_at = |x: &[f64]| {
                let s = geo.interpret(x, Level::Metric).expect("interpretation");
                mat(n, |i, j| at(&s, n, Field::G, &[i, j]))
            };
            let h_at = |x: &[f64]| {
                let g = g_at(x);
                mul(&mul(&g, &cometric), &g)
            };
            let h = h_at(&r);
            let hinv = mat(n, |i, j| at(&st, n, Field::HInv, &[i, j]));
            let id = mul(&hinv, &h);
            for i in 0..n {
                for j in 0..n {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (id[i][j] - want).abs() < 1e-11,
                        "n={n}: (h* h)[{i}][{j}] = {}",
                        id[i][j]
                    );
                }
            }
            let step = 1e-3;
            let mut worst = 0.0f64;
            let mut scale = 0.0f64;
            for k in 0..n {
                let hs = |s: f64| {
                    let mut x = r.clone();
                    x[k] += s * step;
                    h_at(&x)
                };
                let (p1, m1, p2, m2) = (hs(1.0), hs(-1.0), hs(2.0), hs(-2.0));
                let gam = |m: usize, a: usize, b: usize| at(&st, n, Field::Christoffel, &[m, a, b]);
                let nh = mat(n, |a, b| {
                    let dh = (8.0 * (p1[a][b] - m1[a][b]) - (p2[a][b] - m2[a][b])) / (12.0 * step);
                    dh - (0..n)
                        .map(|m| gam(m, k, a) * h[m][b] + gam(m, k, b) * h[a][m])
                        .sum::<f64>()
                });
                let want = mul(&mul(&hinv, &nh), &hinv);
                for a in 0..n {
                    for b in 0..n {
                        let ours = at(&st, n, Field::NablaHInv, &[k, a, b]);
                        worst = worst.max((ours + want[a][b]).abs());
                        scale = scale.max(ours.abs());
                    }
                }
            }
            assert!(
                worst <= 1e-7 * scale,
                "n={n}: ∇h* vs −h*(∇h)h*: {worst:e} (scale {scale:e})"
            );
        }
    }
}

#[test]
fn singular_or_misshapen_cometrics_are_rejected() {
    let mut sys = dense(2);
    let shape = sys.shape.clone();
    let (metric, connection) = (sys.metric.clone(), sys.connection.clone());
    let mut derive = |c: Vec<Vec<f64>>| {
        geometry::derive(
            &mut sys.ctx,
            &GeometryInput {
                shape: &shape,
                metric: &metric,
                connection: &connection,
                cometric: &c,
            },
        )
    };
    let e = derive(vec![vec![1.0, 2.0], vec![2.0, 4.0]]).unwrap_err();
    assert!(
        matches!(
            e,
            DeriveError::Cometric(CometricError::Singular { column: 1 })
        ),
        "{e}"
    );
    let e = derive(vec![vec![1.0, 0.0]]).unwrap_err();
    assert!(
        matches!(
            e,
            DeriveError::Cometric(CometricError::Shape {
                expected: 2,
                rows: 1,
                ..
            })
        ),
        "{e}"
    );
}
