//! The plane a shape panel shows when the swimmer has more than two joints: the two principal
//! directions of the gaits' sampled shapes, through their mean.
//!
//! A shape r ∈ ℝⁿ is drawn at c = Pᵀ(r − r̄), where r̄ is the mean of the samples and the columns
//! of P (n × 2, orthonormal) are the two eigenvectors of their covariance with the largest
//! eigenvalues. The metric drawn at c is the metric restricted to the plane, Pᵀ g(r̄ + P c) P:
//! its ellipses are the in-plane shape velocities of unit cost rate.

/// A two-dimensional view of an n-dimensional shape space (n ≥ 2).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeProjection {
    /// The plane's origin r̄ (the mean of the samples), n entries.
    pub mean: Vec<f64>,
    /// The plane's two orthonormal directions, n entries each: the covariance's eigenvectors of
    /// the largest and the second-largest eigenvalue, each signed so that its entry of largest
    /// magnitude is positive.
    pub directions: [Vec<f64>; 2],
    /// The share of the samples' total variance along each direction, in [0, 1].
    pub explained: [f64; 2],
}

impl ShapeProjection {
    /// The principal plane of `samples` (each of one length n ≥ 2); `None` for fewer than two
    /// samples, unequal or too short samples, or non-finite values.
    pub fn principal(samples: &[Vec<f64>]) -> Option<Self> {
        let n = samples.first()?.len();
        if n < 2 || samples.len() < 2 || samples.iter().any(|s| s.len() != n) {
            return None;
        }
        if samples.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let m = samples.len() as f64;
        let mut mean = vec![0.0; n];
        for s in samples {
            for (a, b) in mean.iter_mut().zip(s) {
                *a += b / m;
            }
        }
        let mut cov = vec![vec![0.0; n]; n];
        for s in samples {
            for i in 0..n {
                for j in 0..n {
                    cov[i][j] += (s[i] - mean[i]) * (s[j] - mean[j]) / m;
                }
            }
        }
        let (values, vectors) = sym_eigen(cov);
        let total: f64 = values.iter().map(|v| v.max(0.0)).sum();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
        let direction = |k: usize| {
            let mut v: Vec<f64> = (0..n).map(|i| vectors[i][order[k]]).collect();
            let big = v
                .iter()
                .copied()
                .reduce(|a, b| if b.abs() > a.abs() { b } else { a })
                .unwrap_or(1.0);
            if big < 0.0 {
                v.iter_mut().for_each(|x| *x = -*x);
            }
            v
        };
        let share = |k: usize| {
            if total > 0.0 {
                values[order[k]].max(0.0) / total
            } else {
                0.0
            }
        };
        Some(Self {
            mean,
            directions: [direction(0), direction(1)],
            explained: [share(0), share(1)],
        })
    }

    /// The shape dimension n.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Plane coordinates c = Pᵀ(r − r̄) of a shape (missing entries count as r̄'s).
    pub fn project(&self, r: &[f64]) -> [f64; 2] {
        let mut c = [0.0; 2];
        for (ck, d) in c.iter_mut().zip(&self.directions) {
            *ck = d
                .iter()
                .zip(&self.mean)
                .zip(r)
                .map(|((p, m), x)| p * (x - m))
                .sum();
        }
        c
    }

    /// The shape r̄ + P c of plane coordinates c.
    pub fn lift(&self, c: [f64; 2]) -> Vec<f64> {
        (0..self.dim())
            .map(|i| self.mean[i] + self.directions[0][i] * c[0] + self.directions[1][i] * c[1])
            .collect()
    }

    /// The metric restricted to the plane, Pᵀ g P, of a metric `g` given as `g(i, j)`.
    pub fn restrict(&self, g: impl Fn(usize, usize) -> f64) -> [[f64; 2]; 2] {
        let n = self.dim();
        let mut out = [[0.0; 2]; 2];
        for (a, row) in out.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                let (p, q) = (&self.directions[a], &self.directions[b]);
                *v = (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| p[i] * g(i, j) * q[j])
                    .sum();
            }
        }
        out
    }

    /// The part of the plane inside the joint-limit box `limits[i][0] ≤ rᵢ ≤ limits[i][1]`
    /// (joints without an entry are unlimited), as a convex polygon in plane coordinates
    /// clipped to the square window (w_lo, w_hi)²; empty when they do not meet.
    pub fn limit_slice(&self, limits: &[[f64; 2]], (w_lo, w_hi): (f64, f64)) -> Vec<[f64; 2]> {
        let mut poly = vec![[w_lo, w_lo], [w_hi, w_lo], [w_hi, w_hi], [w_lo, w_hi]];
        for (i, &[lo, hi]) in limits.iter().enumerate().take(self.dim()) {
            let p = [self.directions[0][i], self.directions[1][i]];
            // rᵢ = r̄ᵢ + p·c: keep p·c ≤ hi − r̄ᵢ and −p·c ≤ r̄ᵢ − lo.
            poly = clip(&poly, p, hi - self.mean[i]);
            poly = clip(&poly, [-p[0], -p[1]], self.mean[i] - lo);
            if poly.is_empty() {
                break;
            }
        }
        poly
    }
}

