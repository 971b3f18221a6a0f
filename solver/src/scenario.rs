//! The paper's Fig. 3 protocol: one cycle of the current gait from phase 0, on to the start
//! phase t₀, the optimal transition, then one cycle of the target gait from its phase t_f.
//!
//! [`play`] plays an already solved [`Transition`] back between its two gaits; [`run_scenario`]
//! is [`solve_transition`] followed by [`play`]. Both the command line's `transition` and its
//! `demo` take their poses from here, so the two compute the body motion the same way.
//!
//! Every sample carries the exact shape velocity: the gaits' own derivatives on the gait
//! segments, the transition's sampled ṙ (the ODE state) on the transition. The body pose is
//! integrated on SE(2) with the geometry's local connection by [`reconstruct`] (fourth-order
//! Magnus steps on the Hermite interpolant of the samples and those velocities); the
//! accumulated cost by the trapezoid rule on the cost rate of the transition's cost kind.
//!
//! Each segment holds both of its ends, so the two junction times appear twice: once as the
//! last sample of the segment before, once as the first of the segment after (same time and
//! shape; the cost rate may differ there, since the acceleration jumps). A zero time step adds
//! nothing to the pose or the cost.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::se2::{reconstruct, relative, Pose};
use crate::shoot::systems::{cost_rate, SplineKind};
use crate::shoot::EvalError;
use crate::transition::{
    solve_transition, CostKind, Trajectory, Transition, TransitionError, TransitionOptions,
};
use serde::{Deserialize, Serialize};

/// Which part of a scenario a sample belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// The current gait, before the transition.
    Before,
    /// The transition.
    Transition,
    /// The target gait, after the transition.
    After,
}

/// The time series of a played-back scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Playback {
    /// Time from the start of the run.
    pub t: Vec<f64>,
    /// Shape at each time.
    pub r: Vec<Vec<f64>>,
    /// Shape velocity at each time.
    pub rdot: Vec<Vec<f64>>,
    /// Body pose of the base frame (start: the identity).
    pub pose: Vec<Pose>,
    /// Accumulated cost.
    pub cost: Vec<f64>,
    /// Segment of each sample.
    pub segment: Vec<Segment>,
    /// Scenario times at which the transition starts and ends; `None` when only the current
    /// gait was played ([`play_lead`]).
    pub window: Option<[f64; 2]>,
}

impl Playback {
    /// The body's motion over the transition alone, in the body frame at its start; `None`
    /// without a transition segment.
    pub fn transition_displacement(&self) -> Option<Pose> {
        let first = self
            .segment
            .iter()
            .position(|s| *s == Segment::Transition)?;
        let last = self
            .segment
            .iter()
            .rposition(|s| *s == Segment::Transition)?;
        Some(relative(*self.pose.get(first)?, *self.pose.get(last)?))
    }
}

/// The whole gait → transition → gait run: the solved transition and its playback.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// The transition.
    pub transition: Transition,
    /// Its playback between the two gaits.
    pub playback: Playback,
}

/// Why a scenario could not be played back.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Solving the transition failed ([`run_scenario`]).
    #[error(transparent)]
    Transition(#[from] TransitionError),
    /// The geometry could not be evaluated at a sample of a gait.
    #[error("cost rate at scenario time {t} ({segment:?} segment): {source}")]
    Geometry {
        /// The segment.
        segment: Segment,
        /// Scenario time of the sample.
        t: f64,
        /// The geometry's failure.
        source: EvalError,
    },
    /// The transition's samples do not match the gaits' shape dimension.
    #[error("transition sample {index} has {found} shape coordinates, the gaits {expected}")]
    Dimension {
        /// Index of the offending sample.
        index: usize,
        /// Its length.
        found: usize,
        /// The gaits' dimension.
        expected: usize,
    },
    /// The transition has no samples to play.
    #[error("the transition's trajectory has no samples")]
    EmptyTrajectory,
}

/// Samples under construction (fixed-size shapes).
struct Series<const N: usize> {
    t: Vec<f64>,
    r: Vec<[f64; N]>,
    rdot: Vec<[f64; N]>,
    rate: Vec<f64>,
    segment: Vec<Segment>,
}

impl<const N: usize> Series<N> {
    const fn new() -> Self {
        Self {
            t: Vec::new(),
            r: Vec::new(),
            rdot: Vec::new(),
            rate: Vec::new(),
            segment: Vec::new(),
        }
    }

