//! Invariants that an error in the derivation would break: the metric is symmetric positive
//! definite; it does not depend on the base frame while A transforms as A' = Ad_{β⁻¹}A − J_β
//! (β and J_β computed independently, J_β by finite differences); length scaling; mirror
//! symmetry; and no valid spec makes derivation or evaluation panic.

mod physics_support;

use gaitspline_codegen::cas::{Ctx, Tape};
use gaitspline_codegen::physics::{derive, evaluate, lower, PhysicsError};
use gaitspline_codegen::spec::{BaseFrame, Spec};
use physics_support::{
    adjoint, all_frames, base, chain, inv_se2, max_abs, mul3, random_spec, rel_diff, Rng, M3,
};
use proptest::prelude::*;

/// Derive once, evaluate many times.
struct Compiled {
    tape: Tape,
    m: usize,
    out: Vec<f64>,
    scratch: Vec<f64>,
}

impl Compiled {
    fn new(spec: &Spec) -> Self {
        let mut ctx = Ctx::new();
        let phys = derive(&mut ctx, spec).expect("derives");
        let tape = lower(&ctx, &phys).expect("lowers");
        let out = vec![0.0; tape.outputs.len()];
        Compiled {
            tape,
            m: spec.shape_dim(),
            out,
            scratch: Vec::new(),
        }
    }

    fn eval(&mut self, r: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        self.tape.eval(r, &mut self.out, &mut self.scratch);
        let m = self.m;
        let a = self.out[..3 * m].chunks(m).map(<[f64]>::to_vec).collect();
        let g = self.out[3 * m..].chunks(m).map(<[f64]>::to_vec).collect();
        (a, g)
    }
}

