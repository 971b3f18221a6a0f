//! The Dormand–Prince 5(4) stepper with PI step control and dense output.

use super::{OdeError, OdeStats, OdeVector, Tolerances};

// Butcher tableau of DOPRI5 (Hairer's `dopri5.f`).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th- minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (4th-order continuous extension).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size controller (Hairer's defaults).
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2; // hnew/h >= 0.2
const FAC_MAX: f64 = 10.0; // hnew/h <= 10
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Shrink factor after a trial step produced a non-finite value.
const NONFINITE_SHRINK: f64 = 0.1;

/// One accepted step with its dense-output interpolant.
#[derive(Clone, Copy, Debug)]
pub struct Step<'a, Y> {
    /// Start of the step.
    pub t0: f64,
    /// End of the step (`t1 < t0` when integrating backwards).
    pub t1: f64,
    /// The state at `t0`.
    pub y0: &'a Y,
    /// The state at `t1`.
    pub y1: &'a Y,
    /// The derivative `f(t0, y0)`.
    pub f0: &'a Y,
    /// The derivative `f(t1, y1)`.
    pub f1: &'a Y,
    k: &'a [Y; 7],
}

impl<Y: OdeVector> Step<'_, Y> {
    /// The signed step size `t1 − t0`.
    #[inline]
    pub fn h(&self) -> f64 {
        self.t1 - self.t0
    }

    /// The state at `t` by Dormand–Prince's 4th-order continuous extension (exact at both ends;
    /// `t` outside the step extrapolates).
    pub fn interpolate(&self, t: f64) -> Y {
        let h = self.h();
        if h == 0.0 {
            return *self.y0;
        }
        let th = (t - self.t0) / h;
        let th1 = 1.0 - th;
        let k = self.k;
        // ydiff = y1 − y0; bspl = h k1 − ydiff; r4 = ydiff − h k7 − bspl; r5 = h Σ dᵢ kᵢ.
        let mut ydiff = *self.y1;
        ydiff.axpy(-1.0, self.y0);
        let mut bspl = Y::zero();
        bspl.axpy(h, &k[0]);
        bspl.axpy(-1.0, &ydiff);
        let mut r4 = ydiff;
        r4.axpy(-h, &k[6]);
        r4.axpy(-1.0, &bspl);
        let mut r5 = Y::zero();
        r5.axpy(h * D1, &k[0]);
        r5.axpy(h * D3, &k[2]);
        r5.axpy(h * D4, &k[3]);
        r5.axpy(h * D5, &k[4]);
        r5.axpy(h * D6, &k[5]);
        r5.axpy(h * D7, &k[6]);
        // y0 + θ(ydiff + θ1(bspl + θ(r4 + θ1 r5))), expanded by Horner from the inside.
        let mut acc = r4;
        acc.axpy(th1, &r5);
        let mut t3 = bspl;
        t3.axpy(th, &acc);
        let mut t2 = ydiff;
        t2.axpy(th1, &t3);
        let mut y = *self.y0;
        y.axpy(th, &t2);
        y
    }
}

/// `y + h Σ aᵢ kᵢ` over the given stage weights.
#[inline]
fn stage<Y: OdeVector>(y: &Y, h: f64, terms: &[(f64, &Y)]) -> Y {
    let mut out = *y;
    for &(a, k) in terms {
        out.axpy(h * a, k);
    }
    out
}

