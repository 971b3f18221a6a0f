//! `gaitspline demo`: the paper's Fig. 3 scenario end to end.

pub mod body;
pub mod figures;
