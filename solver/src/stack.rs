//! How much stack a thread that runs the solver needs.
//!
//! The solver keeps its geometry in fixed-size arrays ([`crate::GeometryJet`]), so one jet of
//! dual numbers at shape dimension `n` holds about `n⁴` Riemann entries of `4n + 2` numbers
//! each (the splines' widest dual, `Dual<4n + 1>`): 6.5 MB at `n = 11` (twelve links), far
//! beyond a spawned thread's default 2 MiB. Every thread the solver or the command line starts
//! for it is given [`worker_stack_bytes`], and `spawn_scoped` is the one way the solver starts
//! one.

use std::thread::{Scope, ScopedJoinHandle};

/// The least stack any solver thread gets (the main thread's usual size).
const FLOOR: usize = 8 << 20;

/// How many geometry jets of the widest dual type a thread's stack holds at once, with room
/// for the frames around them. An estimate, not a measurement: a few jets are live at once in
/// the right-hand sides and the chain rule, and the bound is generous because stack pages are
/// committed only when touched.
const JETS: usize = 40;

/// A stack size, in bytes, for a thread that runs the solver at shape dimension `n`: room for
/// 40 jets of `Dual<4n + 1>` numbers, at least 8 MiB.
pub fn worker_stack_bytes(n: usize) -> usize {
    let entries = n.pow(4) + 2 * n.pow(3) + 3 * n * n;
    let per_number = (4 * n + 2) * core::mem::size_of::<f64>();
    JETS.saturating_mul(entries)
        .saturating_mul(per_number)
        .max(FLOOR)
}

/// Spawn a scoped thread with [`worker_stack_bytes`]`(n)` of stack.
///
/// # Panics
/// When the operating system cannot create the thread (as [`std::thread::Scope::spawn`]).
pub(crate) fn spawn_scoped<'scope, 'env, T: Send + 'scope>(
    s: &'scope Scope<'scope, 'env>,
    n: usize,
    f: impl FnOnce() -> T + Send + 'scope,
) -> ScopedJoinHandle<'scope, T> {
    std::thread::Builder::new()
        .stack_size(worker_stack_bytes(n))
        .spawn_scoped(s, f)
        .unwrap_or_else(|e| panic!("cannot start a solver thread: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stack_holds_the_widest_jets_with_room() {
        use crate::{Dual, GeometryJet};
        // the floor for small systems, and growth with the jet's size
        assert_eq!(worker_stack_bytes(2), FLOOR);
        let jet = core::mem::size_of::<GeometryJet<Dual<45>, 11>>();
        assert!(worker_stack_bytes(11) >= 30 * jet, "{jet}");
        assert!(worker_stack_bytes(11) < 1 << 30);
        let jet5 = core::mem::size_of::<GeometryJet<Dual<21>, 5>>();
        assert!(worker_stack_bytes(5) >= 30 * jet5);
    }
}
