//! Gauss–Newton with backtracking for the direct problems: a cost that is a sum of squares of
//! residuals with an exact Jacobian.

use super::fixed_ends::RitzError;

/// Scratch space of the direct solves ([`super::FixedEnds::minimize`],
/// [`super::GeodesicEnds::minimize`]), reused across solves (sized on first use).
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    pub(super) r: Vec<f64>,
    pub(super) jac: Vec<f64>,
    normal: Vec<f64>,
    grad: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    factor: Vec<f64>,
    /// Geometry evaluations so far (`f64` and dual).
    pub evals: usize,
}

impl Workspace {
    /// Size the residual and Jacobian buffers for `rows` residuals in `cols` unknowns.
    pub(super) fn size(&mut self, rows: usize, cols: usize) {
        self.r.resize(rows, 0.0);
        self.jac.resize(rows * cols, 0.0);
        self.normal.resize(cols * cols, 0.0);
        self.grad.resize(cols, 0.0);
        self.step.resize(cols, 0.0);
        self.factor.resize(cols * cols, 0.0);
    }
}

/// A cost `Σ rᵢ(c)²` over `unknowns()` coefficients.
pub(super) trait SumOfSquares {
    /// Number of coefficients.
    fn unknowns(&self) -> usize;
    /// The residuals at `c` into `ws.r` (sized by the problem).
    fn residuals(&self, c: &[f64], ws: &mut Workspace) -> Result<(), RitzError>;
    /// The residuals and their exact Jacobian at `c` into `ws` (row-major, rows × unknowns),
    /// with dual numbers of `M` lanes.
    fn residuals_and_jacobian<const M: usize>(
        &self,
        c: &[f64],
        ws: &mut Workspace,
    ) -> Result<(), RitzError>;

    /// The cost at `c`; leaves the residuals in `ws.r`.
    fn value(&self, c: &[f64], ws: &mut Workspace) -> Result<f64, RitzError> {
        self.residuals(c, ws)?;
        let total: f64 = ws.r.iter().map(|r| r * r).sum();
        if total.is_finite() {
            Ok(total)
        } else {
            Err(RitzError::NonFinite)
        }
    }

    /// [`Self::residuals_and_jacobian`], failing when any entry is not finite.
    fn jacobian<const M: usize>(&self, c: &[f64], ws: &mut Workspace) -> Result<(), RitzError> {
        self.residuals_and_jacobian::<M>(c, ws)?;
        if ws.r.iter().chain(&ws.jac).all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(RitzError::NonFinite)
        }
    }
}

/// Gauss–Newton iterations at most per solve.
const MAX_ITERATIONS: usize = 30;

