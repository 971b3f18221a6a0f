//! A grid minimum whose row is flat within the grid's own interpolation error, resolved on half
//! rows (docs/solver.md, "Flat valleys").
//!
//! Between the nodes of the grid, a smooth landscape can dip below its node values by up to
//! `e = ⅛ (|Δ²_f V| + |Δ²_T V|)`, the interpolation error of a cell whose second differences
//! are those at the minimum. Where a row's values stay within `e` of the best value over
//! several columns (a flat valley floor), another basin can hide between this row and the
//! next, below the best node: the atlas's acceleration transition at t₀ = 0.685 with twice the
//! default penalty had its best optimum 0.02 P above the last row, in a valley that the row saw
//! as one minimum. Those columns are solved again at the two half rows, halfway to the rows
//! below and above (the row above also when the sweep stopped before it: its time penalty
//! bounds only the row, not the band below it), and the lowest of the half rows' local minima
//! over the span that lies below the grid's own minimum, or below the bound in another basin,
//! becomes a polishing seed.

use crate::geometry::Geometry;
use crate::ritz::{Basis, Workspace};
use crate::transition::grid::node::{family, problem, solve_node};
use crate::transition::grid::SplineGrid;
use crate::transition::setup::spline::SplineSetup;

/// A point of a half row below the best value, as the refine phase re-solves it.
pub(crate) struct FlatSeed {
    pub(crate) tf: f64,
    pub(crate) t: f64,
    /// Its direct solution's coefficients (on the half row's family).
    pub(crate) coeffs: Vec<f64>,
}

/// The interpolation error bound `⅛ |Δ²|` of the three values `a, b, c` at spacings `ha`
/// (from `a` to `b`) and `hb` (from `b` to `c`), scaled to a cell of the larger spacing; `0`
/// where a value is missing.
fn cell_error(a: f64, b: f64, c: f64, ha: f64, hb: f64) -> f64 {
    if !(a.is_finite() && b.is_finite() && c.is_finite() && ha > 0.0 && hb > 0.0) {
        return 0.0;
    }
    // the second derivative of the parabola through the three points, times h² / 8
    let d2 = 2.0 * ((c - b) / hb - (b - a) / ha) / (ha + hb);
    let h = ha.max(hb);
    d2.abs() * h * h / 8.0
}

/// The interpolation error of the grid's cell at minimum `(j, i)`: in t_f from its row's
/// neighbours, in T from the rows around it (the two below it when the row above was not
/// swept).
fn error_at(grid: &SplineGrid, (j, i): (usize, usize)) -> f64 {
    let (value, rows) = (&grid.value, &grid.rows);
    let n = grid.tf.len();
    let v = value[j][i];
    let ef = cell_error(
        value[j][(i + n - 1) % n],
        v,
        value[j][(i + 1) % n],
        1.0,
        1.0,
    );
    let swept = |k: usize| value.get(k).is_some_and(|r| r[i].is_finite());
    let et = if j > 0 && swept(j + 1) {
        cell_error(
            value[j - 1][i],
            v,
            value[j + 1][i],
            rows[j] - rows[j - 1],
            rows[j + 1] - rows[j],
        )
    } else if j > 1 {
        cell_error(
            value[j - 2][i],
            value[j - 1][i],
            v,
            rows[j - 1] - rows[j - 2],
            rows[j] - rows[j - 1],
        )
    } else {
        0.0
    };
    ef + et
}

