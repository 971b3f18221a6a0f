//! One [`Stage`] as straight-line Rust: SSA `let`s, split into parts of bounded size that pass
//! values across part boundaries through a small stack array.

use super::literal::{float, NonFiniteConstant};
use super::optimize::{Op, Program, Val};
use crate::cas::{Instr, Op as TapeOp, Operand};
use crate::geometry::{Field, Slot, Stage};
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeMap;

/// A parameter group of the emitted stage functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Group {
    Shape,
    Jet,
    Pivot,
    Dg,
    Ddg,
    Connection,
}

fn group(f: Field) -> Group {
    match f {
        Field::Shape => Group::Shape,
        Field::G
        | Field::GInv
        | Field::Christoffel
        | Field::Riemann
        | Field::HInv
        | Field::NablaHInv => Group::Jet,
        Field::Pivot => Group::Pivot,
        Field::Dg => Group::Dg,
        Field::Ddg => Group::Ddg,
        Field::Connection => Group::Connection,
    }
}

/// The Rust place of a slot (`jet.g[0][1]`, `dg[4]`, …).
fn place(s: &Slot) -> TokenStream {
    let idx = s.index.iter().map(|&i| {
        let i = proc_macro2::Literal::usize_unsuffixed(i);
        quote!([#i])
    });
    let base = match s.field {
        Field::Shape => quote!(r),
        Field::Pivot => quote!(pivot),
        Field::Dg => quote!(dg),
        Field::Ddg => quote!(ddg),
        Field::Connection => quote!(a),
        f => {
            let name = format_ident!("{}", f.name());
            quote!(jet.#name)
        }
    };
    quote!(#base #(#idx)*)
}

/// Context for emitting: the solver path and dimensions.
pub struct Ctx<'a> {
    /// Path of the solver crate (`::gaitspline_solver`).
    pub solver: &'a TokenStream,
    /// Shape dimension.
    pub n: usize,
    /// Maximum instructions per emitted function.
    pub max_instructions: usize,
}

/// Parameter list tokens for the groups a stage touches (fixed order), plus argument tokens for
/// calling it from `eval`.
fn params(st: &Stage, cx: &Ctx<'_>) -> (Vec<TokenStream>, Vec<TokenStream>, Vec<TokenStream>) {
    let solver = cx.solver;
    let n = proc_macro2::Literal::usize_unsuffixed(cx.n);
    let read: Vec<Group> = st.read_fields().into_iter().map(group).collect();
    let written: Vec<Group> = st.written_fields().into_iter().map(group).collect();
    let mut groups: Vec<Group> = read.iter().chain(&written).copied().collect();
    groups.sort();
    groups.dedup();
    let mut ps = Vec::new();
    let mut args = Vec::new();
    let mut eval_args = Vec::new();
    for g in groups {
        let m = written.contains(&g);
        let mt = if m { quote!(&mut) } else { quote!(&) };
        let len = |f: Field| proc_macro2::Literal::usize_unsuffixed(f.len(cx.n));
        let (name, ty) = match g {
            Group::Shape => (quote!(r), quote!([S; #n])),
            Group::Jet => (quote!(jet), quote!(#solver::GeometryJet<S, #n>)),
            Group::Pivot => (quote!(pivot), quote!([S; #n])),
            Group::Dg => {
                let l = len(Field::Dg);
                (quote!(dg), quote!([S; #l]))
            }
            Group::Ddg => {
                let l = len(Field::Ddg);
                (quote!(ddg), quote!([S; #l]))
            }
            Group::Connection => (quote!(a), quote!([[S; #n]; 3])),
        };
        ps.push(quote!(#name: #mt #ty));
        // in `eval`, `r` and `jet` are references already; the arrays are locals
        eval_args.push(match g {
            Group::Shape | Group::Jet => name.clone(),
            _ => quote!(#mt #name),
        });
        args.push(name);
    }
    (ps, args, eval_args)
}

fn resolve(op: Operand, temps: &[Option<usize>]) -> Val {
    match op {
        Operand::Input(i) => Val::In(i as usize),
        Operand::Temp(t) => Val::Ssa(
            temps
                .get(t as usize)
                .copied()
                .flatten()
                .unwrap_or(usize::MAX),
        ),
        Operand::Const(c) => Val::Const(c),
    }
}

fn val_tokens(v: Val) -> Result<TokenStream, NonFiniteConstant> {
    Ok(match v {
        Val::In(i) => {
            let id = format_ident!("x{}", i);
            quote!(#id)
        }
        Val::Ssa(s) => {
            let id = format_ident!("t{}", s);
            quote!(#id)
        }
        Val::Const(c) => {
            let l = float(c)?;
            quote!(S::from_f64(#l))
        }
    })
}

/// Stages longer than this many instructions multiply with `Scalar::mul_outlined`: their
/// straight-line code, with every wide dual product expanded in place, outgrows the instruction
/// cache, which then costs more than a call per product.
pub const OUTLINE_PRODUCTS_ABOVE: usize = 800;

fn instr_tokens(
    op: Op,
    a: Val,
    b: Option<Val>,
    outline: bool,
) -> Result<TokenStream, NonFiniteConstant> {
    let at = val_tokens(a)?;
    let bt = match b {
        Some(b) => val_tokens(b)?,
        None => quote!(S::zero()),
    };
    Ok(match op {
        Op::Add => quote!(#at + #bt),
        Op::Sub => quote!(#at - #bt),
        Op::Mul if outline => quote!(#at.mul_outlined(#bt)),
        Op::Mul => quote!(#at * #bt),
        Op::Div => quote!(#at / #bt),
        Op::Neg => quote!(-#at),
        Op::Sqrt => quote!(#at.sqrt()),
        Op::Sin => quote!(#at.sin()),
        Op::Cos => quote!(#at.cos()),
        Op::Powi(k) => {
            let k = proc_macro2::Literal::i32_unsuffixed(k);
            quote!(#at.powi(#k))
        }
        Op::Scale(c) => {
            let l = float(c)?;
            quote!(#at.scale(#l))
        }
        Op::AddConst(c) => {
            let l = float(c)?;
            quote!(#at.add_f64(#l))
        }
        Op::ConstSub(c) => {
            let l = float(c)?;
            quote!(#at.f64_sub(#l))
        }
        Op::ConstDiv(c) => {
            let l = float(c)?;
            quote!(#at.f64_div(#l))
        }
    })
}

struct Ssa {
    /// (SSA id == instruction index, op, a, b)
    instrs: Vec<(TapeOp, Val, Option<Val>)>,
    outputs: Vec<Val>,
}

fn to_ssa(instrs: &[Instr], outputs: &[Operand], n_temps: usize) -> Ssa {
    let mut temps: Vec<Option<usize>> = vec![None; n_temps.max(1)];
    let mut out = Vec::with_capacity(instrs.len());
    for (k, ins) in instrs.iter().enumerate() {
        let a = resolve(ins.a, &temps);
        let b = ins.b.map(|b| resolve(b, &temps));
        out.push((ins.op, a, b));
        let d = ins.dst as usize;
        if d >= temps.len() {
            temps.resize(d + 1, None);
        }
        temps[d] = Some(k);
    }
    Ssa {
        instrs: out,
        outputs: outputs.iter().map(|&o| resolve(o, &temps)).collect(),
    }
}

/// Why a stage could not be emitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StageEmitError {
    /// A non-finite constant in a tape.
    #[error("stage `{stage}`: {source}")]
    Constant {
        /// Stage name.
        stage: &'static str,
        /// The constant.
        source: NonFiniteConstant,
    },
    /// The tape refers to a temporary before writing it.
    #[error("stage `{stage}`: malformed tape (temporary read before it is written)")]
    Malformed {
        /// Stage name.
        stage: &'static str,
    },
}

/// Emitted functions for one stage and the call tokens used by `eval`.
pub struct EmittedStage {
    /// The function items (the entry function first, then its parts).
    pub items: Vec<TokenStream>,
    /// `Self::name(args…)`.
    pub call: TokenStream,
}

/// Emit a stage as one function, or an entry function calling parts of at most
/// `max_instructions` instructions each.
pub fn emit_stage(st: &Stage, cx: &Ctx<'_>) -> Result<EmittedStage, StageEmitError> {
    let name = st.name;
    let cerr = |source| StageEmitError::Constant {
        stage: name,
        source,
    };
    let ssa = to_ssa(&st.tape.instrs, &st.tape.outputs, st.tape.n_temps);
    let len = ssa.instrs.len();
    let bad = |v: &Val| matches!(v, Val::Ssa(s) if *s >= len);
    if ssa.instrs.iter().enumerate().any(|(k, (_, a, b))| {
        bad(a)
            || b.as_ref().is_some_and(bad)
            || matches!(a, Val::Ssa(s) if *s >= k)
            || matches!(b, Some(Val::Ssa(s)) if *s >= k)
    }) || ssa.outputs.iter().any(bad)
    {
        return Err(StageEmitError::Malformed { stage: name });
    }
    let prog = Program::from_tape(ssa.instrs, ssa.outputs).optimize();
    let len = prog.instrs.len();
    let outline = len > OUTLINE_PRODUCTS_ABOVE;
    let max = cx.max_instructions.max(1);
    let n_parts = len.div_ceil(max).max(1);
    let part_of = |ssa_id: usize| ssa_id / max;

    // values carried across part boundaries
    let mut carry: BTreeMap<usize, usize> = BTreeMap::new();
    if n_parts > 1 {
        for (k, ins) in prog.instrs.iter().enumerate() {
            for v in std::iter::once(ins.a).chain(ins.b) {
                if let Val::Ssa(s) = v {
                    if part_of(s) != part_of(k) {
                        let next = carry.len();
                        carry.entry(s).or_insert(next);
                    }
                }
            }
        }
    }
    let n_carry = carry.len();

    // the stores of each output, right after the instruction that computes it (so the value
    // need not stay live to the end); outputs that are inputs or constants go at the end of
    // part 0
    let mut stores_after: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let mut direct: Vec<usize> = Vec::new();
    for (o, v) in prog.outputs.iter().enumerate() {
        match v {
            Val::Ssa(s) => stores_after.entry(*s).or_default().push(o),
            _ => direct.push(o),
        }
    }
    let stores = |o: usize, body: &mut Vec<TokenStream>| -> Result<(), StageEmitError> {
        let v = prog.outputs[o];
        for d in &st.outputs[o] {
            let dst = place(&d.slot);
            let rhs = match (v, d.negate) {
                (Val::Const(c), neg) => {
                    let l = float(if neg { -c } else { c }).map_err(cerr)?;
                    quote!(S::from_f64(#l))
                }
                (v, false) => val_tokens(v).map_err(cerr)?,
                (v, true) => {
                    let t = val_tokens(v).map_err(cerr)?;
                    quote!(-#t)
                }
            };
            body.push(quote!(#dst = #rhs;));
        }
        Ok(())
    };

    let (ps, args, eval_args) = params(st, cx);
    let fn_name = format_ident!("{}", name);
    let mut bodies: Vec<TokenStream> = Vec::with_capacity(n_parts);
    for p in 0..n_parts {
        let lo = p * max;
        let hi = ((p + 1) * max).min(len);
        let mut body = Vec::new();
        // inputs used in this part (and by outputs written in it)
        let mut used_in: Vec<usize> = Vec::new();
        let mut loads: Vec<usize> = Vec::new();
        let note = |v: Val, used_in: &mut Vec<usize>, loads: &mut Vec<usize>| match v {
            Val::In(i) => used_in.push(i),
            Val::Ssa(s) if n_parts > 1 && part_of(s) != p => loads.push(s),
            _ => {}
        };
        for ins in &prog.instrs[lo..hi] {
            note(ins.a, &mut used_in, &mut loads);
            if let Some(b) = ins.b {
                note(b, &mut used_in, &mut loads);
            }
        }
        if p == 0 {
            for &o in &direct {
                if let Val::In(i) = prog.outputs[o] {
                    used_in.push(i);
                }
            }
        }
        used_in.sort_unstable();
        used_in.dedup();
        loads.sort_unstable();
        loads.dedup();
        for i in used_in {
            let id = format_ident!("x{}", i);
            let src = st
                .inputs
                .get(i)
                .map(place)
                .ok_or(StageEmitError::Malformed { stage: name })?;
            body.push(quote!(let #id = #src;));
        }
        for s in loads {
            let id = format_ident!("t{}", s);
            let slot = proc_macro2::Literal::usize_unsuffixed(carry[&s]);
            body.push(quote!(let #id = c[#slot];));
        }
        for (k, ins) in prog.instrs[lo..hi].iter().enumerate() {
            let id = format_ident!("t{}", lo + k);
            let e = instr_tokens(ins.op, ins.a, ins.b, outline).map_err(cerr)?;
            body.push(quote!(let #id = #e;));
            for &o in stores_after.get(&(lo + k)).into_iter().flatten() {
                stores(o, &mut body)?;
            }
        }
        for (k, _) in prog.instrs[lo..hi].iter().enumerate() {
            if let Some(&slot) = carry.get(&(lo + k)) {
                let id = format_ident!("t{}", lo + k);
                let slot = proc_macro2::Literal::usize_unsuffixed(slot);
                body.push(quote!(c[#slot] = #id;));
            }
        }
        if p == 0 {
            for &o in &direct {
                stores(o, &mut body)?;
            }
        }
        if p == 0 {
            for z in &st.zeros {
                let dst = place(z);
                body.push(quote!(#dst = S::zero();));
            }
        }
        bodies.push(quote!(#(#body)*));
    }

    let solver = cx.solver;
    let doc = format!(
        " Stage `{}`: {} instructions.",
        name,
        st.stats().instructions
    );
    let mut items = Vec::new();
    if n_parts == 1 {
        let body = &bodies[0];
        // hint inlining only for small stages: big bodies stay separate functions so that LLVM
        // optimizes them one at a time (compile time)
        let inline = if len <= 200 {
            quote!(#[inline])
        } else {
            quote!()
        };
        items.push(quote! {
            #[doc = #doc]
            #inline
            fn #fn_name<S: #solver::Scalar>(#(#ps),*) {
                #body
            }
        });
    } else {
        let nc = proc_macro2::Literal::usize_unsuffixed(n_carry.max(1));
        let part_names: Vec<Ident> = (0..n_parts)
            .map(|p| format_ident!("{}_part{}", name, p))
            .collect();
        let part_calls: Vec<TokenStream> = part_names
            .iter()
            .map(|pn| quote!(Self::#pn(#(#args,)* &mut c);))
            .collect();
        items.push(quote! {
            #[doc = #doc]
            fn #fn_name<S: #solver::Scalar>(#(#ps),*) {
                let mut c = [S::zero(); #nc];
                #(#part_calls)*
            }
        });
        for (pn, body) in part_names.iter().zip(&bodies) {
            let pdoc = format!(" Part of stage `{name}`.");
            items.push(quote! {
                #[doc = #pdoc]
                fn #pn<S: #solver::Scalar>(#(#ps,)* c: &mut [S; #nc]) {
                    #body
                }
            });
        }
    }
    Ok(EmittedStage {
        items,
        call: quote!(Self::#fn_name(#(#eval_args),*)),
    })
}
