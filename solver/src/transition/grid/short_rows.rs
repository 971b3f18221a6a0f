//! The short rows of the direct landscape, resolved in the target phase.
//!
//! A short transition's value is dominated by how well the target state matches the start: on a
//! flat metric the fixed-end cubic costs `12 ‖Δ − T v̄‖² / T³ + …` with `Δ = φ_d(t_f) − x₀`,
//! so along t_f its curvature at a minimum is about `24 ‖φ̇_d‖² / T³`, and its optimum in T
//! balances that against `c T` (`V ≈ ⁴⁄₃ c T`). A basin of duration T is therefore only about
//! `T² √(c) / ‖φ̇_d‖` wide in t_f: it shrinks with the square of the duration, and the columns
//! of the grid, spaced `P / tf_points` apart, step over the basins of the shortest rows (at
//! four times the default time penalty the three-link torque optimum from t₀ = 0.05 P lasts
//! 0.019 P, and its row needs a t_f spacing of 5e-4 P, a fortieth of a column).
//!
//! The basins are narrow, but the function behind them is not. On the flat estimate the Hermite
//! curve's cost is `12 ‖Δ − T v̄‖² / T³ + 4 (‖v₀‖² + ⟨v₀, v₁⟩ + ‖v₁‖²) / T`: smooth functions of
//! t_f on the target gait's own scale, the scale the grid's columns resolve for the long rows,
//! divided by powers of T. Its minima along t_f sit where the gait puts them at any T; only
//! their sharpness grows as T shrinks. So for every swept row whose basins are narrower than
//! the columns (by [`required_spacing`]), this phase evaluates the Hermite curve's cost at the
//! grid's columns (one cost per column, no Gauss–Newton: at short durations the direct minimum
//! differs little from it), takes each local minimum along the ring, and narrows it by golden
//! section down to half the spacing the row needs. Each of those seeds a local search of the
//! direct value `V(t_f, T)` in both coordinates ([`refine`]). The refined points join the grid's
//! minima as polishing candidates.
//!
//! [`required_spacing`] is the spacing at which a node half a spacing from a basin's minimum
//! exceeds it by at most [`EXCESS`] of the row's time penalty `c T` (the lower bound of every
//! value in the row), by the flat estimate above with the target gait's largest speed in the
//! cost's metric.

use crate::geometry::Geometry;
use crate::ritz::{Basis, Workspace};
use crate::shoot::systems::cost_rate;
use crate::transition::grid::node::{family, problem, solve_node, Ends};
use crate::transition::landscape::{BandRow, ROW_RATIO};
use crate::transition::setup::mean_cost_rate;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::vertex::vertex;

/// The excess over a basin's minimum, as a fraction of the row's time penalty `c T`, that a
/// node half a spacing away may have ([`required_spacing`]).
pub(crate) const EXCESS: f64 = 0.25;

/// A seed is refined only while its direct value at its own row is at most this multiple of the
/// best value so far. On the flat estimate a row 1.5× longer or shorter than a basin's optimal
/// duration lies at most 1.34× above the basin's minimum (`V = k / T³ + c T` with
/// `k = c T*⁴ / 3`; the rows are 1.5× apart), and only minima within 1.25× of the best are
/// polished (`refine::FINE_WINDOW`): 1.34 × 1.25.
pub(crate) const SEED_WINDOW: f64 = 1.34 * 1.25;

/// A seed is not solved at all when the Hermite curve's cost at it exceeds this multiple of the
/// best value so far: its direct minimum would have to lie below a quarter of that cost (the
/// Hermite curve is optimal on a flat metric, and a short curve sees little of the metric's
/// variation) and still within [`SEED_WINDOW`] of the best.
pub(crate) const HERMITE_WINDOW: f64 = 4.0 * SEED_WINDOW;

/// Moves of the local search in T before it stops.
const T_MOVES: usize = 6;

/// A refined local minimum of the direct value found in the short rows.
#[derive(Clone, Debug)]
pub(crate) struct Seed {
    /// `V = J_K + c T` at the refined point.
    pub(crate) value: f64,
    pub(crate) tf: f64,
    pub(crate) t: f64,
    /// The direct solution's coefficients.
    pub(crate) coeffs: Vec<f64>,
    /// The t_f spacing it was resolved to.
    pub(crate) spacing: f64,
}

