//! The symbolic derivation agrees with an independent plain-f64 link-by-link implementation
//! (tests/physics_support) for N = 2…6, every base frame, both fluids, random parameters and
//! random shapes.

mod physics_support;

use gaitspline_codegen::cas::Ctx;
use gaitspline_codegen::physics::{derive, evaluate, lower, PhysicsError};
use physics_support::{all_frames, oracle, random_spec, rel_diff, Rng};

#[test]
fn symbolic_matches_f64_oracle_for_every_frame_n2_to_n6() {
    let mut rng = Rng::new(20_261_214);
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    for n in 2..=6 {
        for frame in all_frames(n) {
            for perfect in [false, true] {
                let spec = random_spec(&mut rng, n, perfect, frame);
                let mut ctx = Ctx::new();
                let phys = derive(&mut ctx, &spec).expect("derives");
                assert_eq!((phys.connection.rows, phys.connection.cols), (3, n - 1));
                assert_eq!((phys.metric.rows, phys.metric.cols), (n - 1, n - 1));
                let tape = lower(&ctx, &phys).expect("lowers");
                let mut out = vec![0.0; tape.outputs.len()];
                let mut scratch = Vec::new();
                for _ in 0..4 {
                    let r: Vec<f64> = (0..n - 1).map(|_| rng.uniform(-2.5, 2.5)).collect();
                    tape.eval(&r, &mut out, &mut scratch);
                    let m = n - 1;
                    let a: Vec<Vec<f64>> = out[..3 * m].chunks(m).map(<[f64]>::to_vec).collect();
                    let g: Vec<Vec<f64>> = out[3 * m..].chunks(m).map(<[f64]>::to_vec).collect();
                    let (a_ref, g_ref) = oracle(&spec, &r);
                    let (ea, eg) = (rel_diff(&a, &a_ref), rel_diff(&g, &g_ref));
                    assert!(
                        ea < 1e-10 && eg < 1e-10,
                        "N={n} frame={frame} {} r={r:?}: rel err A {ea:e}, metric {eg:e}\n\
                         A {a:?}\n oracle {a_ref:?}\nG {g:?}\n oracle {g_ref:?}\nspec {spec:?}",
                        spec.fluid.model_name()
                    );
                    worst = worst.max(ea).max(eg);
                    cases += 1;
                }
            }
        }
    }
    println!("{cases} cases, worst relative difference {worst:e}");
    assert_eq!(cases, 4 * 2 * (6 + 7 + 8 + 9 + 10));
}

#[test]
fn evaluate_checks_the_shape() {
    let mut rng = Rng::new(7);
    let spec = random_spec(
        &mut rng,
        4,
        true,
        gaitspline_codegen::spec::BaseFrame::Center,
    );
    let err = evaluate(&spec, &[0.1, 0.2]).expect_err("wrong length");
    assert!(
        err.to_string()
            .contains("has 3 joint angles, but the shape has 2"),
        "{err}"
    );
    let err = evaluate(&spec, &[0.1, f64::NAN, 0.3]).expect_err("NaN");
    assert!(err.to_string().contains("a2"), "{err}");
    let (a, g) = evaluate(&spec, &[0.1, 0.2, 0.3]).expect("evaluates");
    // Hand-built specs that break the loader's invariants give typed errors, not panics.
    for broken in [
        {
            let mut s = spec.clone();
            s.body.base_frame = gaitspline_codegen::spec::BaseFrame::Link(9);
            s
        },
        {
            let mut s = spec.clone();
            s.body.link_weights.pop();
            s
        },
        {
            let mut s = spec.clone();
            s.body.links = 0;
            s
        },
    ] {
        let err = evaluate(&broken, &[0.1, 0.2, 0.3]).expect_err("inconsistent");
        assert!(
            matches!(err, PhysicsError::InconsistentSpec { .. }),
            "{err:?}"
        );
        let err = derive(&mut Ctx::new(), &broken).expect_err("inconsistent");
        assert!(
            matches!(err, PhysicsError::InconsistentSpec { .. }),
            "{err:?}"
        );
    }
    let (a_ref, g_ref) = oracle(&spec, &[0.1, 0.2, 0.3]);
    assert!(rel_diff(&a, &a_ref) < 1e-10 && rel_diff(&g, &g_ref) < 1e-10);
}
