//! Unit tests of the run-time tape geometry.

use super::*;
use gaitspline_codegen::cas::{Ctx, SymMatrix};
use gaitspline_codegen::geometry::{derive, GeometryInput};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::Dual;

/// The closed-form test metric, derived by the CAS and interpreted at run time, must equal
/// the solver's hand-written closed form (Γ, R, h*, ∇h*; f64 and dual numbers).
fn closed_form_by_cas() -> TapeGeometry<2> {
    let mut ctx = Ctx::new();
    let a1 = ctx.symbol("r0");
    let a2 = ctx.symbol("r1");
    let two = ctx.int(2);
    let c1 = ctx.cos(a1);
    let c2 = ctx.cos(a2);
    let s = ctx.add(a1, a2);
    let cs = ctx.cos(s);
    let quarter = ctx.rational(1, 4).unwrap();
    let half = ctx.rational(1, 2).unwrap();
    let q = ctx.mul(quarter, cs);
    let g01 = ctx.add(half, q);
    let g00 = ctx.add(two, c2);
    let g11 = ctx.add(two, c1);
    let metric = SymMatrix::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => g00,
        (1, 1) => g11,
        _ => g01,
    });
    // A made-up connection so the connection tape is exercised too.
    let sa1 = ctx.sin(a1);
    let prod = ctx.mul(a1, a2);
    let zero = ctx.zero();
    let connection = SymMatrix::from_fn(3, 2, |i, j| match (i, j) {
        (0, 0) => sa1,
        (2, 1) => prod,
        _ => zero,
    });
    let cometric = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
    let derived = derive(
        &mut ctx,
        &GeometryInput {
            shape: &[a1, a2],
            metric: &metric,
            connection: &connection,
            cometric: &cometric,
        },
    )
    .unwrap();
    TapeGeometry::new(
        derived,
        "closed_form_cas",
        0,
        Fluid::Synthetic,
        None,
        &cometric,
    )
    .unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn interpreted_tapes_match_the_closed_form() {
    let tg = closed_form_by_cas();
    for r in [[0.3, -1.2], [2.0, 0.7], [-0.4, 0.05]] {
        let mut a = GeometryJet::<f64, 2>::default();
        let mut b = GeometryJet::<f64, 2>::default();
        tg.eval(&r, Level::Effort, &mut a).unwrap();
        ClosedForm.eval(&r, Level::Effort, &mut b).unwrap();
        let fa = [
            a.g.as_flattened(),
            a.g_inv.as_flattened(),
            a.christoffel.as_flattened().as_flattened(),
            a.riemann.as_flattened().as_flattened().as_flattened(),
            a.h_inv.as_flattened(),
            a.nabla_h_inv.as_flattened().as_flattened(),
        ];
        let fb = [
            b.g.as_flattened(),
            b.g_inv.as_flattened(),
            b.christoffel.as_flattened().as_flattened(),
            b.riemann.as_flattened().as_flattened().as_flattened(),
            b.h_inv.as_flattened(),
            b.nabla_h_inv.as_flattened().as_flattened(),
        ];
        for (x, y) in fa.iter().zip(&fb) {
            for (p, q) in x.iter().zip(y.iter()) {
                assert!(close(*p, *q), "{r:?}: {p} vs {q}");
            }
        }
        let conn = tg.connection(&r);
        assert!(close(conn[0][0], r[0].sin()) && close(conn[2][1], r[0] * r[1]));
        assert_eq!(conn[1], [0.0, 0.0]);
    }
}

