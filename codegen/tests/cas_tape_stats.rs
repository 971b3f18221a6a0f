//! Snapshot of the tape statistics of the swimmer-metric reference problem (diffsol style: a
//! change in instruction counts or registers shows up in review), plus a check that the tape
//! computes what direct evaluation computes.

#[path = "cas_support/metric.rs"]
mod metric;

use gaitspline_codegen::cas::{Ctx, Tape};

#[test]
fn swimmer_metric_tape_stats() {
    let mut all = Vec::new();
    for s in [2usize, 3] {
        let t = metric::pipeline(s);
        all.push((s, t.stats()));
    }
    insta::assert_json_snapshot!("swimmer_metric_tape_stats", all);
}

#[test]
fn swimmer_metric_tape_matches_eval() {
    let s = 2;
    let mut c = Ctx::new();
    let (k, r) = metric::metric(&mut c, s);
    let (m, a) = k.schur_complement(&mut c, 3).unwrap();
    let mut outs = m.data.clone();
    outs.extend(&a.data);
    for &e in &m.data {
        for &v in &r {
            outs.push(c.diff(e, v).unwrap());
        }
    }
    let tape = Tape::lower(&c, &r, &outs).unwrap();
    let x = [0.4, -0.9];
    let binds: Vec<_> = r.iter().copied().zip(x).collect();
    let want = c.eval_many(&outs, &binds).unwrap();
    let mut got = vec![0.0; outs.len()];
    tape.eval(&x, &mut got, &mut Vec::new());
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-11 * (1.0 + w.abs()), "{g} vs {w}");
    }
}
