//! The sweep over the direct landscape's grid: row by row outward from the shortest duration,
//! each node warm-started from its solved neighbours.
//!
//! The ring of target-phase columns is cut into two halves, `0 .. ⌈n/2⌉` and `⌈n/2⌉ .. n`,
//! and each half is swept on its own. In each row:
//!
//! 1. **forward**: each node from the lowest of its left neighbour's solution, the node below's
//!    and, at every other column, the Hermite curve (each screened, the lowest one minimized);
//! 2. the halves exchange their first nodes as the forward sweep left them;
//! 3. **backward**: each node from its right neighbour where that costs less than the node's
//!    own solution (another branch); a half's last node from the other half's first node;
//! 4. the halves exchange their lowest values, and the sweep stops after the first row whose
//!    time penalty `c T` alone exceeds the best value so far: no node of that row can be the
//!    best, but it bounds the band of durations below it, where the optimum can lie, and it
//!    is where the downward sweep starts.
//!
//! Then, once every row is swept, **downward**: each column from its top row to its first,
//! each node from the node above, screened against the node's own minimum (the lower one
//! kept), except where the node above is the forward sweep's continuation of the node's own
//! solution. The rows are swept upward, so a branch of the fixed-end problem that is reached
//! only from longer durations (the Hermite curve and the shorter neighbours lie on another)
//! would otherwise never be carried down to the durations where it is the best.
//!
//! A half reads nothing that the other writes in the same step, so the landscape is the same
//! whether the halves run on two threads ([`RitzOptions::parallel`](crate::transition::RitzOptions::parallel)) or one after the
//! other.

use crate::geometry::Geometry;
use crate::ritz::{Basis, Workspace};
use crate::transition::grid::node::{
    column_problem, family, solve_if_lower, solve_node, solve_node_from, Ends,
};
use std::sync::mpsc;

/// The grid's values and solutions, row by row (`NaN` and `None` where no node was solved,
/// and in the rows past the stop).
pub(crate) struct Sweep {
    pub(crate) value: Vec<Vec<f64>>,
    pub(crate) cs: Vec<Vec<Option<Vec<f64>>>>,
    /// Geometry evaluations spent.
    pub(crate) evals: usize,
    /// How many rows were swept (the first ones).
    pub(crate) swept: usize,
    /// The most bubble modes of a row swept.
    pub(crate) max_modes: usize,
}

/// Sweep the rows of durations `rows` (all of them if `fixed`, else up to the first whose `c T`
/// exceeds the best value), the halves on two threads if `parallel`.
pub(crate) fn sweep<G: Geometry<N>, const N: usize, const M: usize>(
    ends: &Ends<'_, G, N>,
    rows: &[f64],
    fixed: bool,
    parallel: bool,
) -> Sweep {
    let n = ends.targets.len();
    let h = n.div_ceil(2);
    let mut a = Half::new(ends, 0, h);
    let mut b = Half::new(ends, h, n - h);
    let stop = |t: f64, v_best: f64| !fixed && ends.c * t > v_best;
    if parallel && n > 1 {
        let (to_b, from_a) = mpsc::channel();
        let (to_a, from_b) = mpsc::channel();
        std::thread::scope(|s| {
            let other = crate::stack::spawn_scoped(s, N, || {
                b.run::<M>(
                    rows,
                    &stop,
                    Peer {
                        tx: to_a,
                        rx: from_a,
                    },
                )
            });
            a.run::<M>(
                rows,
                &stop,
                Peer {
                    tx: to_b,
                    rx: from_b,
                },
            );
            if let Err(e) = other.join() {
                std::panic::resume_unwind(e);
            }
        });
    } else {
        let mut v_best = f64::INFINITY;
        for &t in rows {
            a.forward::<M>(t);
            b.forward::<M>(t);
            let (seam_a, seam_b) = (b.first(), a.first());
            a.backward::<M>(t, seam_a.as_deref());
            b.backward::<M>(t, seam_b.as_deref());
            v_best = v_best.min(a.row_min()).min(b.row_min());
            if stop(t, v_best) {
                break;
            }
        }
        a.downward::<M>(rows);
        b.downward::<M>(rows);
    }
    let swept = a.value.len();
    let mut value = vec![vec![f64::NAN; n]; rows.len()];
    let mut cs = vec![vec![None; n]; rows.len()];
    for (j, (vj, cj)) in value.iter_mut().zip(&mut cs).enumerate().take(swept) {
        *vj = [a.value[j].as_slice(), &b.value[j]].concat();
        *cj = a.cs[j].drain(..).chain(b.cs[j].drain(..)).collect();
    }
    let max_modes = rows[..swept]
        .iter()
        .map(|&t| ends.modes_at(t))
        .max()
        .unwrap_or(0);
    Sweep {
        value,
        cs,
        evals: a.ws.evals + b.ws.evals,
        swept,
        max_modes,
    }
}

