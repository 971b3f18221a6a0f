//! Property tests on random expression graphs (with sharing): canonicalization preserves values,
//! derivatives agree with finite differences, the tape interpreter agrees with direct
//! evaluation, substitution agrees with evaluation at the substituted point, and structurally
//! equal inputs intern to the same id (regardless of operand or creation order).
//!
//! A random "program" is a list of operations on earlier nodes; it is run once in plain `f64`
//! (the oracle, no CAS involved) and once through the CAS constructors.

mod cas_support;

use gaitspline_codegen::cas::{Ctx, Expr, Tape};
use proptest::prelude::*;

const VARS: [&str; 3] = ["x", "y", "z"];

#[derive(Clone, Copy, Debug)]
enum Op {
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Pow(usize, i32),
    /// sqrt(1 + a²)
    SqrtOnePlusSq(usize),
    Sin(usize),
    Cos(usize),
    /// (k/3)·a + 1/2
    Affine(usize, i32),
}

fn op_strategy() -> impl Strategy<Value = Op> {
    let i = any::<usize>();
    prop_oneof![
        (i, any::<usize>()).prop_map(|(a, b)| Op::Add(a, b)),
        (i, any::<usize>()).prop_map(|(a, b)| Op::Sub(a, b)),
        (i, any::<usize>()).prop_map(|(a, b)| Op::Mul(a, b)),
        (i, any::<usize>()).prop_map(|(a, b)| Op::Div(a, b)),
        (i, -2i32..=3).prop_map(|(a, k)| Op::Pow(a, k)),
        i.prop_map(Op::SqrtOnePlusSq),
        i.prop_map(Op::Sin),
        i.prop_map(Op::Cos),
        (i, -4i32..=4).prop_map(|(a, k)| Op::Affine(a, k)),
    ]
}

/// Leaves: x, y, z, 2, pi. Operand indices are reduced modulo the number of nodes so far.
const N_LEAVES: usize = 5;

fn leaf_f64(i: usize, p: &[f64; 3]) -> f64 {
    match i {
        0..=2 => p[i],
        3 => 2.0,
        _ => std::f64::consts::PI,
    }
}

/// Resolves operand indices and replaces ops that would be ill-conditioned at `p` (small
/// denominators, large values) by safe ones, so later runs need no guards.
fn sanitize(ops: &[Op], p: &[f64; 3]) -> Vec<Op> {
    let mut vals: Vec<f64> = (0..N_LEAVES).map(|i| leaf_f64(i, p)).collect();
    let mut out = Vec::new();
    for &op in ops {
        let n = vals.len();
        let r = |i: usize| i % n;
        let mut op = match op {
            Op::Add(a, b) => Op::Add(r(a), r(b)),
            Op::Sub(a, b) => Op::Sub(r(a), r(b)),
            Op::Mul(a, b) => Op::Mul(r(a), r(b)),
            Op::Div(a, b) => Op::Div(r(a), r(b)),
            Op::Pow(a, k) => Op::Pow(r(a), k),
            Op::SqrtOnePlusSq(a) => Op::SqrtOnePlusSq(r(a)),
            Op::Sin(a) => Op::Sin(r(a)),
            Op::Cos(a) => Op::Cos(r(a)),
            Op::Affine(a, k) => Op::Affine(r(a), k),
        };
        match op {
            Op::Div(a, b) if vals[b].abs() < 0.2 => op = Op::Mul(a, b),
            Op::Pow(a, k) if k < 0 && vals[a].abs() < 0.2 => op = Op::Pow(a, -k),
            _ => {}
        }
        let mut v = apply_f64(op, &vals);
        if v.is_nan() || v.abs() >= 1e3 {
            let a = match op {
                Op::Add(a, _) | Op::Sub(a, _) | Op::Mul(a, _) | Op::Div(a, _) => a,
                Op::Pow(a, _) | Op::SqrtOnePlusSq(a) | Op::Sin(a) | Op::Cos(a) => a,
                Op::Affine(a, _) => a,
            };
            op = Op::Sin(a);
            v = apply_f64(op, &vals);
        }
        vals.push(v);
        out.push(op);
    }
    out
}

fn apply_f64(op: Op, v: &[f64]) -> f64 {
    match op {
        Op::Add(a, b) => v[a] + v[b],
        Op::Sub(a, b) => v[a] - v[b],
        Op::Mul(a, b) => v[a] * v[b],
        Op::Div(a, b) => v[a] / v[b],
        Op::Pow(a, k) => v[a].powi(k),
        Op::SqrtOnePlusSq(a) => (1.0 + v[a] * v[a]).sqrt(),
        Op::Sin(a) => v[a].sin(),
        Op::Cos(a) => v[a].cos(),
        Op::Affine(a, k) => f64::from(k) / 3.0 * v[a] + 0.5,
    }
}

