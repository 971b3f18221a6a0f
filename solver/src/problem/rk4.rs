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
