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

    /// `[x, y, θ]`.
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.theta]
    }
}

impl From<[f64; 3]> for Pose {
    fn from([x, y, theta]: [f64; 3]) -> Self {
        Self { x, y, theta }
    }
}

impl From<Pose> for [f64; 3] {
    fn from(p: Pose) -> Self {
        p.to_array()
    }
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

/// The group inverse: `compose(a, inverse(a))` is the identity.
pub fn inverse(a: Pose) -> Pose {
    let (s, c) = a.theta.sin_cos();
    Pose {
        x: -(c * a.x + s * a.y),
        y: s * a.x - c * a.y,
        theta: -a.theta,
    }
}

/// The motion from `a` to `b` seen in `a`'s body frame, `a⁻¹ · b`.
pub fn relative(a: Pose, b: Pose) -> Pose {
    compose(inverse(a), b)
}

/// Integrate ġ = g (−A(r) ṙ)^ along a sampled shape path with the exponential midpoint rule:
/// on each interval `[t_i, t_{i+1}]` the twist is `−A(r_mid) ṙ_mid`. When `rdot` has one rate
/// per sample, `r_mid` and `ṙ_mid` are the midpoint values of the cubic Hermite interpolant of
/// `(r, ṙ)` at both ends (exact for cubic paths, so the interpolation adds only O(h⁴)); else
/// `r_mid = (r_i + r_{i+1})/2` and `ṙ_mid` is the chord `(r_{i+1} − r_i)/(t_{i+1} − t_i)`.
/// Returns the pose at every sample, starting with `start`. Samples beyond the shorter of `r`
/// and `t` are ignored; a zero time step leaves the pose unchanged. Second-order accurate;
/// exact when the twist is constant.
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
            let (r0, r1) = (r[i][j], r[i + 1][j]);
            let chord = if dt != 0.0 { (r1 - r0) / dt } else { 0.0 };
            if use_rates {
                // The cubic Hermite interpolant of (r, ṙ) at both ends, at the midpoint.
                let (v0, v1) = (rdot[i][j], rdot[i + 1][j]);
                mid[j] = 0.5 * (r0 + r1) + 0.125 * dt * (v0 - v1);
                vel[j] = 1.5 * chord - 0.25 * (v0 + v1);
            } else {
                mid[j] = 0.5 * (r0 + r1);
                vel[j] = chord;
            }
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
