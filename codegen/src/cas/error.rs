//! Typed errors of the CAS kernel.

/// Everything that can go wrong while building, transforming, evaluating or lowering expressions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CasError {
    /// Division by an expression that is exactly zero; carries the printed numerator.
    #[error("division by exact zero (numerator: {numerator})")]
    DivisionByZero {
        /// Printed form of the numerator.
        numerator: String,
    },
    /// Checked `i128` rational arithmetic overflowed.
    #[error("rational overflow in {op}")]
    RationalOverflow {
        /// The operation that overflowed (e.g. `"add"`, `"mul"`, `"pow"`).
        op: &'static str,
    },
    /// A symbol without a value at evaluation, or not among the inputs at lowering.
    #[error("unknown symbol `{name}`")]
    UnknownSymbol {
        /// The symbol's name.
        name: String,
    },
    /// Differentiation with respect to something that is not a symbol.
    #[error("not a symbol: {expr}")]
    NotASymbol {
        /// Printed form of the offending expression.
        expr: String,
    },
    /// A NaN or infinite constant or result.
    #[error("non-finite value: {what}")]
    NonFinite {
        /// What was non-finite.
        what: String,
    },
    /// A pass ran out of its budget.
    #[error("pass `{pass}` exhausted its budget of {budget}")]
    BudgetExhausted {
        /// The pass.
        pass: &'static str,
        /// The budget it was given.
        budget: usize,
    },
}