/// Cholesky pivots of a symmetric matrix (all positive iff SPD).
fn cholesky_pivots(g: &[Vec<f64>]) -> Vec<f64> {
    let m = g.len();
    let mut l = vec![vec![0.0; m]; m];
    let mut pivots = Vec::with_capacity(m);
    for j in 0..m {
        let d = g[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        pivots.push(d);
        if d <= 0.0 {
            return pivots;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..m {
            l[i][j] = (g[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    pivots
}

fn random_shape(rng: &mut Rng, m: usize) -> Vec<f64> {
    (0..m).map(|_| rng.uniform(-2.5, 2.5)).collect()
}

#[test]
fn metric_is_symmetric_positive_definite_at_random_shapes() {
    let mut rng = Rng::new(1);
    for n in 2..=6 {
        for perfect in [false, true] {
            let spec = random_spec(&mut rng, n, perfect, BaseFrame::Center);
            let mut c = Compiled::new(&spec);
            for _ in 0..64 {
                let r = random_shape(&mut rng, n - 1);
                let (_, g) = c.eval(&r);
                for i in 0..n - 1 {
                    for j in 0..i {
                        assert_eq!(g[i][j], g[j][i], "N={n} r={r:?}: asymmetric {g:?}");
                    }
                }
                let pivots = cholesky_pivots(&g);
                let scale = max_abs(&g);
                assert!(
                    pivots.len() == n - 1 && pivots.iter().all(|&p| p > 1e-9 * scale),
                    "N={n} {} r={r:?}: not SPD, pivots {pivots:?}, metric {g:?}",
                    spec.fluid.model_name()
                );
            }
        }
    }
}

/// β(r) = B_center⁻¹ B_frame(r), from the independent chain construction.
fn beta(spec: &Spec, frame: BaseFrame, r: &[f64]) -> M3 {
    let ch = chain(&spec.body.link_lengths, r);
    let (b_old, _) = base(&ch, BaseFrame::Center, r);
    let (b_new, _) = base(&ch, frame, r);
    mul3(&inv_se2(&b_old), &b_new)
}

/// J_β = (β⁻¹ ∂β/∂r)^∨ by central differences.
fn j_beta(spec: &Spec, frame: BaseFrame, r: &[f64]) -> Vec<Vec<f64>> {
    let m = r.len();
    let h = 1e-6;
    let b_inv = inv_se2(&beta(spec, frame, r));
    let mut j = vec![vec![0.0; m]; 3];
    for k in 0..m {
        let (mut rp, mut rm) = (r.to_vec(), r.to_vec());
        rp[k] += h;
        rm[k] -= h;
        let (bp, bm) = (beta(spec, frame, &rp), beta(spec, frame, &rm));
        let mut d = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                d[a][b] = (bp[a][b] - bm[a][b]) / (2.0 * h);
            }
        }
        let x = mul3(&b_inv, &d);
        // se(2) element [[0, −ω, v_x], [ω, 0, v_y], [0, 0, 0]].
        j[0][k] = x[0][2];
        j[1][k] = x[1][2];
        j[2][k] = x[1][0];
    }
    j
}

#[test]
fn metric_is_frame_independent_and_connection_transforms() {
    let mut rng = Rng::new(2);
    for n in 2..=6 {
        for perfect in [false, true] {
            let spec = random_spec(&mut rng, n, perfect, BaseFrame::Center);
            let mut center = Compiled::new(&spec);
            for frame in all_frames(n) {
                let mut other_spec = spec.clone();
                other_spec.body.base_frame = frame;
                let mut other = Compiled::new(&other_spec);
                for _ in 0..4 {
                    let r = random_shape(&mut rng, n - 1);
                    let (a, g) = center.eval(&r);
                    let (a2, g2) = other.eval(&r);
                    let eg = rel_diff(&g2, &g);
                    assert!(eg < 1e-11, "N={n} frame={frame}: metric differs by {eg:e}");
                    // A' = Ad_{β⁻¹} A − J_β
                    let ad = adjoint(&inv_se2(&beta(&spec, frame, &r)));
                    let jb = j_beta(&spec, frame, &r);
                    let want: Vec<Vec<f64>> = (0..3)
                        .map(|i| {
                            (0..n - 1)
                                .map(|j| (0..3).map(|k| ad[i][k] * a[k][j]).sum::<f64>() - jb[i][j])
                                .collect()
                        })
                        .collect();
                    let ea = rel_diff(&a2, &want);
                    assert!(
                        ea < 1e-7,
                        "N={n} frame={frame} r={r:?}: A' off by {ea:e}\n got {a2:?}\nwant {want:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn length_scaling() {
    let mut rng = Rng::new(3);
    for n in [2, 3, 4, 5, 6] {
        for perfect in [false, true] {
            let spec = random_spec(&mut rng, n, perfect, BaseFrame::ComMean);
            let s = 2.5;
            let mut scaled = spec.clone();
            scaled.body.total_length *= s;
            for l in &mut scaled.body.link_lengths {
                *l *= s;
            }
            let power = if perfect { 4 } else { 3 };
            let r = random_shape(&mut rng, n - 1);
            let (a, g) = evaluate(&spec, &r).expect("evaluates");
            let (a2, g2) = evaluate(&scaled, &r).expect("evaluates");
            let g_want: Vec<Vec<f64>> = g
                .iter()
                .map(|row| row.iter().map(|x| x * s.powi(power)).collect())
                .collect();
            assert!(
                rel_diff(&g2, &g_want) < 1e-12,
                "N={n}: metric does not scale as s^{power}"
            );
            let a_want: Vec<Vec<f64>> = a
                .iter()
                .enumerate()
                .map(|(i, row)| row.iter().map(|x| if i < 2 { x * s } else { *x }).collect())
                .collect();
            assert!(
                rel_diff(&a2, &a_want) < 1e-12,
                "N={n}: A does not scale (s, s, 1)"
            );
        }
    }
}

#[test]
fn mirror_symmetry_of_equal_link_swimmers() {
    // Reflecting the motion about the base x-axis maps r to −r and (ξ_x, ξ_y, ξ_θ) to
    // (ξ_x, −ξ_y, −ξ_θ); with ξ = −A(r)ṙ this makes A_x odd, A_y and A_θ even in r, and the
    // metric even (for any link lengths, in the centre frame, which reflects with the body).
    let mut rng = Rng::new(4);
    for n in 2..=6 {
        for perfect in [false, true] {
            let spec = random_spec(&mut rng, n, perfect, BaseFrame::Center);
            let mut c = Compiled::new(&spec);
            let r = random_shape(&mut rng, n - 1);
            let minus: Vec<f64> = r.iter().map(|x| -x).collect();
            let (a, g) = c.eval(&r);
            let (am, gm) = c.eval(&minus);
            assert!(rel_diff(&gm, &g) < 1e-13);
            let flipped: Vec<Vec<f64>> = am
                .iter()
                .enumerate()
                .map(|(i, row)| row.iter().map(|x| if i == 0 { -x } else { *x }).collect())
                .collect();
            assert!(rel_diff(&flipped, &a) < 1e-13, "N={n}: {a:?} vs {am:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Extreme but valid parameters: derivation and evaluation return a value or a typed error.
    #[test]
    fn valid_specs_never_panic(
        n in 2usize..=6,
        perfect in any::<bool>(),
        frame_pick in 0usize..10,
        exps in prop::collection::vec(-12.0f64..12.0, 6),
        shape in prop::collection::vec(-1e3f64..1e3, 5),
    ) {
        let frames = all_frames(n);
        let frame = frames[frame_pick % frames.len()];
        let mut rng = Rng::new(5);
        let mut spec = random_spec(&mut rng, n, perfect, frame);
        let p = |k: usize| 10f64.powf(exps[k]);
        spec.body.total_length = p(0);
        spec.body.link_weights[0] = p(1);
        let sum: f64 = spec.body.link_weights.iter().sum();
        spec.body.link_lengths =
            spec.body.link_weights.iter().map(|w| spec.body.total_length * w / sum).collect();
        spec.body.aspect_ratio = p(2);
        spec.fluid = if perfect {
            gaitspline_codegen::spec::FluidSpec::Perfect { fluid_density: p(3), body_density: p(4) }
        } else {
            gaitspline_codegen::spec::FluidSpec::Viscous { drag_coefficient: p(3), drag_ratio: p(5) }
        };
        match evaluate(&spec, &shape[..n - 1]) {
            Ok((a, g)) => {
                prop_assert!(a.iter().flatten().chain(g.iter().flatten()).all(|x| x.is_finite()));
            }
            Err(PhysicsError::NonFiniteResult { .. } | PhysicsError::Cas { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}
