//! Test support shared by the `cas_*` integration tests: a tiny infix parser (shunting-yard,
//! iterative) producing reverse Polish notation, which can be built into CAS expressions or
//! evaluated directly in `f64` (the independent oracle for canonicalization).

#![allow(dead_code)]

use gaitspline_codegen::cas::{CasError, Ctx, Expr};

/// One RPN item.
#[derive(Clone, Debug, PartialEq)]
pub enum Rpn {
    /// Integer or decimal literal (text kept for exact construction).
    Num(String),
    /// Identifier (symbol) or `pi`.
    Ident(String),
    /// Binary operator `+ - * / ^`.
    Bin(char),
    /// Unary minus.
    Neg,
    /// `sin`, `cos`, `sqrt`.
    Func(String),
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(String),
    Ident(String),
    Op(char),
    LParen,
    RParen,
}

fn lex(s: &str) -> Vec<Tok> {
    let cs: Vec<char> = s.chars().collect();
    let mut i = 0;
    let mut out = Vec::new();
    while i < cs.len() {
        let c = cs[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let st = i;
            while i < cs.len() && (cs[i].is_ascii_digit() || cs[i] == '.' || cs[i] == 'e') {
                // An exponent sign belongs to the literal (`1e-7`).
                if cs[i] == 'e' && matches!(cs.get(i + 1), Some('-') | Some('+')) {
                    i += 1;
                }
                i += 1;
            }
            out.push(Tok::Num(cs[st..i].iter().collect()));
        } else if c.is_alphabetic() || c == '_' {
            let st = i;
            while i < cs.len() && (cs[i].is_alphanumeric() || cs[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(cs[st..i].iter().collect()));
        } else if c == '(' {
            out.push(Tok::LParen);
            i += 1;
        } else if c == ')' {
            out.push(Tok::RParen);
            i += 1;
        } else {
            out.push(Tok::Op(c));
            i += 1;
        }
    }
    out
}

#[derive(Clone, Debug, PartialEq)]
enum StackOp {
    Bin(char),
    Neg,
    Func(String),
    LParen,
}

fn prec(o: &StackOp) -> (u8, bool) {
    // (precedence, right associative)
    match o {
        StackOp::Bin('+') | StackOp::Bin('-') => (1, false),
        StackOp::Bin('*') | StackOp::Bin('/') => (2, false),
        StackOp::Neg => (3, true),
        StackOp::Bin('^') => (4, true),
        _ => (0, false),
    }
}

fn to_rpn(o: StackOp) -> Rpn {
    match o {
        StackOp::Bin(c) => Rpn::Bin(c),
        StackOp::Neg => Rpn::Neg,
        StackOp::Func(f) => Rpn::Func(f),
        StackOp::LParen => unreachable!("unbalanced parenthesis"),
    }
}

/// Parses infix text to RPN. Panics on malformed test input (test support only).
pub fn rpn(s: &str) -> Vec<Rpn> {
    let toks = lex(s);
    let mut out = Vec::new();
    let mut ops: Vec<StackOp> = Vec::new();
    let mut expect_operand = true;
    let mut i = 0;
    while i < toks.len() {
        match &toks[i] {
            Tok::Num(n) => {
                out.push(Rpn::Num(n.clone()));
                expect_operand = false;
            }
            Tok::Ident(id) => {
                if toks.get(i + 1) == Some(&Tok::LParen) {
                    ops.push(StackOp::Func(id.clone()));
                } else {
                    out.push(Rpn::Ident(id.clone()));
                    expect_operand = false;
                }
            }
            Tok::LParen => {
                ops.push(StackOp::LParen);
                expect_operand = true;
            }
            Tok::RParen => {
                while let Some(o) = ops.pop() {
                    if o == StackOp::LParen {
                        break;
                    }
                    out.push(to_rpn(o));
                }
                if let Some(StackOp::Func(_)) = ops.last() {
                    out.push(to_rpn(ops.pop().unwrap()));
                }
                expect_operand = false;
            }
            Tok::Op(c) => {
                let op = if *c == '-' && expect_operand {
                    StackOp::Neg
                } else {
                    StackOp::Bin(*c)
                };
                let (p, right) = prec(&op);
                // A prefix operator binds to what follows; it pops nothing.
                while let Some(top) = ops.last().filter(|_| op != StackOp::Neg) {
                    if matches!(top, StackOp::LParen | StackOp::Func(_)) {
                        break;
                    }
                    let (tp, _) = prec(top);
                    if tp > p || (tp == p && !right) {
                        out.push(to_rpn(ops.pop().unwrap()));
                    } else {
                        break;
                    }
                }
                ops.push(op);
                expect_operand = true;
            }
        }
        i += 1;
    }
    while let Some(o) = ops.pop() {
        out.push(to_rpn(o));
    }
    out
}

/// Builds RPN into a CAS expression (symbols created on demand).
pub fn build(ctx: &mut Ctx, code: &[Rpn]) -> Result<Expr, CasError> {
    let mut st: Vec<Expr> = Vec::new();
    for item in code {
        let e = match item {
            Rpn::Num(n) => {
                if let Ok(i) = n.parse::<i64>() {
                    ctx.int(i)
                } else {
                    ctx.decimal(n.parse::<f64>().expect("number"))?
                }
            }
            Rpn::Ident(id) if id == "pi" => ctx.pi(),
            Rpn::Ident(id) => ctx.symbol(id),
            Rpn::Neg => {
                let a = st.pop().expect("operand");
                ctx.neg(a)
            }
            Rpn::Func(f) => {
                let a = st.pop().expect("operand");
                match f.as_str() {
                    "sin" => ctx.sin(a),
                    "cos" => ctx.cos(a),
                    "sqrt" => ctx.sqrt(a),
                    other => panic!("unknown function {other}"),
                }
            }
            Rpn::Bin(c) => {
                let b = st.pop().expect("operand");
                let a = st.pop().expect("operand");
                match c {
                    '+' => ctx.add(a, b),
                    '-' => ctx.sub(a, b),
                    '*' => ctx.mul(a, b),
                    '/' => ctx.div(a, b)?,
                    '^' => {
                        let n = ctx.constant_value(b).expect("integer exponent");
                        ctx.pow(a, n as i32)?
                    }
                    other => panic!("unknown operator {other}"),
                }
            }
        };
        st.push(e);
    }
    Ok(st.pop().expect("empty expression"))
}

/// Evaluates RPN directly in `f64` (no CAS involved): the oracle.
pub fn eval_f64(code: &[Rpn], var: impl Fn(&str) -> f64) -> f64 {
    let mut st: Vec<f64> = Vec::new();
    for item in code {
        let v = match item {
            Rpn::Num(n) => n.parse::<f64>().expect("number"),
            Rpn::Ident(id) if id == "pi" => std::f64::consts::PI,
            Rpn::Ident(id) => var(id),
            Rpn::Neg => -st.pop().expect("operand"),
            Rpn::Func(f) => {
                let a = st.pop().expect("operand");
                match f.as_str() {
                    "sin" => a.sin(),
                    "cos" => a.cos(),
                    "sqrt" => a.sqrt(),
                    other => panic!("unknown function {other}"),
                }
            }
            Rpn::Bin(c) => {
                let b = st.pop().expect("operand");
                let a = st.pop().expect("operand");
                match c {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    '^' => a.powi(b as i32),
                    other => panic!("unknown operator {other}"),
                }
            }
        };
        st.push(v);
    }
    st.pop().expect("empty expression")
}

/// Parses and builds in one go.
pub fn parse(ctx: &mut Ctx, s: &str) -> Result<Expr, CasError> {
    build(ctx, &rpn(s))
}

/// A deterministic value for a symbol name (for value checks): in [0.3, 1.3).
pub fn sample(name: &str, seed: u64) -> f64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ seed;
    for b in name.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    0.3 + (h >> 11) as f64 / (1u64 << 53) as f64
}