    fn push(&mut self, t: f64, r: [f64; N], rdot: [f64; N], rate: f64, segment: Segment) {
        self.t.push(t);
        self.r.push(r);
        self.rdot.push(rdot);
        self.rate.push(rate);
        self.segment.push(segment);
    }

    /// Append samples of `gait` over gait time `[s0, s0 + span]`, at scenario time `t_off` for
    /// `s0`, with about `per_period` samples per gait period (at least two intervals). When the
    /// series already ends in the same segment at `t_off`, that junction is not repeated.
    #[allow(clippy::too_many_arguments)]
    fn push_gait<G: Geometry<N>>(
        &mut self,
        geom: &G,
        gait: &Gait<N>,
        kind: Option<SplineKind>,
        s0: f64,
        span: f64,
        t_off: f64,
        per_period: usize,
        segment: Segment,
    ) -> Result<(), ScenarioError> {
        if span <= 0.0 {
            return Ok(());
        }
        let m = ((span / gait.period) * per_period as f64).ceil().max(2.0) as usize;
        let continues = self.segment.last() == Some(&segment)
            && self.t.last().is_some_and(|t| (t - t_off).abs() <= 1e-12);
        for i in usize::from(continues)..=m {
            let s = s0 + span * i as f64 / m as f64;
            let t = t_off + (s - s0);
            let (x, xd, xdd) = (gait.eval(s, 0), gait.eval(s, 1), gait.eval(s, 2));
            let rate = cost_rate(geom, kind, &x, &xd, &xdd)
                .map_err(|source| ScenarioError::Geometry { segment, t, source })?;
            self.push(t, x, xd, rate, segment);
        }
        Ok(())
    }

    /// The current gait from phase 0: one whole cycle (so that one period is a sample), then on
    /// to the start phase `t0` (wrapped into one period). Returns the scenario time reached.
    fn push_lead<G: Geometry<N>>(
        &mut self,
        geom: &G,
        from: &Gait<N>,
        t0: f64,
        kind: Option<SplineKind>,
        per_period: usize,
    ) -> Result<f64, ScenarioError> {
        let p = from.period;
        let phase = t0.rem_euclid(p);
        self.push_gait(geom, from, kind, 0.0, p, 0.0, per_period, Segment::Before)?;
        self.push_gait(geom, from, kind, p, phase, p, per_period, Segment::Before)?;
        Ok(p + phase)
    }

    /// Integrate pose and cost.
    fn finish<G: Geometry<N>>(self, geom: &G, window: Option<[f64; 2]>) -> Playback {
        let mut cost = Vec::with_capacity(self.t.len());
        let mut acc = 0.0;
        for i in 0..self.t.len() {
            if i > 0 {
                let dt = self.t[i] - self.t[i - 1];
                if dt > 0.0 {
                    acc += 0.5 * (self.rate[i - 1] + self.rate[i]) * dt;
                }
            }
            cost.push(acc);
        }
        let pose = reconstruct(geom, &self.r, &self.rdot, &self.t, Pose::IDENTITY);
        Playback {
            t: self.t,
            r: self.r.iter().map(|x| x.to_vec()).collect(),
            rdot: self.rdot.iter().map(|x| x.to_vec()).collect(),
            pose,
            cost,
            segment: self.segment,
            window,
        }
    }
}

/// The transition's samples as fixed-size rows: `(t, r, ṙ, cost rate)`.
type Rows<const N: usize> = (Vec<f64>, Vec<[f64; N]>, Vec<[f64; N]>, Vec<f64>);

fn rows<const N: usize>(traj: &Trajectory) -> Result<Rows<N>, ScenarioError> {
    let n = traj
        .t
        .len()
        .min(traj.r.len())
        .min(traj.rdot.len())
        .min(traj.cost_rate.len());
    if n == 0 {
        return Err(ScenarioError::EmptyTrajectory);
    }
    let fixed = |index: usize, v: &[f64]| -> Result<[f64; N], ScenarioError> {
        <[f64; N]>::try_from(v).map_err(|_| ScenarioError::Dimension {
            index,
            found: v.len(),
            expected: N,
        })
    };
    let mut r = Vec::with_capacity(n);
    let mut rdot = Vec::with_capacity(n);
    for k in 0..n {
        r.push(fixed(k, &traj.r[k])?);
        rdot.push(fixed(k, &traj.rdot[k])?);
    }
    Ok((traj.t[..n].to_vec(), r, rdot, traj.cost_rate[..n].to_vec()))
}

