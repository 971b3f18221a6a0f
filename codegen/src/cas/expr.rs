//! The hash-consed expression arena: [`Expr`] ids, [`Node`] shapes and the [`Ctx`] that owns them.
//!
//! Invariants:
//! - every node is created through [`Ctx::intern`], so structurally equal nodes have equal ids;
//! - a node's children are always created before it, so child ids are smaller than parent ids
//!   (ascending id order is a topological order; all traversals rely on this, none recurse);
//! - each node carries a structural ordering key computed bottom-up from its children's keys,
//!   never from ids, so printed and emitted orders do not depend on creation order.

use super::hash::{combine, hash_str, FastMap, FastSet};
use super::rational::Num;
use std::cmp::Ordering;

/// Interned expression id. Copy + Eq + Hash. `Ord` exists only for maps; never use it for
/// output order (use [`Ctx::cmp_structural`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Expr(pub(crate) u32);

impl Expr {
    /// The arena index (for dense side tables; not meaningful across contexts).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The shape of one node. Canonical forms are maintained by the constructors in `build.rs`:
///
/// - `Add { konst, terms }`: `konst + Σ cᵢ·tᵢ`, at least two summands in total, every `cᵢ ≠ 0`,
///   no `tᵢ` is a number, a sum, or a product with a coefficient other than 1; terms distinct and
///   sorted structurally;
/// - `Mul { coef, factors }`: `coef · Π bᵢ^eᵢ`, `coef ≠ 0`, every `eᵢ ≠ 0`, no `bᵢ` is a number or
///   a product, bases distinct and sorted structurally; not a bare `1·b^1`, and not `c·(sum)^1`
///   (numeric coefficients are distributed over sums).  Integer powers are `Mul`s with one factor.
///
/// Canonical means "equal construction ⇒ equal id", not a normal form of the value: a
/// coefficient is distributed over a sum only when the sum is the sole factor, so
/// `2·(a+b)/c` and `(2a+2b)/c` are distinct nodes (with equal values); products of sums are
/// never expanded.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric constant.
    Num(Num),
    /// π.
    Pi,
    /// A symbol (index into the context's name table).
    Sym(u32),
    /// A canonical sum.
    Add {
        /// Constant part.
        konst: Num,
        /// `(coefficient, term)` pairs.
        terms: Box<[(Num, Expr)]>,
    },
    /// A canonical product.
    Mul {
        /// Numeric coefficient.
        coef: Num,
        /// `(base, exponent)` pairs.
        factors: Box<[(Expr, i64)]>,
    },
    /// Square root (principal).
    Sqrt(Expr),
    /// Sine.
    Sin(Expr),
    /// Cosine.
    Cos(Expr),
}

impl Node {
    /// Rank of the node kind in the structural order.
    fn rank(&self) -> u8 {
        match self {
            Node::Num(_) => 0,
            Node::Pi => 1,
            Node::Sym(_) => 2,
            Node::Mul { .. } => 3,
            Node::Add { .. } => 4,
            Node::Sqrt(_) => 5,
            Node::Sin(_) => 6,
            Node::Cos(_) => 7,
        }
    }

    /// Calls `f` on each child, in structural order.
    pub fn for_each_child(&self, mut f: impl FnMut(Expr)) {
        match self {
            Node::Num(_) | Node::Pi | Node::Sym(_) => {}
            Node::Add { terms, .. } => terms.iter().for_each(|&(_, t)| f(t)),
            Node::Mul { factors, .. } => factors.iter().for_each(|&(b, _)| f(b)),
            Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => f(*a),
        }
    }
}

/// Hash of a node for the intern table (ids of children are fine here: it never leaks).
fn intern_hash(node: &Node) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = super::hash::FastHasher::default();
    node.hash(&mut h);
    h.finish()
}

/// Per-node data computed at construction.
#[derive(Clone, Debug)]
pub(crate) struct NodeData {
    pub(crate) node: Node,
    /// Saturating tree size (first component of the structural order).
    pub(crate) weight: u32,
    /// Structural hash (from children's hashes, never ids).
    pub(crate) hash: u64,
    /// Whether any symbol occurs below.
    pub(crate) has_symbols: bool,
}