/// The column spacing a row of duration `t` needs: `t² √(EXCESS · c / (3 s²))`, with `s²` the
/// largest squared speed of the target gait in the cost's metric (see the module docs).
pub(crate) fn required_spacing(t: f64, c: f64, speed2: f64) -> f64 {
    t * t * (EXCESS * c / (3.0 * speed2)).sqrt()
}

/// The largest `‖φ̇_d(t)‖²_m` over 64 phases of the target gait (`m` the cost's metric: g for
/// the cubic, the induced metric h for the effort spline); `None` if the geometry fails.
pub(crate) fn max_speed2<G: Geometry<N>, const N: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
) -> Option<f64> {
    let to = setup.to;
    let zero = [0.0; N];
    let mut s2 = 0.0_f64;
    for k in 0..64 {
        let t = to.period * k as f64 / 64.0;
        // with zero velocity the covariant acceleration is the acceleration: its squared
        // norm in the cost's metric is the rate of the cost
        let v = cost_rate(sg, Some(setup.kind), &to.eval(t, 0), &zero, &to.eval(t, 1)).ok()?;
        if !v.is_finite() {
            return None;
        }
        s2 = s2.max(v);
    }
    (s2 > 0.0).then_some(s2)
}

/// The factor (at most 1) by which the grid's shortest row is shortened for the time penalty:
/// the optimal duration of a short transition scales as `c^(−1/4)` (`V = k / T³ + c T` is least
/// at `T = (3k / c)^(1/4)`), so above the target gait's own mean cost rate `c₀` the rows start
/// at `(c₀ / c)^(1/4)` times the grid's shortest duration. 1 when `c ≤ c₀` or `c₀` is not
/// available.
pub(crate) fn shortest_scale<G: Geometry<N>, const N: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
) -> f64 {
    match mean_cost_rate(sg, setup.to, setup.opts.cost) {
        Ok(c0) if c0.is_finite() && c0 > 0.0 && setup.c > c0 => (c0 / setup.c).powf(0.25),
        _ => 1.0,
    }
}

/// What the short rows found: their refined minima and how each row was resolved.
#[derive(Default)]
pub(crate) struct Band {
    pub(crate) seeds: Vec<Seed>,
    pub(crate) rows: Vec<BandRow>,
    pub(crate) evals: usize,
}

/// What the band's solves reuse: the Gauss–Newton workspace and the curve families by mode
/// count (built once each).
#[derive(Default)]
struct Scratch {
    ws: Workspace,
    bases: Vec<Option<Basis>>,
}

/// The distance of two target phases on the ring of one period.
fn phase_distance(a: f64, b: f64, period: f64) -> f64 {
    let d = (a - b).rem_euclid(period);
    d.min(period - d)
}

/// Resolve the rows of `rows` (the swept ones) whose basins are narrower than the grid's `n0`
/// columns (see the module docs); `v_best` is the grid's lowest value.
pub(crate) fn short_band<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ends: &Ends<'_, G, N>,
    rows: &[f64],
    n0: usize,
    v_best: f64,
) -> Band {
    let mut band = Band::default();
    let period = setup.to.period;
    let Some(speed2) = max_speed2(sg, setup) else {
        return band;
    };
    let mut scratch = Scratch::default();
    let mut v_best = v_best;
    let mut seeds: Vec<(f64, f64, f64, f64)> = Vec::new();
    let h = period / n0 as f64;
    for &t in rows {
        if setup.c * t > v_best {
            break;
        }
        let need = required_spacing(t, setup.c, speed2);
        if need >= h {
            // the grid's own columns resolve this row and every longer one
            break;
        }
        let k = ends.modes_at(t);
        let Scratch { ws, bases } = &mut scratch;
        let basis = family(bases, k);
        let zeros = vec![0.0; k * N];
        let mut hermite = |tf: f64| {
            problem(sg, setup, basis, tf, t)
                .value(&zeros, ws)
                .map_or(f64::NAN, |j| j + setup.c * t)
        };
        let ring: Vec<f64> = (0..n0).map(|i| hermite(h * i as f64)).collect();
        let mut minima = 0;
        for i in 0..n0 {
            let (l, m, r) = (ring[(i + n0 - 1) % n0], ring[i], ring[(i + 1) % n0]);
            if m.is_finite() && !below(l, m) && !below(r, m) {
                minima += 1;
                let (v, tf) = golden(&mut hermite, h * i as f64, h, need / 2.0);
                v_best = v_best.min(v);
                seeds.push((v, tf, t, need / 2.0));
            }
        }
        band.rows.push(BandRow {
            duration: t,
            required_spacing: need,
            minima,
        });
    }
    // best first; a seed next to a refined point (within two of their spacings and a row)
    // lies in the same basin
    seeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (hv, tf, t, spacing) in seeds {
        if !within(hv, HERMITE_WINDOW * v_best) {
            // sorted: every later seed costs more
            break;
        }
        let near = |s: &Seed| {
            phase_distance(s.tf, tf, period) <= 2.0 * spacing.max(s.spacing)
                && (s.t / t).ln().abs() <= ROW_RATIO.ln() * 1.01
        };
        if band.seeds.iter().any(near) {
            continue;
        }
        let Some(seed) =
            refine::<G, N, M>(sg, setup, ends, speed2, (tf, t), h, v_best, &mut scratch)
        else {
            continue;
        };
        if !within(seed.value, SEED_WINDOW * v_best) {
            continue;
        }
        v_best = v_best.min(seed.value);
        band.seeds.push(seed);
    }
    // a seed whose refined point fell next to another's is the same basin
    band.seeds.sort_by(|a, b| a.value.total_cmp(&b.value));
    let mut kept: Vec<Seed> = Vec::new();
    for s in band.seeds.drain(..) {
        let dup = kept.iter().any(|k| {
            phase_distance(k.tf, s.tf, period) <= k.spacing.max(s.spacing)
                && (k.t / s.t).ln().abs() <= 0.05
        });
        if !dup {
            kept.push(s);
        }
    }
    band.seeds = kept;
    band.evals = scratch.ws.evals;
    band
}