/// The body pose along the transition alone, from the identity at its start, one per sample
/// of its trajectory: the same integration as the transition segment of [`play`].
///
/// # Errors
/// [`ScenarioError::EmptyTrajectory`] or [`ScenarioError::Dimension`].
pub fn transition_poses<G: Geometry<N>, const N: usize>(
    geom: &G,
    tr: &Transition,
) -> Result<Vec<Pose>, ScenarioError> {
    let (t, r, rdot, _) = rows::<N>(&tr.trajectory)?;
    Ok(reconstruct(geom, &r, &rdot, &t, Pose::IDENTITY))
}

/// Play the solved transition `tr` (from `from` at its `t0` to `to` at its `t_f`) back in the
/// protocol, with `samples_per_cycle` samples per gait cycle (the transition contributes its own
/// samples). A transition that did not converge is played all the same: its status says so.
///
/// # Errors
/// [`ScenarioError`] when a gait sample's cost rate cannot be evaluated or the transition's
/// samples are empty or of the wrong dimension.
pub fn play<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    to: &Gait<N>,
    tr: &Transition,
    samples_per_cycle: usize,
) -> Result<Playback, ScenarioError> {
    let path = PlayedPath {
        t_f: tr.t_f,
        duration: tr.duration,
        trajectory: &tr.trajectory,
    };
    play_path(geom, from, to, tr, &path, samples_per_cycle)
}

/// Play the constrained optimum of `tr` ([`Transition::constrained`], the best transition
/// inside the joint limits) back in the protocol, as [`play`] plays the unconstrained one.
///
/// # Errors
/// [`ScenarioError::EmptyTrajectory`] when `tr` has no constrained optimum (or one without
/// samples: none converged), else as [`play`].
pub fn play_constrained<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    to: &Gait<N>,
    tr: &Transition,
    samples_per_cycle: usize,
) -> Result<Playback, ScenarioError> {
    let c = tr
        .constrained
        .as_ref()
        .ok_or(ScenarioError::EmptyTrajectory)?;
    let path = PlayedPath {
        t_f: c.t_f,
        duration: c.duration,
        trajectory: &c.trajectory,
    };
    play_path(geom, from, to, tr, &path, samples_per_cycle)
}

/// What [`play_path`] plays between the gaits: where it arrives, after how long, along what.
struct PlayedPath<'a> {
    t_f: f64,
    duration: f64,
    trajectory: &'a Trajectory,
}

/// The protocol around `path`, leaving `from` at `tr.t0` with `tr`'s cost.
fn play_path<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    to: &Gait<N>,
    tr: &Transition,
    path: &PlayedPath<'_>,
    samples_per_cycle: usize,
) -> Result<Playback, ScenarioError> {
    let n = samples_per_cycle.max(2);
    let kind = tr.cost_kind.spline();
    let (t, r, rdot, rate) = rows::<N>(path.trajectory)?;
    let mut s = Series::new();
    let start = s.push_lead(geom, from, tr.t0, kind, n)?;
    for k in 0..t.len() {
        s.push(start + t[k], r[k], rdot[k], rate[k], Segment::Transition);
    }
    let end = start + path.duration;
    s.push_gait(geom, to, kind, path.t_f, to.period, end, n, Segment::After)?;
    Ok(s.finish(geom, Some([start, end])))
}

/// The current gait alone, from phase 0 through one cycle and on to `t0`: what [`play`] shows
/// before the transition, for a transition that failed.
///
/// # Errors
/// [`ScenarioError::Geometry`] when a sample's cost rate cannot be evaluated.
pub fn play_lead<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    cost: CostKind,
    samples_per_cycle: usize,
) -> Result<Playback, ScenarioError> {
    let mut s = Series::new();
    s.push_lead(geom, from, t0, cost.spline(), samples_per_cycle.max(2))?;
    Ok(s.finish(geom, None))
}

/// Solve the transition ([`solve_transition`]) and [`play`] it with `samples_per_cycle`
/// samples per gait cycle (the transition uses `opts.samples`).
///
/// # Errors
/// [`ScenarioError::Transition`] from the solve, or a playback failure of [`play`].
pub fn run_scenario<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
    samples_per_cycle: usize,
) -> Result<Scenario, ScenarioError>
where
    crate::transition::FullWidths: crate::transition::ShootingWidths<N>,
{
    let transition = solve_transition(geom, from, t0, to, opts)?;
    let playback = play(geom, from, to, &transition, samples_per_cycle)?;
    Ok(Scenario {
        transition,
        playback,
    })
}
