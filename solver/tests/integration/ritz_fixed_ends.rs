//! The direct (Ritz) fixed-end problem against closed forms: flat space in Cartesian and in
//! polar coordinates (where the optimal cubic is the Euclidean cubic, so the exact optimum is
//! known), optimality under perturbation, and an upper bound that tightens with the modes.

use gaitspline_solver::ritz::{Basis, FixedEnds, Workspace};
use gaitspline_solver::shoot::guess::hermite;
use gaitspline_solver::shoot::systems::SplineKind;
use gaitspline_solver::testgeom::{FlatCartesian, FlatPolar};

/// ∫₀ᵀ |ẍ|² dt of the Cartesian cubic Hermite curve (ẍ is linear: Simpson is exact).
fn hermite_cost_cartesian(x0: [f64; 2], v0: [f64; 2], x1: [f64; 2], v1: [f64; 2], t: f64) -> f64 {
    let acc = |s: f64| hermite(&x0, &v0, &x1, &v1, t, s)[2];
    let sq = |a: [f64; 2]| a[0] * a[0] + a[1] * a[1];
    t / 6.0 * (sq(acc(0.0)) + 4.0 * sq(acc(0.5 * t)) + sq(acc(t)))
}

/// Polar (ρ, φ) position and velocity of a Cartesian point and velocity.
fn to_polar(p: [f64; 2], v: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let rho = p[0].hypot(p[1]);
    let phi = p[1].atan2(p[0]);
    let rho_dot = (p[0] * v[0] + p[1] * v[1]) / rho;
    let phi_dot = (p[0] * v[1] - p[1] * v[0]) / (rho * rho);
    ([rho, phi], [rho_dot, phi_dot])
}

/// Cartesian boundary data `(p₀, u₀, p₁, u₁, T)` of a curve that turns around the origin, away
/// from ρ = 0.
const TURN: ([f64; 2], [f64; 2], [f64; 2], [f64; 2], f64) =
    ([1.0, 0.0], [0.2, 1.0], [-0.3, 1.2], [-1.0, 0.1], 1.5);

/// The cubic's fixed-end problem of [`TURN`] in polar coordinates on `basis`.
fn polar_problem(basis: &Basis) -> FixedEnds<'_, FlatPolar, 2> {
    let (p0, u0, p1, u1, t) = TURN;
    let (x0, v0) = to_polar(p0, u0);
    let (x1, v1) = to_polar(p1, u1);
    FixedEnds {
        geom: &FlatPolar,
        kind: SplineKind::Cubic,
        basis,
        x0,
        v0,
        x1,
        v1,
        duration: t,
        cometric: None,
    }
}

#[test]
fn flat_cartesian_optimum_is_the_hermite_curve() {
    let basis = Basis::new(6, 12);
    let (x0, v0, x1, v1, t) = ([0.1, -0.2], [0.5, 0.3], [1.0, 0.4], [-0.2, 0.7], 0.8);
    let prob = FixedEnds {
        geom: &FlatCartesian::<2>,
        kind: SplineKind::Cubic,
        basis: &basis,
        x0,
        v0,
        x1,
        v1,
        duration: t,
        cometric: None,
    };
    let mut ws = Workspace::default();
    // start away from the optimum: the minimizer must walk back to c = 0
    let mut c: Vec<f64> = (0..prob.unknowns())
        .map(|k| 0.3 * (k as f64).sin())
        .collect();
    let j = prob.minimize::<3>(&mut c, &mut ws).unwrap();
    let exact = hermite_cost_cartesian(x0, v0, x1, v1, t);
    assert!((j - exact).abs() <= 1e-12 * exact, "{j} vs {exact}");
    assert!(c.iter().all(|x| x.abs() < 1e-10), "{c:?}");
}

#[test]
fn flat_polar_converges_to_the_euclidean_cubic_from_above() {
    let (p0, u0, p1, u1, t) = TURN;
    let exact = hermite_cost_cartesian(p0, u0, p1, u1, t);
    let mut last = f64::INFINITY;
    for (modes, lanes_case) in [(1, 0), (2, 1), (4, 2), (8, 3), (12, 4)] {
        let basis = Basis::new(modes, 24);
        let prob = polar_problem(&basis);
        let mut ws = Workspace::default();
        let mut c = vec![0.0; prob.unknowns()];
        // the Jacobian's chunk width does not change the answer
        let j = match lanes_case % 3 {
            0 => prob.minimize::<1>(&mut c, &mut ws),
            1 => prob.minimize::<4>(&mut c, &mut ws),
            _ => prob.minimize::<6>(&mut c, &mut ws),
        }
        .unwrap();
        // an upper bound of the optimum over all curves, tightening with the modes
        assert!(
            j >= exact * (1.0 - 1e-10),
            "modes {modes}: {j} below the optimum {exact}"
        );
        assert!(j <= last * (1.0 + 1e-12), "modes {modes}: {j} above {last}");
        last = j;
        // stationary: no coordinate perturbation lowers the cost
        for k in 0..c.len() {
            for h in [1e-4, -1e-4] {
                let mut cp = c.clone();
                cp[k] += h;
                let jp = prob.value(&cp, &mut ws).unwrap();
                assert!(
                    jp >= j * (1.0 - 1e-13),
                    "modes {modes}, coefficient {k}: {jp} < {j}"
                );
            }
        }
    }
    let rel = (last - exact) / exact;
    assert!(rel < 1e-7, "12 modes: {last} vs {exact} ({rel:e})");
}

/// The direct solution's start derivatives are those of the Euclidean cubic, mapped to polar
/// coordinates: the data the shooting polish starts from.
#[test]
fn start_derivatives_of_the_flat_polar_optimum() {
    let (p0, u0, p1, u1, t) = TURN;
    let basis = Basis::new(12, 24);
    let prob = polar_problem(&basis);
    let mut ws = Workspace::default();
    let mut c = vec![0.0; prob.unknowns()];
    prob.minimize::<6>(&mut c, &mut ws).unwrap();
    let (acc, _) = prob.start_derivatives(&c);
    // ρ̈ and φ̈ of the Cartesian cubic at t = 0, by central differences of its polar image
    let h = 1e-4;
    let polar_at = |s: f64| to_polar(hermite(&p0, &u0, &p1, &u1, t, s)[0], [0.0, 0.0]).0;
    let (a, b, m) = (polar_at(2.0 * h), polar_at(h), polar_at(0.0));
    // one-sided second difference (the curve starts at 0): O(h) accurate
    let fd = [
        (a[0] - 2.0 * b[0] + m[0]) / (h * h),
        (a[1] - 2.0 * b[1] + m[1]) / (h * h),
    ];
    for i in 0..2 {
        assert!(
            (acc[i] - fd[i]).abs() < 1e-3 * (1.0 + fd[i].abs()),
            "{acc:?} vs {fd:?}"
        );
    }
}
