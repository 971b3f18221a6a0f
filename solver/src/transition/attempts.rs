//! The book-keeping over the attempts of one transition: every distinct converged solution,
//! the best failure, and the counts the result reports.

use crate::shoot::newton::{NewtonReport, Outcome};
use crate::transition::report::SolveMethod;

/// One converged solution of the square system.
#[derive(Clone, Debug)]
pub(crate) struct Found {
    /// Its objective (internal units).
    pub(crate) objective: f64,
    /// The solver's report.
    pub(crate) rep: NewtonReport,
    /// How it was found.
    pub(crate) method: SolveMethod,
}

/// Book-keeping over all attempts: every distinct converged solution, and the best failure.
pub(crate) struct Attempts {
    pub(crate) optima: Vec<Found>,
    pub(crate) failed: Option<NewtonReport>,
    pub(crate) iterations: usize,
    pub(crate) tried: usize,
    pub(crate) found: usize,
    /// Geometry evaluations of the direct global phase.
    pub(crate) geometry_evals: usize,
    /// The fallbacks' budget, when they stopped on it (set where they end).
    pub(crate) budget_spent: Option<usize>,
    period: f64,
}

impl Attempts {
    /// Book-keeping for a target gait of period `period` (phases are compared modulo it).
    pub(crate) fn new(period: f64) -> Self {
        Self {
            optima: Vec::new(),
            failed: None,
            iterations: 0,
            tried: 0,
            found: 0,
            geometry_evals: 0,
            budget_spent: None,
            period,
        }
    }

    /// Whether two converged unknown vectors are the same solution: target phases equal modulo
    /// the period, the other unknowns equal to 1e-5 relative.
    fn same(&self, a: &[f64], b: &[f64]) -> bool {
        let d = (a[0] - b[0]).rem_euclid(self.period);
        if d.min(self.period - d) > 1e-6 * self.period {
            return false;
        }
        let size = a[1..].iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        a[1..]
            .iter()
            .zip(&b[1..])
            .all(|(x, y)| (x - y).abs() <= 1e-5 * size)
    }

    /// Record a report; `objective` ranks converged ones.
    pub(crate) fn record(
        &mut self,
        rep: NewtonReport,
        objective: Option<f64>,
        method: SolveMethod,
    ) {
        self.iterations += rep.iterations;
        if rep.outcome == Outcome::Converged {
            if let Some(obj) = objective.filter(|o| o.is_finite()) {
                self.found += 1;
                let dup = self.optima.iter().position(|f| self.same(&f.rep.z, &rep.z));
                match dup {
                    Some(k) if obj < self.optima[k].objective => {
                        self.optima[k] = Found {
                            objective: obj,
                            rep,
                            method,
                        }
                    }
                    Some(_) => {}
                    None => self.optima.push(Found {
                        objective: obj,
                        rep,
                        method,
                    }),
                }
                return;
            }
        }
        if self.failed.as_ref().is_none_or(|f| rep.norm < f.norm) {
            self.failed = Some(rep);
        }
    }

    /// The distinct optima, best first.
    pub(crate) fn sorted(&self) -> Vec<Found> {
        let mut v = self.optima.clone();
        v.sort_by(|a, b| a.objective.total_cmp(&b.objective));
        v
    }

    /// The report to show when nothing converged: the best failure, or a placeholder of `n`
    /// NaN unknowns when not even a start could be set up.
    pub(crate) fn failure_report(&mut self, n: usize) -> NewtonReport {
        self.failed.take().unwrap_or(NewtonReport {
            z: vec![f64::NAN; n],
            residual: Vec::new(),
            norm: f64::INFINITY,
            iterations: 0,
            outcome: Outcome::IterationLimit,
        })
    }
}
