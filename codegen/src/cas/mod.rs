//! The computer algebra kernel: an interned expression arena with canonical constructors, exact
//! rationals, memoized differentiation, substitution, evaluation, lowering to a three-address
//! tape (with its interpreter) and small symbolic matrices.
//!
//! ```
//! use gaitspline_codegen::cas::{Ctx, Tape};
//! let mut ctx = Ctx::new();
//! let x = ctx.symbol("x");
//! let s = ctx.sin(x);
//! let s2 = ctx.pow(s, 2).unwrap();
//! let c = ctx.cos(x);
//! let c2 = ctx.pow(c, 2).unwrap();
//! let two_x = ctx.add(x, x);
//! let e = ctx.sum(&[s2, c2, two_x]);
//! assert_eq!(ctx.display(e), "2*x + 1");
//! let de = ctx.diff(e, x).unwrap();
//! assert_eq!(ctx.display(de), "2");
//! let tape = Tape::lower(&ctx, &[x], &[e]).unwrap();
//! let mut out = [0.0];
//! tape.eval(&[0.25], &mut out, &mut Vec::new());
//! assert_eq!(out[0], 1.5);
//! ```
//!
//! Invariants: no traversal recurses (graphs 2.5·10⁵ deep pass in a 2 MiB stack); ids never decide printed or
//! emitted order; simplification is local and happens at construction only.

mod build;
mod diff;
mod display;
mod error;
mod eval;
mod expr;
mod hash;
mod linked;
mod matrix;
mod program;
mod rational;
mod subst;
mod tape;

pub use display::MAX_DISPLAY_LEN;
pub use error::CasError;
pub use expr::{Ctx, Expr, Node};
pub use linked::{Linked, Linker, Reg, F64_REGISTERS};
pub use matrix::SymMatrix;
pub use program::{F64Arithmetic, Program, Site, TapeArithmetic, TapeError};
pub use rational::{Num, Rational};
pub use tape::{Instr, Op, Operand, Tape, TapeStats};