#[test]
fn induced_level_is_effort_without_curvature() {
    let tg = closed_form_by_cas();
    for r in [[0.3, -1.2], [2.0, 0.7]] {
        let mut full = GeometryJet::<f64, 2>::default();
        tg.eval(&r, Level::Effort, &mut full).unwrap();
        let mut ind = GeometryJet::<f64, 2> {
            riemann: [[[[7.0; 2]; 2]; 2]; 2],
            ..Default::default()
        };
        tg.eval(&r, Level::Induced, &mut ind).unwrap();
        assert_eq!(
            (
                ind.g,
                ind.g_inv,
                ind.christoffel,
                ind.h_inv,
                ind.nabla_h_inv
            ),
            (
                full.g,
                full.g_inv,
                full.christoffel,
                full.h_inv,
                full.nabla_h_inv
            )
        );
        assert_eq!(ind.riemann, [[[[7.0; 2]; 2]; 2]; 2]);
    }
}

#[test]
fn a_malformed_tape_is_an_error_not_zero() {
    let good = closed_form_by_cas();
    let mut derived = good.derived;
    let tape = &mut derived.metric_d2.tape;
    let k = tape
        .instrs
        .iter()
        .position(|i| i.op.is_binary())
        .expect("the metric tape has a binary operation");
    tape.instrs[k].b = None;
    let err = TapeGeometry::<2>::new(
        derived,
        "broken",
        0,
        Fluid::Synthetic,
        None,
        &[vec![1.0, 0.0], vec![0.0, 1.0]],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            TapeGeometryError::Tape {
                stage: "metric_d2",
                source: TapeError::MissingOperand { .. }
            }
        ),
        "{err:?}"
    );
}

#[test]
fn dual_numbers_flow_through_the_interpreter() {
    let tg = closed_form_by_cas();
    let r = [Dual::<2>::variable(0.3, 0), Dual::<2>::variable(-1.2, 1)];
    let mut a = GeometryJet::<Dual<2>, 2>::default();
    let mut b = GeometryJet::<Dual<2>, 2>::default();
    tg.eval(&r, Level::Curvature, &mut a).unwrap();
    ClosedForm.eval(&r, Level::Curvature, &mut b).unwrap();
    for k in 0..2 {
        for i in 0..2 {
            for j in 0..2 {
                let (p, q) = (a.christoffel[k][i][j], b.christoffel[k][i][j]);
                assert!(close(p.re, q.re));
                assert!(close(p.du[0], q.du[0]) && close(p.du[1], q.du[1]));
            }
        }
    }
    let bad = tg.eval(&[f64::NAN, 0.0], Level::Metric, &mut GeometryJet::default());
    assert!(matches!(bad, Err(GeometryError::NonFinite { .. })));
}

/// Behind the command line's trait object the tapes evaluate bit for bit what they do directly,
/// in `f64`, the compiled width, `Dual<N>` and the wide shooting duals (both through one
/// `Dual<N>` interpretation and the chain rule), with a compiled width `J = 1 < N` as the
/// five- and six-link swimmers have.
#[test]
fn behind_the_trait_object_the_tapes_evaluate_what_they_do_directly() {
    use gaitspline_solver::Erased;
    let tg = closed_form_by_cas();
    let view = Interpreted(&tg);
    let erased = Erased::<2, 1>(&view);
    fn same<S: Scalar, A: Geometry<2>, B: Geometry<2>>(a: &A, b: &B, r: [S; 2]) {
        for level in [Level::Metric, Level::Curvature, Level::Effort] {
            let (mut x, mut y) = (GeometryJet::default(), GeometryJet::default());
            a.eval(&r, level, &mut x).unwrap();
            b.eval(&r, level, &mut y).unwrap();
            assert_eq!(format!("{x:?}"), format!("{y:?}"), "{level:?}");
        }
    }
    fn seeded<const K: usize>() -> [Dual<K>; 2] {
        core::array::from_fn(|i| Dual {
            re: 0.3 - 0.5 * i as f64,
            du: core::array::from_fn(|k| (i + 2 * k) as f64 * 0.25 - 0.4),
        })
    }
    same(&tg, &erased, [0.3, -0.2]);
    same(&tg, &erased, seeded::<1>());
    same(&tg, &erased, seeded::<2>());
    same(&tg, &erased, seeded::<6>());
}

