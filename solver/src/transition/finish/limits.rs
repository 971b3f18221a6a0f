//! The limits a trajectory is checked against: the system's joint limits, and the torque and
//! acceleration limits of the options. A NaN sample is not known to be within a limit: it
//! counts as outside.

use crate::geometry::Geometry;
use crate::shoot::newton::max_abs;
use crate::transition::options::TransitionOptions;
use crate::transition::report::Trajectory;

/// The joint limits in force: the options' override, else the system's own. An override of
/// the wrong length is rejected before any solve (`joint_limits_checked`).
pub(crate) fn joint_limits<G: Geometry<N>, const N: usize>(
    geom: &G,
    opts: &TransitionOptions,
) -> Option<[[f64; 2]; N]> {
    match &opts.joint_limits {
        Some(v) if v.len() == N => Some(core::array::from_fn(|j| v[j])),
        Some(_) => None,
        None => geom.info().joint_limits,
    }
}

/// (joint limits left, torque limit exceeded, acceleration limit exceeded): the joints on
/// `shapes`, the torque and acceleration on `traj` — both the dense check points of the
/// integration (`sample::collect_dense`), not the reported samples.
pub(crate) fn limit_flags<G: Geometry<N>, const N: usize>(
    geom: &G,
    shapes: impl IntoIterator<Item = [f64; N]>,
    traj: &Trajectory,
    opts: &TransitionOptions,
) -> (bool, bool, bool) {
    let joints = leaves_limits(geom, opts, shapes);
    // a NaN sample is not known to be within a limit: it counts as exceeding it
    let maxabs = |rows: &Vec<Vec<f64>>| max_abs(rows.iter().flatten().copied());
    let torque = opts
        .torque_limit
        .is_some_and(|l| above(maxabs(&traj.torque), l));
    let acc = opts
        .acceleration_limit
        .is_some_and(|l| above(maxabs(&traj.acceleration), l));
    (joints, torque, acc)
}

/// Whether `x` exceeds `limit`; a NaN does (it is not known to be within).
fn above(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}

/// Whether `x` is outside `[lo, hi]`; a NaN is (it is not known to be inside).
fn outside(x: f64, [lo, hi]: [f64; 2]) -> bool {
    !(lo <= x && x <= hi)
}

/// Whether sampled shapes leave the joint limits in force ([`joint_limits`]).
pub(crate) fn leaves_limits<G: Geometry<N>, const N: usize>(
    geom: &G,
    opts: &TransitionOptions,
    shapes: impl IntoIterator<Item = [f64; N]>,
) -> bool {
    let Some(lim) = joint_limits(geom, opts) else {
        return false;
    };
    shapes
        .into_iter()
        .any(|r| r.iter().zip(&lim).any(|(x, b)| outside(*x, *b)))
}

#[cfg(test)]
mod tests {
    use super::limit_flags;
    use crate::testgeom::FlatCartesian;
    use crate::transition::options::{CostKind, TransitionOptions};
    use crate::transition::report::Trajectory;

    #[test]
    fn a_nan_sample_exceeds_every_limit() {
        let opts = TransitionOptions::new(CostKind::Torque)
            .with_torque_limit(1.0)
            .with_acceleration_limit(1.0);
        let traj = |x: f64| Trajectory {
            r: vec![vec![0.0, 0.0], vec![x, 0.0]],
            torque: vec![vec![0.5, 0.0], vec![x, 0.0]],
            acceleration: vec![vec![0.5, 0.0], vec![x, 0.0]],
            ..Trajectory::default()
        };
        assert_eq!(
            limit_flags(&FlatCartesian::<2>, [[0.5, 0.0]], &traj(0.5), &opts),
            (false, false, false)
        );
        let (joints, torque, acc) =
            limit_flags(&FlatCartesian::<2>, [[0.5, 0.0]], &traj(f64::NAN), &opts);
        assert!(!joints, "FlatCartesian has no joint limits");
        assert!(
            torque && acc,
            "a NaN torque or acceleration is not within a limit"
        );
    }
}
