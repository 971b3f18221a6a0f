//! Body motion on SE(2): poses, the exponential of a body twist, and reconstruction of the
//! body's motion from a shape path through the local connection, ġ = g (−A(r) ṙ)^.

use crate::geometry::Geometry;

/// A planar pose: position and heading (`theta` is not wrapped, so accumulated turning shows).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pose {
    /// x position.
    pub x: f64,
    /// y position.
    pub y: f64,
    /// Heading (radians, unwrapped).
    pub theta: f64,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };
}

/// `sin(w)/w` and `(1 − cos w)/w`, with series near 0.
fn sinc_terms(w: f64) -> (f64, f64) {
    if w.abs() < 1e-4 {
        let w2 = w * w;
        (1.0 - w2 / 6.0 + w2 * w2 / 120.0, w / 2.0 - w * w2 / 24.0)
    } else {
        (w.sin() / w, (1.0 - w.cos()) / w)
    }
}

/// The exact SE(2) exponential of a body twist `xi = [vx, vy, ω]` (applied for unit time).
pub fn exp_twist(xi: [f64; 3]) -> Pose {
    let [vx, vy, w] = xi;
    let (a, b) = sinc_terms(w);
    Pose {
        x: a * vx - b * vy,
        y: b * vx + a * vy,
        theta: w,
    }
}

/// The group product `a · b` (b expressed in a's body frame).
pub fn compose(a: Pose, b: Pose) -> Pose {
    let (s, c) = a.theta.sin_cos();
    Pose {
        x: a.x + c * b.x - s * b.y,
        y: a.y + s * b.x + c * b.y,
        theta: a.theta + b.theta,
    }
}

/// Integrate ġ = g (−A(r) ṙ)^ along a sampled shape path with the exponential midpoint rule:
/// on each interval `[t_i, t_{i+1}]` the twist is `−A(r_mid) ṙ_mid` with
/// `r_mid = (r_i + r_{i+1})/2` and `ṙ_mid = (ṙ_i + ṙ_{i+1})/2` when `rdot` has one rate per
/// sample, else the finite difference `(r_{i+1} − r_i)/(t_{i+1} − t_i)`. Returns the pose at
/// every sample, starting with `start`. Samples beyond the shorter of `r` and `t` are ignored.
/// Second-order accurate; exact when the twist is constant.
pub fn reconstruct<G: Geometry<N>, const N: usize>(
    geom: &G,
    r: &[[f64; N]],
    rdot: &[[f64; N]],
    t: &[f64],
    start: Pose,
) -> Vec<Pose> {
    let n = r.len().min(t.len());
    let mut poses = Vec::with_capacity(n);
    if n == 0 {
        return poses;
    }
    poses.push(start);
    let use_rates = rdot.len() >= n;
    let mut g = start;
    for i in 0..n - 1 {
        let dt = t[i + 1] - t[i];
        let mut mid = [0.0; N];
        let mut vel = [0.0; N];
        for j in 0..N {
            mid[j] = 0.5 * (r[i][j] + r[i + 1][j]);
            vel[j] = if use_rates {
                0.5 * (rdot[i][j] + rdot[i + 1][j])
            } else if dt != 0.0 {
                (r[i + 1][j] - r[i][j]) / dt
            } else {
                0.0
            };
        }
        let a = geom.connection(&mid);
        let mut xi = [0.0; 3];
        for (x, row) in xi.iter_mut().zip(&a) {
            let s: f64 = row.iter().zip(&vel).map(|(aij, vj)| aij * vj).sum();
            *x = -s * dt;
        }
        g = compose(g, exp_twist(xi));
        poses.push(g);
    }
    poses
}
