//! An independent plain-f64 implementation of the swimmer physics (no CAS), written straight
//! from the conventions of docs/physics.md §1–§4 the way sysplotter does it: the chain is built
//! in the tail frame from homogeneous 3×3 SE(2) matrices, the link-1-fixed Jacobians J̃ᵢ come
//! from adjoints of joint frames, the base frame B and its Jacobian J_B from the table of §1.3,
//! and the reduction is a numeric 3×3 solve. It shares nothing with `codegen::physics` but the spec types.
#![allow(dead_code)]
// Index loops mirror the matrix formulas of docs/physics.md one to one.
#![allow(clippy::needless_range_loop)]

use gaitspline_codegen::spec::{Actuation, BaseFrame, Body, FluidSpec, Spec};

pub type M3 = [[f64; 3]; 3];

/// Homogeneous SE(2) matrix of (x, y, θ).
pub fn se2(x: f64, y: f64, th: f64) -> M3 {
    let (s, c) = th.sin_cos();
    [[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]]
}

pub fn mul3(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// Inverse of a rigid motion.
pub fn inv_se2(g: &M3) -> M3 {
    let (c, s, x, y) = (g[0][0], g[1][0], g[0][2], g[1][2]);
    [
        [c, s, -(c * x + s * y)],
        [-s, c, s * x - c * y],
        [0.0, 0.0, 1.0],
    ]
}

/// Ad_g for g = (R, p): [R, (p_y, −p_x)ᵀ; 0 0 1].
pub fn adjoint(g: &M3) -> M3 {
    [
        [g[0][0], g[0][1], g[1][2]],
        [g[1][0], g[1][1], -g[0][2]],
        [0.0, 0.0, 1.0],
    ]
}

/// Angle of a rigid motion.
pub fn angle(g: &M3) -> f64 {
    g[1][0].atan2(g[0][0])
}

/// `a · b` for a 3×3 `a` and a 3×m `b` (rows).
fn mul_3m(a: &M3, b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let m = b[0].len();
    (0..3)
        .map(|i| {
            (0..m)
                .map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())
                .collect()
        })
        .collect()
}

/// The chain in the tail frame: link centre frames Gᵢ and joint frames Hⱼ.
pub struct Chain {
    pub g: Vec<M3>,
    pub h: Vec<M3>,
    pub theta: Vec<f64>,
    pub lengths: Vec<f64>,
}

pub fn chain(lengths: &[f64], r: &[f64]) -> Chain {
    let n = lengths.len();
    let mut g = vec![se2(0.0, 0.0, 0.0)];
    let mut h = Vec::new();
    let mut theta = vec![0.0];
    for j in 0..n - 1 {
        let hj = mul3(&g[j], &se2(lengths[j] / 2.0, 0.0, 0.0));
        let next = mul3(
            &mul3(&hj, &se2(0.0, 0.0, r[j])),
            &se2(lengths[j + 1] / 2.0, 0.0, 0.0),
        );
        h.push(hj);
        g.push(next);
        theta.push(theta[j] + r[j]);
    }
    Chain {
        g,
        h,
        theta,
        lengths: lengths.to_vec(),
    }
}

/// J̃ᵢ: ṙ ↦ body twist of link i with link 1 fixed; column j is Ad_{Gᵢ⁻¹Hⱼ} e_θ for joints
/// proximal to link i.
pub fn jtilde(ch: &Chain, i: usize) -> Vec<Vec<f64>> {
    let m = ch.h.len();
    let mut out = vec![vec![0.0; m]; 3];
    let gi_inv = inv_se2(&ch.g[i]);
    for j in 0..i.min(m) {
        let q = mul3(&gi_inv, &ch.h[j]);
        let ad = adjoint(&q);
        for row in 0..3 {
            out[row][j] = ad[row][2];
        }
    }
    out
}

