//! Hot paths allocate nothing: DOPRI5 integration (with dense output in the observer) of
//! geodesics in `f64` and in dual numbers, jet evaluation at every level, gait evaluation, the
//! direct (Ritz) fixed-end solve.
//!
//! Runs without the test harness (`harness = false`), on the main thread only, so the
//! process-wide allocation counter of `stats_alloc` sees nothing but the code under test.

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

use gaitspline_solver::gait::{Gait, GaitLibrary};
use gaitspline_solver::geometry::{Geometry, GeometryError, GeometryJet, Level};
use gaitspline_solver::ode::{integrate, OdeError, Tolerances};
use gaitspline_solver::ritz::{Basis, ConstantCometric, FixedEnds, Workspace};
use gaitspline_solver::shoot::systems::SplineKind;
use gaitspline_solver::testgeom::{ClosedForm, Sphere};
use gaitspline_solver::{Dual, Scalar};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Allocations (including reallocations) made while running `f`.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let region = Region::new(GLOBAL);
    let out = f();
    let s = region.change();
    (out, s.allocations + s.reallocations)
}

/// Geodesic state (x, v) plus the arclength quadrature.
type State<S> = [[S; 2]; 3];

fn geodesic<S: Scalar, G: Geometry<2>>(
    geom: &G,
) -> impl FnMut(f64, &State<S>, &mut State<S>) -> Result<(), GeometryError> + '_ {
    let mut jet = GeometryJet::<S, 2>::default();
    move |_t, y, dy| {
        geom.eval(&y[0], Level::Christoffel, &mut jet)?;
        let v = y[1];
        let mut len2 = S::zero();
        for k in 0..2 {
            dy[0][k] = v[k];
            let mut acc = S::zero();
            for i in 0..2 {
                for j in 0..2 {
                    acc -= jet.christoffel[k][i][j] * v[i] * v[j];
                    if k == 0 {
                        len2 += jet.g[i][j] * v[i] * v[j];
                    }
                }
            }
            dy[1][k] = acc;
        }
        dy[2] = [len2.sqrt(), S::zero()];
        Ok(())
    }
}

fn run_f64() -> Result<f64, OdeError<GeometryError>> {
    let mut sampled = 0.0;
    let (y, _) = integrate(
        geodesic::<f64, _>(&ClosedForm),
        0.0,
        3.0,
        [[0.1, -0.4], [0.8, 0.5], [0.0, 0.0]],
        &Tolerances::default(),
        |s| sampled += s.interpolate(0.5 * (s.t0 + s.t1))[0][0],
    )?;
    Ok(y[2][0] + sampled)
}

fn run_dual() -> Result<f64, OdeError<GeometryError>> {
    type D = Dual<4>;
    let y0 = [
        [D::variable(0.1, 0), D::variable(-0.4, 1)],
        [D::variable(0.8, 2), D::variable(0.5, 3)],
        [D::constant(0.0); 2],
    ];
    let (y, _) = integrate(
        geodesic::<D, _>(&ClosedForm),
        0.0,
        3.0,
        y0,
        &Tolerances::default(),
        |s| {
            let _ = s.interpolate(s.t1);
        },
    )?;
    Ok(y[0][0].du[2])
}

fn jets() -> Result<f64, GeometryError> {
    let mut a = GeometryJet::<f64, 2>::default();
    let mut b = GeometryJet::<Dual<6>, 2>::default();
    ClosedForm.eval(&[0.3, 0.7], Level::Effort, &mut a)?;
    Sphere.eval(&[0.9, 0.1], Level::Effort, &mut a)?;
    ClosedForm.eval(
        &[Dual::variable(0.3, 0), Dual::variable(0.7, 1)],
        Level::Effort,
        &mut b,
    )?;
    Ok(a.riemann[0][0][1][1] + b.nabla_h_inv[0][0][0].du[1])
}

/// A named hot path: whether it succeeded and how many allocations it made.
type Check = fn() -> (bool, usize);

fn main() {
    // The counter works: a Vec allocates.
    let (_, n) = allocations(|| vec![1u8; 64].len());
    assert!(n >= 1, "the allocation counter does not count");

    let checks: [(&str, Check); 3] = [
        ("integrate (f64, dense output)", || {
            let (r, n) = allocations(run_f64);
            (r.is_ok(), n)
        }),
        ("integrate (Dual<4>)", || {
            let (r, n) = allocations(run_dual);
            (r.is_ok(), n)
        }),
        ("jet evaluation up to Level::Effort", || {
            let (r, n) = allocations(jets);
            (r.is_ok(), n)
        }),
    ];
    let mut failed = false;
    for (name, check) in checks {
        let (ok, n) = check();
        println!("{name}: ok = {ok}, allocations = {n}");
        failed |= !ok || n != 0;
    }
    // Gait evaluation (the gait itself is built outside the counted region).
    let lib = GaitLibrary::bundled_three_link();
    let gait: Gait<2> = lib.get("forward").unwrap_or_else(|e| panic!("{e}"));
    let (sum, n) = allocations(|| {
        let mut s = 0.0;
        for d in 0..4 {
            s += gait.eval(0.3, d)[0] + gait.eval(Dual::<3>::variable(0.3, 0), d)[1].du[0];
        }
        s
    });
    println!("gait evaluation (f64 and Dual<3>, d = 0..3): allocations = {n}");
    failed |= n != 0 || !sum.is_finite();
    // The direct (Ritz) fixed-end solve with a warm workspace: cost, exact Jacobians in
    // Dual<6>, the damped Gauss–Newton iteration.
    // Both ways of the effort cost's h*: read from the geometry, and from g⁻¹ and a constant
    // cometric (the closed form's is the identity).
    let basis = Basis::new(8, 18);
    let cometric = ConstantCometric::of(&ClosedForm, &[[0.3, -0.2], [-0.4, 0.6]]);
    failed |= cometric.is_none();
    for cometric in [None, cometric.as_ref()] {
        let prob = FixedEnds {
            geom: &ClosedForm,
            kind: SplineKind::Effort,
            basis: &basis,
            x0: [0.3, -0.2],
            v0: [0.5, 1.0],
            x1: [-0.4, 0.6],
            v1: [1.0, -0.3],
            duration: 1.2,
            cometric,
        };
        let mut ws = Workspace::default();
        let mut c = vec![0.0; prob.unknowns()];
        let warm = prob.minimize::<6>(&mut c, &mut ws);
        c.iter_mut().for_each(|x| *x *= 0.5);
        let (again, n) = allocations(|| prob.minimize::<6>(&mut c, &mut ws));
        println!(
            "direct fixed-end solve (warm workspace, Dual<6>, constant cometric: {}): allocations = {n}",
            cometric.is_some()
        );
        failed |= n != 0 || warm.is_err() || again.is_err();
    }
    assert!(!failed, "a hot path failed or allocated");
    println!("core_alloc: all hot paths allocation-free");
}