/// A half-row seed around the grid minimum `(j, i)`: none unless its row stays within the
/// cell's interpolation error of the best value `v_best` on both sides of the minimum; then the
/// lowest of the half rows' local minima over that span that lie below the grid minimum's own
/// value, or below that bound two or more columns away from it (the geometry evaluations are
/// counted in `ws`).
pub(crate) fn flat_seeds<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    grid: &SplineGrid,
    (j, i): (usize, usize),
    v_best: f64,
    ws: &mut Workspace,
) -> Vec<FlatSeed> {
    if grid.fixed {
        return Vec::new();
    }
    let (value, rows, tf) = (&grid.value, &grid.rows, &grid.tf);
    let n = tf.len();
    let bound = v_best + error_at(grid, (j, i));
    let below = |k: usize| value[j][k].is_finite() && value[j][k] < bound;
    // the valley floor: the columns next to the minimum, each way, that stay below the bound
    let walk = |step: usize| {
        let mut out = Vec::new();
        let mut k = (i + step) % n;
        while k != i && below(k) && out.len() + 1 < n / 2 {
            out.push(k);
            k = (k + step) % n;
        }
        out
    };
    let (left, right) = (walk(n - 1), walk(1));
    if left.is_empty() || right.is_empty() {
        // not flat on both sides: the minimum's own refinement covers its cell
        return Vec::new();
    }
    let span: Vec<usize> = left
        .iter()
        .rev()
        .copied()
        .chain(core::iter::once(i))
        .chain(right.iter().copied())
        .collect();
    let half_rows: Vec<f64> = [
        (j > 0).then(|| 0.5 * (rows[j - 1] + rows[j])),
        rows.get(j + 1).map(|&t| 0.5 * (rows[j] + t)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut bases: Vec<Option<Basis>> = Vec::new();
    let modes_of = |c: &[f64]| c.len() / N;
    let mut found = Vec::new();
    for &t in &half_rows {
        // the half row over the span, each node from the row's solution at its column and its
        // solved neighbour on the half row
        let mut line: Vec<Option<(f64, Vec<f64>)>> = Vec::with_capacity(span.len());
        for (s, &k) in span.iter().enumerate() {
            let Some(ck) = grid.cs[j][k].as_ref() else {
                line.push(None);
                continue;
            };
            let modes = modes_of(ck);
            let basis = family(&mut bases, modes);
            let prob = problem(sg, setup, basis, tf[k], t);
            let prev = s
                .checked_sub(1)
                .and_then(|p| line[p].as_ref())
                .map(|(_, c)| c.as_slice())
                .filter(|c| c.len() == ck.len());
            let guesses: Vec<&[f64]> = core::iter::once(ck.as_slice()).chain(prev).collect();
            line.push(
                solve_node::<G, N, M>(&prob, &guesses, ws, 1e-5)
                    .map(|(jv, c)| (jv + setup.c * t, c)),
            );
        }
        // the half row's own minima over the span that beat the grid minimum's row value
        for s in 1..span.len().saturating_sub(1) {
            let Some((v, c)) = line[s].as_ref() else {
                continue;
            };
            let at = |p: usize| line[p].as_ref().map_or(f64::INFINITY, |x| x.0);
            // news: a point below the grid minimum itself, or below the bound at least two
            // columns away from it (next to the minimum, a half row's minimum is the minimum's
            // own basin, which its polish reaches)
            let apart = {
                let d = span[s].abs_diff(i);
                d.min(n - d) >= 2
            };
            let news = *v < value[j][i] || (apart && *v < bound);
            if news && *v <= at(s - 1) && *v <= at(s + 1) {
                found.push((
                    *v,
                    FlatSeed {
                        tf: tf[span[s]],
                        t,
                        coeffs: c.clone(),
                    },
                ));
            }
        }
    }
    // the lowest one: each seed costs a polish, and the lowest is the one that can beat the
    // minimum by most
    found
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, s)| s)
        .into_iter()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::cell_error;

    #[test]
    fn the_cell_error_is_an_eighth_of_the_second_difference() {
        // V = x² on a unit grid: V'' = 2, h = 1 → 2 / 8
        assert!((cell_error(1.0, 0.0, 1.0, 1.0, 1.0) - 0.25).abs() < 1e-15);
        // non-uniform spacings: V = x² at −1, 0, 2 → V'' = 2, h = 2 → 2 · 4 / 8
        assert!((cell_error(1.0, 0.0, 4.0, 1.0, 2.0) - 1.0).abs() < 1e-15);
        assert_eq!(cell_error(f64::NAN, 0.0, 1.0, 1.0, 1.0), 0.0);
    }
}
