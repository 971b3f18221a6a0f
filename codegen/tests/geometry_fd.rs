//! The staged derivation against independent oracles, through the tape interpreter: Γ against
//! central differences of g, R against central differences of Γ (Lee's formula, every index),
//! and the staged R against the monolithic symbolic derivation (symbolic inverse, no symmetry).

#![allow(clippy::needless_range_loop)]

mod geometry_support;
use gaitspline_codegen::cas::Tape;
use gaitspline_codegen::geometry::{monolithic, Field, Level};
use geometry_support::*;

fn fd_field(
    geo: &gaitspline_codegen::geometry::DerivedGeometry,
    r: &[f64],
    k: usize,
    f: Field,
    h: f64,
) -> Vec<f64> {
    let e = |s: f64| {
        let mut x = r.to_vec();
        x[k] += s * h;
        geo.interpret(&x, Level::Effort)
            .expect("interpretation")
            .field(f)
            .to_vec()
    };
    let (p1, m1, p2, m2) = (e(1.0), e(-1.0), e(2.0), e(-2.0));
    (0..p1.len())
        .map(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h))
        .collect()
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let s = max_abs(b).max(1e-300);
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y) / s).collect();
    max_abs(&d)
}

fn check(mut sys: System, seed: u64) {
    let n = sys.n();
    let geo = sys.derive(&identity(n));
    let mut rng = Lcg(seed);
    for _ in 0..6 {
        let r = rng.point(n, -0.8, 0.8);
        let st = eval(&geo, &r);
        let ginv = |i: usize, j: usize| at(&st, n, Field::GInv, &[i, j]);
        let gam = |k: usize, i: usize, j: usize| at(&st, n, Field::Christoffel, &[k, i, j]);
        for i in 0..n {
            for j in 0..n {
                let s: f64 = (0..n)
                    .map(|k| at(&st, n, Field::G, &[i, k]) * ginv(k, j))
                    .sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-12, "n={n}: (g g⁻¹)[{i}][{j}] = {s}");
            }
        }
        let dg: Vec<Vec<f64>> = (0..n)
            .map(|k| fd_field(&geo, &r, k, Field::G, 1e-3))
            .collect();
        let dgam: Vec<Vec<f64>> = (0..n)
            .map(|k| fd_field(&geo, &r, k, Field::Christoffel, 1e-3))
            .collect();
        // Γ
        let mut fd = Vec::new();
        let mut ours = Vec::new();
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    let s: f64 = (0..n)
                        .map(|l| {
                            0.5 * ginv(k, l)
                                * (dg[i][j * n + l] + dg[j][i * n + l] - dg[l][i * n + j])
                        })
                        .sum();
                    fd.push(s);
                    ours.push(gam(k, i, j));
                }
            }
        }
        let e = rel(&ours, &fd);
        assert!(e < 1e-8, "n={n}: Γ vs FD {e:e}");
        // R
        let mut fd = Vec::new();
        let mut ours = Vec::new();
        for l in 0..n {
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let mut s = dgam[i][(l * n + j) * n + k] - dgam[j][(l * n + i) * n + k];
                        for m in 0..n {
                            s += gam(m, j, k) * gam(l, i, m) - gam(m, i, k) * gam(l, j, m);
                        }
                        fd.push(s);
                        ours.push(at(&st, n, Field::Riemann, &[l, i, j, k]));
                    }
                }
            }
        }
        let e = rel(&ours, &fd);
        assert!(e < 1e-7, "n={n}: R vs FD of Γ {e:e} at {r:?}");
    }
}

#[test]
fn test_metric_matches_finite_differences() {
    check(test_metric(), 1);
}

#[test]
fn dense_metrics_match_finite_differences() {
    for n in 2..=5 {
        check(dense(n), 2 + n as u64);
    }
}

#[test]
fn staged_curvature_equals_the_monolithic_derivation() {
    for n in 2..=3 {
        let mut sys = dense(n);
        let geo = sys.derive(&identity(n));
        let shape = sys.shape.clone();
        let metric = sys.metric.clone();
        let m = monolithic::derive(&mut sys.ctx, &shape, &metric).expect("monolithic");
        let tape = Tape::lower(&sys.ctx, &shape, &m.riemann).expect("lower");
        let gt = Tape::lower(&sys.ctx, &shape, &m.christoffel).expect("lower");
        let mut rng = Lcg(40 + n as u64);
        for _ in 0..10 {
            let r = rng.point(n, -1.0, 1.0);
            let st = eval(&geo, &r);
            let mut out = vec![0.0; n.pow(4)];
            tape.eval(&r, &mut out, &mut Vec::new());
            let e = rel(st.field(Field::Riemann), &out);
            assert!(e < 1e-12, "n={n}: staged R vs monolithic {e:e}");
            let mut out = vec![0.0; n.pow(3)];
            gt.eval(&r, &mut out, &mut Vec::new());
            let e = rel(st.field(Field::Christoffel), &out);
            assert!(e < 1e-12, "n={n}: staged Γ vs monolithic {e:e}");
        }
    }
}
