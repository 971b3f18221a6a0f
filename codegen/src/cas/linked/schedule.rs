//! List scheduling of the `f64` stretches of a linked program.

use super::fast::Fast;
use std::collections::HashMap;

/// How many instructions apart a value's producer and its first reader should be for the
/// interpreter's loads, product, sum and store to overlap (about the latency of one
/// instruction through the register file over the time to issue one).
const SPREAD: usize = 12;

/// Reorder a stretch of `x · m + y` instructions so that dependent ones are about [`SPREAD`]
/// apart where the program allows (list scheduling by longest path to the end): the processor
/// then overlaps independent instructions instead of waiting on each result. Only the order
/// changes, never an operation or a register, and every read still sees the value it saw
/// before (reads after the write they read, writes after the reads of the value they replace).
pub(super) fn schedule(code: &mut [Fast]) {
    let n = code.len();
    if n < 3 {
        return;
    }
    // Dependences through registers: read after write, write after read, write after write.
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut preds = vec![0u32; n];
    let mut last_write: HashMap<u16, usize> = HashMap::new();
    let mut readers: HashMap<u16, Vec<usize>> = HashMap::new();
    let edge = |from: usize, to: usize, succ: &mut Vec<Vec<u32>>, preds: &mut Vec<u32>| {
        if from != to && succ[from].last() != Some(&(to as u32)) {
            succ[from].push(to as u32);
            preds[to] += 1;
        }
    };
    for (j, c) in code.iter().enumerate() {
        for r in [c.x, c.m, c.y] {
            if let Some(&w) = last_write.get(&r) {
                edge(w, j, &mut succ, &mut preds);
            }
        }
        if let Some(rs) = readers.get_mut(&c.d) {
            for &i in rs.iter() {
                edge(i, j, &mut succ, &mut preds);
            }
            rs.clear();
        }
        if let Some(&w) = last_write.get(&c.d) {
            edge(w, j, &mut succ, &mut preds);
        }
        for r in [c.x, c.m, c.y] {
            readers.entry(r).or_default().push(j);
        }
        last_write.insert(c.d, j);
    }
    // Longest path to the end of the stretch.
    let mut height = vec![1usize; n];
    for i in (0..n).rev() {
        height[i] = 1 + succ[i]
            .iter()
            .map(|&s| height[s as usize])
            .max()
            .unwrap_or(0);
    }
    // Issue one instruction per slot: among those whose inputs are ready, the highest; when
    // none is ready yet, the one that will be ready first.
    let mut ready_at = vec![0usize; n];
    let mut ready: std::collections::BinaryHeap<(usize, std::cmp::Reverse<usize>)> =
        std::collections::BinaryHeap::new();
    let mut waiting: std::collections::BinaryHeap<std::cmp::Reverse<(usize, usize)>> =
        std::collections::BinaryHeap::new();
    for i in 0..n {
        if preds[i] == 0 {
            ready.push((height[i], std::cmp::Reverse(i)));
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut slot = 0usize;
    while order.len() < n {
        while let Some(&std::cmp::Reverse((t, i))) = waiting.peek() {
            if t > slot && !ready.is_empty() {
                break;
            }
            waiting.pop();
            slot = slot.max(t);
            ready.push((height[i], std::cmp::Reverse(i)));
        }
        let Some((_, std::cmp::Reverse(i))) = ready.pop() else {
            break;
        };
        order.push(i);
        for &s in &succ[i] {
            let s = s as usize;
            ready_at[s] = ready_at[s].max(slot + SPREAD);
            preds[s] -= 1;
            if preds[s] == 0 {
                waiting.push(std::cmp::Reverse((ready_at[s], s)));
            }
        }
        slot += 1;
    }
    if order.len() == n {
        let old = code.to_vec();
        for (dst, &i) in code.iter_mut().zip(&order) {
            *dst = old[i];
        }
    }
}
