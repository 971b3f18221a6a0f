//! Hand-built metrics and numerical helpers shared by the geometry tests.
#![allow(dead_code)]

use gaitspline_codegen::cas::{Ctx, Expr, SymMatrix};
use gaitspline_codegen::geometry::{self, DerivedGeometry, Field, GeometryInput, Level, Store};

/// A symbolic test system.
pub struct System {
    pub ctx: Ctx,
    pub shape: Vec<Expr>,
    pub metric: SymMatrix,
    pub connection: SymMatrix,
}

impl System {
    pub fn derive(&mut self, cometric: &[Vec<f64>]) -> DerivedGeometry {
        let input = GeometryInput {
            shape: &self.shape,
            metric: &self.metric,
            connection: &self.connection,
            cometric,
        };
        geometry::derive(&mut self.ctx, &input).expect("derivation")
    }
    pub fn n(&self) -> usize {
        self.shape.len()
    }
}

pub fn identity(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

fn shape(ctx: &mut Ctx, n: usize) -> Vec<Expr> {
    (0..n).map(|k| ctx.symbol(&format!("a{}", k + 1))).collect()
}

fn finish(mut ctx: Ctx, shape: Vec<Expr>, entries: Vec<Expr>) -> System {
    let n = shape.len();
    let metric = SymMatrix {
        rows: n,
        cols: n,
        data: entries,
    };
    let connection = SymMatrix::zeros(&mut ctx, 3, n);
    System {
        ctx,
        shape,
        metric,
        connection,
    }
}

/// The unit 2-sphere, g = diag(1, sin²θ).
pub fn sphere2() -> System {
    let mut ctx = Ctx::new();
    let s = shape(&mut ctx, 2);
    let sn = ctx.sin(s[0]);
    let s2 = ctx.pow(sn, 2).unwrap();
    let z = ctx.zero();
    let one = ctx.one();
    finish(ctx, s, vec![one, z, z, s2])
}

/// The unit 3-sphere, g = diag(1, sin²a, sin²a sin²b).
pub fn sphere3() -> System {
    let mut ctx = Ctx::new();
    let s = shape(&mut ctx, 3);
    let sa = ctx.sin(s[0]);
    let sa2 = ctx.pow(sa, 2).unwrap();
    let sb = ctx.sin(s[1]);
    let sb2 = ctx.pow(sb, 2).unwrap();
    let g22 = ctx.mul(sa2, sb2);
    let z = ctx.zero();
    let one = ctx.one();
    finish(ctx, s, vec![one, z, z, z, sa2, z, z, z, g22])
}

/// The hyperbolic plane (upper half plane), g = (dx² + dy²)/y², K = −1.
pub fn hyperbolic() -> System {
    let mut ctx = Ctx::new();
    let s = shape(&mut ctx, 2);
    let g = ctx.pow(s[1], -2).unwrap();
    let z = ctx.zero();
    finish(ctx, s, vec![g, z, z, g])
}

/// The closed-form test metric g = [[2+cos a2, ½+¼cos(a1+a2)], [·, 2+cos a1]].
pub fn test_metric() -> System {
    let mut ctx = Ctx::new();
    let s = shape(&mut ctx, 2);
    let two = ctx.int(2);
    let c2 = ctx.cos(s[1]);
    let g00 = ctx.add(two, c2);
    let c1 = ctx.cos(s[0]);
    let g11 = ctx.add(two, c1);
    let sum = ctx.add(s[0], s[1]);
    let c12 = ctx.cos(sum);
    let q = ctx.rational(1, 4).unwrap();
    let h = ctx.rational(1, 2).unwrap();
    let t = ctx.mul(q, c12);
    let g01 = ctx.add(h, t);
    finish(ctx, s, vec![g00, g01, g01, g11])
}

/// A generic dense n-dimensional metric: gᵢⱼ = (n+1) δᵢⱼ + ½ cos(c_ij · r + i) + ¼ sin(rᵢ rⱼ)
/// style couplings, positive definite near the origin (diagonally dominant).
pub fn dense(n: usize) -> System {
    let mut ctx = Ctx::new();
    let s = shape(&mut ctx, n);
    let mut data = vec![ctx.zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let mut terms = Vec::new();
            if i == j {
                terms.push(ctx.int(n as i64 + 2));
            }
            // a linear form in the shape
            let mut lin = Vec::new();
            for (k, &x) in s.iter().enumerate() {
                let c = ctx
                    .rational(((i + 2 * j + 3 * k) % 5) as i128 - 2, 3)
                    .unwrap();
                lin.push(ctx.mul(c, x));
            }
            let phase = ctx.int(i as i64 + j as i64);
            lin.push(phase);
            let l = ctx.sum(&lin);
            let cl = ctx.cos(l);
            let half = ctx.rational(1, 2).unwrap();
            terms.push(ctx.mul(half, cl));
            let prod = ctx.mul(s[i], s[j]);
            let sp = ctx.sin(prod);
            let q = ctx.rational(1, 4).unwrap();
            terms.push(ctx.mul(q, sp));
            let e = ctx.sum(&terms);
            data[i * n + j] = e;
            data[j * n + i] = e;
        }
    }
    finish(ctx, s, data)
}

/// A deterministic pseudo-random number in [lo, hi).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn point(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.next(lo, hi)).collect()
    }
}

/// Evaluate everything with the interpreter.
pub fn eval(geo: &DerivedGeometry, r: &[f64]) -> Store {
    geo.interpret(r, Level::Effort).expect("interpretation")
}

/// `t[idx]` for a field with row-major layout.
pub fn at(store: &Store, n: usize, f: Field, idx: &[usize]) -> f64 {
    store.get(n, &gaitspline_codegen::geometry::Slot::new(f, idx))
}

/// Covariant Riemann Rm_ijkl = g_lm R_ijk^m from the interpreter's fields.
pub fn rm(store: &Store, n: usize, i: usize, j: usize, k: usize, l: usize) -> f64 {
    (0..n)
        .map(|m| at(store, n, Field::G, &[l, m]) * at(store, n, Field::Riemann, &[m, i, j, k]))
        .sum()
}

/// The largest absolute value in a slice, NaN when any entry is NaN (`f64::max` alone would
/// skip it and let a NaN pass a check).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| {
        if m.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}
