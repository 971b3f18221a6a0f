//! Unit tests of the linked program and its `f64` interpreter.

use super::*;
use crate::cas::{Ctx, F64Arithmetic};

/// Two tapes in sequence: `u = sin(x)·y − x/y + 3 + y⁵ − x⁻²`, `v = 2x`, then
/// `w = u·v − cos(u)`, `z = −u`, `c = 7` on `(u, v)`.
fn tapes() -> (Tape, Tape) {
    let mut ctx = Ctx::new();
    let x = ctx.symbol("x");
    let y = ctx.symbol("y");
    let s = ctx.sin(x);
    let sy = ctx.mul(s, y);
    let yi = ctx.pow(y, -1).unwrap();
    let q0 = ctx.mul(x, yi);
    let m1 = ctx.int(-1);
    let q = ctx.mul(m1, q0);
    let three = ctx.int(3);
    let y5 = ctx.pow(y, 5).unwrap();
    let xm2 = ctx.pow(x, -2).unwrap();
    let nxm2 = ctx.mul(m1, xm2);
    let u = ctx.sum(&[sy, q, three, y5, nxm2]);
    let two = ctx.int(2);
    let v = ctx.mul(two, x);
    let first = Tape::lower(&ctx, &[x, y], &[u, v]).unwrap();
    let mut c2 = Ctx::new();
    let u = c2.symbol("u");
    let v = c2.symbol("v");
    let uv = c2.mul(u, v);
    let cu = c2.cos(u);
    let m1 = c2.int(-1);
    let ncu = c2.mul(m1, cu);
    let w = c2.add(uv, ncu);
    let z = c2.mul(m1, u);
    let seven = c2.int(7);
    let second = Tape::lower(&c2, &[u, v], &[w, z, seven]).unwrap();
    (first, second)
}

fn reference(first: &Tape, second: &Tape, x: f64, y: f64) -> Vec<f64> {
    let mut uv = [0.0; 2];
    first.eval(&[x, y], &mut uv, &mut Vec::new());
    let mut out = [0.0; 3];
    second.eval(&uv, &mut out, &mut Vec::new());
    let mut all = uv.to_vec();
    all.extend(out);
    all
}

/// The two tapes of [`tapes`] linked, one segment each: the program, its inputs `x`, `y`, and
/// the registers of `u, v, w, z, c`.
fn linked_pair(first: &Tape, second: &Tape) -> (Linked, [Reg; 2], Vec<Reg>) {
    let mut lk = Linker::new();
    let x = lk.input();
    let y = lk.input();
    let uv = lk.append(first, &[x, y]).unwrap();
    assert_eq!(lk.mark(), 0);
    let out = lk.append(second, &uv).unwrap();
    assert_eq!(lk.mark(), 1);
    let p = lk.finish();
    assert_eq!(p.segments(), 2);
    assert!(p.has_f64_form());
    (p, [x, y], uv.iter().chain(&out).copied().collect())
}

#[test]
fn linked_tapes_equal_the_tapes_run_one_by_one_bit_for_bit() {
    let (first, second) = tapes();
    let (p, [x, y], regs_of) = linked_pair(&first, &second);
    for (xv, yv) in [(0.7, -1.3), (-2.0, 0.4), (1e-3, 5.0)] {
        let want = reference(&first, &second, xv, yv);
        // Generic interpreter.
        let mut regs = vec![0.0; p.n_registers()];
        p.load_constants::<F64Arithmetic>(&mut regs).unwrap();
        regs[p.index(x)] = xv;
        regs[p.index(y)] = yv;
        p.run_segment::<F64Arithmetic>(0, &mut regs).unwrap();
        p.run_segment::<F64Arithmetic>(1, &mut regs).unwrap();
        let got: Vec<f64> = regs_of.iter().map(|&r| regs[p.index(r)]).collect();
        assert_eq!(
            got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "generic {got:?} vs {want:?}"
        );
        // Branch-free f64 interpreter.
        let mut fr: Box<[f64; F64_REGISTERS]> = vec![f64::NAN; F64_REGISTERS]
            .into_boxed_slice()
            .try_into()
            .unwrap();
        p.load_constants_f64(&mut fr);
        fr[p.index(x)] = xv;
        fr[p.index(y)] = yv;
        p.run_segment_f64(0, &mut fr).unwrap();
        p.run_segment_f64(1, &mut fr).unwrap();
        let got: Vec<f64> = regs_of.iter().map(|&r| fr[p.index(r)]).collect();
        assert_eq!(
            got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "f64 form {got:?} vs {want:?}"
        );
    }
}

