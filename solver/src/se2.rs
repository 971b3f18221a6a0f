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

/// The body twist −A(r) ṙ.
fn twist<G: Geometry<N>, const N: usize>(geom: &G, r: &[f64; N], rdot: &[f64; N]) -> [f64; 3] {
    let a = geom.connection(r);
    let mut xi = [0.0; 3];
    for (x, row) in xi.iter_mut().zip(&a) {
        *x = -row.iter().zip(rdot).map(|(aij, vj)| aij * vj).sum::<f64>();
    }
    xi
}

/// Shape and rate at the fraction `s` of an interval of length `h`, on the cubic Hermite
/// interpolant of `(r0, v0)` and `(r1, v1)`.
fn hermite<const N: usize>(
    s: f64,
    h: f64,
    (r0, v0): (&[f64; N], &[f64; N]),
    (r1, v1): (&[f64; N], &[f64; N]),
) -> ([f64; N], [f64; N]) {
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        3.0 * s2 - 2.0 * s3,
        s3 - s2,
    );
    let (d00, d10, d11) = (
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        3.0 * s2 - 2.0 * s,
    );
    let mut r = [0.0; N];
    let mut v = [0.0; N];
    for j in 0..N {
        r[j] = h00 * r0[j] + h10 * h * v0[j] + h01 * r1[j] + h11 * h * v1[j];
        v[j] = if h != 0.0 {
            d00 * (r0[j] - r1[j]) / h
        } else {
            0.0
        } + d10 * v0[j]
            + d11 * v1[j];
    }
    (r, v)
}

/// Integrate ġ = g (−A(r) ṙ)^ along a sampled shape path: each interval `[t_i, t_{i+1}]`
/// multiplies g by the exponential of a twist Ω.
///
/// - When `rdot` has one rate per sample, the path between two samples is the cubic Hermite
///   interpolant of `(r, ṙ)` at both ends (exact for cubic paths), and Ω is the fourth-order
///   Magnus step with two Gauss points, Ω = h/2 (ξ₁ + ξ₂) + (√3/12) h² [ξ₁, ξ₂], ξ = −A(r) ṙ:
///   fourth-order accurate.
/// - Without rates, the exponential midpoint rule with the mean shape and the chord
///   `(r_{i+1} − r_i)/(t_{i+1} − t_i)`: second-order accurate.
///
/// Returns the pose at every sample, starting with `start`. Samples beyond the shorter of `r`
/// and `t` are ignored; a zero time step leaves the pose unchanged. Both rules are exact when
/// the twist is constant.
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
    // Gauss–Legendre nodes on [0, 1] and the Magnus commutator weight.
    let off = 3.0_f64.sqrt() / 6.0;
    let weight = 3.0_f64.sqrt() / 12.0;
    let mut g = start;
    for i in 0..n - 1 {
        let h = t[i + 1] - t[i];
        let omega = if use_rates {
            let ends = ((&r[i], &rdot[i]), (&r[i + 1], &rdot[i + 1]));
            let (ra, va) = hermite(0.5 - off, h, ends.0, ends.1);
            let (rb, vb) = hermite(0.5 + off, h, ends.0, ends.1);
            let (x1, x2) = (twist(geom, &ra, &va), twist(geom, &rb, &vb));
            // [ξ₁, ξ₂] in se(2): (ω₁ J v₂ − ω₂ J v₁, 0) with J the quarter turn.
            let bracket = [
                -x1[2] * x2[1] + x2[2] * x1[1],
                x1[2] * x2[0] - x2[2] * x1[0],
            ];
            let h2 = h * h * weight;
            [
                0.5 * h * (x1[0] + x2[0]) + h2 * bracket[0],
                0.5 * h * (x1[1] + x2[1]) + h2 * bracket[1],
                0.5 * h * (x1[2] + x2[2]),
            ]
        } else {
            let mut mid = [0.0; N];
            let mut chord = [0.0; N];
            for j in 0..N {
                mid[j] = 0.5 * (r[i][j] + r[i + 1][j]);
                chord[j] = if h != 0.0 {
                    (r[i + 1][j] - r[i][j]) / h
                } else {
                    0.0
                };
            }
            twist(geom, &mid, &chord).map(|x| x * h)
        };
        g = compose(g, exp_twist(omega));
        poses.push(g);
    }
    poses
}