/// `a < b`, false when either is NaN (an unsolved neighbour is never the lower one).
fn below(a: f64, b: f64) -> bool {
    a < b
}

/// `a ≤ limit`, false when either is NaN (a NaN value is never within a window).
fn within(a: f64, limit: f64) -> bool {
    a <= limit
}

/// The minimum of `f` bracketed by `[x − h, x + h]` around a sampled minimum at `x`, by golden
/// section until the bracket is narrower than `tol` (or has shrunk by 1e-20, where rounding
/// stops it): `(f(x*), x*)`.
fn golden(f: &mut impl FnMut(f64) -> f64, x: f64, h: f64, tol: f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (x - h, x + h);
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    // 0.618^96 ≈ 1e-20
    for _ in 0..96 {
        if within(b - a, tol) || (b - a).is_nan() {
            break;
        }
        // NaN counts as high: the bracket moves away from it
        if fc < fd || fd.is_nan() {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = f(d);
        }
    }
    if fc < fd || fd.is_nan() {
        (fc, c)
    } else {
        (fd, d)
    }
}

/// The direct value minimized over t_f near `tf` at duration `t`: the node and its neighbours
/// `spacing` away on each side, then the vertex of their parabola. `(V, t_f, coefficients)`.
fn best_in_tf<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ends: &Ends<'_, G, N>,
    (tf, t): (f64, f64),
    spacing: f64,
    warm: Option<&[f64]>,
    scratch: &mut Scratch,
) -> Option<(f64, f64, Vec<f64>)> {
    let k = ends.modes_at(t);
    let Scratch { ws, bases } = scratch;
    let basis = family(bases, k);
    let mut start = warm.map_or_else(|| vec![0.0; k * N], <[f64]>::to_vec);
    start.resize(k * N, 0.0);
    let at = |tfc: f64, start: &[f64], ws: &mut Workspace| {
        let prob = problem(sg, setup, basis, tfc, t);
        solve_node::<G, N, M>(&prob, &[start], ws, ends.tol).map(|(j, c)| (j + setup.c * t, c))
    };
    let mut centre = tf;
    let mut mid = at(centre, &start, ws)?;
    // walk along t_f while a neighbour is lower, then take the parabola's vertex
    for _ in 0..8 {
        let l = at(centre - spacing, &mid.1, ws);
        let r = at(centre + spacing, &mid.1, ws);
        let (lv, rv) = (
            l.as_ref().map_or(f64::NAN, |x| x.0),
            r.as_ref().map_or(f64::NAN, |x| x.0),
        );
        if lv < mid.0 && !below(rv, lv) {
            centre -= spacing;
            mid = l?;
            continue;
        }
        if rv < mid.0 {
            centre += spacing;
            mid = r?;
            continue;
        }
        let x = vertex(lv, mid.0, rv, 1.0, 1.0);
        if x != 0.0 {
            if let Some(v) = at(centre + x * spacing, &mid.1, ws) {
                if v.0 < mid.0 {
                    return Some((v.0, centre + x * spacing, v.1));
                }
            }
        }
        return Some((mid.0, centre, mid.1));
    }
    Some((mid.0, centre, mid.1))
}

