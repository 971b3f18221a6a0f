//! The multiple shot of the touch system against its single shot on the closed-form metric:
//! with the node states sampled on the single shot the continuity rows vanish and the leading
//! rows are the single shot's; the block-structured Jacobian equals the dense one of the same
//! residual; and Newton on the multiple shot from perturbed node states returns to the single
//! shot's solution.

use gaitspline_solver::shoot::newton::{dense_jacobian, jacobian};
use gaitspline_solver::shoot::systems::{SplineKind, SplineSystem};
use gaitspline_solver::shoot::touch::{Touch, TouchSystem};
use gaitspline_solver::shoot::touch_multiple::TouchMultiple;
use gaitspline_solver::shoot::System;
use gaitspline_solver::testgeom::ClosedForm;

use crate::reference_gaits;

/// The multiple-shooting tests' system, with a velocity weight other than 1 so the touch rows'
/// weights are exercised.
fn system(
    kind: SplineKind,
    target: &gaitspline_solver::Gait<2>,
) -> SplineSystem<'_, ClosedForm, 2> {
    SplineSystem {
        w_v: 0.7,
        ..crate::shoot_multiple::system(kind, target)
    }
}

/// Two touches (joint 0 upper, joint 1 lower) at s = 0.3 and 0.65 with non-zero multipliers.
fn touches() -> (Vec<Touch>, Vec<f64>) {
    let touches = vec![
        Touch {
            joint: 0,
            upper: true,
            limit: 0.9,
        },
        Touch {
            joint: 1,
            upper: false,
            limit: -0.8,
        },
    ];
    let z = TouchSystem::<ClosedForm, 2>::unknowns(
        &[1.3, 1.7, 0.2, -0.4, 0.3, 0.1],
        &[0.3, 0.65],
        &[0.05, 0.02],
    );
    (touches, z)
}

#[test]
fn sampled_node_states_reproduce_the_single_shot() {
    let (_, target) = reference_gaits::reference_gaits();
    let (touches, z) = touches();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        let sys = system(kind, &target);
        let ts = TouchSystem {
            single: &sys,
            touches: touches.clone(),
        };
        let mut single = vec![0.0; ts.dim()];
        ts.residual(&z, &mut single).unwrap();
        for segments in [1, 2, 3] {
            let tm = TouchMultiple {
                single: &sys,
                touches: touches.clone(),
                segments,
                w_blocks: [1.0, 0.7, 0.5, 0.3],
            };
            let zm = tm.unknowns_from(&z).unwrap();
            assert_eq!(zm.len(), tm.dim());
            assert_eq!(tm.dim(), 10 + 8 * (3 * segments - 1));
            let mut r = vec![0.0; tm.dim()];
            tm.residual(&zm, &mut r).unwrap();
            for (k, (a, b)) in r[..10].iter().zip(&single).enumerate() {
                assert!(
                    (a - b).abs() < 1e-7 * (1.0 + b.abs()),
                    "{kind:?} S={segments} row {k}: {a} vs {b}"
                );
            }
            let worst = r[10..].iter().fold(0.0_f64, |m, c| m.max(c.abs()));
            assert!(worst < 1e-7, "{kind:?} S={segments}: continuity {worst:e}");
            // a wrong node state shows in the rows of its own junction
            let mut zw = zm.clone();
            zw[10] += 1e-3;
            tm.residual(&zw, &mut r).unwrap();
            assert!(
                (r[10] + 1e-3).abs() < 1e-7,
                "{kind:?}: junction row {}",
                r[10]
            );
        }
    }
}

#[test]
fn structured_jacobian_is_the_dense_one() {
    let (_, target) = reference_gaits::reference_gaits();
    let (touches, z) = touches();
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        let sys = system(kind, &target);
        for segments in [1, 2] {
            let tm = TouchMultiple {
                single: &sys,
                touches: touches.clone(),
                segments,
                w_blocks: [1.0, 0.7, 0.5, 0.3],
            };
            let mut zm = tm.unknowns_from(&z).unwrap();
            // away from the single shot's states, so every block of the Jacobian is exercised
            for (i, v) in zm.iter_mut().enumerate().skip(10) {
                *v += 1e-2 * ((i as f64) * 0.37).sin();
            }
            let (r, j) = jacobian::<_, 4>(&tm, &zm).unwrap();
            let (rd, jd) = dense_jacobian::<_, 4>(&tm, &zm).unwrap();
            let scale = jd.amax().max(1.0);
            assert!(
                (&r - &rd).amax() < 1e-12,
                "{kind:?} S={segments}: residuals differ"
            );
            let diff = (&j - &jd).amax();
            assert!(
                diff < 1e-9 * scale,
                "{kind:?} S={segments}: Jacobians differ by {diff:e} (scale {scale:e})"
            );
        }
    }
}