/// What the two halves tell each other in a row.
enum Message {
    /// A half's first node as its forward sweep left it.
    First(Option<Vec<f64>>),
    /// A half's lowest value in the row.
    Lowest(f64),
}

/// One half's end of the two channels between the halves.
struct Peer {
    tx: mpsc::Sender<Message>,
    rx: mpsc::Receiver<Message>,
}

impl Peer {
    /// Send `m` and receive the other half's message of the same step; `None` once the other
    /// half has stopped (it panicked: the scope re-raises that).
    fn swap(&self, m: Message) -> Option<Message> {
        self.tx.send(m).ok()?;
        self.rx.recv().ok()
    }
}

/// The columns `lo .. lo + len` of the grid, and everything swept there so far.
struct Half<'a, G, const N: usize> {
    ends: &'a Ends<'a, G, N>,
    lo: usize,
    len: usize,
    /// Values and solutions of this half's columns, one entry per row swept.
    value: Vec<Vec<f64>>,
    cs: Vec<Vec<Option<Vec<f64>>>>,
    /// Whether a node's solution is the forward sweep's continuation of the node below's
    /// (final) solution, not replaced since: the downward sweep skips the node below it.
    continues_below: Vec<Vec<bool>>,
    /// The curve families by number of modes.
    bases: Vec<Option<Basis>>,
    ws: Workspace,
}

impl<'a, G: Geometry<N>, const N: usize> Half<'a, G, N> {
    fn new(ends: &'a Ends<'a, G, N>, lo: usize, len: usize) -> Self {
        Self {
            ends,
            lo,
            len,
            value: Vec::new(),
            cs: Vec::new(),
            continues_below: Vec::new(),
            bases: Vec::new(),
            ws: Workspace::default(),
        }
    }

    /// The sweep of this half on its own thread, in step with the other half through `peer`.
    fn run<const M: usize>(&mut self, rows: &[f64], stop: &dyn Fn(f64, f64) -> bool, peer: Peer) {
        let mut v_best = f64::INFINITY;
        for &t in rows {
            self.forward::<M>(t);
            let Some(Message::First(seam)) = peer.swap(Message::First(self.first())) else {
                return;
            };
            self.backward::<M>(t, seam.as_deref());
            let mine = self.row_min();
            let Some(Message::Lowest(theirs)) = peer.swap(Message::Lowest(mine)) else {
                return;
            };
            // in the same order as the sequential sweep: the first half's value first
            v_best = if self.lo == 0 {
                v_best.min(mine).min(theirs)
            } else {
                v_best.min(theirs).min(mine)
            };
            if stop(t, v_best) {
                break;
            }
        }
        // the columns are independent from here on: no exchange
        self.downward::<M>(rows);
    }

    /// The forward sweep of a new row of duration `t`.
    fn forward<const M: usize>(&mut self, t: f64) {
        let Self {
            ends,
            lo,
            len,
            cs: rows,
            bases,
            ws,
            ..
        } = self;
        let modes = ends.modes_at(t);
        let basis = family(bases, modes);
        let p = modes * N;
        let zero = vec![0.0; p];
        // the row below on this row's family (modes are hierarchical: pad or truncate)
        let below: Vec<Option<Vec<f64>>> = match rows.last() {
            Some(row) => row
                .iter()
                .map(|c| {
                    c.as_ref().map(|c| {
                        let mut c = c.clone();
                        c.resize(p, 0.0);
                        c
                    })
                })
                .collect(),
            None => vec![None; *len],
        };
        let mut value = vec![f64::NAN; *len];
        let mut cs: Vec<Option<Vec<f64>>> = vec![None; *len];
        let mut continues = vec![false; *len];
        for k in 0..*len {
            let prob = column_problem(ends, basis, *lo + k, t);
            let prev = k.checked_sub(1).and_then(|p| cs[p].as_deref());
            // the neighbours' solutions and, at every other column (and wherever a neighbour is
            // missing), the Hermite curve itself: at long durations the direct problem has
            // several minima (curves winding differently), and a branch that no neighbour is on
            // can still be the Hermite curve's; once found, the forward sweep carries it along
            // the row
            let mut guesses: Vec<&[f64]> = Vec::with_capacity(3);
            guesses.extend(prev);
            guesses.extend(below[k].as_deref());
            if (*lo + k) % 2 == 0 || guesses.len() < 2 {
                guesses.push(&zero);
            }
            let from_below = below[k].as_ref().map(|_| usize::from(prev.is_some()));
            let got = solve_node_from::<G, N, M>(&prob, &guesses, ws, ends.tol);
            let won = got.as_ref().map(|g| g.2);
            if keep(
                got.map(|(j, c, _)| (j, c)),
                ends.c * t,
                &mut value[k],
                &mut cs[k],
            ) {
                continues[k] = won.is_some() && won == from_below;
            }
        }
        self.value.push(value);
        self.cs.push(cs);
        self.continues_below.push(continues);
    }

