//! The one adaptive continuation loop: a solution followed in a parameter `s` from 0 (where it
//! is known) to 1 (the problem asked for).
//!
//! Both of its users are legacy strategies ([`crate::transition::legacy`]): the multistart's
//! continuations (the metric homotopy, the effort spline's cost homotopy, the penalty
//! continuation), and the metric-homotopy seed of a node of the shot landscape. They follow
//! the same rule — a first step of [`FIRST_STEP`], a step that converges grows by
//! [`GROWTH`], one that fails is halved — and differ in one number only, the smallest step
//! before a path is abandoned: [`PATH_MIN_STEP`] for a continuation of the multistart (the
//! last resort of a transition), [`SEED_MIN_STEP`] for a seed (one node among many, which the
//! landscape's march may reach otherwise).

/// The first step in `s`.
pub(crate) const FIRST_STEP: f64 = 0.25;

/// The factor a converged step grows by.
const GROWTH: f64 = 1.5;

/// The smallest step of a continuation of the multistart before it is abandoned.
pub(crate) const PATH_MIN_STEP: f64 = 1e-3;

/// The smallest step of a node's metric-homotopy seed before it is abandoned.
pub(crate) const SEED_MIN_STEP: f64 = 1.0 / 64.0;

/// Follow a path from `s = 0` to `s = 1` with adaptive steps, from a step of `first_step`
/// until the step falls to `min_step` or below. `step(s, last)` solves the problem at `s` from
/// the last solution it found (it keeps that itself; `last` is true at `s = 1`) and returns
/// `Some` when it converged. Returns what `step` returned at `s = 1`, if the path got there.
///
/// # Errors
/// The first error of `step`.
pub(crate) fn follow<T, E>(
    first_step: f64,
    min_step: f64,
    mut step: impl FnMut(f64, bool) -> Result<Option<T>, E>,
) -> Result<Option<T>, E> {
    let (mut s, mut ds) = (0.0_f64, first_step);
    while ds > min_step {
        let s_next = (s + ds).min(1.0);
        let last = s_next >= 1.0;
        match step(s_next, last)? {
            Some(at_end) => {
                s = s_next;
                ds *= GROWTH;
                if last {
                    return Ok(Some(at_end));
                }
            }
            None => ds *= 0.5,
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::{follow, FIRST_STEP, PATH_MIN_STEP, SEED_MIN_STEP};

    #[test]
    fn steps_grow_on_success_and_halve_on_failure() {
        // a problem that only converges in steps of at most 0.1
        let mut at = 0.0_f64;
        let mut tried = Vec::new();
        let end = follow::<f64, ()>(FIRST_STEP, PATH_MIN_STEP, |s, last| {
            tried.push(s);
            if s - at <= 0.1 + 1e-12 {
                at = s;
                Ok(Some(if last { 1.0 } else { s }))
            } else {
                Ok(None)
            }
        });
        assert_eq!(end, Ok(Some(1.0)));
        assert!((at - 1.0).abs() < 1e-15);
        assert!((tried[0] - 0.25).abs() < 1e-15 && (tried[1] - 0.125).abs() < 1e-15);
    }

    #[test]
    fn a_path_that_never_converges_gives_up_at_its_smallest_step() {
        for (min, want) in [(PATH_MIN_STEP, 8), (SEED_MIN_STEP, 4)] {
            let mut n = 0;
            let end = follow::<(), ()>(FIRST_STEP, min, |_, _| {
                n += 1;
                Ok(None)
            });
            assert_eq!((end, n), (Ok(None), want));
        }
    }
}
