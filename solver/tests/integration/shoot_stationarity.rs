//! Stationarity: on the curved closed-form metric, the cost of each solved transition has a
//! vanishing first variation under proper variations γ + ε b (b and ḃ vanish at both ends), while
//! the same check on solutions of deliberately wrong equations (curvature sign flipped, ∇h* term
//! dropped) does not — so the check can fail.
//!
//! The cost is recomputed independently of the solver, by Simpson quadrature of the coordinate
//! formula (a = γ̈ + Γ(γ̇, γ̇); |γ̇|_g, g(a, a) or aᵀ h a) over the sampled curve, and
//! differentiated exactly in ε with a dual number. "Relative" means |dJ/dε| / ∫|∂L/∂ε| dt: the
//! first variation compared with what it would be without cancellation.

use gaitspline_solver::problem::{christoffel_contract, inner, pair, spd_solve, RhsFlags};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, Status, Transition, TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::{Dual, Geometry, GeometryJet, Level, Scalar, Tolerances};
use std::f64::consts::{PI, TAU};

use crate::reference_gaits;
use reference_gaits::reference_gaits as gaits;

/// Bump k ∈ {0, 1} at s = t/T: value, d/dt, d²/dt² of sin⁴(πs)·(1 or sin 2πs).
fn bump(k: usize, t: f64, t_end: f64) -> [f64; 3] {
    let s = t / t_end;
    let (sn, cs) = (PI * s).sin_cos();
    let f = sn.powi(4);
    let f1 = 4.0 * PI * sn.powi(3) * cs;
    let f2 = 4.0 * PI * PI * sn * sn * (3.0 * cs * cs - sn * sn);
    let (g, g1, g2) = if k == 0 {
        (1.0, 0.0, 0.0)
    } else {
        let (a, b) = (TAU * s).sin_cos();
        (a, TAU * b, -TAU * TAU * a)
    };
    let inv = 1.0 / t_end;
    [
        f * g,
        (f1 * g + f * g1) * inv,
        (f2 * g + 2.0 * f1 * g1 + f * g2) * inv * inv,
    ]
}

/// (dJ/dε, ∫|∂L/∂ε| dt, J) for the variation direction `w` on bump `k`.
fn first_variation(tr: &Transition, cost: CostKind, k: usize, w: [f64; 2]) -> (f64, f64, f64) {
    let traj = &tr.trajectory;
    let n = traj.t.len() - 1;
    assert!(n % 2 == 0);
    let h = tr.duration / n as f64;
    let mut jet0 = GeometryJet::<f64, 2>::default();
    let mut jet = GeometryJet::<Dual<1>, 2>::default();
    let (mut dj, mut abs, mut j) = (0.0, 0.0, 0.0);
    for i in 0..=n {
        let t = traj.t[i];
        let r = [traj.r[i][0], traj.r[i][1]];
        let v = [traj.rdot[i][0], traj.rdot[i][1]];
        // Coordinate acceleration from the covariant one.
        ClosedForm.eval(&r, Level::Christoffel, &mut jet0).unwrap();
        let gvv = christoffel_contract(&jet0.christoffel, &v, &v);
        let xdd = [
            traj.acceleration[i][0] - gvv[0],
            traj.acceleration[i][1] - gvv[1],
        ];
        let [b, bd, bdd] = bump(k, t, tr.duration);
        let lift = |x: [f64; 2], d: f64| {
            [
                Dual {
                    re: x[0],
                    du: [d * w[0]],
                },
                Dual {
                    re: x[1],
                    du: [d * w[1]],
                },
            ]
        };
        let (re, ve, ae) = (lift(r, b), lift(v, bd), lift(xdd, bdd));
        ClosedForm.eval(&re, Level::Effort, &mut jet).unwrap();
        let l = match cost {
            CostKind::Path => inner(&jet.g, &ve, &ve).sqrt(),
            CostKind::Acceleration | CostKind::Torque => {
                let c = christoffel_contract(&jet.christoffel, &ve, &ve);
                let a = [ae[0] + c[0], ae[1] + c[1]];
                if cost == CostKind::Acceleration {
                    inner(&jet.g, &a, &a)
                } else {
                    let e = spd_solve(&jet.h_inv, &a, "h").unwrap();
                    pair(&e, &a)
                }
            }
        };
        let wgt = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        } * h
            / 3.0;
        dj += wgt * l.du[0];
        abs += wgt * l.du[0].abs();
        j += wgt * l.re();
    }
    (dj, abs, j)
}

fn solve(cost: CostKind, flags: RhsFlags, t0: f64) -> Transition {
    let (from, to) = gaits();
    let mut opts = TransitionOptions::new(cost)
        .with_samples(2001)
        .with_rhs_flags(flags)
        .with_ode_tolerances(Tolerances::default().with_tolerances(1e-12, 1e-13));
    if cost != CostKind::Path {
        opts = opts.with_fixed_duration(3.0).with_time_penalty(1.0);
    }
    let tr = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, t0, &to, &opts).unwrap();
    assert_eq!(tr.status, Status::Converged, "{cost:?} {flags:?}");
    tr
}

/// The largest relative first variation over a few variation directions.
fn worst_variation(tr: &Transition, cost: CostKind) -> f64 {
    let mut worst = 0.0_f64;
    for k in 0..2 {
        for w in [[1.0, 0.0], [0.0, 1.0], [0.6, -0.8]] {
            let (dj, abs, j) = first_variation(tr, cost, k, w);
            assert!(
                (j - tr.cost).abs() < 1e-8 * tr.cost,
                "quadrature cost {j} vs solver {}",
                tr.cost
            );
            worst = worst.max(dj.abs() / abs);
        }
    }
    worst
}

#[test]
fn correct_equations_are_stationary() {
    for cost in [CostKind::Path, CostKind::Acceleration, CostKind::Torque] {
        for t0 in [0.0, 2.0] {
            let tr = solve(cost, RhsFlags::default(), t0);
            let w = worst_variation(&tr, cost);
            println!("{cost:?} t0 = {t0}: relative first variation {w:e}");
            assert!(
                w < 1e-8,
                "{cost:?} t0 = {t0}: relative first variation {w:e}"
            );
        }
    }
}

#[test]
fn wrong_equations_are_not_stationary() {
    let cases = [
        (
            CostKind::Acceleration,
            RhsFlags {
                flip_curvature: true,
                drop_nabla_h: false,
                drop_envelope: false,
            },
        ),
        (
            CostKind::Torque,
            RhsFlags {
                flip_curvature: true,
                drop_nabla_h: false,
                drop_envelope: false,
            },
        ),
        (
            CostKind::Torque,
            RhsFlags {
                flip_curvature: false,
                drop_nabla_h: true,
                drop_envelope: false,
            },
        ),
    ];
    for (cost, flags) in cases {
        let tr = solve(cost, flags, 0.0);
        let w = worst_variation(&tr, cost);
        println!("{cost:?} {flags:?}: relative first variation {w:e}");
        assert!(
            w > 1e-4,
            "{cost:?} {flags:?}: wrong equation looks stationary ({w:e})"
        );
    }
}