    /// The downward sweep over the rows swept (durations `rows[..swept]`): in each column, from
    /// the second row from the top down to the first, each node from the node above (on this
    /// row's family), screened against its own solution, keeping the lower; skipped where the
    /// node above is the continuation of this node's own solution (it leads back to it).
    fn downward<const M: usize>(&mut self, rows: &[f64]) {
        let Self {
            ends,
            lo,
            len,
            value: values,
            cs: sols,
            continues_below,
            bases,
            ws,
        } = self;
        for j in (0..values.len().saturating_sub(1)).rev() {
            let t = rows[j];
            let modes = ends.modes_at(t);
            let basis = family(bases, modes);
            let (lower, upper) = sols.split_at_mut(j + 1);
            let (below, above) = (&mut lower[j], &upper[0]);
            for k in 0..*len {
                let Some(c) = above[k].as_ref() else { continue };
                if continues_below[j + 1][k] {
                    continue;
                }
                let mut c = c.clone();
                c.resize(modes * N, 0.0);
                let prob = column_problem(ends, basis, *lo + k, t);
                // screened against the node's own minimum: the node above's curve, made for a
                // longer duration, starts costlier than the minimum it leads to
                let own = values[j][k] - ends.c * t;
                let got = solve_if_lower::<G, N, M>(&prob, &c, own, ws, ends.tol);
                // another branch only if lower by more than the node tolerance resolves
                let significant = got
                    .as_ref()
                    .is_some_and(|(jn, _)| own.is_nan() || *jn < own - ends.tol * own.abs());
                if keep(got, ends.c * t, &mut values[j][k], &mut below[k]) && significant {
                    continues_below[j][k] = false;
                }
            }
        }
    }

    /// This half's first node in the current row.
    fn first(&self) -> Option<Vec<f64>> {
        self.cs.last()?.first()?.clone()
    }

    /// The lowest value of this half in the current row (`∞` if none).
    fn row_min(&self) -> f64 {
        self.value.last().map_or(f64::INFINITY, |r| {
            r.iter().copied().fold(f64::INFINITY, f64::min)
        })
    }

    /// The backward sweep of the current row (duration `t`, after [`Self::forward`]); `seam`
    /// is the right neighbour of this half's last node.
    fn backward<const M: usize>(&mut self, t: f64, seam: Option<&[f64]>) {
        let Self {
            ends,
            lo,
            len,
            value: values,
            cs: rows,
            continues_below,
            bases,
            ws,
        } = self;
        let (Some(value), Some(cs), Some(continues)) = (
            values.last_mut(),
            rows.last_mut(),
            continues_below.last_mut(),
        ) else {
            return;
        };
        let basis = family(bases, ends.modes_at(t));
        for k in (0..*len).rev() {
            let next = if k + 1 < *len {
                cs[k + 1].as_deref()
            } else {
                seam
            };
            let Some(c) = next else { continue };
            let prob = column_problem(ends, basis, *lo + k, t);
            let here = value[k] - ends.c * t;
            // worth a solve unless the node's own solution is known to cost no more
            let worth = prob.value(c, ws).is_ok_and(|v| here.is_nan() || v < here);
            if !worth {
                continue;
            }
            let got = solve_node::<G, N, M>(&prob, &[c], ws, ends.tol);
            if keep(got, ends.c * t, &mut value[k], &mut cs[k]) {
                continues[k] = false;
            }
        }
    }
}

/// Keep a node's new solution `got = (J, c)` if its value `J + penalty` is lower than
/// `value`'s (or `value` is unset); whether it was kept.
fn keep(
    got: Option<(f64, Vec<f64>)>,
    penalty: f64,
    value: &mut f64,
    cs: &mut Option<Vec<f64>>,
) -> bool {
    if let Some((j, c)) = got {
        let v = j + penalty;
        if !value.is_finite() || v < *value - 1e-12 * v.abs() {
            *value = v;
            *cs = Some(c);
            return true;
        }
    }
    false
}
