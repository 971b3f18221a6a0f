//! Multiple shooting against single shooting on the closed-form metric: with the interior
//! states taken from the single shot's own trajectory the continuity rows vanish and the end rows
//! are the single shot's; a wrong interior state shows in its own continuity rows only; and
//! Newton on the multiple shot from perturbed interior states returns to the single shot's
//! unknowns.

use gaitspline_solver::ode::{Step, Tolerances};
use gaitspline_solver::problem::{cubic, RhsFlags};
use gaitspline_solver::shoot::inexact::InexactJacobian;
use gaitspline_solver::shoot::multiple::MultipleShooting;
use gaitspline_solver::shoot::newton::{self, Method, NewtonOptions, Outcome};
use gaitspline_solver::shoot::systems::{SplineKind, SplineSystem};
use gaitspline_solver::shoot::System;
use gaitspline_solver::testgeom::ClosedForm;
use std::cell::Cell;

use crate::reference_gaits;

/// The spline system of `kind` on the closed-form metric from a fixed start, toward `target`
/// (also the touch multiple shot's tests' system).
pub(crate) fn system<'a>(
    kind: SplineKind,
    target: &'a gaitspline_solver::Gait<2>,
) -> SplineSystem<'a, ClosedForm, 2> {
    SplineSystem {
        geom: &ClosedForm,
        control_bound: None,
        kind,
        flags: RhsFlags::default(),
        x0: [0.4, -0.3],
        v0: [0.8, 0.5],
        target,
        c: 1.0,
        fixed_duration: None,
        fixed_phase: None,
        tol: Tolerances::default(),
        x_box: [[-20.0, 20.0]; 2],
        w_x: 1.0,
        w_v: 1.0,
        w_h: 1.0,
        t_max: 100.0,
        evals: Cell::new(0),
        last_cost: Cell::new(f64::NAN),
    }
}

/// The single shot's state at `τ = s / segments`, s = 1 … segments − 1, as `[x, v, p, q]`.
fn interior(
    sys: &SplineSystem<'_, ClosedForm, 2>,
    z: &[f64],
    segments: usize,
) -> Vec<[[f64; 2]; 4]> {
    let (_, t, p0, q0) = SplineSystem::<ClosedForm, 2>::split(z);
    let mut y = [sys.x0, sys.v0, p0, q0, [0.0; 2]];
    let mut out = Vec::new();
    for s in 1..segments {
        let span = ((s - 1) as f64 / segments as f64, s as f64 / segments as f64);
        let (end, _) = sys
            .shoot_segment(t, y, span, |_: &Step<'_, cubic::State<f64, 2>>| {})
            .unwrap();
        out.push([end[0], end[1], end[2], end[3]]);
        y = end;
    }
    out
}

#[test]
fn multiple_shot_agrees_with_the_single_shot() {
    let (_, target) = reference_gaits::reference_gaits();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        let sys = system(kind, &target);
        let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
        let mut single = [0.0; 6];
        sys.residual(&z, &mut single).unwrap();
        for segments in [2, 3, 5] {
            let ms = MultipleShooting::new(&sys, segments, [1.0, 1.0, 1.0, 1.0]);
            let states = interior(&sys, &z, segments);
            let zm = MultipleShooting::<ClosedForm, 2>::unknowns(&z, &states);
            assert_eq!(zm.len(), ms.dim());
            let mut r = vec![0.0; ms.dim()];
            ms.residual(&zm, &mut r).unwrap();
            // end rows first, then the continuity rows
            for (a, b) in r[..6].iter().zip(&single) {
                assert!(
                    (a - b).abs() < 1e-8 * (1.0 + b.abs()),
                    "{kind:?} S={segments}: {a} vs {b}"
                );
            }
            assert!(
                r[6..].iter().all(|c| c.abs() < 1e-9),
                "{kind:?} S={segments}: {:?}",
                &r[6..]
            );
            // a wrong interior state shows in the rows of its own junctions only
            let mut zw = zm.clone();
            zw[6] += 1e-3; // x of the first interior state
            ms.residual(&zw, &mut r).unwrap();
            assert!(
                (r[6] + 1e-3).abs() < 1e-12,
                "{kind:?}: junction 1 row {}",
                r[6]
            );
            if segments > 2 {
                assert!(r[6 + 8..].iter().skip(8).all(|c| c.abs() < 1e-9));
            }
        }
    }
}

