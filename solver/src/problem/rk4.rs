//! A classical fixed-step RK4 step for the equations' own tests, independent of the solver's
//! adaptive integrator (tests only).

/// One RK4 step of size `h` of `ẏ = f(y)` on a state of `B` blocks of `N`.
pub(crate) fn step<const B: usize, const N: usize>(
    y: &[[f64; N]; B],
    h: f64,
    mut f: impl FnMut(&[[f64; N]; B]) -> [[f64; N]; B],
) -> [[f64; N]; B] {
    let add = |y: &[[f64; N]; B], k: &[[f64; N]; B], c: f64| {
        let mut o = *y;
        for (ob, kb) in o.iter_mut().zip(k) {
            for (x, d) in ob.iter_mut().zip(kb) {
                *x += c * d;
            }
        }
        o
    };
    let k1 = f(y);
    let k2 = f(&add(y, &k1, h / 2.0));
    let k3 = f(&add(y, &k2, h / 2.0));
    let k4 = f(&add(y, &k3, h));
    let mut o = *y;
    for b in 0..B {
        for i in 0..N {
            o[b][i] += h / 6.0 * (k1[b][i] + 2.0 * k2[b][i] + 2.0 * k3[b][i] + k4[b][i]);
        }
    }
    o
}

/// Follow `steps` RK4 steps of size `h` from `y0`, where `observe(y) = (H, bound value)`:
/// the largest relative drift of H, and how many steps ended with the bounded value above and
/// at or below `bound`.
pub(crate) fn drift_and_bound<const B: usize, const N: usize>(
    y0: [[f64; N]; B],
    h: f64,
    steps: usize,
    bound: f64,
    mut step: impl FnMut(&[[f64; N]; B], f64) -> [[f64; N]; B],
    observe: impl Fn(&[[f64; N]; B]) -> (f64, f64),
) -> (f64, usize, usize) {
    let mut y = y0;
    let (h0, _) = observe(&y);
    let (mut drift, mut above, mut below) = (0.0_f64, 0, 0);
    for _ in 0..steps {
        y = step(&y, h);
        let (hy, value) = observe(&y);
        drift = drift.max((hy - h0).abs() / h0.abs().max(1.0));
        if value > bound {
            above += 1;
        } else {
            below += 1;
        }
    }
    (drift, above, below)
}