/// Minimize the cost over the coefficients from `c` (updated in place), stopping once an
/// accepted step lowers it by less than `rel` relatively; returns the minimal cost.
///
/// Each iteration takes the Gauss–Newton step (damped only where the normal matrix is not
/// numerically positive definite) and, where the full step does not lower the cost,
/// backtracks along it to the minimum of the parabola through the cost, its slope and the
/// trial value: one trial evaluation per backtrack, no refactorization.
///
/// # Errors
/// [`RitzError`] when the problem cannot be evaluated at the start coefficients.
pub(super) fn minimize_to<P: SumOfSquares, const M: usize>(
    prob: &P,
    c: &mut [f64],
    ws: &mut Workspace,
    rel: f64,
) -> Result<f64, RitzError> {
    let p = prob.unknowns();
    // the first Jacobian's residuals give the start cost (no separate evaluation)
    prob.jacobian::<M>(c, ws)?;
    let mut v: f64 = ws.r.iter().map(|r| r * r).sum();
    // sized here only: the trial point is moved out of `ws` while it is evaluated
    ws.trial.resize(p, 0.0);
    let mut mu = MIN_DAMPING;
    for it in 0..MAX_ITERATIONS {
        if it > 0 {
            prob.jacobian::<M>(c, ws)?;
        }
        let Some(gd) = gauss_newton_step(ws, p, &mut mu) else {
            break;
        };
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..MAX_BACKTRACKS {
            for ((t, ci), st) in ws.trial.iter_mut().zip(c.iter()).zip(&ws.step) {
                *t = ci - alpha * st;
            }
            let trial = core::mem::take(&mut ws.trial);
            let got = prob.value(&trial, ws);
            ws.trial = trial;
            match got {
                Ok(vt) if vt <= v => {
                    accepted = Some(vt);
                    break;
                }
                // φ(s) = cost at c − s δ: φ(0) = v, φ'(0) = −2 gᵀδ, φ(α) = vt
                Ok(vt) => {
                    let next = gd * alpha * alpha / (vt - v + 2.0 * gd * alpha);
                    alpha = if next.is_finite() {
                        next.clamp(0.1 * alpha, 0.5 * alpha)
                    } else {
                        0.25 * alpha
                    };
                }
                Err(_) => alpha *= 0.25,
            }
        }
        let Some(vt) = accepted else { break };
        c.copy_from_slice(&ws.trial);
        let decrease = v - vt;
        v = vt;
        if decrease <= rel * v.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    Ok(v)
}

/// Relative damping of every step (only to keep the factorization well defined).
const MIN_DAMPING: f64 = 1e-10;

/// Backtracks at most along one step.
const MAX_BACKTRACKS: usize = 8;

/// The Gauss–Newton step at the Jacobian in `ws` into `ws.step`, and `gᵀδ` (`g = Jᵀr`; the
/// cost's slope along `−δ` is `−2 gᵀδ`); the damping `mu` grows where the normal matrix is not
/// numerically positive definite. `None` when no damping makes it so, or the step does not
/// descend.
fn gauss_newton_step(ws: &mut Workspace, p: usize, mu: &mut f64) -> Option<f64> {
    normal_equations(ws, p);
    for _ in 0..12 {
        if damped_solve(&ws.normal, &ws.grad, *mu, &mut ws.factor, &mut ws.step) {
            let gd: f64 = ws.grad.iter().zip(&ws.step).map(|(g, d)| g * d).sum();
            return (gd > 0.0).then_some(gd);
        }
        *mu = (*mu * 10.0).max(1e-8);
    }
    None
}

/// `JᵀJ` into `ws.normal` and `Jᵀr` into `ws.grad` from the row-major Jacobian. The lower
/// triangle of `JᵀJ` takes four rows' outer products per pass (a quarter of the loads and
/// stores of the product; the inner loop is contiguous, so it vectorizes), a block of four zero
/// entries skipping its row of the product; the upper triangle is then mirrored.
fn normal_equations(ws: &mut Workspace, p: usize) {
    let normal = &mut ws.normal[..p * p];
    normal.fill(0.0);
    let grad = &mut ws.grad[..p];
    grad.fill(0.0);
    let jac = &ws.jac[..ws.r.len() * p];
    for (row, &r) in jac.chunks_exact(p).zip(&ws.r) {
        for (g, &ja) in grad.iter_mut().zip(row) {
            *g += ja * r;
        }
    }
    let mut blocks = jac.chunks_exact(4 * p);
    for block in &mut blocks {
        let (j0, rest) = block.split_at(p);
        let (j1, rest) = rest.split_at(p);
        let (j2, j3) = rest.split_at(p);
        add_outer_products(normal, [j0, j1, j2, j3]);
    }
    for row in blocks.remainder().chunks_exact(p) {
        add_outer_products(normal, [row]);
    }
    for a in 0..p {
        for b in 0..a {
            normal[b * p + a] = normal[a * p + b];
        }
    }
}

/// Add `Σ_r jᵣ jᵣᵀ` over the `R` rows to the lower triangle of the `p × p` matrix `normal`
/// (`p` the rows' length); a column that is zero in every row skips its row of the product.
fn add_outer_products<const R: usize>(normal: &mut [f64], rows: [&[f64]; R]) {
    let p = rows.first().map_or(0, |r| r.len());
    for a in 0..p {
        let x: [f64; R] = core::array::from_fn(|k| rows[k][a]);
        if x.iter().all(|&v| v == 0.0) {
            continue;
        }
        for (b, n) in normal[a * p..=a * p + a].iter_mut().enumerate() {
            // left to right, as the products are written out
            let mut s = x[0] * rows[0][b];
            for k in 1..R {
                s += x[k] * rows[k][b];
            }
            *n += s;
        }
    }
}

/// Solve `(A + μ diag(A)) δ = g` by Cholesky (factor in `l`) into `out`; `false` when not
/// positive definite.
fn damped_solve(a: &[f64], g: &[f64], mu: f64, l: &mut [f64], out: &mut [f64]) -> bool {
    let p = g.len();
    l.copy_from_slice(a);
    for i in 0..p {
        l[i * p + i] += mu * a[i * p + i].abs().max(1e-300);
    }
    for j in 0..p {
        let mut d = l[j * p + j];
        for k in 0..j {
            d -= l[j * p + k] * l[j * p + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let dj = d.sqrt();
        l[j * p + j] = dj;
        for i in (j + 1)..p {
            let mut s = l[i * p + j];
            for k in 0..j {
                s -= l[i * p + k] * l[j * p + k];
            }
            l[i * p + j] = s / dj;
        }
    }
    for i in 0..p {
        let mut s = g[i];
        for k in 0..i {
            s -= l[i * p + k] * out[k];
        }
        out[i] = s / l[i * p + i];
    }
    for i in (0..p).rev() {
        let mut s = out[i];
        for k in (i + 1)..p {
            s -= l[k * p + i] * out[k];
        }
        out[i] = s / l[i * p + i];
    }
    true
}