#[test]
fn newton_on_the_multiple_shot_recovers_the_single_shot_solution() {
    let (_, target) = reference_gaits::reference_gaits();
    let mut sys = system(SplineKind::Cubic, &target);
    // a fixed-(t_f, T) problem whose single-shot solution is the shot of these costates
    let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
    let (_, t, p0, q0) = SplineSystem::<ClosedForm, 2>::split(&z);
    let (end, _) = sys
        .shoot(t, p0, q0, |_: &Step<'_, cubic::State<f64, 2>>| {})
        .unwrap();
    // aim the target at the shot's end: the rows vanish at z when the target gait passes
    // through the end state, so instead fix (t_f, T) and compare against the single residual
    sys.fixed_duration = Some(t);
    sys.fixed_phase = Some(z[0]);
    let mut r0 = [0.0; 6];
    sys.residual(&z, &mut r0).unwrap();
    assert!(end[0].iter().all(|x| x.is_finite()));
    let segments = 4;
    let ms = MultipleShooting::new(&sys, segments, [1.0, 1.0, 1.0, 1.0]);
    let states = interior(&sys, &z, segments);
    let exact = MultipleShooting::<ClosedForm, 2>::unknowns(&z, &states);
    // perturb the costates and every interior state; Newton must return to the single shot's
    // unknowns and trajectory
    let mut z0 = exact.clone();
    for (k, v) in z0.iter_mut().enumerate().skip(2) {
        *v += 1e-2 * ((k as f64) * 0.7).sin();
    }
    let shifted = Shifted {
        inner: &ms,
        offset: r0,
        blocks: false,
    };
    let mut o = NewtonOptions::new(Method::Newton);
    o.tol = 1e-11;
    let rep = newton::solve::<_, 6>(&shifted, &z0, &o).unwrap();
    assert_eq!(rep.outcome, Outcome::Converged, "{rep:?}");
    for (a, b) in rep.z.iter().zip(&exact) {
        assert!((a - b).abs() < 1e-8 * (1.0 + b.abs()), "{a} vs {b}");
    }
}

/// A multiple shot with the Jacobian of the same shot at a looser tolerance (`InexactJacobian`,
/// the polish's): the rows that `residual_and_jacobian` returns are the tight shot's own, bit for
/// bit, whether the last `f64` residual was at the same point or not; the Jacobian is near the
/// exact one but not equal to it; and Newton from perturbed states still converges to the exact
/// solution.
#[test]
fn a_jacobian_from_a_looser_integration_keeps_the_rows_and_the_solution() {
    let (_, target) = reference_gaits::reference_gaits();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        let mut sys = system(kind, &target);
        let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
        sys.fixed_duration = Some(z[1]);
        sys.fixed_phase = Some(z[0]);
        let mut r0 = [0.0; 6];
        sys.residual(&z, &mut r0).unwrap();
        let segments = 4;
        let mut loose_sys = system(kind, &target);
        loose_sys.fixed_duration = Some(z[1]);
        loose_sys.fixed_phase = Some(z[0]);
        loose_sys.tol = Tolerances::default().with_tolerances(1e-5, 1e-7);
        let exact_ms = MultipleShooting::new(&sys, segments, [1.0, 1.0, 1.0, 1.0]);
        let loose_ms = MultipleShooting::new(&loose_sys, segments, [1.0, 1.0, 1.0, 1.0]);
        let ms = InexactJacobian::new(&exact_ms, &loose_ms).expect("one dimension");
        let states = interior(&sys, &z, segments);
        let exact = MultipleShooting::<ClosedForm, 2>::unknowns(&z, &states);
        let mut z0 = exact.clone();
        for (k, v) in z0.iter_mut().enumerate().skip(2) {
            *v += 1e-2 * ((k as f64) * 0.7).sin();
        }
        let mut own = vec![0.0; ms.dim()];
        exact_ms.residual(&z0, &mut own).unwrap();
        // cold (another point's residual cached) and warm (this point's)
        let mut other = vec![0.0; ms.dim()];
        ms.residual(&exact, &mut other).unwrap();
        let (cold, j) = ms.residual_and_jacobian::<9>(&z0).unwrap();
        ms.residual(&z0, &mut other).unwrap();
        let (warm, _) = ms.residual_and_jacobian::<9>(&z0).unwrap();
        assert_eq!(cold.as_slice(), own.as_slice(), "{kind:?}: cold rows");
        assert_eq!(warm.as_slice(), own.as_slice(), "{kind:?}: warm rows");
        let (_, je) = exact_ms.residual_and_jacobian::<9>(&z0).unwrap();
        assert_near_but_not_exact(&j, &je, &format!("{kind:?}"));
        let rep = converged_shifted::<_, 9>(&ms, r0, &z0, &format!("{kind:?}"));
        for (a, b) in rep.z.iter().zip(&exact) {
            assert!(
                (a - b).abs() < 1e-8 * (1.0 + b.abs()),
                "{kind:?}: {a} vs {b}"
            );
        }
    }
}