/// The arena. Hash-consed: structurally equal expressions get the same [`Expr`].
#[derive(Clone, Debug, Default)]
pub struct Ctx {
    pub(crate) nodes: Vec<NodeData>,
    /// Intern table keyed by a 64-bit hash of the node (the node itself lives only in `nodes`);
    /// the rare second node with an already-used hash goes to `collisions`.
    pub(crate) interned: FastMap<u64, Expr>,
    pub(crate) collisions: FastMap<Node, Expr>,
    pub(crate) names: Vec<String>,
    pub(crate) name_ids: FastMap<String, u32>,
    /// Memo of derivatives: `(node, var) -> derivative`.
    pub(crate) diff_memo: FastMap<(Expr, Expr), Expr>,
}

impl Ctx {
    /// An empty context.
    pub fn new() -> Self {
        Self::default()
    }

    /// The node behind an id.
    pub fn node(&self, e: Expr) -> &Node {
        &self.nodes[e.index()].node
    }

    pub(crate) fn data(&self, e: Expr) -> &NodeData {
        &self.nodes[e.index()]
    }

    /// Looks a node up without creating it.
    pub(crate) fn lookup(&self, node: &Node) -> Option<Expr> {
        self.lookup_hashed(node, intern_hash(node))
    }

    fn lookup_hashed(&self, node: &Node, h: u64) -> Option<Expr> {
        let &e = self.interned.get(&h)?;
        if self.nodes[e.index()].node == *node {
            Some(e)
        } else {
            self.collisions.get(node).copied()
        }
    }

