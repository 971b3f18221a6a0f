//! Quick smoke checks of the CAS kernel's canonical forms (the full table is in cas_canonical.rs).

use gaitspline_codegen::cas::{Ctx, Tape};

#[test]
fn smoke() {
    let mut c = Ctx::new();
    let x = c.symbol("x");
    let y = c.symbol("y");
    let e = c.add(x, x);
    assert_eq!(c.display(e), "2*x");
    let e = c.mul(x, x);
    assert_eq!(c.display(e), "x^2");
    let xy = c.mul(x, y);
    let e = c.div(xy, x).unwrap();
    assert_eq!(e, y);
    let s = c.sin(x);
    let s2 = c.pow(s, 2).unwrap();
    let co = c.cos(x);
    let c2 = c.pow(co, 2).unwrap();
    let e = c.add(s2, c2);
    assert_eq!(c.display(e), "1");
    let e = c.sub(xy, xy);
    assert!(c.is_zero(e));
    let p = c.product(&[x, y, s]);
    let d = c.diff(p, x).unwrap();
    println!("{}", c.display(d));
    let t = Tape::lower(&c, &[x, y], &[d, p]).unwrap();
    println!("{:?}", t);
    let mut out = [0.0; 2];
    t.eval(&[0.3, 0.7], &mut out, &mut Vec::new());
    let v = c.eval_many(&[d, p], &[(x, 0.3), (y, 0.7)]).unwrap();
    assert!((out[0] - v[0]).abs() < 1e-14 && (out[1] - v[1]).abs() < 1e-14);
}
