//! The dual-number widths of the bundled swimmers, by shape dimension `n`: the one width each
//! geometry is compiled for, and the widths the command line solves with.
//!
//! `regen` precompiles `f64` and the single dual width [`jacobian`] into
//! `gaitspline-generated` (`EmitOptions::with_precompiled_lanes` of the emitter). Every other dual
//! width reaches the geometry through its shape Jacobian (`⌈n / jacobian(n)⌉` evaluations in
//! that width) and the chain rule (`gaitspline_solver::eval_by_jacobian`). So the solver can
//! take each shooting Jacobian in one pass at its full width ([`geodesic`]: the geodesic's
//! `n + 1` unknowns, [`spline`]: a multiple shot's segment's `4n + 1` inputs), and the build
//! compiles each geometry, the longest code of the workspace, for two scalar types only.
//!
//! - `n ≤ 3` (three and four links, 2 600 and 7 400 emitted lines): `Dual<n>`, the whole
//!   Jacobian in one evaluation.
//! - `n ≥ 4` (five and six links, 15 000–34 000 lines): `Dual<2>`, the Jacobian in
//!   `⌈n / 2⌉` evaluations. Compiling a geometry for a dual type costs time roughly in
//!   proportion to the type's width and the geometry's length, and wider types for these two
//!   would dominate the build.

/// The dual width a geometry of shape dimension `n` is compiled for.
pub const fn jacobian(n: usize) -> usize {
    match n {
        0 => 1,
        1..=3 => n,
        _ => 2,
    }
}

/// Lanes of the geodesic's Jacobian: all `n + 1` unknowns `(t_f, v₀)` in one pass.
pub const fn geodesic(n: usize) -> usize {
    n + 1
}

/// Lanes of the splines' Jacobians: all `4n + 1` inputs of a multiple shot's segment (its
/// duration and its start state `x, v, p, q`) in one pass, so the geometry's shape Jacobian is
/// taken once per right-hand side of a segment; the single shot's `2n + 2` unknowns
/// `(t_f, T, p₀, q₀)` fit too.
pub const fn spline(n: usize) -> usize {
    4 * n + 1
}

/// The widths to precompile for a shape dimension `n`.
pub fn precompiled(n: usize) -> Vec<usize> {
    normalized([jacobian(n)])
}

/// A list of widths sorted and without repeats (how the emitter's `EmitOptions` keeps them).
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
    fn every_width_is_positive_and_at_most_what_it_serves() {
        for n in 1..=8 {
            assert!((1..=n).contains(&jacobian(n)), "n = {n}");
            assert_eq!(precompiled(n), vec![jacobian(n)]);
            assert_eq!((geodesic(n), spline(n)), (n + 1, 4 * n + 1));
        }
    }
}
