//! A reference problem shared by the CAS bench and the tape-statistics snapshot: an expression
//! shaped like a swimmer metric. A symmetric (3+s)×(3+s) matrix K of trig polynomials in `s`
//! shape angles, its Schur complement M = K_rr − K_grᵀ K_gg⁻¹ K_gr (and A = K_gg⁻¹ K_gr), all
//! first and second derivatives of M with respect to the shape angles, lowered to one tape.

#![allow(dead_code)]

use gaitspline_codegen::cas::{Ctx, Expr, SymMatrix, Tape};

/// K for `s` shape angles: entries are sums over "links" k of rational multiples of
/// cos(φ_k)·cos(φ_m), sin(φ_k)·cos(φ_m), sin(φ_k)·sin(φ_m) with φ_k = r_1 + … + r_k, like
/// the pulled-back link metrics of an N-link chain.
pub fn metric(c: &mut Ctx, s: usize) -> (SymMatrix, Vec<Expr>) {
    let r: Vec<Expr> = (1..=s).map(|i| c.symbol(&format!("r{i}"))).collect();
    let mut phi = vec![c.zero()];
    for &ri in &r {
        let last = *phi.last().unwrap_or(&ri);
        phi.push(c.add(last, ri));
    }
    let cs: Vec<Expr> = phi.iter().map(|&p| c.cos(p)).collect();
    let sn: Vec<Expr> = phi.iter().map(|&p| c.sin(p)).collect();
    let n = 3 + s;
    let mut k = SymMatrix::zeros(c, n, n);
    for i in 0..n {
        for j in i..n {
            let mut terms = Vec::new();
            for l in 0..=s {
                for m in 0..=s {
                    if (i + j + l + m) % 3 == 0 || (l > i.min(s) && m > j.min(s)) {
                        continue;
                    }
                    let w = c
                        .rational((1 + i + j + l) as i128, (2 + m) as i128)
                        .unwrap_or(cs[0]);
                    let f = match (i + l + m) % 3 {
                        0 => c.mul(cs[l], cs[m]),
                        1 => c.mul(sn[l], cs[m]),
                        _ => c.mul(sn[l], sn[m]),
                    };
                    terms.push(c.mul(w, f));
                }
            }
            if i == j {
                terms.push(c.int(4 + i as i64));
            }
            let e = c.sum(&terms);
            k.set(i, j, e);
            k.set(j, i, e);
        }
    }
    (k, r)
}

/// The full pipeline; returns the tape.
pub fn pipeline(s: usize) -> Tape {
    let mut c = Ctx::new();
    let (k, r) = metric(&mut c, s);
    let (m, a) = k.schur_complement(&mut c, 3).expect("K_gg invertible");
    let mut outs: Vec<Expr> = m.data.clone();
    outs.extend(&a.data);
    for i in 0..s {
        for j in i..s {
            let e = m.get(i, j);
            for (p, &rp) in r.iter().enumerate() {
                let d = c.diff(e, rp).expect("symbol");
                outs.push(d);
                for &rq in &r[p..] {
                    outs.push(c.diff(d, rq).expect("symbol"));
                }
            }
        }
    }
    Tape::lower(&c, &r, &outs).expect("lowering")
}