    /// Interns a node (which must already be canonical).
    pub(crate) fn intern(&mut self, node: Node) -> Expr {
        let ih = intern_hash(&node);
        if let Some(e) = self.lookup_hashed(&node, ih) {
            return e;
        }
        let (weight, hash, has_symbols) = self.summarize(&node);
        let id = Expr(u32::try_from(self.nodes.len()).unwrap_or_else(|_| {
            // 4 billion nodes would exhaust memory long before; keep the invariant loud.
            panic!("CAS arena exceeded u32::MAX nodes")
        }));
        match self.interned.entry(ih) {
            std::collections::hash_map::Entry::Occupied(_) => {
                self.collisions.insert(node.clone(), id);
            }
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(id);
            }
        }
        self.nodes.push(NodeData {
            node,
            weight,
            hash,
            has_symbols,
        });
        id
    }

    fn summarize(&self, node: &Node) -> (u32, u64, bool) {
        let mut weight: u32 = 1;
        let mut h = combine(0x6a09_e667_f3bc_c908, u64::from(node.rank()));
        let mut syms = false;
        let mut child = |e: Expr, h: &mut u64| {
            let d = &self.nodes[e.index()];
            weight = weight.saturating_add(d.weight);
            *h = combine(*h, d.hash);
            syms |= d.has_symbols;
        };
        match node {
            Node::Num(n) => h = combine(h, n.hash_word()),
            Node::Pi => {}
            Node::Sym(i) => {
                h = combine(h, hash_str(&self.names[*i as usize]));
                syms = true;
            }
            Node::Add { konst, terms } => {
                h = combine(h, konst.hash_word());
                for &(c, t) in terms.iter() {
                    h = combine(h, c.hash_word());
                    child(t, &mut h);
                }
            }
            Node::Mul { coef, factors } => {
                h = combine(h, coef.hash_word());
                for &(b, e) in factors.iter() {
                    h = combine(h, e as u64);
                    child(b, &mut h);
                }
            }
            Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => child(*a, &mut h),
        }
        (weight, h, syms)
    }

    /// A symbol; the same name always gives the same [`Expr`].
    pub fn symbol(&mut self, name: &str) -> Expr {
        let id = match self.name_ids.get(name) {
            Some(&i) => i,
            None => {
                let i = u32::try_from(self.names.len()).unwrap_or(u32::MAX);
                self.names.push(name.to_owned());
                self.name_ids.insert(name.to_owned(), i);
                i
            }
        };
        self.intern(Node::Sym(id))
    }

    /// The name of a symbol, `None` for anything else.
    pub fn symbol_name(&self, e: Expr) -> Option<&str> {
        match self.node(e) {
            Node::Sym(i) => Some(&self.names[*i as usize]),
            _ => None,
        }
    }

    /// Arena size (number of distinct nodes ever created).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Whether `e` is exactly zero.
    pub fn is_zero(&self, e: Expr) -> bool {
        matches!(self.node(e), Node::Num(n) if n.is_zero())
    }

    /// The numeric constant behind `e`, if `e` is one.
    pub fn num(&self, e: Expr) -> Option<Num> {
        match self.node(e) {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// Whether any symbol occurs in `e`.
    pub fn has_symbols(&self, e: Expr) -> bool {
        self.data(e).has_symbols
    }

    /// `Some(value)` if `e` contains no symbols (a number, π, `sqrt(2)`, `sin(1)`, ...) and
    /// evaluates to a finite value.
    pub fn constant_value(&self, e: Expr) -> Option<f64> {
        match self.node(e) {
            Node::Num(n) => Some(n.to_f64()).filter(|v| v.is_finite()),
            _ if self.has_symbols(e) => None,
            _ => self.eval(e, &[]).ok(),
        }
    }

    /// All nodes reachable from `roots`, in ascending id order (a topological order: children
    /// before parents). Iterative.
    pub fn reachable(&self, roots: &[Expr]) -> Vec<Expr> {
        self.reachable_until(roots, |_| false)
    }

    /// Like [`Ctx::reachable`], but does not descend below nodes for which `stop` is true (they
    /// are still included).
    pub(crate) fn reachable_until(&self, roots: &[Expr], stop: impl Fn(Expr) -> bool) -> Vec<Expr> {
        let mut seen: FastSet<Expr> = FastSet::default();
        let mut stack: Vec<Expr> = Vec::new();
        for &r in roots {
            if seen.insert(r) {
                stack.push(r);
            }
        }
        let mut out = Vec::new();
        while let Some(e) = stack.pop() {
            out.push(e);
            if stop(e) {
                continue;
            }
            self.node(e).for_each_child(|c| {
                if seen.insert(c) {
                    stack.push(c);
                }
            });
        }
        out.sort_unstable();
        out
    }

    /// Number of distinct nodes reachable from `roots`.
    pub fn dag_size(&self, roots: &[Expr]) -> usize {
        self.reachable(roots).len()
    }

    /// The deterministic structural order used for sorting terms and factors: by tree size, kind,
    /// symbol name, structural hash, and on a hash tie a full structural comparison. Independent
    /// of ids and creation order.
    pub fn cmp_structural(&self, a: Expr, b: Expr) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let o = self.cmp_shallow(a, b);
        if o != Ordering::Equal {
            return o;
        }
        self.cmp_deep(a, b)
    }

    fn cmp_shallow(&self, a: Expr, b: Expr) -> Ordering {
        let (da, db) = (self.data(a), self.data(b));
        da.weight
            .cmp(&db.weight)
            .then(da.node.rank().cmp(&db.node.rank()))
            .then_with(|| match (&da.node, &db.node) {
                (Node::Sym(x), Node::Sym(y)) => {
                    self.names[*x as usize].cmp(&self.names[*y as usize])
                }
                (Node::Num(x), Node::Num(y)) => x.total_cmp(*y),
                _ => Ordering::Equal,
            })
            .then(da.hash.cmp(&db.hash))
    }

    /// Full lexicographic structural comparison (only reached on a 64-bit hash tie). Iterative.
    fn cmp_deep(&self, a: Expr, b: Expr) -> Ordering {
        let mut stack = vec![(a, b)];
        while let Some((x, y)) = stack.pop() {
            if x == y {
                continue;
            }
            let o = self.cmp_shallow(x, y);
            if o != Ordering::Equal {
                return o;
            }
            let mut pairs: Vec<(Expr, Expr)> = Vec::new();
            let o = match (self.node(x), self.node(y)) {
                (
                    Node::Add {
                        konst: k1,
                        terms: t1,
                    },
                    Node::Add {
                        konst: k2,
                        terms: t2,
                    },
                ) => {
                    let mut o = k1.total_cmp(*k2).then(t1.len().cmp(&t2.len()));
                    for (p, q) in t1.iter().zip(t2.iter()) {
                        o = o.then(p.0.total_cmp(q.0));
                        pairs.push((p.1, q.1));
                    }
                    o
                }
                (
                    Node::Mul {
                        coef: c1,
                        factors: f1,
                    },
                    Node::Mul {
                        coef: c2,
                        factors: f2,
                    },
                ) => {
                    let mut o = c1.total_cmp(*c2).then(f1.len().cmp(&f2.len()));
                    for (p, q) in f1.iter().zip(f2.iter()) {
                        o = o.then(p.1.cmp(&q.1));
                        pairs.push((p.0, q.0));
                    }
                    o
                }
                (Node::Sqrt(p), Node::Sqrt(q))
                | (Node::Sin(p), Node::Sin(q))
                | (Node::Cos(p), Node::Cos(q)) => {
                    pairs.push((*p, *q));
                    Ordering::Equal
                }
                _ => Ordering::Equal,
            };
            if o != Ordering::Equal {
                return o;
            }
            stack.extend(pairs.into_iter().rev());
        }
        // Structurally identical yet distinct ids cannot happen (hash-consing); keep total.
        a.cmp(&b)
    }
}