/// All node values in plain f64.
fn run_f64(ops: &[Op], p: &[f64; 3]) -> Vec<f64> {
    let mut vals: Vec<f64> = (0..N_LEAVES).map(|i| leaf_f64(i, p)).collect();
    for &op in ops {
        let v = apply_f64(op, &vals);
        vals.push(v);
    }
    vals
}

/// All nodes through the CAS; `swap` commutes the operands of + and ·.
fn run_cas(c: &mut Ctx, ops: &[Op], swap: bool) -> Vec<Expr> {
    let mut es: Vec<Expr> = VARS.iter().map(|n| c.symbol(n)).collect();
    let two = c.int(2);
    es.push(two);
    es.push(c.pi());
    for &op in ops {
        let e = match op {
            Op::Add(a, b) if swap => c.add(es[b], es[a]),
            Op::Add(a, b) => c.add(es[a], es[b]),
            Op::Sub(a, b) => c.sub(es[a], es[b]),
            Op::Mul(a, b) if swap => c.mul(es[b], es[a]),
            Op::Mul(a, b) => c.mul(es[a], es[b]),
            Op::Div(a, b) => c.div(es[a], es[b]).unwrap(),
            Op::Pow(a, k) => c.pow(es[a], k).unwrap(),
            Op::SqrtOnePlusSq(a) => {
                let one = c.one();
                let sq = c.mul(es[a], es[a]);
                let s = c.add(one, sq);
                c.sqrt(s)
            }
            Op::Sin(a) => c.sin(es[a]),
            Op::Cos(a) => c.cos(es[a]),
            Op::Affine(a, k) => {
                let q = c.rational(i128::from(k), 3).unwrap();
                let h = c.rational(1, 2).unwrap();
                let t = c.mul(q, es[a]);
                c.add(t, h)
            }
        };
        es.push(e);
    }
    es
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-1.5f64..1.5, -1.5f64..1.5, -1.5f64..1.5]
}

fn program() -> impl Strategy<Value = Vec<Op>> {
    prop::collection::vec(op_strategy(), 1..30)
}

fn bindings(c: &mut Ctx, p: &[f64; 3]) -> Vec<(Expr, f64)> {
    VARS.iter().zip(p).map(|(n, &v)| (c.symbol(n), v)).collect()
}

