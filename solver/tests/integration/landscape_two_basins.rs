//! The global phase on a problem built to have two separated basins of different depth.
//!
//! Flat plane, target gait an ellipse (semi-axes 1 and 0.46, period 1) whose slow points are the
//! two ends of its major axis; the current gait a small circle off-centre, so the start can reach
//! the target "either way round" and one way is cheaper. In flat space the Riemannian cubic
//! between two states is the cubic Hermite polynomial, so `V(t_f, T) = J_H + c T` and the
//! geodesic length `|φ_d(t_f) − x₀|` are closed forms: the brute-force scan below shares no code
//! with the solver. It checks, from every start phase, that the solver's optimum is the global
//! one, that the landscape shows both basins, and that a deliberately coarse grid misses the
//! deep basin (so the test can fail) unless its short rows are resolved.

use crate::flat_oracle::{hermite_value, state, two_basin_gaits as gaits};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{
    solve_transition, CostKind, LandscapeOptions, RitzOptions, Search, Status, TransitionOptions,
};
use gaitspline_solver::Erased;

const C: f64 = 49.962;
/// Brute force: a dense (t_f, T) scan, then a shrinking pattern search from the best node.
fn brute_force_spline(t0: f64) -> (f64, f64, f64) {
    let (from, to) = gaits();
    let (x0, v0) = state(&from, t0);
    let f = |tf: f64, t: f64| hermite_value((x0, v0), state(&to, tf), t, C);
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..720 {
        let tf = i as f64 / 720.0;
        for j in 0..600 {
            let t = 0.01 + 3.0 * j as f64 / 600.0;
            let v = f(tf, t);
            if v < best.0 {
                best = (v, tf, t);
            }
        }
    }
    let (mut v, mut tf, mut t) = best;
    let mut h = 1.0 / 720.0;
    while h > 1e-12 {
        let mut moved = false;
        for (dtf, dt) in [(h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h)] {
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
    (v, tf.rem_euclid(1.0), t)
}

/// Brute force for the geodesic: a dense scan of |φ_d(t_f) − x₀|, refined by bisection-like
/// shrinking steps.
fn brute_force_length(t0: f64) -> (f64, f64) {
    let (from, to) = gaits();
    let (x0, _) = state(&from, t0);
    let f = |tf: f64| {
        let (x1, _) = state(&to, tf);
        ((x1[0] - x0[0]).powi(2) + (x1[1] - x0[1]).powi(2)).sqrt()
    };
    let (mut v, mut tf) = (0..7200)
        .map(|i| (f(i as f64 / 7200.0), i as f64 / 7200.0))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    let mut h = 1.0 / 7200.0;
    while h > 1e-13 {
        let (l, r) = (f(tf - h), f(tf + h));
        if l < v {
            (v, tf) = (l, tf - h);
        } else if r < v {
            (v, tf) = (r, tf + h);
        } else {
            h *= 0.5;
        }
    }
    (v, tf.rem_euclid(1.0))
}

fn phase_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

fn run_splines(cost: CostKind, search: Search) {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(cost)
        .with_time_penalty(C)
        .with_samples(11)
        .with_search(search);
    let mut two_basins = 0;
    for k in 0..12 {
        let t0 = k as f64 / 12.0;
        let tr =
            solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts).unwrap();
        let (v_bf, tf_bf, t_bf) = brute_force_spline(t0);
        assert_eq!(tr.status, Status::Converged, "{cost:?} t0 = {t0}");
        assert!(tr.boundary_error < 1e-9, "{cost:?} t0 = {t0}");
        let rel = (tr.objective - v_bf) / v_bf;
        assert!(
            rel.abs() < 1e-8,
            "{cost:?} t0 = {t0}: solver {} (t_f {}, T {}) vs brute force {v_bf} (t_f {tf_bf}, T {t_bf})",
            tr.objective,
            tr.t_f,
            tr.duration
        );
        assert!(phase_gap(tr.t_f, tf_bf) < 1e-5 && (tr.duration - t_bf).abs() < 1e-5);
        if tr.local_optima.len() >= 2 {
            two_basins += 1;
            let worse = &tr.local_optima[1];
            assert!(worse.value > tr.objective && phase_gap(worse.t_f, tr.t_f) > 0.3);
        }
        assert!(tr.local_optima[0].chosen);
    }
    assert_eq!(
        two_basins, 12,
        "{cost:?}: the landscape must show both basins"
    );
}

#[test]
fn cubic_finds_the_deeper_basin_from_every_start_phase() {
    run_splines(CostKind::Acceleration, Search::default());
}

#[test]
fn cubic_shot_landscape_finds_the_deeper_basin_from_every_start_phase() {
    run_splines(
        CostKind::Acceleration,
        Search::Landscape(LandscapeOptions::default()),
    );
}

#[test]
fn torque_finds_the_deeper_basin_from_every_start_phase() {
    // flat metric, identity cometric: h = g g = I, the effort spline is the cubic
    run_splines(CostKind::Torque, Search::default());
}

#[test]
fn a_coarse_grid_misses_the_deep_basin() {
    let coarse_shot = Search::Landscape(LandscapeOptions {
        tf_points: 1,
        ..LandscapeOptions::default()
    });
    let coarse_ritz = Search::Ritz(RitzOptions {
        tf_points: 1,
        short_rows: false,
        ..RitzOptions::default()
    });
    for search in [coarse_shot, coarse_ritz] {
        coarse_grid_misses(search);
    }
}

#[test]
fn the_short_rows_find_the_deep_basin_from_one_column() {
    // the short rows narrow every minimum of the Hermite cost along their ring by golden
    // section, so even one column (the whole period as its bracket) reaches the deep basin
    // that the one-column grid alone misses (above)
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(C)
        .with_samples(11)
        .with_search(Search::Ritz(RitzOptions {
            tf_points: 1,
            ..RitzOptions::default()
        }));
    for k in 0..12 {
        let t0 = k as f64 / 12.0;
        let tr =
            solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts).unwrap();
        let (v_bf, _, _) = brute_force_spline(t0);
        assert_eq!(tr.status, Status::Converged, "t0 = {t0}");
        assert!(
            (tr.objective - v_bf).abs() <= 1e-6 * v_bf,
            "t0 = {t0}: {} against the brute force {v_bf}",
            tr.objective
        );
    }
}

fn coarse_grid_misses(search: Search) {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(C)
        .with_samples(11)
        .with_search(search.clone());
    let mut missed = 0;
    for k in 0..12 {
        let t0 = k as f64 / 12.0;
        let tr =
            solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts).unwrap();
        let (v_bf, _, _) = brute_force_spline(t0);
        if tr.status != Status::Converged || tr.objective > v_bf * (1.0 + 1e-3) {
            missed += 1;
        }
    }
    assert!(
        missed >= 6,
        "the one-column grid ({search:?}) found the deep basin {} times out of 12",
        12 - missed
    );
}

#[test]
fn geodesic_finds_the_nearer_basin_from_every_start_phase() {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Path).with_samples(11);
    for k in 0..12 {
        let t0 = k as f64 / 12.0;
        let tr =
            solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts).unwrap();
        let (l_bf, tf_bf) = brute_force_length(t0);
        assert_eq!(tr.status, Status::Converged, "t0 = {t0}");
        assert!(
            (tr.cost - l_bf).abs() < 1e-9 * l_bf,
            "t0 = {t0}: length {} (t_f {}) vs brute force {l_bf} (t_f {tf_bf})",
            tr.cost,
            tr.t_f
        );
        assert!(tr.local_optima.len() >= 2, "t0 = {t0}: both basins");
    }
}
