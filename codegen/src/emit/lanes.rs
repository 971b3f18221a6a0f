//! The dual-number widths (derivative lanes per Jacobian chunk) the bundled geometries are
//! compiled with, by shape dimension `n`: one dual type per geometry and problem kind. `regen`
//! precompiles exactly these widths (and `f64`) into `gaitspline-generated`
//! ([`super::EmitOptions::with_precompiled_lanes`]), and the command line solves with them.
//!
//! The solver's Jacobians are exact for any width (`gaitspline_solver::solve_transition_lanes`
//! computes them in chunks, and every width gives the same Jacobian to the last bit); the width
//! only trades run time against compile time. The geodesic has `n + 1` unknowns, the splines
//! `2n + 2`.
//! - `n = 2` (the paper's three-link swimmers, 2 600 emitted lines each): `Dual<2>` and the
//!   full spline width `Dual<6>`. The direct grid's Jacobians seed the shape only, so `Dual<2>`
//!   has no idle lane there (BENCHMARKS.md: 4–8 % less time summed over the demo's phases); the
//!   geodesic's shooting Jacobian takes two evaluations.
//! - `n = 3` (four links, 7 400 lines): `Dual<4>` for both; a spline Jacobian takes two
//!   evaluations.
//! - `n ≥ 4` (five and six links, 15 000–34 000 lines): `Dual<2>`; Jacobians take
//!   `⌈unknowns / 2⌉` evaluations. Compiling a geometry for a dual type costs time roughly in
//!   proportion to the type's width and the geometry's length, and these two would otherwise
//!   dominate the build.

/// Lanes of the geodesic's Jacobian.
pub const fn geodesic(n: usize) -> usize {
    match n {
        0 => 1,
        1 | 2 => n,
        3 => 4,
        _ => 2,
    }
}
/// Lanes of the splines' Jacobian.
pub const fn spline(n: usize) -> usize {
    match n {
        0..=2 => 2 * n + 2,
        3 => 4,
        _ => 2,
    }
}

/// The widths to precompile for a shape dimension `n`: both problem kinds', deduplicated.
pub fn precompiled(n: usize) -> Vec<usize> {
    normalized([geodesic(n), spline(n)])
}

/// A list of widths sorted and without repeats (how [`super::EmitOptions`] keeps them).
pub fn normalized(widths: impl IntoIterator<Item = usize>) -> Vec<usize> {
    let mut v: Vec<usize> = widths.into_iter().collect();
    v.sort_unstable();
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_width_is_positive_and_at_most_the_unknowns() {
        for n in 1..=8 {
            for (m, unknowns) in [(geodesic(n), n + 1), (spline(n), 2 * n + 2)] {
                assert!(
                    (1..=unknowns).contains(&m),
                    "n = {n}: {m} lanes for {unknowns}"
                );
            }
            assert!(!precompiled(n).is_empty());
        }
    }
}
