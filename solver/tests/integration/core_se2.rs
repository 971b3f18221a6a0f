//! SE(2): the exponential, the product and the inverse against 3×3 matrices; reconstruction.

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

use gaitspline_solver::geometry::{Geometry, GeometryError, GeometryJet, Level, SystemInfo};
use gaitspline_solver::se2::{compose, exp_twist, inverse, reconstruct, relative, Pose};
use gaitspline_solver::{Fluid, Scalar};

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// exp of a 3×3 matrix by scaling and squaring with a 30-term Taylor series.
fn expm(m: &M3) -> M3 {
    let s = 8;
    let scale = 0.5f64.powi(s);
    let a = m.map(|r| r.map(|x| x * scale));
    let mut term = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut sum = term;
    for n in 1..30 {
        term = mul(&term, &a).map(|r| r.map(|x| x / f64::from(n)));
        for i in 0..3 {
            for j in 0..3 {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        sum = mul(&sum, &sum);
    }
    sum
}

fn matrix(p: Pose) -> M3 {
    let (s, c) = p.theta.sin_cos();
    [[c, -s, p.x], [s, c, p.y], [0.0, 0.0, 1.0]]
}

fn close(a: Pose, m: &M3, tol: f64) -> bool {
    let b = matrix(a);
    (0..3).all(|i| (0..3).all(|j| (b[i][j] - m[i][j]).abs() < tol))
}

#[test]
fn exp_matches_the_matrix_exponential() {
    for xi in [
        [0.3, -0.2, 1.1],
        [1.0, 2.0, -2.9],
        [0.5, 0.1, 1e-9],
        [0.5, 0.1, 0.0],
        [0.0, 0.0, 0.7],
        [-1.0, 0.4, 3e-5],
    ] {
        let hat = [[0.0, -xi[2], xi[0]], [xi[2], 0.0, xi[1]], [0.0, 0.0, 0.0]];
        let p = exp_twist(xi);
        assert!(close(p, &expm(&hat), 1e-13), "{xi:?}: {p:?}");
        assert_eq!(p.theta, xi[2]);
    }
}

#[test]
fn compose_is_the_matrix_product() {
    let a = Pose {
        x: 0.3,
        y: -1.0,
        theta: 0.8,
    };
    let b = Pose {
        x: -2.0,
        y: 0.5,
        theta: 2.5,
    };
    let c = Pose {
        x: 1.0,
        y: 1.0,
        theta: -1.3,
    };
    assert!(close(compose(a, b), &mul(&matrix(a), &matrix(b)), 1e-14));
    let l = compose(compose(a, b), c);
    let r = compose(a, compose(b, c));
    assert!(
        (l.x - r.x).abs() < 1e-14 && (l.y - r.y).abs() < 1e-14 && (l.theta - r.theta).abs() < 1e-14
    );
    assert_eq!(compose(Pose::IDENTITY, a), a);
    // exp(s ξ) exp(t ξ) = exp((s + t) ξ).
    let xi = [0.4, -0.3, 0.9];
    let e = compose(
        exp_twist(xi.map(|x| 0.3 * x)),
        exp_twist(xi.map(|x| 0.7 * x)),
    );
    assert!(close(e, &matrix(exp_twist(xi)), 1e-14));
}

#[test]
fn inverse_is_the_matrix_inverse() {
    let a = Pose {
        x: 0.7,
        y: -1.2,
        theta: 2.2,
    };
    let b = Pose {
        x: -0.4,
        y: 0.9,
        theta: -0.6,
    };
    // M(a) M(a⁻¹) = I, and a⁻¹ (a b) = b.
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert!(close(
        Pose::IDENTITY,
        &mul(&matrix(a), &matrix(inverse(a))),
        1e-14
    ));
    assert!(close(compose(inverse(a), a), &id, 1e-14));
    assert!(close(relative(a, compose(a, b)), &matrix(b), 1e-14));
    assert_eq!(Pose::from(a.to_array()), a);
    assert_eq!(<[f64; 3]>::from(b), [b.x, b.y, b.theta]);
}

/// A geometry with a shape-dependent local connection A(r) = A0 + r₁ A1 (flat metric).
struct Connected {
    a0: [[f64; 2]; 3],
    a1: [[f64; 2]; 3],
}

impl Geometry<2> for Connected {
    fn info(&self) -> SystemInfo<2> {
        SystemInfo {
            name: "connected",
            links: 0,
            fluid: Fluid::Synthetic,
            joint_limits: None,
        }
    }
    fn eval<S: Scalar>(
        &self,
        _r: &[S; 2],
        _l: Level,
        _o: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        Ok(())
    }
    fn connection<S: Scalar>(&self, r: &[S; 2]) -> [[S; 2]; 3] {
        let mut a = [[S::zero(); 2]; 3];
        for i in 0..3 {
            for j in 0..2 {
                a[i][j] = S::from_f64(self.a0[i][j]) + r[0].scale(self.a1[i][j]);
            }
        }
        a
    }
}

const A0: [[f64; 2]; 3] = [[0.5, -0.2], [0.1, 0.3], [-0.4, 0.6]];

#[test]
fn constant_twist_is_reconstructed_exactly() {
    let geom = Connected {
        a0: A0,
        a1: [[0.0; 2]; 3],
    };
    let c = [0.7, -1.3];
    // Irregular samples of the straight shape path r = r0 + c t.
    let t: Vec<f64> = (0..13)
        .map(|i| 0.1 * f64::from(i) + 0.03 * f64::from(i % 3))
        .collect();
    let r: Vec<[f64; 2]> = t
        .iter()
        .map(|&t| [0.2 + c[0] * t, -0.1 + c[1] * t])
        .collect();
    let rdot = vec![c; t.len()];
    let start = Pose {
        x: 1.0,
        y: 2.0,
        theta: 0.3,
    };
    let xi: [f64; 3] = [0, 1, 2].map(|i| -(A0[i][0] * c[0] + A0[i][1] * c[1]));
    for rates in [&rdot[..], &[]] {
        let poses = reconstruct(&geom, &r, rates, &t, start);
        assert_eq!(poses.len(), t.len());
        for (p, &ti) in poses.iter().zip(&t) {
            let e = compose(start, exp_twist(xi.map(|x| x * (ti - t[0]))));
            assert!(
                (p.x - e.x).abs() < 1e-13
                    && (p.y - e.y).abs() < 1e-13
                    && (p.theta - e.theta).abs() < 1e-13,
                "{p:?} vs {e:?}"
            );
        }
    }
    assert!(reconstruct(&geom, &[], &[], &[], start).is_empty());
}

#[test]
fn reconstruction_converges_at_fourth_order_with_rates_and_second_without() {
    let geom = Connected {
        a0: A0,
        a1: [[0.3, 0.1], [-0.2, 0.4], [0.5, -0.3]],
    };
    let run = |n: usize, rates: bool| {
        let t: Vec<f64> = (0..=n).map(|i| 2.0 * i as f64 / n as f64).collect();
        let r: Vec<[f64; 2]> = t.iter().map(|&t| [t.sin(), (2.0 * t).cos()]).collect();
        let rd: Vec<[f64; 2]> = t
            .iter()
            .map(|&t| [t.cos(), -2.0 * (2.0 * t).sin()])
            .collect();
        *reconstruct(&geom, &r, if rates { &rd } else { &[] }, &t, Pose::IDENTITY)
            .last()
            .unwrap()
    };
    let d = |a: Pose, b: Pose| (a.x - b.x).abs() + (a.y - b.y).abs() + (a.theta - b.theta).abs();
    for (rates, order) in [(true, 16.0), (false, 4.0)] {
        let (p1, p2, p4, p8) = (
            run(25, rates),
            run(50, rates),
            run(100, rates),
            run(200, rates),
        );
        let ratio = d(p1, p4) / d(p2, p8);
        assert!(
            (0.85 * order..1.15 * order).contains(&ratio),
            "rates {rates}: convergence ratio {ratio}, expected ≈ {order}"
        );
    }
    // Both rules converge to the same motion.
    assert!(d(run(400, true), run(3200, false)) < 1e-5);
}
