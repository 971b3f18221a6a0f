//! DOPRI5: order, tolerance scaling, dense output, backward integration, errors, work counts.

use gaitspline_solver::ode::{integrate, OdeError, OdeStats, Tolerances};
use gaitspline_solver::{Dual, Scalar};

type Y1 = [[f64; 1]; 1];
type Y2 = [[f64; 2]; 1];

fn no_obs<Y>(_: &gaitspline_solver::Step<'_, Y>) {}

/// y' = λ y.
fn expo(lambda: f64) -> impl FnMut(f64, &Y1, &mut Y1) -> Result<(), ()> {
    move |_t, y, dy| {
        dy[0][0] = lambda * y[0][0];
        Ok(())
    }
}

/// x'' = −x as (x, v).
fn oscillator(_t: f64, y: &Y2, dy: &mut Y2) -> Result<(), ()> {
    dy[0][0] = y[0][1];
    dy[0][1] = -y[0][0];
    Ok(())
}

fn loose_single_step(h: f64) -> Tolerances {
    Tolerances {
        rtol: 1e3,
        atol: 1e3,
        h_init: Some(h),
        ..Tolerances::default()
    }
}

#[test]
fn one_step_local_error_is_sixth_order() {
    // A single step of size h (the span) has local error C h⁶ for a 5th-order method.
    let err = |h: f64| {
        let (y, st) = integrate(expo(1.0), 0.0, h, [[1.0]], &loose_single_step(h), no_obs).unwrap();
        assert_eq!(st.steps, 1);
        (y[0][0] - h.exp()).abs()
    };
    for h in [0.4, 0.2] {
        let ratio = err(h) / err(h / 2.0);
        assert!(
            (50.0..80.0).contains(&ratio),
            "h = {h}: error ratio {ratio}, expected ≈ 64"
        );
    }
}

#[test]
fn dense_output_is_fourth_order_within_a_step() {
    // The continuous extension has local error C h⁵ inside the step.
    let err = |h: f64| {
        let mut e = 0.0_f64;
        integrate(expo(1.0), 0.0, h, [[1.0]], &loose_single_step(h), |s| {
            let tm = s.t0 + 0.37 * s.h();
            e = (s.interpolate(tm)[0][0] - tm.exp()).abs();
        })
        .unwrap();
        e
    };
    let ratio = err(0.4) / err(0.2);
    assert!(
        (22.0..45.0).contains(&ratio),
        "ratio {ratio}, expected ≈ 32"
    );
}

#[test]
fn global_error_follows_tolerance_and_steps_scale_like_fifth_root() {
    let t1 = 10.0;
    let mut prev: Option<(f64, usize)> = None;
    for k in [5, 7, 9, 11] {
        let tol = 10f64.powi(-k);
        let tols = Tolerances::default().with_tolerances(tol, tol);
        let (y, st) = integrate(oscillator, 0.0, t1, [[1.0, 0.0]], &tols, no_obs).unwrap();
        let err = (y[0][0] - t1.cos()).abs().max((y[0][1] + t1.sin()).abs());
        assert!(err < 50.0 * tol, "tol {tol:e}: error {err:e}");
        if let Some((e0, s0)) = prev {
            // Two decades of tolerance: error drops by at least ~30, steps grow by ≈ 100^(1/5).
            assert!(e0 / err > 30.0, "error {e0:e} -> {err:e}");
            let growth = st.steps as f64 / s0 as f64;
            assert!(
                (2.0..3.2).contains(&growth),
                "steps {s0} -> {} ({growth})",
                st.steps
            );
        }
        prev = Some((err, st.steps));
    }
}

#[test]
fn dense_output_tracks_the_solution() {
    let tols = Tolerances::default().with_tolerances(1e-10, 1e-10);
    let mut worst = 0.0_f64;
    let mut ends_exact = true;
    let mut last_t = 0.0;
    integrate(oscillator, 0.0, 20.0, [[1.0, 0.0]], &tols, |s| {
        assert!(
            s.t1 > s.t0 && (s.t0 - last_t).abs() == 0.0,
            "steps must chain"
        );
        last_t = s.t1;
        ends_exact &= s.interpolate(s.t0) == *s.y0;
        let e1 = s.interpolate(s.t1);
        ends_exact &=
            (e1[0][0] - s.y1[0][0]).abs() < 1e-15 && (e1[0][1] - s.y1[0][1]).abs() < 1e-15;
        for i in 1..10 {
            let t = s.t0 + s.h() * f64::from(i) / 10.0;
            let y = s.interpolate(t);
            worst = worst
                .max((y[0][0] - t.cos()).abs())
                .max((y[0][1] + t.sin()).abs());
        }
    })
    .unwrap();
    assert!(ends_exact);
    assert_eq!(last_t, 20.0, "the last step lands on t1 exactly");
    assert!(worst < 1e-8, "dense output error {worst:e}");
}

#[test]
fn backward_integration() {
    let tols = Tolerances::default().with_tolerances(1e-11, 1e-12);
    let t1 = 7.5_f64;
    let yt = [[t1.cos(), -t1.sin()]];
    let mut n = 0;
    let (y0, st) = integrate(oscillator, t1, 0.0, yt, &tols, |s| {
        assert!(s.t1 < s.t0);
        let tm = 0.5 * (s.t0 + s.t1);
        assert!((s.interpolate(tm)[0][0] - tm.cos()).abs() < 1e-8);
        n += 1;
    })
    .unwrap();
    assert_eq!(n, st.steps);
    assert!(
        (y0[0][0] - 1.0).abs() < 1e-9 && y0[0][1].abs() < 1e-9,
        "{y0:?}"
    );
    // y' = λy backwards: y(0) = y(1) e^{-λ}.
    let (y, _) = integrate(expo(-2.0), 1.0, 0.0, [[1.0]], &tols, no_obs).unwrap();
    assert!((y[0][0] - 2f64.exp()).abs() < 1e-9 * 2f64.exp());
}

#[test]
fn fsal_work_count() {
    let tols = Tolerances::default();
    let (_, st) = integrate(oscillator, 0.0, 3.0, [[1.0, 0.0]], &tols, no_obs).unwrap();
    // One evaluation at t0, one for the initial-step heuristic, six per attempted step.
    assert_eq!(st.rhs_evals, 2 + 6 * (st.steps + st.rejected), "{st:?}");
    let fixed = Tolerances {
        h_init: Some(0.01),
        ..tols
    };
    let (_, st) = integrate(oscillator, 0.0, 3.0, [[1.0, 0.0]], &fixed, no_obs).unwrap();
    assert_eq!(st.rhs_evals, 1 + 6 * (st.steps + st.rejected), "{st:?}");
    let (y, st) = integrate(oscillator, 1.0, 1.0, [[1.0, 0.0]], &tols, no_obs).unwrap();
    assert_eq!((y, st), ([[1.0, 0.0]], OdeStats::default()));
}

#[test]
fn dual_numbers_carry_parameter_sensitivities() {
    // y' = −k y, y(0) = 1: ∂y(1)/∂k = −e^{−k}.
    let k = Dual::<1>::variable(0.7, 0);
    let f = |_t: f64, y: &[[Dual<1>; 1]; 1], dy: &mut [[Dual<1>; 1]; 1]| -> Result<(), ()> {
        dy[0][0] = -(k * y[0][0]);
        Ok(())
    };
    let tols = Tolerances::default().with_tolerances(1e-12, 1e-12);
    let (y, _) = integrate(f, 0.0, 1.0, [[Dual::constant(1.0)]], &tols, no_obs).unwrap();
    let exact = (-0.7f64).exp();
    assert!((y[0][0].re() - exact).abs() < 1e-11);
    assert!((y[0][0].du[0] + exact).abs() < 1e-9, "{}", y[0][0].du[0]);
}

#[test]
fn step_size_too_small() {
    let tols = Tolerances {
        rtol: 1e-10,
        atol: 1e-10,
        h_min: 0.01,
        ..Tolerances::default()
    };
    match integrate(expo(-5000.0), 0.0, 1.0, [[1.0]], &tols, no_obs) {
        Err(OdeError::StepSizeTooSmall { t, h }) => {
            assert!(h.abs() < 0.01 && (0.0..1.0).contains(&t), "t {t} h {h}")
        }
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
}

#[test]
fn too_many_steps() {
    let tols = Tolerances {
        max_steps: 5,
        ..Tolerances::default()
    };
    match integrate(oscillator, 0.0, 100.0, [[1.0, 0.0]], &tols, no_obs) {
        Err(OdeError::TooManySteps { t, max_steps: 5 }) => assert!(t > 0.0 && t < 100.0),
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

#[test]
fn nan_in_rhs_is_non_finite() {
    let f = |t: f64, y: &Y1, dy: &mut Y1| -> Result<(), ()> {
        dy[0][0] = if t > 0.5 { f64::NAN } else { -y[0][0] };
        Ok(())
    };
    match integrate(f, 0.0, 1.0, [[1.0]], &Tolerances::default(), no_obs) {
        Err(OdeError::NonFinite { t }) => assert!((0.45..=0.5).contains(&t), "t = {t}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    match integrate(
        expo(1.0),
        0.0,
        1.0,
        [[f64::INFINITY]],
        &Tolerances::default(),
        no_obs,
    ) {
        Err(OdeError::NonFinite { t }) => assert_eq!(t, 0.0),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn rhs_error_is_passed_through() {
    // Fails once the solution of y' = −y drops below 0.5 (t = ln 2).
    let f = |_t: f64, y: &Y1, dy: &mut Y1| {
        if y[0][0] < 0.5 {
            return Err(format!("y = {} below 0.5", y[0][0]));
        }
        dy[0][0] = -y[0][0];
        Ok(())
    };
    match integrate(f, 0.0, 2.0, [[1.0]], &Tolerances::default(), no_obs) {
        Err(OdeError::Rhs { t, source }) => {
            assert!(t > 0.3 && t < 1.0, "t = {t}");
            assert!(source.contains("below 0.5"));
        }
        other => panic!("expected Rhs, got {other:?}"),
    }
}
