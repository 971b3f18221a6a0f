//! Planar chain kinematics for drawing a swimmer: where each link is, in the world, given the
//! base frame's pose and the shape. Conventions of `docs/physics.md` §1 (link 1 is the
//! tail, αⱼ is the angle of link j+1 relative to link j, counter-clockwise positive).

use gaitspline_solver::se2;
/// Which frame a swimmer's pose (x, y, θ) refers to: the solver's type, shared with the
/// generated registry and the command line's system metadata.
pub use gaitspline_solver::BaseFrame;

/// A planar pose (x, y, θ).
pub type Pose = [f64; 3];

/// The group product on the array form, by the solver's [`gaitspline_solver::se2::compose`].
fn compose(a: Pose, b: Pose) -> Pose {
    se2::compose(a.into(), b.into()).into()
}

/// The group inverse on the array form, by the solver's [`gaitspline_solver::se2::inverse`].
fn inverse(a: Pose) -> Pose {
    se2::inverse(a.into()).into()
}

/// World poses (centre x, centre y, angle) of every link, for link lengths `lengths` (N),
/// joint angles `shape` (N−1; extra or missing angles count as 0), base frame `base` at world
/// pose `pose`.
pub fn link_frames(lengths: &[f64], shape: &[f64], base: BaseFrame, pose: Pose) -> Vec<Pose> {
    let n = lengths.len();
    if n == 0 {
        return Vec::new();
    }
    let alpha = |j: usize| shape.get(j).copied().unwrap_or(0.0);
    // Chain in the tail frame: centres G_i and joints H_j.
    let mut centres = Vec::with_capacity(n);
    let mut joints = Vec::with_capacity(n.saturating_sub(1));
    let mut g: Pose = [0.0, 0.0, 0.0];
    centres.push(g);
    for i in 1..n {
        let h = compose(g, [0.5 * lengths[i - 1], 0.0, 0.0]);
        joints.push(h);
        g = compose(
            compose(h, [0.0, 0.0, alpha(i - 1)]),
            [0.5 * lengths[i], 0.0, 0.0],
        );
        centres.push(g);
    }
    let link = |k: usize| centres[k.clamp(1, n) - 1];
    let b: Pose = match base {
        BaseFrame::Tail => link(1),
        BaseFrame::Head => link(n),
        BaseFrame::Link(k) => link(k),
        BaseFrame::Center if n % 2 == 1 => link(n.div_ceil(2)),
        BaseFrame::Center => {
            let j = n / 2; // joint j (1-based) between links j and j+1
            compose(joints[j - 1], [0.0, 0.0, 0.5 * alpha(j - 1)])
        }
        BaseFrame::ComMean => {
            let total: f64 = lengths.iter().sum();
            let mut m = [0.0; 3];
            for (c, &l) in centres.iter().zip(lengths) {
                for k in 0..3 {
                    m[k] += l * c[k] / total;
                }
            }
            m
        }
    };
    let to_world = compose(pose, inverse(b));
    centres.iter().map(|&c| compose(to_world, c)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_chain_is_centred_on_the_middle_link() {
        let f = link_frames(&[1.0, 1.0, 1.0], &[0.0, 0.0], BaseFrame::Center, [0.0; 3]);
        assert_eq!(f.len(), 3);
        for (i, x) in [-1.0, 0.0, 1.0].iter().enumerate() {
            assert!((f[i][0] - x).abs() < 1e-15 && f[i][1].abs() < 1e-15);
        }
    }

    #[test]
    fn links_stay_connected_and_angles_follow_the_shape() {
        let l = [0.3, 0.5, 0.2, 0.4];
        let r = [0.7, -1.1, 0.4];
        for base in [
            BaseFrame::Center,
            BaseFrame::Tail,
            BaseFrame::Head,
            BaseFrame::Link(2),
            BaseFrame::ComMean,
        ] {
            let pose = [0.3, -0.2, 0.9];
            let f = link_frames(&l, &r, base, pose);
            for i in 0..3 {
                assert!((f[i + 1][2] - f[i][2] - r[i]).abs() < 1e-12);
                // Distal end of link i == proximal end of link i+1.
                let e = |k: usize, s: f64| {
                    [
                        f[k][0] + s * 0.5 * l[k] * f[k][2].cos(),
                        f[k][1] + s * 0.5 * l[k] * f[k][2].sin(),
                    ]
                };
                let (a, b) = (e(i, 1.0), e(i + 1, -1.0));
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12, "{base:?}");
            }
        }
        // Tail frame: link 1 sits exactly at the pose.
        let f = link_frames(&l, &r, BaseFrame::Tail, [0.3, -0.2, 0.9]);
        assert!((f[0][0] - 0.3).abs() < 1e-15 && (f[0][2] - 0.9).abs() < 1e-15);
        // Even N centre frame bisects the middle joint.
        let f = link_frames(&l, &r, BaseFrame::Center, [0.0; 3]);
        assert!((f[1][2] + f[2][2]).abs() < 1e-12);
        assert_eq!(BaseFrame::parse("com-mean", 4), Some(BaseFrame::ComMean));
        assert_eq!(BaseFrame::parse("2", 4), Some(BaseFrame::Link(2)));
        assert_eq!(BaseFrame::parse("0", 4), None);
    }
}