/// Integrate `y' = f(t, y)` from `t0` to `t1` (either direction) with DOPRI5.
///
/// `f(t, y, dy)` writes `dy`; its error aborts the integration as [`OdeError::Rhs`]. `observer`
/// sees every accepted step, in order (for sampling and dense output). Returns the state at `t1`
/// (reached exactly) and the work counters. Allocates nothing.
///
/// A trial step whose stages or error estimate are not finite is rejected and retried with a
/// ten times smaller step; if that runs into the smallest step size the result is
/// [`OdeError::NonFinite`].
pub fn integrate<Y, E, F, O>(
    mut f: F,
    t0: f64,
    t1: f64,
    y0: Y,
    tol: &Tolerances,
    mut observer: O,
) -> Result<(Y, OdeStats), OdeError<E>>
where
    Y: OdeVector,
    F: FnMut(f64, &Y, &mut Y) -> Result<(), E>,
    O: FnMut(&Step<'_, Y>),
{
    let mut stats = OdeStats::default();
    if !t0.is_finite() || !t1.is_finite() || !y0.is_finite() {
        return Err(OdeError::NonFinite { t: t0 });
    }
    if t1 == t0 {
        return Ok((y0, stats));
    }
    let dir = if t1 > t0 { 1.0 } else { -1.0 };
    let span = (t1 - t0).abs();
    let (atol, rtol) = (tol.atol, tol.rtol);

    let mut eval = |t: f64, y: &Y, dy: &mut Y, stats: &mut OdeStats| {
        stats.rhs_evals += 1;
        f(t, y, dy).map_err(|source| OdeError::Rhs { t, source })
    };

    let mut t = t0;
    let mut y = y0;
    let mut k: [Y; 7] = [Y::zero(); 7];
    eval(t, &y, &mut k[0], &mut stats)?;
    if !k[0].is_finite() {
        return Err(OdeError::NonFinite { t });
    }

    let mut h = match tol.h_init {
        Some(h0) if h0 > 0.0 && h0.is_finite() => h0.min(span),
        _ => initial_step(&mut eval, t, &y, &k[0], span, dir, atol, rtol, &mut stats)?,
    } * dir;

    let mut facold: f64 = 1e-4;
    let mut last_rejected = false;
    let mut last_nonfinite = false;
    let mut attempts = 0usize;

    loop {
        // Land exactly on t1.
        let mut last = false;
        if (t + 1.01 * h - t1) * dir >= 0.0 {
            h = t1 - t;
            last = true;
        }
        let too_small = h.abs() < tol.h_min || 0.1 * h.abs() <= t.abs() * f64::EPSILON;
        if too_small {
            return Err(if last_nonfinite {
                OdeError::NonFinite { t }
            } else {
                OdeError::StepSizeTooSmall { t, h }
            });
        }
        if attempts >= tol.max_steps {
            return Err(OdeError::TooManySteps {
                t,
                max_steps: tol.max_steps,
            });
        }
        attempts += 1;

        let y2 = stage(&y, h, &[(A21, &k[0])]);
        eval(t + C2 * h, &y2, &mut k[1], &mut stats)?;
        let y3 = stage(&y, h, &[(A31, &k[0]), (A32, &k[1])]);
        eval(t + C3 * h, &y3, &mut k[2], &mut stats)?;
        let y4 = stage(&y, h, &[(A41, &k[0]), (A42, &k[1]), (A43, &k[2])]);
        eval(t + C4 * h, &y4, &mut k[3], &mut stats)?;
        let y5 = stage(
            &y,
            h,
            &[(A51, &k[0]), (A52, &k[1]), (A53, &k[2]), (A54, &k[3])],
        );
        eval(t + C5 * h, &y5, &mut k[4], &mut stats)?;
        let y6 = stage(
            &y,
            h,
            &[
                (A61, &k[0]),
                (A62, &k[1]),
                (A63, &k[2]),
                (A64, &k[3]),
                (A65, &k[4]),
            ],
        );
        let tn = if last { t1 } else { t + h };
        eval(tn, &y6, &mut k[5], &mut stats)?;
        let yn = stage(
            &y,
            h,
            &[
                (A71, &k[0]),
                (A73, &k[2]),
                (A74, &k[3]),
                (A75, &k[4]),
                (A76, &k[5]),
            ],
        );
        eval(tn, &yn, &mut k[6], &mut stats)?;

        let e = stage(
            &Y::zero(),
            h,
            &[
                (E1, &k[0]),
                (E3, &k[2]),
                (E4, &k[3]),
                (E5, &k[4]),
                (E6, &k[5]),
                (E7, &k[6]),
            ],
        );
        let err = Y::error_norm(&e, &y, &yn, atol, rtol);

        if !err.is_finite() || !yn.is_finite() || !k[6].is_finite() {
            stats.rejected += 1;
            last_rejected = true;
            last_nonfinite = true;
            h *= NONFINITE_SHRINK;
            continue;
        }
        last_nonfinite = false;

        let fac11 = err.powf(EXPO1);
        // Lund stabilization (the PI part).
        let fac = (fac11 / facold.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut hnew = h / fac;

        if err <= 1.0 {
            facold = err.max(1e-4);
            stats.steps += 1;
            {
                let step = Step {
                    t0: t,
                    t1: tn,
                    y0: &y,
                    y1: &yn,
                    f0: &k[0],
                    f1: &k[6],
                    k: &k,
                };
                observer(&step);
            }
            k[0] = k[6];
            y = yn;
            t = tn;
            if last {
                return Ok((y, stats));
            }
            if last_rejected {
                hnew = dir * hnew.abs().min(h.abs());
            }
            last_rejected = false;
            h = hnew;
        } else {
            stats.rejected += 1;
            last_rejected = true;
            h /= (fac11 / SAFE).min(1.0 / FAC_MIN);
        }
    }
}

/// Hairer's `HINIT`: a first step size from the size of `f` and a finite-difference estimate
/// of the second derivative (one right-hand-side evaluation). Returns a magnitude.
#[allow(clippy::too_many_arguments)]
fn initial_step<Y, E, G>(
    eval: &mut G,
    t: f64,
    y: &Y,
    f0: &Y,
    span: f64,
    dir: f64,
    atol: f64,
    rtol: f64,
    stats: &mut OdeStats,
) -> Result<f64, OdeError<E>>
where
    Y: OdeVector,
    G: FnMut(f64, &Y, &mut Y, &mut OdeStats) -> Result<(), OdeError<E>>,
{
    const ORDER: f64 = 5.0;
    let dnf = Y::error_norm(f0, y, y, atol, rtol);
    let dny = Y::error_norm(y, y, y, atol, rtol);
    let mut h = if dnf <= 1e-5 || dny <= 1e-5 {
        1e-6
    } else {
        0.01 * dny / dnf
    };
    h = h.min(span);
    let mut y1 = *y;
    y1.axpy(h * dir, f0);
    let mut f1 = Y::zero();
    eval(t + h * dir, &y1, &mut f1, stats)?;
    let mut df = f1;
    df.axpy(-1.0, f0);
    let der2 = Y::error_norm(&df, y, y, atol, rtol) / h;
    let der12 = der2.max(dnf);
    let h1 = if !der12.is_finite() {
        h * 1e-3
    } else if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / ORDER)
    };
    Ok((100.0 * h).min(h1).min(span))
}
