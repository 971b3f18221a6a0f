//! The paper's Fig. 3 protocol: one cycle of the current gait from phase 0, on to the start
//! phase t₀, the optimal transition, then one cycle of the target gait from its phase t_f.
//!
//! Returns the time series of shape, shape velocity, the body pose (integrated on SE(2) with the
//! geometry's local connection, [`crate::se2::reconstruct`]) and the accumulated cost, plus the
//! times at which the transition starts and ends.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::se2::{reconstruct, Pose};
use crate::shoot::systems::cost_rate;
use crate::transition::{
    solve_transition, CostKind, Transition, TransitionError, TransitionOptions,
};
use serde::Serialize;

/// The whole gait → transition → gait run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// The transition.
    pub transition: Transition,
    /// Time from the start of the run.
    pub t: Vec<f64>,
    /// Shape at each time.
    pub r: Vec<Vec<f64>>,
    /// Shape velocity at each time.
    pub rdot: Vec<Vec<f64>>,
    /// Body pose (start: the identity).
    pub pose: Vec<Pose>,
    /// Accumulated cost (trapezoid rule on the cost rate of the transition's cost kind).
    pub cost: Vec<f64>,
    /// Segment of each sample: 0 current gait, 1 transition, 2 target gait.
    pub segment: Vec<u8>,
    /// When the transition starts.
    pub transition_start: f64,
    /// When it ends.
    pub transition_end: f64,
}

/// Run the protocol with `samples_per_cycle` samples per gait cycle (the transition uses
/// `opts.samples`). A transition that did not converge is still played back (its status says
/// so).
///
/// # Errors
/// [`TransitionError`] from [`solve_transition`], or a geometry failure along the gaits.
pub fn run_scenario<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
    samples_per_cycle: usize,
) -> Result<Scenario, TransitionError> {
    let tr = solve_transition(geom, from, t0, to, opts)?;
    let n = samples_per_cycle.max(2);
    let phase0 = t0.rem_euclid(from.period);
    let lead = from.period + phase0;
    let mut out = Scenario {
        transition: tr,
        t: Vec::new(),
        r: Vec::new(),
        rdot: Vec::new(),
        pose: Vec::new(),
        cost: Vec::new(),
        segment: Vec::new(),
        transition_start: lead,
        transition_end: 0.0,
    };
    // Cost rate at each sample as the right end of the interval before it (`rates`) and as the
    // left end of the interval after it (`rates_out`): they differ at the junctions, where the
    // acceleration jumps.
    let mut rates = Vec::new();
    let mut rates_out = Vec::new();
    let cost = opts.cost;
    let rate = |g: &Gait<N>, s: f64| -> Result<f64, TransitionError> {
        cost_rate(
            geom,
            spline_of(cost),
            &g.eval(s, 0),
            &g.eval(s, 1),
            &g.eval(s, 2),
        )
        .map_err(|e| TransitionError::Geometry(e.to_string()))
    };
    // 1. The current gait from phase 0 to one cycle plus t0.
    let m = ((lead / from.period) * n as f64).ceil().max(2.0) as usize;
    for i in 0..=m {
        let s = lead * i as f64 / m as f64;
        out.t.push(s);
        out.r.push(from.eval(s, 0).to_vec());
        out.rdot.push(from.eval(s, 1).to_vec());
        out.segment.push(0);
        rates.push(rate(from, s)?);
    }
    rates_out.clone_from(&rates);
    if let (Some(last), Some(first)) = (
        rates_out.last_mut(),
        out.transition.trajectory.cost_rate.first(),
    ) {
        *last = *first;
    }
    // 2. The transition (skip its first sample, which repeats the junction).
    let traj = &out.transition.trajectory;
    for i in 1..traj.t.len() {
        out.t.push(lead + traj.t[i]);
        out.r.push(traj.r[i].clone());
        out.rdot.push(traj.rdot[i].clone());
        out.segment.push(1);
        rates.push(traj.cost_rate[i]);
        rates_out.push(traj.cost_rate[i]);
    }
    let end = lead + out.transition.duration;
    out.transition_end = end;
    // 3. One cycle of the target gait from t_f.
    let tf = out.transition.t_f;
    if let Some(last) = rates_out.last_mut() {
        *last = rate(to, tf)?;
    }
    for i in 1..=n {
        let s = to.period * i as f64 / n as f64;
        out.t.push(end + s);
        out.r.push(to.eval(tf + s, 0).to_vec());
        out.rdot.push(to.eval(tf + s, 1).to_vec());
        out.segment.push(2);
        let r = rate(to, tf + s)?;
        rates.push(r);
        rates_out.push(r);
    }
    // Accumulated cost.
    let mut acc = 0.0;
    out.cost.push(0.0);
    for i in 1..out.t.len() {
        acc += 0.5 * (rates[i] + rates_out[i - 1]) * (out.t[i] - out.t[i - 1]);
        out.cost.push(acc);
    }
    // Body motion.
    let to_arr =
        |v: &Vec<f64>| -> [f64; N] { core::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0)) };
    let r: Vec<[f64; N]> = out.r.iter().map(to_arr).collect();
    let rdot: Vec<[f64; N]> = out.rdot.iter().map(to_arr).collect();
    out.pose = reconstruct(
        geom,
        &r,
        &rdot,
        &out.t,
        Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        },
    );
    Ok(out)
}

fn spline_of(cost: CostKind) -> Option<crate::shoot::systems::SplineKind> {
    use crate::shoot::systems::SplineKind;
    match cost {
        CostKind::Path => None,
        CostKind::Acceleration => Some(SplineKind::Cubic),
        CostKind::Torque => Some(SplineKind::Effort),
    }
}