#[test]
fn every_level_has_its_own_plan_with_the_contracts_stages() {
    for (i, level) in Level::ALL.into_iter().enumerate() {
        assert_eq!(plan_index(level), i, "{level:?}");
    }
    let mut order = LINK_ORDER.to_vec();
    order.sort_by_key(|&l| plan_index(l));
    assert_eq!(order, Level::ALL, "every level is linked once");
    let g = closed_form_by_cas();
    for level in Level::ALL {
        let stages: Vec<EvalStage> = g.levels[plan_index(level)]
            .steps
            .iter()
            .map(|s| s.stage)
            .collect();
        assert_eq!(stages, level.stages(), "{level:?}");
    }
}

/// A bundled system's emitted `f64` code paired with its tape ([`EmittedF64`], what the command
/// line runs above three joint angles), behind the trait object: `f64` evaluations are the
/// emitted code's own, bit for bit, and agree with the tape's to rounding; every dual
/// evaluation is the tape's, bit for bit.
#[test]
fn the_emitted_f64_and_tape_pair_takes_each_scalar_from_its_own_side() {
    use gaitspline_solver::Erased;
    let spec = crate::systems::bundled_spec("six_link_perfect").expect("bundled spec");
    let derived = crate::systems::derive_spec(&spec).expect("derives");
    let limits = spec.meta().joint_limits_array::<5>();
    let tape = crate::systems::spec_tapes::<5>(&spec, derived, limits).expect("tapes");
    let emitted = gaitspline_generated::SixLinkPerfect;
    let pair = EmittedF64 {
        emitted: &emitted,
        tape: &tape,
    };
    let (erased, interpreted) = (Erased::<5, 2>(&pair), Erased::<5, 2>(&Interpreted(&tape)));
    let r = [0.4, -0.3, 0.2, 0.5, -0.6];
    let flat = |j: &GeometryJet<f64, 5>| -> Vec<f64> {
        let mut v = j.g.as_flattened().to_vec();
        v.extend(j.g_inv.as_flattened());
        v.extend(j.christoffel.as_flattened().as_flattened());
        v.extend(j.riemann.as_flattened().as_flattened().as_flattened());
        v.extend(j.h_inv.as_flattened());
        v.extend(j.nabla_h_inv.as_flattened().as_flattened());
        v
    };
    for level in [
        Level::Metric,
        Level::Christoffel,
        Level::Curvature,
        Level::Effort,
    ] {
        let (mut a, mut b, mut c) = (
            GeometryJet::default(),
            GeometryJet::default(),
            GeometryJet::default(),
        );
        erased.eval(&r, level, &mut a).unwrap();
        emitted.eval(&r, level, &mut b).unwrap();
        tape.eval(&r, level, &mut c).unwrap();
        assert_eq!(
            format!("{a:?}"),
            format!("{b:?}"),
            "{level:?}: not the emitted f64"
        );
        let scale = flat(&c).iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for (x, y) in flat(&a).iter().zip(flat(&c)) {
            assert!((x - y).abs() <= 1e-12 * scale, "{level:?}: {x} vs tape {y}");
        }
        let seeded: [Dual<11>; 5] = core::array::from_fn(|i| Dual {
            re: r[i],
            du: core::array::from_fn(|k| ((i + 3 * k) % 7) as f64 * 0.2 - 0.5),
        });
        let (mut d, mut e) = (GeometryJet::default(), GeometryJet::default());
        erased.eval(&seeded, level, &mut d).unwrap();
        interpreted.eval(&seeded, level, &mut e).unwrap();
        assert_eq!(
            format!("{d:?}"),
            format!("{e:?}"),
            "{level:?}: not the tape's duals"
        );
    }
    assert_eq!(
        erased.connection(&r),
        emitted.connection(&r),
        "connection in f64"
    );
}
