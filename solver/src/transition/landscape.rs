//! The value landscape over the free boundary data, as data (the result reports it), and the
//! shape of every landscape grid: its rows and its local minima.
//!
//! For the splines the free data are the target phase t_f and the duration T; the value of a
//! node is `V(t_f, T) = J*(t_f, T) + c T`, the cost of the two-point problem with both ends
//! fixed plus the time penalty. Rows are outward from short T:
//!
//! ```text
//! t_f ∈ { P i / n_tf : i = 0 … n_tf − 1 }            (periodic)
//! T   ∈ { P t_min · 1.5ʲ while finer than Δt, then uniform in Δt }
//! ```
//!
//! For geodesics the free datum is t_f alone and the landscape is `L(t_f)` over one row. The
//! grid's local minima (8-neighbourhood, periodic in t_f) are the basins' representatives.

use serde::Serialize;

/// The ratio between successive geometric rows ([`rows`]); also the short rows' local search's
/// first step in T (`grid::short_rows`).
pub(crate) const ROW_RATIO: f64 = 1.5;

/// The value landscape, as data: `value[j][i]` at duration `duration[j]` and target phase
/// `t_f[i]` (physical units; `NaN` where a node was not solved or was pruned by the bound).
/// Geodesics have one row (`duration` empty) holding `L(t_f)`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Landscape {
    /// Target phases of the columns.
    pub t_f: Vec<f64>,
    /// Durations of the rows (empty for geodesics).
    pub duration: Vec<f64>,
    /// `J* + c T` (splines) or `L` (geodesics), one row per duration.
    pub value: Vec<Vec<f64>>,
    /// Nodes solved.
    pub nodes_solved: usize,
    /// Nodes whose boundary value problem did not converge.
    pub nodes_failed: usize,
    /// Right-hand-side evaluations spent on the grid.
    pub rhs_evals: usize,
    /// How finely the direct landscape was resolved (the direct search of the splines only).
    pub resolution: Option<Resolution>,
}

/// How a short row was resolved: its duration, the t_f spacing its basins need, and the local
/// minima of the Hermite cost found along it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandRow {
    /// The row's duration T.
    pub duration: f64,
    /// The t_f spacing the basins' width estimate asks for (time on the target gait); each
    /// minimum along the row is narrowed to half of it.
    pub required_spacing: f64,
    /// Local minima of the Hermite curve's cost along the row.
    pub minima: usize,
}

/// How finely the direct landscape was resolved, as the result reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Resolution {
    /// The grid's t_f spacing (target periods of time).
    pub grid_spacing: f64,
    /// The short rows whose basins are narrower than the grid's columns, shortest first
    /// (empty when the columns resolve every row).
    pub short_rows: Vec<BandRow>,
    /// Distinct local minima of the direct landscape refined into polishing candidates.
    pub basins_seen: usize,
    /// The t_f spacing to which the lowest refined minimum was resolved.
    pub spacing_at_best: Option<f64>,
    /// The t_f spacing to which the landscape was resolved at the reported optimum's duration
    /// (the finest among the short rows within a factor 1.5 of it; the grid's otherwise).
    pub chosen_spacing: Option<f64>,
}

impl Resolution {
    /// The t_f spacing the landscape was resolved to around duration `t`: half the spacing
    /// needed by the finest short row within a factor 1.5 of `t`, else the grid's.
    pub fn spacing_near(&self, t: f64) -> f64 {
        self.short_rows
            .iter()
            .filter(|r| (r.duration / t).ln().abs() <= ROW_RATIO.ln() * 1.01)
            .map(|r| r.required_spacing / 2.0)
            .fold(self.grid_spacing, f64::min)
    }
}

/// Indices of the grid's local minima, best first: nodes with a finite value not above any of
/// their (up to) eight neighbours; t_f wraps around, T does not. Unsolved neighbours count as
/// `+∞`.
pub(crate) fn local_minima(value: &[Vec<f64>]) -> Vec<(usize, usize)> {
    let rows = value.len();
    let mut out = Vec::new();
    for (j, row) in value.iter().enumerate() {
        let cols = row.len();
        for (i, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let mut is_min = true;
            'nb: for dj in [-1_isize, 0, 1] {
                let jj = j as isize + dj;
                if jj < 0 || jj >= rows as isize {
                    continue;
                }
                for di in [-1_isize, 0, 1] {
                    if di == 0 && dj == 0 {
                        continue;
                    }
                    let ii = (i as isize + di).rem_euclid(cols as isize) as usize;
                    let w = value[jj as usize].get(ii).copied().unwrap_or(f64::NAN);
                    if w.is_finite() && w < v {
                        is_min = false;
                        break 'nb;
                    }
                }
            }
            if is_min {
                out.push((j, i));
            }
        }
    }
    out.sort_by(|a, b| value[a.0][a.1].total_cmp(&value[b.0][b.1]));
    out
}

/// The rows of the landscape: geometric (ratio [`ROW_RATIO`]) from `t_min` while that is finer
/// than the uniform step, then uniform; ending at `t_end` (included when `include_end`).
pub(crate) fn rows(t_min: f64, t_step: f64, t_end: f64, include_end: bool) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = t_min;
    while t < t_end * (1.0 - 1e-9) {
        out.push(t);
        t = (t * ROW_RATIO).min(t + t_step);
    }
    if include_end || out.is_empty() {
        out.push(t_end);
    }
    out
}
