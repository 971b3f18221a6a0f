//! Independent pieces of one transition on the machine's two cores: `f(0) … f(n − 1)`
//! computed on two threads (the even indices on this one, the odd ones on a second) and
//! returned in index order, so that what is done with them does not depend on which thread
//! computed what.

/// `[f(0), …, f(n − 1)]`, on two threads if `parallel` and `n > 1`; the second thread gets
/// the stack of a solver thread at shape dimension `dim` ([`crate::worker_stack_bytes`]).
pub(crate) fn map_in_order<R: Send>(
    parallel: bool,
    dim: usize,
    n: usize,
    f: impl Fn(usize) -> R + Sync,
) -> Vec<R> {
    if !parallel || n < 2 {
        return (0..n).map(f).collect();
    }
    let f = &f;
    let (even, odd) = std::thread::scope(|s| {
        let other = crate::stack::spawn_scoped(s, dim, move || {
            (1..n).step_by(2).map(f).collect::<Vec<_>>()
        });
        let even: Vec<R> = (0..n).step_by(2).map(f).collect();
        match other.join() {
            Ok(odd) => (even, odd),
            Err(e) => std::panic::resume_unwind(e),
        }
    });
    let mut out = Vec::with_capacity(n);
    let mut odd = odd.into_iter();
    for e in even {
        out.push(e);
        out.extend(odd.next());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::map_in_order;

    #[test]
    fn results_come_back_in_index_order() {
        for n in 0..6 {
            let want: Vec<usize> = (0..n).map(|k| k * k).collect();
            assert_eq!(map_in_order(true, 2, n, |k| k * k), want, "n = {n}");
            assert_eq!(map_in_order(false, 2, n, |k| k * k), want, "n = {n}");
        }
    }
}