/// Sutherland–Hodgman: the part of a convex polygon with a·c ≤ b.
fn clip(poly: &[[f64; 2]], a: [f64; 2], b: f64) -> Vec<[f64; 2]> {
    let side = |c: &[f64; 2]| a[0] * c[0] + a[1] * c[1] - b;
    let mut out = Vec::with_capacity(poly.len() + 1);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sp, sq) = (side(&p), side(&q));
        if sp <= 0.0 {
            out.push(p);
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let f = sp / (sp - sq);
            out.push([p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]);
        }
    }
    out
}

/// Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations: (eigenvalues,
/// eigenvectors as the columns of the second matrix), unordered.
fn sym_eigen(mut a: Vec<Vec<f64>>) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let mut v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let scale: f64 = (0..n).map(|i| a[i][i] * a[i][i]).sum::<f64>() + off;
        if off <= 1e-30 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (x, y) = (row[p], row[q]);
                    row[p] = c * x - s * y;
                    row[q] = s * x + c * y;
                }
                let (upper, lower) = a.split_at_mut(q);
                for (x, y) in upper[p].iter_mut().zip(lower[0].iter_mut()) {
                    let (u, w) = (*x, *y);
                    *x = c * u - s * w;
                    *y = s * u + c * w;
                }
                for row in v.iter_mut() {
                    let (x, y) = (row[p], row[q]);
                    row[p] = c * x - s * y;
                    row[q] = s * x + c * y;
                }
            }
        }
    }
    ((0..n).map(|i| a[i][i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of an ellipse in the plane spanned by `u` and `w` through `c`, with semi-axes 2
    /// (along u) and 1 (along w), in ℝ⁴.
    fn ellipse(c: [f64; 4], u: [f64; 4], w: [f64; 4]) -> Vec<Vec<f64>> {
        (0..200)
            .map(|k| {
                let s = std::f64::consts::TAU * k as f64 / 200.0;
                (0..4)
                    .map(|i| c[i] + 2.0 * s.cos() * u[i] + s.sin() * w[i])
                    .collect()
            })
            .collect()
    }

    #[test]
    fn principal_plane_of_a_planar_ellipse() {
        let h = 0.5;
        let u = [h, h, h, h];
        let w = [h, -h, h, -h];
        let p = ShapeProjection::principal(&ellipse([0.1, 0.2, 0.3, 0.4], u, w)).unwrap();
        for (i, m) in [0.1, 0.2, 0.3, 0.4].iter().enumerate() {
            assert!((p.mean[i] - m).abs() < 1e-12);
        }
        for i in 0..4 {
            assert!(
                (p.directions[0][i] - u[i]).abs() < 1e-9,
                "{:?}",
                p.directions
            );
            assert!((p.directions[1][i].abs() - w[i].abs()).abs() < 1e-9);
        }
        // variances 2 and 0.5 of 2.5: 80 % and 20 %
        assert!((p.explained[0] - 0.8).abs() < 1e-9 && (p.explained[1] - 0.2).abs() < 1e-9);
        // project ∘ lift is the identity on the plane
        let c = [0.7, -0.3];
        let back = p.project(&p.lift(c));
        assert!((back[0] - c[0]).abs() < 1e-12 && (back[1] - c[1]).abs() < 1e-12);
        // the restriction of the identity is the identity (orthonormal directions)
        let g = p.restrict(|i, j| f64::from(u8::from(i == j)));
        assert!((g[0][0] - 1.0).abs() < 1e-12 && (g[1][1] - 1.0).abs() < 1e-12);
        assert!(g[0][1].abs() < 1e-12 && g[1][0].abs() < 1e-12);
    }

    #[test]
    fn jacobi_diagonalizes() {
        let a = vec![
            vec![4.0, 1.0, 0.5],
            vec![1.0, 3.0, -0.25],
            vec![0.5, -0.25, 1.0],
        ];
        let (l, v) = sym_eigen(a.clone());
        for k in 0..3 {
            for i in 0..3 {
                let av: f64 = (0..3).map(|j| a[i][j] * v[j][k]).sum();
                assert!((av - l[k] * v[i][k]).abs() < 1e-12);
            }
        }
        let trace: f64 = l.iter().sum();
        assert!((trace - 8.0).abs() < 1e-12);
    }

    #[test]
    fn limit_slice_is_the_box_section() {
        // The plane r₃ = r₄ = 0 of ℝ⁴ through the origin: the slice is the box's own square,
        // clipped to the window.
        let p = ShapeProjection {
            mean: vec![0.0; 4],
            directions: [vec![1.0, 0.0, 0.0, 0.0], vec![0.0, 1.0, 0.0, 0.0]],
            explained: [0.5, 0.5],
        };
        let s = p.limit_slice(&[[-1.0, 1.0]; 4], (-3.0, 3.0));
        assert_eq!(s.len(), 4, "{s:?}");
        assert!(s.iter().all(|c| c[0].abs() == 1.0 && c[1].abs() == 1.0));
        let s = p.limit_slice(&[[-1.0, 1.0]; 4], (0.0, 3.0));
        assert!(s.iter().all(|c| (0.0..=1.0).contains(&c[0])), "{s:?}");
        // a plane that misses the box
        let far = ShapeProjection {
            mean: vec![0.0, 0.0, 5.0, 0.0],
            ..p
        };
        assert!(far.limit_slice(&[[-1.0, 1.0]; 4], (-3.0, 3.0)).is_empty());
        assert!(ShapeProjection::principal(&[vec![1.0, 2.0]]).is_none());
        assert!(ShapeProjection::principal(&[vec![1.0], vec![2.0]]).is_none());
    }
}
