//! A single shot whose Jacobian comes from a looser integration (`InexactJacobian`, what the
//! polish's full-tolerance single shot uses): the rows are the tight integration's own, bit for
//! bit; the Jacobian is near the exact one but not equal to it; Newton still converges to the
//! tight integration's solution.

use gaitspline_solver::ode::Tolerances;
use gaitspline_solver::shoot::inexact::InexactJacobian;
use gaitspline_solver::shoot::multiple::MultipleShooting;
use gaitspline_solver::shoot::newton::{self, Method, NewtonOptions, Outcome};
use gaitspline_solver::shoot::systems::SplineKind;
use gaitspline_solver::shoot::System;

use crate::reference_gaits;
use crate::shoot_multiple::{assert_near_but_not_exact, converged_shifted, system, Shifted};

#[test]
fn a_single_shot_with_a_looser_jacobian_keeps_the_rows_and_the_solution() {
    let (_, target) = reference_gaits::reference_gaits();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        let tight = system(kind, &target);
        let mut loose = system(kind, &target);
        loose.tol = Tolerances::default().with_tolerances(1e-5, 1e-7);
        let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
        // the offsets make z the solution of the shifted tight system
        let mut r0 = [0.0; 6];
        tight.residual(&z, &mut r0).unwrap();
        let sys = InexactJacobian::new(&tight, &loose).expect("same dimension");
        let z0: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(k, v)| {
                if k < 2 {
                    *v
                } else {
                    v + 1e-3 * ((k as f64) * 0.7).sin()
                }
            })
            .collect();
        let mut own = [0.0; 6];
        tight.residual(&z0, &mut own).unwrap();
        // cold (another point's residual cached) and warm (this point's)
        let mut other = [0.0; 6];
        sys.residual(&z, &mut other).unwrap();
        let (cold, j) = sys.residual_and_jacobian::<6>(&z0).unwrap();
        sys.residual(&z0, &mut other).unwrap();
        let (warm, _) = sys.residual_and_jacobian::<6>(&z0).unwrap();
        assert_eq!(cold.as_slice(), own.as_slice(), "{kind:?}: cold rows");
        assert_eq!(warm.as_slice(), own.as_slice(), "{kind:?}: warm rows");
        let (_, je) = newton::dense_jacobian::<_, 6>(&tight, &z0).unwrap();
        assert_near_but_not_exact(&j, &je, &format!("{kind:?}"));
        let rep = converged_shifted::<_, 6>(&sys, r0, &z0, &format!("{kind:?}"));
        for (a, b) in rep.z.iter().zip(&z) {
            assert!(
                (a - b).abs() < 1e-9 * (1.0 + b.abs()),
                "{kind:?}: {a} vs {b}"
            );
        }
        // the solution's residual is the tight system's, recomputed
        let mut at = [0.0; 6];
        tight.residual(&rep.z, &mut at).unwrap();
        let worst = newton::max_abs(at.iter().zip(r0).map(|(a, b)| a - b));
        assert!(worst < 1e-11, "{kind:?}: recomputed residual {worst:e}");
    }
}

#[test]
fn systems_of_different_dimensions_are_refused() {
    let (_, target) = reference_gaits::reference_gaits();
    let single = system(SplineKind::Cubic, &target);
    let ms = MultipleShooting::new(&single, 3, [1.0; 4]);
    assert!(InexactJacobian::new(&single, &ms).is_none());
    assert!(InexactJacobian::new(&single, &single).is_some());
}

/// With coarse rows, every `f64` residual at or above the threshold is the derivative system's
/// own, and the first one below it is evaluated again on the rows' system, as is every later
/// one, even above the threshold; Newton's converged residual is the tight system's.
#[test]
fn coarse_rows_serve_only_above_the_threshold_and_never_after_it() {
    let (_, target) = reference_gaits::reference_gaits();
    let tight = system(SplineKind::Effort, &target);
    let mut loose = system(SplineKind::Effort, &target);
    loose.tol = Tolerances::default().with_tolerances(1e-5, 1e-7);
    let z = [1.3, 1.7, 0.2, -0.4, 0.3, 0.1];
    let mut r0 = [0.0; 6];
    tight.residual(&z, &mut r0).unwrap();
    let far: Vec<f64> = z
        .iter()
        .enumerate()
        .map(|(k, v)| if k < 2 { *v } else { v + 0.05 })
        .collect();
    let near: Vec<f64> = z
        .iter()
        .enumerate()
        .map(|(k, v)| if k < 2 { *v } else { v + 1e-9 })
        .collect();
    let eval = |s: &dyn Fn(&[f64], &mut [f64]), x: &[f64]| {
        let mut out = [0.0; 6];
        s(x, &mut out);
        out.iter().zip(r0).map(|(a, b)| a - b).collect::<Vec<_>>()
    };
    let on_tight = |x: &[f64], o: &mut [f64]| tight.residual(x, o).unwrap();
    let on_loose = |x: &[f64], o: &mut [f64]| loose.residual(x, o).unwrap();
    let threshold = 0.5 * newton::max_abs(eval(&on_tight, &far));
    assert!(threshold > 1e-6, "the far point is far: {threshold:e}");
    // the offsets inside the pair, so that the threshold sees the shifted residual
    let (tight_s, loose_s) = (
        Shifted {
            inner: &tight,
            offset: r0,
            blocks: false,
        },
        Shifted {
            inner: &loose,
            offset: r0,
            blocks: false,
        },
    );
    let inexact = InexactJacobian::new(&tight_s, &loose_s)
        .expect("same dimension")
        .with_coarse_rows(threshold);
    let rows = |x: &[f64]| {
        let mut out = [0.0; 6];
        inexact.residual(x, &mut out).unwrap();
        out.to_vec()
    };
    // far: the loose rows, bit for bit
    assert_eq!(rows(&far), eval(&on_loose, &far));
    assert!(!inexact.switched());
    // near: below the threshold, so the tight rows, bit for bit; and from then on always
    assert_eq!(rows(&near), eval(&on_tight, &near));
    assert!(inexact.switched());
    assert_eq!(rows(&far), eval(&on_tight, &far));
    // Newton from the far point on a fresh pair converges on the tight rows
    let fresh = InexactJacobian::new(&tight_s, &loose_s)
        .expect("same dimension")
        .with_coarse_rows(threshold);
    let mut o = NewtonOptions::new(Method::Newton);
    o.tol = 1e-11;
    let rep = newton::solve::<_, 6>(&fresh, &far, &o).unwrap();
    assert_eq!(rep.outcome, Outcome::Converged, "{rep:?}");
    assert!(fresh.switched());
    let recomputed = newton::max_abs(eval(&on_tight, &rep.z));
    assert!(recomputed < 1e-11, "recomputed residual {recomputed:e}");
}