/// A product written over its own operand (`t = ⅔ · t`, the temporary of `sin x` reused in
/// place) and read once by a sum is fused like any other: one instruction fewer, the same bits.
#[test]
fn a_product_over_its_own_operand_is_fused() {
    let mut ctx = Ctx::new();
    let x = ctx.symbol("x");
    let y = ctx.symbol("y");
    let s = ctx.sin(x);
    let k = ctx.rational(2, 3).unwrap();
    let ks = ctx.mul(k, s);
    let c = ctx.cos(y);
    let u = ctx.add(ks, c);
    let tape = Tape::lower(&ctx, &[x, y], &[u]).unwrap();
    let mut lk = Linker::new();
    let (xr, yr) = (lk.input(), lk.input());
    let out = lk.append(&tape, &[xr, yr]).unwrap();
    lk.mark();
    let p = lk.finish();
    // sin, cos and the fused ⅔ · t + cos y: the product is gone
    assert_eq!(p.f64_len(), Some(3), "{tape:?}");
    let mut fr: Box<[f64; F64_REGISTERS]> = vec![f64::NAN; F64_REGISTERS]
        .into_boxed_slice()
        .try_into()
        .unwrap();
    p.load_constants_f64(&mut fr);
    for (xv, yv) in [(0.3, -1.1), (2.0, 0.5)] {
        fr[p.index(xr)] = xv;
        fr[p.index(yr)] = yv;
        p.run_segment_f64(0, &mut fr).unwrap();
        let mut want = [0.0];
        tape.eval(&[xv, yv], &mut want, &mut Vec::new());
        assert_eq!(fr[p.index(out[0])].to_bits(), want[0].to_bits());
    }
}

/// A value with one derivative: enough to tell the unrolled loop's lanes from the generic ones.
#[derive(Clone, Copy, Debug)]
struct Tangent;

impl TapeArithmetic for Tangent {
    type Value = (f64, f64);
    fn constant(c: f64) -> (f64, f64) {
        (c, 0.0)
    }
    fn add(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        (a.0 + b.0, a.1 + b.1)
    }
    fn sub(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        (a.0 - b.0, a.1 - b.1)
    }
    fn mul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        (a.0 * b.0, a.1 * b.0 + a.0 * b.1)
    }
    fn div(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        let q = a.0 / b.0;
        (q, (a.1 - q * b.1) / b.0)
    }
    fn scale(a: (f64, f64), c: f64) -> (f64, f64) {
        (a.0 * c, a.1 * c)
    }
    fn neg(a: (f64, f64)) -> (f64, f64) {
        (-a.0, -a.1)
    }
    fn sqrt(a: (f64, f64)) -> (f64, f64) {
        let s = a.0.sqrt();
        (s, a.1 * 0.5 / s)
    }
    fn sin(a: (f64, f64)) -> (f64, f64) {
        (a.0.sin(), a.1 * a.0.cos())
    }
    fn cos(a: (f64, f64)) -> (f64, f64) {
        (a.0.cos(), -a.1 * a.0.sin())
    }
    fn powi(a: (f64, f64), n: i32) -> (f64, f64) {
        (a.0.powi(n), a.1 * f64::from(n) * a.0.powi(n - 1))
    }
}

/// The unrolled loop in a generic arithmetic: in `f64` bit for bit the generic interpreter, in
/// a derivative arithmetic the same values and derivatives to rounding (integer powers become
/// products there).
#[test]
fn unrolled_loop_equals_the_generic_interpreter() {
    let (first, second) = tapes();
    let (p, [x, y], regs_of) = linked_pair(&first, &second);
    fn run<A: TapeArithmetic>(
        p: &Linked,
        inputs: [(Reg, A::Value); 2],
        unrolled: bool,
        zero: A::Value,
    ) -> Vec<A::Value> {
        let mut regs = vec![zero; p.n_registers()];
        p.load_constants::<A>(&mut regs).unwrap();
        for (r, v) in inputs {
            regs[p.index(r)] = v;
        }
        for k in 0..p.segments() {
            if unrolled {
                p.run_segment_unrolled::<A>(k, &mut regs).unwrap();
            } else {
                p.run_segment::<A>(k, &mut regs).unwrap();
            }
        }
        regs
    }
    for (xv, yv) in [(0.7, -1.3), (-2.0, 0.4), (1e-3, 5.0)] {
        let a = run::<F64Arithmetic>(&p, [(x, xv), (y, yv)], false, 0.0);
        let b = run::<F64Arithmetic>(&p, [(x, xv), (y, yv)], true, f64::NAN);
        for &r in &regs_of {
            let (u, v) = (a[p.index(r)], b[p.index(r)]);
            assert_eq!(u.to_bits(), v.to_bits(), "f64 at ({xv}, {yv}): {u} vs {v}");
        }
        // d/dx along (1, 0.5)
        let seeds = [(x, (xv, 1.0)), (y, (yv, 0.5))];
        let a = run::<Tangent>(&p, seeds, false, (0.0, 0.0));
        let b = run::<Tangent>(&p, seeds, true, (f64::NAN, f64::NAN));
        // every output but the constant `c = 7` (the last) depends on the seed
        for (i, &r) in regs_of.iter().enumerate() {
            let (u, v) = (a[p.index(r)], b[p.index(r)]);
            assert_eq!(u.0.to_bits(), v.0.to_bits(), "value at ({xv}, {yv})");
            assert_eq!(
                u.1 == 0.0,
                i + 1 == regs_of.len(),
                "derivative {i}: {}",
                u.1
            );
            assert!(
                (u.1 - v.1).abs() <= 1e-13 * (1.0 + u.1.abs()),
                "derivative at ({xv}, {yv}): {} vs {}",
                u.1,
                v.1
            );
        }
    }
}