/// Base frame B (in the tail frame) and J_B, per docs/physics.md §1.3.
pub fn base(ch: &Chain, frame: BaseFrame, r: &[f64]) -> (M3, Vec<Vec<f64>>) {
    let n = ch.g.len();
    let m = n - 1;
    let link = |k: usize| (ch.g[k], jtilde(ch, k));
    match frame {
        BaseFrame::Tail => (ch.g[0], vec![vec![0.0; m]; 3]),
        BaseFrame::Head => link(n - 1),
        BaseFrame::Link(k) => link(k - 1),
        BaseFrame::Center if n % 2 == 1 => link(n / 2),
        BaseFrame::Center => {
            let j = n / 2 - 1; // 0-based joint index of the middle joint
            let half = se2(0.0, 0.0, r[j] / 2.0);
            let b = mul3(&ch.h[j], &half);
            let ad_rot_inv = adjoint(&inv_se2(&half));
            let ad_t_inv = adjoint(&inv_se2(&se2(ch.lengths[j] / 2.0, 0.0, 0.0)));
            let mut jb = mul_3m(&mul3(&ad_rot_inv, &ad_t_inv), &jtilde(ch, j));
            jb[2][j] += 0.5;
            (b, jb)
        }
        BaseFrame::ComMean => {
            let total: f64 = ch.lengths.iter().sum();
            let (mut px, mut py, mut th) = (0.0, 0.0, 0.0);
            for i in 0..n {
                px += ch.lengths[i] * ch.g[i][0][2] / total;
                py += ch.lengths[i] * ch.g[i][1][2] / total;
                th += ch.lengths[i] * ch.theta[i] / total;
            }
            let b = se2(px, py, th);
            let mut jb = vec![vec![0.0; m]; 3];
            for i in 0..n {
                let jt = jtilde(ch, i);
                let (s, c) = ch.theta[i].sin_cos();
                let w = ch.lengths[i] / total;
                for j in 0..m {
                    // Link velocity in the tail frame, R(θᵢ)·J̃ᵢ[1:2].
                    let vx = c * jt[0][j] - s * jt[1][j];
                    let vy = s * jt[0][j] + c * jt[1][j];
                    let (sb, cb) = th.sin_cos();
                    jb[0][j] += w * (cb * vx + sb * vy);
                    jb[1][j] += w * (-sb * vx + cb * vy);
                    jb[2][j] += w * jt[2][j];
                }
            }
            (b, jb)
        }
    }
}

/// Body-frame diagonal of Kᵢ.
pub fn link_k(fluid: &FluidSpec, aspect: f64, l: f64) -> [f64; 3] {
    use std::f64::consts::PI;
    match *fluid {
        FluidSpec::Viscous {
            drag_coefficient: c,
            drag_ratio: k,
        } => [c * l, c * k * l, c * k * l.powi(3) / 12.0],
        FluidSpec::Perfect {
            fluid_density: rf,
            body_density: rb,
        } => {
            let a = l / 2.0;
            let b = aspect * a;
            let mass = rb * PI * a * b;
            let inertia = mass * (a * a + b * b) / 4.0;
            [
                mass + rf * PI * b * b,
                mass + rf * PI * a * a,
                inertia + rf * PI / 8.0 * (a * a - b * b).powi(2),
            ]
        }
    }
}

/// Solve the 3×3 system `k x = rhs` (columns of rhs) by Gaussian elimination with pivoting.
fn solve3(k: &M3, rhs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let m = rhs[0].len();
    let mut a = *k;
    let mut b: Vec<Vec<f64>> = rhs.to_vec();
    for col in 0..3 {
        let p = (col..3)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .expect("rows");
        a.swap(col, p);
        b.swap(col, p);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            for c in col..3 {
                a[row][c] -= f * a[col][c];
            }
            for c in 0..m {
                b[row][c] -= f * b[col][c];
            }
        }
    }
    let mut x = vec![vec![0.0; m]; 3];
    for row in (0..3).rev() {
        for c in 0..m {
            let s: f64 = (row + 1..3).map(|k| a[row][k] * x[k][c]).sum();
            x[row][c] = (b[row][c] - s) / a[row][row];
        }
    }
    x
}

