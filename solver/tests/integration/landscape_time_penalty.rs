//! The global phase across time penalties, against a brute-force scan that shares no code with
//! the solver.
//!
//! Flat plane: the cubic between two states is the cubic Hermite polynomial, so the value
//! `V(t_f, T) = J_H + c T` is a closed form. The gaits were not used to choose anything in the
//! solver: the unit circle (period 1) and, nearly tangent to it from inside at phase 0, a circle
//! of radius ½ with period ½, so both move at the same speed where they almost touch. The time
//! penalties run from ¼ to 10 times the target gait's mean cost rate. Near the tangency the
//! best transitions last 0.01–0.03 periods and their basins are a sixth to a third of a grid
//! column wide in t_f; elsewhere they are long and wide. The solver must reach the brute force's
//! global optimum at every case, and without its short rows it must not (so the test can fail).

use crate::flat_oracle::{hermite_value, state};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{
    solve_transition, CostKind, RitzOptions, Search, Status, TransitionOptions,
};
use gaitspline_solver::{Erased, Gait};
use std::f64::consts::TAU;

fn gaits() -> (Gait<2>, Gait<2>) {
    let from = Gait {
        name: "unit_circle".into(),
        period: 1.0,
        offset: [0.0, 0.0],
        cos: vec![[1.0, 0.0]],
        sin: vec![[0.0, 1.0]],
    };
    let to = Gait {
        name: "inner_circle".into(),
        period: 0.5,
        offset: [0.505, 0.0],
        cos: vec![[0.5, 0.0]],
        sin: vec![[0.0, 0.5]],
    };
    (from, to)
}

/// The target gait's mean cost rate `⟨|ẍ|²⟩ = ω⁴ r²` (a circle of radius r = ½, ω = 4π).
fn c0() -> f64 {
    (2.0 * TAU).powi(4) * 0.25
}

/// Brute force: 8192 target phases over the target's period × 480 durations (geometric, 0.002
/// to 3), then a shrinking pattern search from each of the ten best nodes.
fn brute_force(t0: f64, c: f64) -> (f64, f64, f64) {
    let (from, to) = gaits();
    let (x0, v0) = state(&from, t0);
    let f = |tf: f64, t: f64| hermite_value((x0, v0), state(&to, tf), t, c);
    let (n_tf, n_t) = (8192, 480);
    let period = to.period;
    let ratio = (3.0_f64 / 0.002).powf(1.0 / (n_t - 1) as f64);
    let mut nodes = Vec::with_capacity(n_tf * n_t);
    for i in 0..n_tf {
        let tf = period * i as f64 / n_tf as f64;
        let mut t = 0.002;
        for _ in 0..n_t {
            nodes.push((f(tf, t), tf, t));
            t *= ratio;
        }
    }
    nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for &(v0, tf0, t0_) in nodes.iter().take(10) {
        let (mut v, mut tf, mut t) = (v0, tf0, t0_);
        let mut h = period / n_tf as f64;
        while h > 1e-13 {
            let mut moved = false;
            for (dtf, dt) in [(h, 0.0), (-h, 0.0), (0.0, h * t), (0.0, -h * t)] {
                let w = f(tf + dtf, t + dt);
                if t + dt > 0.0 && w < v {
                    (v, tf, t) = (w, tf + dtf, t + dt);
                    moved = true;
                }
            }
            if !moved {
                h *= 0.5;
            }
        }
        if v < best.0 {
            best = (v, tf.rem_euclid(period), t);
        }
    }
    best
}

const START_PHASES: [f64; 6] = [0.0, 0.01, 0.02, 0.13, 0.61, 0.89];
const PENALTIES: [f64; 4] = [0.25, 1.0, 4.0, 10.0];

/// `(misses, cases)` of the solver with `search` against the brute force, printing each case.
fn misses(search: &Search) -> (Vec<String>, usize) {
    let (from, to) = gaits();
    let mut out = Vec::new();
    let mut n = 0;
    for factor in PENALTIES {
        let c = factor * c0();
        let opts = TransitionOptions::new(CostKind::Acceleration)
            .with_time_penalty(c)
            .with_samples(5)
            .with_search(search.clone());
        for t0 in START_PHASES {
            n += 1;
            let (v_bf, tf_bf, t_bf) = brute_force(t0, c);
            let tr = solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts)
                .unwrap();
            let excess = (tr.objective - v_bf) / v_bf;
            println!(
                "c = {factor} c0, t0 = {t0}: {:?} t_f {:.5} T {:.5} V {:.9e}; brute force t_f {tf_bf:.5} T {t_bf:.5} V {v_bf:.9e} ({excess:+.2e})",
                tr.status, tr.t_f, tr.duration, tr.objective
            );
            // the brute force is the global minimum of the exact value: nothing converged can
            // be lower than it by more than its own accuracy
            assert!(
                excess.is_nan() || excess >= -1e-8,
                "below the global minimum: {excess:e}"
            );
            if tr.status != Status::Converged || excess.is_nan() || excess > 1e-7 {
                out.push(format!("c = {factor} c0, t0 = {t0}: {excess:+.3e}"));
            }
        }
    }
    (out, n)
}

#[test]
fn the_global_optimum_at_every_time_penalty() {
    let (missed, n) = misses(&Search::default());
    assert_eq!(n, PENALTIES.len() * START_PHASES.len());
    assert!(missed.is_empty(), "missed: {missed:#?}");
}

#[test]
fn the_uniform_grid_alone_misses_short_optima() {
    let (missed, _) = misses(&Search::Ritz(RitzOptions {
        short_rows: false,
        ..RitzOptions::default()
    }));
    assert!(
        !missed.is_empty(),
        "without its short rows the grid reached every optimum: this test cannot fail"
    );
}