#[test]
fn unrolled_powers_equal_powi_bit_for_bit() {
    for n in [-9, -2, -1, 0, 1, 2, 3, 4, 5, 7, 8, 13, 31, 64, 1000] {
        let mut ctx = Ctx::new();
        let x = ctx.symbol("x");
        let e = ctx.pow(x, n).unwrap();
        let Ok(tape) = Tape::lower(&ctx, &[x], &[e]) else {
            continue;
        };
        let mut lk = Linker::new();
        let xr = lk.input();
        let out = lk.append(&tape, &[xr]).unwrap();
        lk.mark();
        let p = lk.finish();
        let mut fr: Box<[f64; F64_REGISTERS]> = vec![0.0; F64_REGISTERS]
            .into_boxed_slice()
            .try_into()
            .unwrap();
        p.load_constants_f64(&mut fr);
        for xv in [0.7_f64, -1.3, 1.0000001, -0.0, 3.5] {
            fr[p.index(xr)] = xv;
            p.run_segment_f64(0, &mut fr).unwrap();
            let mut want = [0.0];
            tape.eval(&[xv], &mut want, &mut Vec::new());
            let got = fr[p.index(out[0])];
            assert!(
                got.to_bits() == want[0].to_bits() || (got.is_nan() && want[0].is_nan()),
                "x^{n} at {xv}: {got} vs {}",
                want[0]
            );
        }
    }
    // Direct unrolling, also for exponents the CAS never produces.
    for n in [-7, -1, 0, 1, 2, 3, 6, 11, 100, i32::MAX, i32::MIN] {
        let mut enc = Encoder::new(2, 3, 4);
        let used = unroll_powi(n, 0, 1, 8, &mut enc);
        enc.mark();
        assert!(used <= 64);
        let fast = enc.finish(8 + used).expect("fits");
        let mut r: Box<[f64; F64_REGISTERS]> = vec![0.0; F64_REGISTERS]
            .into_boxed_slice()
            .try_into()
            .unwrap();
        for xv in [0.9999_f64, -1.0001, 1.5] {
            r[0] = xv;
            r[2] = 1.0;
            r[3] = -1.0;
            r[4] = -0.0;
            fast.run::<F64Arithmetic, _>(0, &mut *r);
            let want = xv.powi(n);
            assert!(
                r[1].to_bits() == want.to_bits() || (r[1].is_nan() && want.is_nan()),
                "x^{n} at {xv}: {} vs {want}",
                r[1]
            );
        }
    }
}

#[test]
fn malformed_tapes_and_wrong_inputs_are_errors() {
    let (first, _) = tapes();
    let mut lk = Linker::new();
    let x = lk.input();
    assert_eq!(
        lk.append(&first, &[x]),
        Err(TapeError::Inputs {
            expected: 2,
            got: 1
        })
    );
    let mut bad = first.clone();
    let k = bad.instrs.iter().position(|i| i.op.is_binary()).unwrap();
    bad.instrs[k].b = None;
    let y = lk.input();
    assert!(matches!(
        lk.append(&bad, &[x, y]),
        Err(TapeError::MissingOperand { .. })
    ));
    let p = lk.finish();
    assert_eq!(p.segments(), 0);
    let mut short = vec![0.0; p.n_registers().saturating_sub(1)];
    if p.n_registers() > 0 {
        assert!(p.run_segment::<F64Arithmetic>(0, &mut short).is_err());
    }
}