/// (A, metric) at shape `r`, computed link by link.
pub fn oracle(spec: &Spec, r: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let lengths = &spec.body.link_lengths;
    let n = lengths.len();
    let m = n - 1;
    let ch = chain(lengths, r);
    let (b, jb) = base(&ch, spec.body.base_frame, r);
    let b_inv = inv_se2(&b);
    let dim = 3 + m;
    let mut big = vec![vec![0.0; dim]; dim];
    for i in 0..n {
        let gi = mul3(&b_inv, &ch.g[i]);
        let ad_gi_inv = adjoint(&inv_se2(&gi));
        let jt = jtilde(&ch, i);
        let corr = mul_3m(&ad_gi_inv, &jb);
        // Full Jacobian 𝒥ᵢ = [Ad_{gᵢ⁻¹} | J̃ᵢ − Ad_{gᵢ}⁻¹ J_B].
        let mut full = vec![vec![0.0; dim]; 3];
        for row in 0..3 {
            for c in 0..3 {
                full[row][c] = ad_gi_inv[row][c];
            }
            for j in 0..m {
                full[row][3 + j] = jt[row][j] - corr[row][j];
            }
        }
        let k = link_k(&spec.fluid, spec.body.aspect_ratio, lengths[i]);
        for p in 0..dim {
            for q in 0..dim {
                big[p][q] += (0..3)
                    .map(|row| k[row] * full[row][p] * full[row][q])
                    .sum::<f64>();
            }
        }
    }
    let mut kgg = [[0.0; 3]; 3];
    for p in 0..3 {
        for q in 0..3 {
            kgg[p][q] = big[p][q];
        }
    }
    let kgr: Vec<Vec<f64>> = (0..3).map(|p| big[p][3..].to_vec()).collect();
    let a = solve3(&kgg, &kgr);
    let metric = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| big[3 + i][3 + j] - (0..3).map(|p| kgr[p][i] * a[p][j]).sum::<f64>())
                .collect()
        })
        .collect();
    (a, metric)
}

/// A small deterministic generator (xorshift64*), so that failures reproduce.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A value in [lo, hi] rounded to `digits` decimals (so that the spec's decimal is short).
    pub fn decimal(&mut self, lo: f64, hi: f64, digits: i32) -> f64 {
        let s = 10f64.powi(digits);
        (self.uniform(lo, hi) * s).round() / s
    }
}

/// A random but valid spec with `n` links (link weights, length, aspect ratio and fluid
/// parameters random), written as a struct literal.
pub fn random_spec(rng: &mut Rng, n: usize, perfect: bool, frame: BaseFrame) -> Spec {
    // Mix short decimals (exact rationals) and full-precision values (which may fall back to
    // inexact constants in the CAS) to exercise both paths.
    let full = rng.next_f64() < 0.3;
    let draw = |rng: &mut Rng, lo: f64, hi: f64| {
        if full {
            rng.uniform(lo, hi)
        } else {
            rng.decimal(lo, hi, 2)
        }
    };
    let weights: Vec<f64> = (0..n).map(|_| draw(rng, 0.5, 2.0)).collect();
    let total_length = draw(rng, 0.5, 3.0);
    let aspect_ratio = draw(rng, 0.05, 0.5);
    let fluid = if perfect {
        FluidSpec::Perfect {
            fluid_density: draw(rng, 0.5, 2.0),
            body_density: draw(rng, 0.5, 2.0),
        }
    } else {
        FluidSpec::Viscous {
            drag_coefficient: draw(rng, 0.5, 2.0),
            drag_ratio: draw(rng, 1.2, 3.0),
        }
    };
    let sum: f64 = weights.iter().sum();
    Spec {
        name: format!("random_{n}"),
        description: None,
        body: Body {
            links: n,
            link_lengths: weights.iter().map(|w| total_length * w / sum).collect(),
            link_weights: weights,
            total_length,
            aspect_ratio,
            base_frame: frame,
        },
        fluid,
        actuation: Actuation {
            cometric: (0..n - 1)
                .map(|i| (0..n - 1).map(|j| f64::from(u8::from(i == j))).collect())
                .collect(),
            joint_limits: None,
        },
    }
}

/// Every base frame of an n-link chain: the named ones and every link index.
pub fn all_frames(n: usize) -> Vec<BaseFrame> {
    let mut v = vec![
        BaseFrame::Center,
        BaseFrame::Tail,
        BaseFrame::Head,
        BaseFrame::ComMean,
    ];
    v.extend((1..=n).map(BaseFrame::Link));
    v
}

/// Largest |entry| of a matrix.
pub fn max_abs(a: &[Vec<f64>]) -> f64 {
    a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// max |a − b| / max |b|.
pub fn rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let d = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    d / max_abs(b).max(f64::MIN_POSITIVE)
}
