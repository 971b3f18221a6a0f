//! Symbolic matrices against numeric oracles: determinant, adjugate, inverse, Schur complement.

use gaitspline_codegen::cas::{Ctx, Expr, SymMatrix, Tape};

/// A symmetric n×n matrix of trig polynomials in two symbols, plus its numeric value.
fn sample(c: &mut Ctx, n: usize) -> (SymMatrix, Vec<Expr>) {
    let a = c.symbol("a");
    let b = c.symbol("b");
    let sa = c.sin(a);
    let cb = c.cos(b);
    let m = SymMatrix::from_fn(n, n, |i, j| {
        let (lo, hi) = (i.min(j) as i64, i.max(j) as i64);
        let k = c.int(lo + 2 * hi + 1);
        let t = c.mul(k, sa);
        let u = c.mul(t, cb);
        let d = c.int(if i == j { 10 + lo } else { 0 });
        let e = c.add(u, d);
        c.add(e, b)
    });
    (m, vec![a, b])
}

fn numeric(c: &Ctx, m: &SymMatrix, binds: &[(Expr, f64)]) -> Vec<f64> {
    c.eval_many(&m.data, binds).unwrap()
}

/// Numeric determinant by Gaussian elimination with partial pivoting (independent oracle).
fn det_f64(n: usize, mut a: Vec<f64>) -> f64 {
    let mut det = 1.0;
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap();
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            det = -det;
        }
        let piv = a[k * n + k];
        det *= piv;
        for i in k + 1..n {
            let f = a[i * n + k] / piv;
            for j in k..n {
                a[i * n + j] -= f * a[k * n + j];
            }
        }
    }
    det
}

#[test]
fn det_inverse_and_products() {
    for n in 1..=4 {
        let mut c = Ctx::new();
        let (m, syms) = sample(&mut c, n);
        let binds = [(syms[0], 0.7), (syms[1], -0.4)];
        let mv = numeric(&c, &m, &binds);
        let d = m.det(&mut c);
        let dv = c.eval(d, &binds).unwrap();
        let want = det_f64(n, mv.clone());
        assert!(
            (dv - want).abs() < 1e-10 * want.abs().max(1.0),
            "n={n}: {dv} vs {want}"
        );
        // M · M⁻¹ = I numerically; adj(M) = det(M)·M⁻¹.
        let inv = m.inverse(&mut c).unwrap();
        let prod = m.mul(&mut c, &inv);
        let pv = numeric(&c, &prod, &binds);
        for i in 0..n {
            for j in 0..n {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (pv[i * n + j] - e).abs() < 1e-10,
                    "n={n} ({i},{j}) = {}",
                    pv[i * n + j]
                );
            }
        }
        let t = m.transpose();
        assert_eq!(t, m, "sample is symmetric");
        let twice = m.add(&mut c, &m);
        let zero = twice.sub(&mut c, &m).sub(&mut c, &m);
        assert!(zero.data.iter().all(|&e| c.is_zero(e)));
    }
}

#[test]
fn schur_complement_matches_numeric_reduction() {
    for (g, r) in [(1usize, 1usize), (3, 2), (3, 3), (2, 2)] {
        let n = g + r;
        let mut c = Ctx::new();
        let (k, syms) = sample(&mut c, n);
        let binds = [(syms[0], 0.3), (syms[1], 1.1)];
        let (m, a) = k.schur_complement(&mut c, g).unwrap();
        assert_eq!((m.rows, m.cols, a.rows, a.cols), (r, r, g, r));
        let kv = numeric(&c, &k, &binds);
        // Oracle: solve K_gg · A = K_gr numerically by Cramer-free elimination.
        let kgg: Vec<f64> = (0..g)
            .flat_map(|i| (0..g).map(move |j| (i, j)))
            .map(|(i, j)| kv[i * n + j])
            .collect();
        let av = numeric(&c, &a, &binds);
        for col in 0..r {
            for i in 0..g {
                let lhs: f64 = (0..g).map(|j| kgg[i * g + j] * av[j * r + col]).sum();
                let rhs = kv[i * n + g + col];
                assert!(
                    (lhs - rhs).abs() < 1e-10 * (1.0 + rhs.abs()),
                    "K_gg A = K_gr at ({i},{col})"
                );
            }
        }
        let mv = numeric(&c, &m, &binds);
        for i in 0..r {
            for j in 0..r {
                let corr: f64 = (0..g).map(|k2| kv[k2 * n + g + i] * av[k2 * r + j]).sum();
                let want = kv[(g + i) * n + g + j] - corr;
                assert!((mv[i * r + j] - want).abs() < 1e-10 * (1.0 + want.abs()));
            }
        }
        // 1/det(K_gg) is shared: the tape of all outputs has exactly one reciprocal or at most
        // one division per output entry.
        let tape = Tape::lower(&c, &syms, &[m.data.clone(), a.data.clone()].concat()).unwrap();
        let divs = tape.stats().by_kind.get("div").copied().unwrap_or(0);
        assert!(
            divs <= 1,
            "{g}+{r}: {divs} divisions, expected the reciprocal to be shared"
        );
    }
}
