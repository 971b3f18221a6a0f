//! The coordinates the shot landscape's predictors extrapolate: the deviation `D = z − H` of a
//! node's unknowns from the flat (cubic-Hermite) unknowns `H(t_f, T)`. The costates grow like
//! powers of 1/T, so extrapolating them across geometric rows overshoots, while `D` varies
//! smoothly.

/// The deviation `z − h` of unknowns `z` from the flat (Hermite) unknowns `h`.
pub(crate) fn deviation(z: &[f64], h: &[f64]) -> Vec<f64> {
    z.iter().zip(h).map(|(a, b)| a - b).collect()
}

/// The unknowns `d + h` predicted by a deviation `d` from the flat unknowns `h`, with
/// `(t_f, T)` pinned to `(tf, t)`.
pub(crate) fn lifted(d: &[f64], h: &[f64], tf: f64, t: f64) -> Vec<f64> {
    let mut z: Vec<f64> = d.iter().zip(h).map(|(a, b)| a + b).collect();
    z[0] = tf;
    z[1] = t;
    z
}