/// A Jacobian from a looser integration: near the exact one `je` (less than 1e-3 relative)
/// but not equal to it.
pub(crate) fn assert_near_but_not_exact(
    j: &nalgebra::DMatrix<f64>,
    je: &nalgebra::DMatrix<f64>,
    what: &str,
) {
    let rel = (j - je).abs().max() / je.abs().max();
    assert!(
        rel > 0.0 && rel < 1e-3,
        "{what}: Jacobian differs from the exact one by {rel:e}"
    );
}

/// Newton (to 1e-11) on `inner` minus the end-row offsets `offset`, with `inner`'s own
/// Jacobian, from `z0`: asserted converged.
pub(crate) fn converged_shifted<S: System, const M: usize>(
    inner: &S,
    offset: [f64; 6],
    z0: &[f64],
    what: &str,
) -> newton::NewtonReport {
    let shifted = Shifted {
        inner,
        offset,
        blocks: true,
    };
    let mut o = NewtonOptions::new(Method::Newton);
    o.tol = 1e-11;
    let rep = newton::solve::<_, M>(&shifted, z0, &o).unwrap();
    assert_eq!(rep.outcome, Outcome::Converged, "{what}: {rep:?}");
    rep
}

/// A system minus constant end-row offsets, its Jacobian the inner system's own (block-structured
/// for a multiple shot, or another integration's: `shoot_inexact.rs`) with `blocks`, else the dense chunked one of the shifted residual.
pub(crate) struct Shifted<'a, S> {
    pub(crate) inner: &'a S,
    pub(crate) offset: [f64; 6],
    pub(crate) blocks: bool,
}

impl<S: System> System for Shifted<'_, S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn residual<T: gaitspline_solver::Scalar>(
        &self,
        z: &[T],
        out: &mut [T],
    ) -> Result<(), gaitspline_solver::shoot::EvalError> {
        self.inner.residual(z, out)?;
        for (o, c) in out.iter_mut().zip(self.offset) {
            *o = o.add_f64(-c);
        }
        Ok(())
    }
    fn residual_and_jacobian<const M: usize>(
        &self,
        z: &[f64],
    ) -> Result<(nalgebra::DVector<f64>, nalgebra::DMatrix<f64>), gaitspline_solver::shoot::EvalError>
    {
        if !self.blocks {
            return newton::dense_jacobian::<Self, M>(self, z);
        }
        let (mut r, j) = self.inner.residual_and_jacobian::<M>(z)?;
        for (o, c) in r.iter_mut().zip(self.offset) {
            *o -= c;
        }
        Ok((r, j))
    }
    fn rhs_evals(&self) -> usize {
        self.inner.rhs_evals()
    }
}

/// The block-structured Jacobian of the multiple shot (each segment differentiated in its own
/// unknowns, the end rows chained through the last end state) equals the dense one (the whole
/// residual differentiated in every unknown), for both splines, free and fixed `(t_f, T)`,
/// several segment counts and chunk widths (so that chunks straddle the blocks).
#[test]
fn block_jacobian_equals_the_dense_jacobian() {
    let (_, target) = reference_gaits::reference_gaits();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        for fixed in [false, true] {
            let mut sys = system(kind, &target);
            let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
            if fixed {
                sys.fixed_duration = Some(1.6);
                sys.fixed_phase = Some(1.2);
            }
            for segments in [1, 2, 3, 5] {
                let ms = MultipleShooting::new(&sys, segments, [1.0, 0.7, 0.5, 0.3]);
                // interior states off the trajectory: nonzero continuity rows
                let mut states = interior(&sys, &z, segments);
                for (s, y) in states.iter_mut().enumerate() {
                    y[2][0] += 0.01 * (s as f64 + 1.0);
                    y[0][1] -= 0.02;
                }
                let zm = MultipleShooting::<ClosedForm, 2>::unknowns(&z, &states);
                let (r_dense, j_dense) = newton::dense_jacobian::<_, 6>(&ms, &zm).unwrap();
                let scale = j_dense.amax();
                let check = |r: &nalgebra::DVector<f64>, j: &nalgebra::DMatrix<f64>, m: usize| {
                    assert!(
                        (r - &r_dense).amax() < 1e-12 * (1.0 + r_dense.amax()),
                        "{kind:?} fixed={fixed} S={segments} M={m}: residuals differ"
                    );
                    let err = (j - &j_dense).amax();
                    assert!(
                        err < 1e-10 * scale,
                        "{kind:?} fixed={fixed} S={segments} M={m}: Jacobians differ by {err:e} (scale {scale:e})"
                    );
                };
                let (r, j) = ms.residual_and_jacobian::<6>(&zm).unwrap();
                check(&r, &j, 6);
                let (r, j) = ms.residual_and_jacobian::<4>(&zm).unwrap();
                check(&r, &j, 4);
                let (r, j) = ms.residual_and_jacobian::<1>(&zm).unwrap();
                check(&r, &j, 1);
            }
        }
    }
}
