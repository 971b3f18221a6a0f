//! Growth tests: sharing keeps derivatives linear in size, and deep graphs never touch the
//! (default 2 MiB) thread stack.

use gaitspline_codegen::cas::{Ctx, Tape};

/// d/dx Π_{i=1}^{200} (1 + x/i) has O(200) distinct DAG nodes and the right value.
#[test]
fn derivative_of_200_factor_product_is_linear() {
    const N: i64 = 200;
    let mut c = Ctx::new();
    let x = c.symbol("x");
    let factors: Vec<_> = (1..=N)
        .map(|i| {
            let k = c.rational(1, i128::from(i)).unwrap();
            let one = c.one();
            let t = c.mul(k, x);
            c.add(one, t)
        })
        .collect();
    let p = c.product(&factors);
    let d = c.diff(p, x).unwrap();
    let size = c.dag_size(&[d]);
    assert!(size < 10 * N as usize, "derivative DAG has {size} nodes");
    // Value check against the closed form P'(x)/P(x) = Σ 1/(x+i) at x = 0.5.
    let x0 = 0.5;
    let v = c.eval(d, &[(x, x0)]).unwrap();
    let pv = c.eval(p, &[(x, x0)]).unwrap();
    let expect = pv * (1..=N).map(|i| 1.0 / (x0 + i as f64)).sum::<f64>();
    assert!(((v - expect) / expect).abs() < 1e-12, "{v} vs {expect}");
    // The tape agrees too.
    let t = Tape::lower(&c, &[x], &[d]).unwrap();
    let mut out = [0.0];
    t.eval(&[x0], &mut out, &mut Vec::new());
    assert!(((out[0] - expect) / expect).abs() < 1e-12);
}

/// A chain `e_{k+1} = x + sin(e_k)/2`, 2.5·10⁵ deep, built, differentiated, substituted,
/// lowered, evaluated and printed inside a thread with a 2 MiB stack: a recursive walk would need
/// at least 8 bytes of stack per level, so any recursion overflows long before the end.
#[test]
fn chain_of_a_quarter_million_in_a_2mib_stack() {
    let h = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(|| {
            const DEPTH: usize = 250_000;
            let mut c = Ctx::new();
            let x = c.symbol("x");
            let half = c.rational(1, 2).unwrap();
            let mut e = x;
            for _ in 0..DEPTH {
                let s = c.sin(e);
                let hs = c.mul(half, s);
                e = c.add(x, hs);
            }
            let d = c.diff(e, x).unwrap();
            assert!(c.dag_size(&[e]) > DEPTH);
            // Oracle: iterate the recurrence and its derivative in f64.
            let x0 = 0.3;
            let (mut v, mut dv): (f64, f64) = (x0, 1.0);
            for _ in 0..DEPTH {
                dv = 1.0 + 0.5 * v.cos() * dv;
                v = x0 + 0.5 * v.sin();
            }
            let got = c.eval_many(&[e, d], &[(x, x0)]).unwrap();
            assert!((got[0] - v).abs() < 1e-9 && (got[1] - dv).abs() < 1e-9);
            let t = Tape::lower(&c, &[x], &[e, d]).unwrap();
            let mut out = [0.0; 2];
            t.eval(&[x0], &mut out, &mut Vec::new());
            assert!(
                (out[0] - v).abs() < 1e-9 && (out[1] - dv).abs() < 1e-9,
                "{out:?} vs {v} {dv}"
            );
            assert!(t.n_temps < 16, "temporaries not reused: {}", t.n_temps);
            let y = c.symbol("y");
            let ey = c.substitute(e, &[(x, y)]);
            let vy = c.eval(ey, &[(y, x0)]).unwrap();
            assert!((vy - v).abs() < 1e-9);
            // Printing is bounded (truncated), not a stack overflow.
            let s = c.display(e);
            assert!(s.len() <= gaitspline_codegen::cas::MAX_DISPLAY_LEN);
        })
        .unwrap();
    h.join().unwrap();
}
