//! The `swimmer!` proc-macro (a thin layer over `gaitspline-codegen`).
