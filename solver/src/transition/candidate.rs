//! A polishing candidate, the one type every global phase hands to the polish (splines and
//! geodesics, direct and shot landscapes alike), and the partition on which it carries the
//! interior states of a multiple shot.

/// A point of a landscape kept as a polishing candidate.
#[derive(Clone, Debug)]
pub(crate) struct Candidate {
    /// Its shooting unknowns: `(t_f, T, p₀, q₀)` (splines) or `(t_f, v₀)` (geodesics).
    pub(crate) z: Vec<f64>,
    /// Interior states `[x, v, p, q]` at `τ = s / S`, s = 1 … S − 1, flat (`4N` each), for a
    /// multiple shot on `S` segments or on any coarser partition whose segment count divides
    /// `S` (`polish::multiple`); `None` for a single shot (every shot landscape's candidate,
    /// and every geodesic's).
    pub(crate) interior: Option<Vec<f64>>,
}

impl Candidate {
    /// A candidate for a single shot from `z`.
    pub(crate) fn single(z: Vec<f64>) -> Self {
        Self { z, interior: None }
    }
}

/// Longest segment of a multiple shot, in target periods.
const SEGMENT_PERIODS: f64 = 0.15;
/// Most segments of a candidate's first multiple shot.
const MAX_SEGMENTS: usize = 8;
/// Most segments of a refined multiple shot (a first one on more than half as many is
/// refined once, to twice its segments). At 16, the six-link perfect-fluid torque transitions
/// from t₀ = P/6 and P/4 (durations 0.65–0.67 P) found nothing: the multiple shots from their
/// direct solutions stalled on 5 and 10 segments with residuals of order 1. On 20 segments they
/// converge in 4–9 iterations.
const MAX_REFINED: usize = 32;

/// Segments of a candidate's first multiple shot for a duration `t` of a target gait of period
/// `period`: one per [`SEGMENT_PERIODS`] of the duration, at least 2, at most [`MAX_SEGMENTS`].
pub(crate) fn segments_for(t: f64, period: f64) -> usize {
    ((t / (SEGMENT_PERIODS * period)).ceil() as usize).clamp(2, MAX_SEGMENTS)
}

/// The finest partition a multiple shot that starts on `first` segments is refined to: `first`
/// doubled at least once and while that stays within [`MAX_REFINED`]. The candidates carry
/// their interior states on this partition, so every coarser one (a divisor) takes a subset of
/// them.
pub(crate) fn finest_segments(first: usize) -> usize {
    let mut s = first.max(1);
    while 2 * s <= MAX_REFINED {
        s *= 2;
    }
    s
}
