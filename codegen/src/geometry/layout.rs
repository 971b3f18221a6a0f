//! Where every derived number lives: the fields of a geometry evaluation and their index layouts.
//!
//! The emitter and the tape interpreter both place tape inputs and outputs through the same
//! [`Slot`]s, so the emitted code and the oracle cannot disagree about layout.
//!
//! Packed layouts (for an `n`-dimensional shape space, `ns = n(n+1)/2`):
//! - symmetric pairs `(i, j)` with `i <= j` are numbered row by row: [`sym_index`];
//! - `Dg[sym(i,j) * n + k]` = ∂ₖ gᵢⱼ;
//! - `Ddg[sym(i,j) * ns + sym(k,l)]` = ∂ₖ∂ₗ gᵢⱼ.

use gaitspline_vocab::EvalStage;

/// A field of one geometry evaluation. Nested fields use row-major index order, exactly as in
/// `gaitspline_solver::GeometryJet`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Field {
    /// The shape `r[k]`.
    Shape,
    /// `g[i][j]` = gᵢⱼ.
    G,
    /// `g_inv[i][j]` = gⁱʲ.
    GInv,
    /// `pivot[k]`: the `k`-th pivot of the metric's LDLᵀ factorization.
    Pivot,
    /// Packed first derivatives of the metric (see the module docs).
    Dg,
    /// Packed second derivatives of the metric (see the module docs).
    Ddg,
    /// `christoffel[k][i][j]` = Γᵏᵢⱼ.
    Christoffel,
    /// `riemann[l][i][j][k]` = R_ijkˡ.
    Riemann,
    /// `h_inv[i][j]` = hⁱʲ.
    HInv,
    /// `nabla_h_inv[k][i][j]` = (∇ₖh*)ⁱʲ.
    NablaHInv,
    /// `connection[row][k]`, rows x, y, θ.
    Connection,
}

/// The fields the evaluation contract checks for finiteness after `stage`
/// ([`gaitspline_vocab::check_finite`]): g, ∂g and ∂²g after every shape stage (those it does
/// not compute are zeros), then the stage's results. The inverse's pivots are checked apart,
/// first ([`gaitspline_vocab::check_pivots`]).
pub const fn checked_fields(stage: EvalStage) -> &'static [Field] {
    match stage {
        EvalStage::Metric | EvalStage::MetricD1 | EvalStage::MetricD2 => {
            &[Field::G, Field::Dg, Field::Ddg]
        }
        EvalStage::Inverse => &[Field::GInv],
        EvalStage::Christoffel => &[Field::Christoffel],
        EvalStage::Curvature => &[Field::Riemann],
        EvalStage::Effort => &[Field::HInv, Field::NablaHInv],
    }
}

impl Field {
    /// Every field, in a fixed order.
    pub const ALL: [Field; 11] = [
        Field::Shape,
        Field::G,
        Field::GInv,
        Field::Pivot,
        Field::Dg,
        Field::Ddg,
        Field::Christoffel,
        Field::Riemann,
        Field::HInv,
        Field::NablaHInv,
        Field::Connection,
    ];

    /// The array dimensions of the field for an `n`-dimensional shape space.
    pub fn dims(self, n: usize) -> Vec<usize> {
        let ns = n * (n + 1) / 2;
        match self {
            Field::Shape | Field::Pivot => vec![n],
            Field::G | Field::GInv | Field::HInv => vec![n, n],
            Field::Dg => vec![ns * n],
            Field::Ddg => vec![ns * ns],
            Field::Christoffel | Field::NablaHInv => vec![n, n, n],
            Field::Riemann => vec![n, n, n, n],
            Field::Connection => vec![3, n],
        }
    }

    /// Number of scalars in the field.
    pub fn len(self, n: usize) -> usize {
        self.dims(n).iter().product()
    }

    /// A short lowercase name (used for the emitted parameter names and in error messages).
    pub fn name(self) -> &'static str {
        match self {
            Field::Shape => "r",
            Field::G => "g",
            Field::GInv => "g_inv",
            Field::Pivot => "pivot",
            Field::Dg => "dg",
            Field::Ddg => "ddg",
            Field::Christoffel => "christoffel",
            Field::Riemann => "riemann",
            Field::HInv => "h_inv",
            Field::NablaHInv => "nabla_h_inv",
            Field::Connection => "connection",
        }
    }
}

/// One scalar of one field.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Slot {
    /// The field.
    pub field: Field,
    /// The index, one entry per dimension of [`Field::dims`].
    pub index: Vec<usize>,
}

impl Slot {
    /// A slot; `index` must match the field's rank.
    pub fn new(field: Field, index: &[usize]) -> Self {
        Self {
            field,
            index: index.to_vec(),
        }
    }

    /// Row-major flat offset of this slot within its field.
    pub fn flat(&self, n: usize) -> usize {
        let dims = self.field.dims(n);
        self.index
            .iter()
            .zip(&dims)
            .fold(0, |acc, (&i, &d)| acc * d + i)
    }
}

/// Where one tape output is written: a slot, possibly negated (antisymmetric copies).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dest {
    /// The destination.
    pub slot: Slot,
    /// Write the negated value.
    pub negate: bool,
}

/// Number of symmetric pairs `i <= j` for dimension `n`.
pub fn sym_count(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Packed index of the symmetric pair `{i, j}` (either order) among `n` indices.
pub fn sym_index(n: usize, i: usize, j: usize) -> usize {
    let (a, b) = if i <= j { (i, j) } else { (j, i) };
    // rows 0..a contribute n, n-1, …, n-a+1 entries
    a * n - a * (a.saturating_sub(1)) / 2 + (b - a)
}

/// All symmetric pairs `(i, j)`, `i <= j`, in packed order.
pub fn sym_pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sym_index_enumerates_pairs_in_order() {
        for n in 1..7 {
            for (k, (i, j)) in sym_pairs(n).into_iter().enumerate() {
                assert_eq!(sym_index(n, i, j), k);
                assert_eq!(sym_index(n, j, i), k);
            }
            assert_eq!(sym_pairs(n).len(), sym_count(n));
        }
    }

    #[test]
    fn flat_offsets_are_row_major() {
        let s = Slot::new(Field::Riemann, &[1, 0, 1, 1]);
        assert_eq!(s.flat(2), 8 + 2 + 1);
        assert_eq!(Slot::new(Field::Connection, &[2, 1]).flat(3), 7);
    }
}