/// A local search of the direct value `V(t_f, T)` from the seed `(tf, t)`: T moves by factors
/// of [`ROW_RATIO`] towards lower values, t_f re-minimized at each T on the spacing that T
/// needs; at a bracketed minimum the parabola's vertex in log T. `None` when the seed's own
/// row value is above [`SEED_WINDOW`] times `v_best`.
#[allow(clippy::too_many_arguments)]
fn refine<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ends: &Ends<'_, G, N>,
    speed2: f64,
    (tf, t): (f64, f64),
    grid_spacing: f64,
    v_best: f64,
    scratch: &mut Scratch,
) -> Option<Seed> {
    let period = setup.to.period;
    let spacing_at = |t: f64| {
        (required_spacing(t, setup.c, speed2) / 2.0)
            .min(grid_spacing)
            .max(period * 1e-9)
    };
    let (v, tf, c) = best_in_tf::<G, N, M>(sg, setup, ends, (tf, t), spacing_at(t), None, scratch)?;
    if !within(v, SEED_WINDOW * v_best) {
        return None;
    }
    let mut mid = (v, tf, t, c);
    let mut step = ROW_RATIO;
    for _ in 0..T_MOVES {
        let side = |factor: f64, mid: &(f64, f64, f64, Vec<f64>), scratch: &mut Scratch| {
            let tt = mid.2 * factor;
            // along the valley the target phase moves with the arrival time
            let tf0 = mid.1 + (tt - mid.2);
            best_in_tf::<G, N, M>(
                sg,
                setup,
                ends,
                (tf0, tt),
                spacing_at(tt),
                Some(&mid.3),
                scratch,
            )
            .map(|(v, tf, c)| (v, tf, tt, c))
        };
        let lo = side(1.0 / step, &mid, scratch);
        let hi = side(step, &mid, scratch);
        let (lv, hv) = (
            lo.as_ref().map_or(f64::NAN, |x| x.0),
            hi.as_ref().map_or(f64::NAN, |x| x.0),
        );
        if lv < mid.0 && !below(hv, lv) {
            mid = lo?;
            continue;
        }
        if hv < mid.0 {
            mid = hi?;
            continue;
        }
        // bracketed: the vertex in log T, then a finer bracket
        let x = vertex(lv, mid.0, hv, 1.0, 1.0);
        if x != 0.0 {
            if let Some(p) = side(step.powf(x), &mid, scratch) {
                if p.0 < mid.0 {
                    mid = p;
                }
            }
        }
        step = step.sqrt();
        if step < 1.02 {
            break;
        }
    }
    let (value, tf, t, coeffs) = mid;
    Some(Seed {
        value,
        tf: tf.rem_euclid(period),
        t,
        coeffs,
        spacing: spacing_at(t),
    })
}

#[cfg(test)]
mod tests {
    use super::{golden, required_spacing, EXCESS};

    #[test]
    fn spacing_shrinks_with_the_square_of_the_duration() {
        let (c, s2) = (4.0, 9.0);
        let a = required_spacing(0.1, c, s2);
        let b = required_spacing(0.05, c, s2);
        assert!((a / b - 4.0).abs() < 1e-12);
        // at the spacing, the flat estimate's excess half a spacing away is EXCESS · c T
        let t = 0.1_f64;
        let excess = 12.0 * s2 * (a / 2.0).powi(2) / t.powi(3);
        assert!((excess / (EXCESS * c * t) - 1.0).abs() < 1e-12, "{excess}");
    }

    #[test]
    fn golden_section_narrows_a_bracketed_minimum() {
        let mut calls = 0;
        let mut f = |x: f64| {
            calls += 1;
            (x - 0.31).powi(2) + 2.0
        };
        let (v, x) = golden(&mut f, 0.3, 0.05, 1e-6);
        assert!((x - 0.31).abs() < 1e-6, "{x}");
        assert!((v - 2.0).abs() < 1e-11);
        assert!(calls < 40, "{calls}");
        // a tolerance below rounding still stops
        let (_, x) = golden(&mut |x: f64| (x - 0.31).powi(2), 0.3, 0.05, 0.0);
        assert!((x - 0.31).abs() < 1e-7, "{x}");
    }
}
