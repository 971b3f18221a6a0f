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

/// The shape of a transition at `time`, interpolated linearly between its samples (`None`
/// for a time that is not finite or a transition without two samples).
fn shape_at(f: &TransitionFile, time: f64) -> Option<Vec<f64>> {
    let (t, r) = (&f.transition.t, &f.transition.r);
    if t.len() < 2 || r.len() != t.len() || !time.is_finite() {
        return None;
    }
    let k = t.partition_point(|&s| s < time).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    let w = if t1 > t0 {
        ((time - t0) / (t1 - t0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Some(
        r[k - 1]
            .iter()
            .zip(&r[k])
            .map(|(a, b)| a + w * (b - a))
            .collect(),
    )
}

/// Whether a transition's marks are drawn: only a converged one's.
fn drawn(f: &TransitionFile) -> bool {
    f.record.status == "converged"
}

/// The shapes at a converged transition's touch points.
pub fn touch_shapes(f: &TransitionFile) -> Vec<Vec<f64>> {
    if !drawn(f) {
        return Vec::new();
    }
    f.touch_points
        .iter()
        .filter_map(|tp| shape_at(f, tp.time))
        .collect()
}

/// The shape path on each of a converged transition's control arcs: the arc's ends
/// (interpolated) and every sample between them.
pub fn arc_shapes(f: &TransitionFile) -> Vec<Vec<Vec<f64>>> {
    if !drawn(f) {
        return Vec::new();
    }
    f.control_arcs
        .iter()
        .filter_map(|&[entry, exit]| {
            let inner = f
                .transition
                .t
                .iter()
                .zip(&f.transition.r)
                .filter(|(t, _)| **t > entry && **t < exit)
                .map(|(_, r)| r.clone());
            let path: Vec<Vec<f64>> = shape_at(f, entry)
                .into_iter()
                .chain(inner)
                .chain(shape_at(f, exit))
                .collect();
            (path.len() >= 2).then_some(path)
        })
        .collect()
}

/// Intervals sorted by entry, those that overlap merged into one.
pub fn merged_arcs(arcs: impl Iterator<Item = [f64; 2]>) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = arcs.filter(|a| a[0] <= a[1]).collect();
    v.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(v.len());
    for a in v {
        match out.last_mut() {
            Some(last) if a[0] <= last[1] => last[1] = last[1].max(a[1]),
            _ => out.push(a),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::merged_arcs;

    #[test]
    fn overlapping_arcs_merge_and_disjoint_ones_stay() {
        let arcs = [[0.5, 0.7], [0.1, 0.2], [0.15, 0.3], [0.7, 0.8], [0.9, 0.85]];
        assert_eq!(
            merged_arcs(arcs.into_iter()),
            vec![[0.1, 0.3], [0.5, 0.8]],
            "an arc whose exit precedes its entry is dropped"
        );
        assert!(merged_arcs(std::iter::empty()).is_empty());
    }
}
