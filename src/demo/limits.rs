//! The joint limits a demo's figures draw and the touch points of its constrained transitions,
//! from the transition files (so `--replot` draws what was solved).

use crate::demo::sweep::TransitionFile;
use crate::systems::SystemMeta;

/// The joint limits the transitions were solved with (`--joint-limits`, recorded in their
/// files), else the system's own.
pub fn limits_in_force(meta: &SystemMeta, files: &[TransitionFile]) -> Option<Vec<[f64; 2]>> {
    files
        .iter()
        .find_map(|f| f.joint_limits.clone())
        .or_else(|| meta.joint_limits.clone())
}

/// The shapes at a transition's touch points, interpolated linearly between its samples.
pub fn touch_shapes(f: &TransitionFile) -> Vec<Vec<f64>> {
    let (t, r) = (&f.transition.t, &f.transition.r);
    if t.len() < 2 || r.len() != t.len() {
        return Vec::new();
    }
    f.touch_points
        .iter()
        .filter_map(|tp| {
            let k = t.partition_point(|&s| s < tp.time).clamp(1, t.len() - 1);
            let (t0, t1) = (t[k - 1], t[k]);
            let w = if t1 > t0 {
                ((tp.time - t0) / (t1 - t0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            tp.time.is_finite().then(|| {
                r[k - 1]
                    .iter()
                    .zip(&r[k])
                    .map(|(a, b)| a + w * (b - a))
                    .collect()
            })
        })
        .collect()
}