fn scale_of(vals: &[f64]) -> f64 {
    1.0 + vals.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn canonicalization_preserves_value(ops in program(), p in point()) {
        let ops = sanitize(&ops, &p);
        let want = run_f64(&ops, &p);
        let mut c = Ctx::new();
        let es = run_cas(&mut c, &ops, false);
        let b = bindings(&mut c, &p);
        let got = c.eval_many(&es, &b).unwrap();
        let tol = 1e-9 * scale_of(&want);
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            prop_assert!((g - w).abs() <= tol, "node {i}: {g} vs {w} ({})", c.display(es[i]));
        }
    }

    #[test]
    fn derivative_matches_finite_difference(ops in program(), p in point()) {
        let ops = sanitize(&ops, &p);
        let base = run_f64(&ops, &p);
        let mut c = Ctx::new();
        let es = run_cas(&mut c, &ops, false);
        let f = *es.last().unwrap();
        let b = bindings(&mut c, &p);
        for (k, var) in VARS.iter().enumerate() {
            let v = c.symbol(var);
            let d = c.diff(f, v).unwrap();
            let got = c.eval(d, &b).unwrap();
            // Richardson-extrapolated central difference, O(h^4).
            let fd = |h: f64| {
                let (mut pp, mut pm) = (p, p);
                pp[k] += h;
                pm[k] -= h;
                let fp = *run_f64(&ops, &pp).last().unwrap();
                let fm = *run_f64(&ops, &pm).last().unwrap();
                (fp - fm) / (2.0 * h)
            };
            // Richardson estimates at several step sizes; their spread estimates the
            // finite-difference error itself (large high derivatives near a guarded pole).
            let rich = |h: f64| (4.0 * fd(h / 2.0) - fd(h)) / 3.0;
            let rs: Vec<f64> = [1e-2, 1e-3, 1e-4].iter().map(|&h| rich(h)).collect();
            let tol = 1e-6 * (1.0 + rs[1].abs()) + 1e-9 * scale_of(&base);
            let ok = (0..2).any(|i| (got - rs[i]).abs() <= tol + 2.0 * (rs[i] - rs[i + 1]).abs());
            prop_assert!(ok, "d/d{var}: {got} vs fd {rs:?}");
        }
    }

    #[test]
    fn tape_matches_direct_evaluation(ops in program(), p in point()) {
        let ops = sanitize(&ops, &p);
        let mut c = Ctx::new();
        let mut es = run_cas(&mut c, &ops, false);
        let f = *es.last().unwrap();
        let inputs: Vec<Expr> = VARS.iter().map(|n| c.symbol(n)).collect();
        for &v in &inputs {
            let d = c.diff(f, v).unwrap();
            es.push(d);
        }
        let b = bindings(&mut c, &p);
        let want = c.eval_many(&es, &b).unwrap();
        let tape = Tape::lower(&c, &inputs, &es).unwrap();
        let mut out = vec![0.0; es.len()];
        let mut scratch = Vec::new();
        tape.eval(&p, &mut out, &mut scratch);
        let tol = 1e-10 * scale_of(&want);
        for (i, (g, w)) in out.iter().zip(&want).enumerate() {
            prop_assert!((g - w).abs() <= tol, "output {i}: tape {g} vs eval {w}");
        }
        // Register reuse never needs more registers than instructions.
        prop_assert!(tape.n_temps <= tape.instrs.len().max(1));
    }

    #[test]
    fn substitution_matches_evaluation_at_the_substituted_point(ops in program(), p in point()) {
        // x -> y/2 + 1/4 and z -> x (simultaneous: the new x is the old symbol x).
        let ops = sanitize(&ops, &p);
        let mut c = Ctx::new();
        let es = run_cas(&mut c, &ops, false);
        let f = *es.last().unwrap();
        let (x, y, z) = (c.symbol("x"), c.symbol("y"), c.symbol("z"));
        let half = c.rational(1, 2).unwrap();
        let quarter = c.rational(1, 4).unwrap();
        let hy = c.mul(half, y);
        let xr = c.add(hy, quarter);
        let g = c.substitute(f, &[(x, xr), (z, x)]);
        let q = [p[1] / 2.0 + 0.25, p[1], p[0]];
        let q_ops = sanitize(&ops, &q);
        // Only compare where sanitization made the same choices at both points.
        prop_assume!(q_ops.iter().zip(&ops).all(|(a, b)| format!("{a:?}") == format!("{b:?}")));
        let want = *run_f64(&ops, &q).last().unwrap();
        let b = bindings(&mut c, &p);
        let got = c.eval(g, &b).unwrap();
        let tol = 1e-9 * scale_of(&run_f64(&ops, &q));
        prop_assert!((got - want).abs() <= tol, "{got} vs {want}");
    }

    #[test]
    fn structurally_equal_inputs_intern_to_the_same_id(ops in program(), p in point()) {
        let ops = sanitize(&ops, &p);
        let mut c = Ctx::new();
        let a = run_cas(&mut c, &ops, false);
        let n = c.node_count();
        let b = run_cas(&mut c, &ops, false);
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(n, c.node_count(), "rebuilding created nodes");
        let s = run_cas(&mut c, &ops, true);
        prop_assert_eq!(&a, &s, "commuted operands gave different ids");
        // A fresh context with a different creation history prints the same.
        let mut d = Ctx::new();
        for v in VARS.iter().rev() {
            d.symbol(v);
        }
        let _ = run_cas(&mut d, &ops[..ops.len() / 2], true);
        let e = run_cas(&mut d, &ops, true);
        let (fa, fe) = (*a.last().unwrap(), *e.last().unwrap());
        prop_assert_eq!(c.display(fa), d.display(fe));
        prop_assert_eq!(c.dag_size(&[fa]), d.dag_size(&[fe]));
        // The printed form is faithful: parsing it back gives the same value. (Not always the
        // same node: `2*(a + b)/c` and `(2*a + 2*b)/c` are distinct canonical forms; numeric
        // coefficients are distributed over a sum only when it is the sole factor.)
        let shown = c.display(fa);
        if !shown.contains('…') {
            let back = cas_support::parse(&mut c, &shown).unwrap();
            let b = bindings(&mut c, &p);
            let (v1, v2) = (c.eval(fa, &b).unwrap(), c.eval(back, &b).unwrap());
            prop_assert!((v1 - v2).abs() <= 1e-9 * (1.0 + v1.abs()), "reparse of {}", shown);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// `decimal(x)` is exact where possible and every constant reaches the tape as exactly `x`.
    #[test]
    fn decimal_constants_round_trip(bits in any::<u64>(), small in -1.0e6f64..1.0e6) {
        for x in [f64::from_bits(bits), small] {
            prop_assume!(x.is_finite());
            let mut c = Ctx::new();
            let e = c.decimal(x).unwrap();
            prop_assert_eq!(c.constant_value(e).map(f64::to_bits), Some(x.to_bits()), "{}", x);
            let s = c.symbol("s");
            let f = c.mul(e, s);
            let tape = Tape::lower(&c, &[s], &[f, e]).unwrap();
            let mut out = [0.0; 2];
            tape.eval(&[1.0], &mut out, &mut Vec::new());
            prop_assert_eq!(out[1].to_bits(), x.to_bits());
            prop_assert_eq!(out[0], x);
        }
    }
}
