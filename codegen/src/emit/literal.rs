//! Round-tripping float literals.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Why a constant cannot be emitted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("cannot emit the non-finite constant {value}")]
pub struct NonFiniteConstant {
    /// The constant.
    pub value: f64,
}

/// The unsigned literal for `|x|`: the shortest decimal that parses back to exactly `|x|`.
fn unsigned(x: f64) -> Result<Literal, NonFiniteConstant> {
    if !x.is_finite() {
        return Err(NonFiniteConstant { value: x });
    }
    let mut s = format!("{:?}", x.abs());
    if !s.contains(['.', 'e', 'E']) {
        s.push_str(".0");
    }
    s.parse::<Literal>()
        .map_err(|_| NonFiniteConstant { value: x })
}

/// Tokens for the `f64` constant `x` (a unary minus and an unsigned literal when negative).
pub fn float(x: f64) -> Result<TokenStream, NonFiniteConstant> {
    let lit = unsigned(x)?;
    Ok(if x.is_sign_negative() {
        quote!(-#lit)
    } else {
        quote!(#lit)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_round_trip() {
        for x in [
            1.0,
            0.1,
            -2.5,
            1e-300,
            3.0e21,
            std::f64::consts::PI,
            -0.0,
            1.0 / 3.0,
        ] {
            let t = float(x).unwrap().to_string().replace(' ', "");
            let back: f64 = t.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {t}");
        }
        assert!(float(f64::NAN).is_err());
        assert!(float(f64::INFINITY).is_err());
    }
}