impl Node {
    /// The `i`-th child (in structural order), if any.
    pub fn child(&self, i: usize) -> Option<Expr> {
        match self {
            Node::Num(_) | Node::Pi | Node::Sym(_) => None,
            Node::Add { terms, .. } => terms.get(i).map(|t| t.1),
            Node::Mul { factors, .. } => factors.get(i).map(|f| f.0),
            Node::Sqrt(a) | Node::Sin(a) | Node::Cos(a) => (i == 0).then_some(*a),
        }
    }
}

impl Ctx {
    fn heavier_first(&self, a: Expr, b: Expr) -> Ordering {
        self.data(b)
            .weight
            .cmp(&self.data(a).weight)
            .then_with(|| self.cmp_structural(a, b))
    }

    /// Post-order (children first) of the nodes reachable from `roots`, visiting roots and
    /// children heaviest (largest tree size) first, ties in structural order — the Sethi–Ullman
    /// heuristic, which keeps few values live (a chain of derivatives interleaves with its
    /// primal chain). Nodes for which `stop` is true are included but not descended into.
    /// Deterministic and independent of ids. Iterative.
    pub fn postorder(&self, roots: &[Expr], stop: impl Fn(Expr) -> bool) -> Vec<Expr> {
        let mut seen: FastSet<Expr> = FastSet::default();
        let mut out = Vec::new();
        // (node, start of its sorted children in `kids`, next child index); `kids` is a stack
        // of child lists, truncated when a node is finished.
        let mut stack: Vec<(Expr, usize, usize)> = Vec::new();
        let mut kids: Vec<Expr> = Vec::new();
        let mut roots = roots.to_vec();
        roots.sort_by(|&a, &b| self.heavier_first(a, b));
        for r in roots {
            if !seen.insert(r) {
                continue;
            }
            self.open(r, &stop, &mut stack, &mut kids);
            while let Some(top) = stack.last_mut() {
                let (e, start, i) = *top;
                if start + i < kids.len() {
                    top.2 += 1;
                    let c = kids[start + i];
                    if seen.insert(c) {
                        self.open(c, &stop, &mut stack, &mut kids);
                    }
                } else {
                    out.push(e);
                    kids.truncate(start);
                    stack.pop();
                }
            }
        }
        out
    }

    fn open(
        &self,
        e: Expr,
        stop: &impl Fn(Expr) -> bool,
        stack: &mut Vec<(Expr, usize, usize)>,
        kids: &mut Vec<Expr>,
    ) {
        let start = kids.len();
        if !stop(e) {
            self.node(e).for_each_child(|c| kids.push(c));
            if kids.len() - start > 1 {
                kids[start..].sort_by(|&a, &b| self.heavier_first(a, b));
            }
        }
        stack.push((e, start, 0));
    }
}
