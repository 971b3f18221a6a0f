//! The body of the `swimmer!` proc-macro, as an ordinary library function on `proc_macro2`
//! tokens (pest style), so that it is unit-tested and compared with the other ways in.
//!
//! Architecture invariant: like [`crate::builder`], this adds no validation of its own; the spec
//! goes through [`crate::frontend::generate_from_path`]. Every failure becomes a
//! `compile_error!` at the macro's string literal whose message is exactly the front end's
//! error message; nothing here panics.

use crate::emit::EmitOptions;
use crate::frontend::generate_from_path;
use proc_macro2::TokenStream;
use quote::quote;
use std::path::{Path, PathBuf};

/// Solver path in code expanded by the macro: users reach the solver through the umbrella crate.
pub const MACRO_SOLVER_PATH: &str = "::gaitspline::solver";

/// Test hook, compiled only with the cargo feature `test-manifest-dir-override` (off by
/// default): if this environment variable is set, relative spec paths are resolved against it
/// instead of `CARGO_MANIFEST_DIR`. Only for trybuild harnesses, which compile the macro's
/// callers in a scratch crate under `target/` (trybuild issue 202); the package
/// `gaitspline-macros-ui` (`macros/ui-tests/`) turns it on for its `ui` test.
#[cfg(feature = "test-manifest-dir-override")]
pub const MANIFEST_DIR_OVERRIDE: &str = "GAITSPLINE_MANIFEST_DIR_OVERRIDE";

/// The directory relative spec paths are resolved against.
fn base_dir() -> Option<PathBuf> {
    #[cfg(feature = "test-manifest-dir-override")]
    if let Some(dir) = std::env::var_os(MANIFEST_DIR_OVERRIDE) {
        return Some(PathBuf::from(dir));
    }
    std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from)
}

/// Expand `swimmer!(<input>)`: the emitted type and its `Geometry` impl, or a compile error at
/// the string literal. The base directory of relative paths is `CARGO_MANIFEST_DIR` of the
/// crate being compiled.
pub fn swimmer(input: TokenStream) -> TokenStream {
    let lit = match syn::parse2::<syn::LitStr>(input) {
        Ok(lit) => lit,
        Err(e) => return e.into_compile_error(),
    };
    let Some(base) = base_dir() else {
        return syn::Error::new(
            lit.span(),
            "swimmer!: CARGO_MANIFEST_DIR is not set; the macro must be expanded by cargo",
        )
        .into_compile_error();
    };
    swimmer_in(&lit, &base).unwrap_or_else(syn::Error::into_compile_error)
}

/// Expand for the spec named by `lit`, relative to `base`. An error's message is exactly what
/// the front end says about the resolved path `base/lit`: absolute, so the user sees where the
/// macro looked (trybuild shows it as `$DIR/…`).
pub fn swimmer_in(lit: &syn::LitStr, base: &Path) -> Result<TokenStream, syn::Error> {
    let err = |msg: String| syn::Error::new(lit.span(), msg);
    let written = lit.value();
    let path = base.join(&written);
    let opts = EmitOptions::default().with_solver_path(MACRO_SOLVER_PATH);
    let generated = generate_from_path(&path, &opts).map_err(|e| err(e.to_string()))?;
    let code: TokenStream = generated.code.parse().map_err(|e: proc_macro2::LexError| {
        err(format!(
            "swimmer!: internal error: the code emitted for `{written}` does not lex: {e}"
        ))
    })?;
    // Make cargo re-run the expansion when the spec changes.
    let tracked = path.to_str().ok_or_else(|| {
        err(format!(
            "swimmer!: the spec path {} is not valid UTF-8",
            path.display()
        ))
    })?;
    Ok(quote! {
        const _: &[u8] = ::core::include_bytes!(#tracked);
        #code
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proc_macro2::Span;

    fn workspace() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
    }

    #[test]
    fn input_that_is_not_one_string_literal_is_a_compile_error() {
        for input in [
            quote!(),
            quote!(42),
            quote!("a.toml", "b.toml"),
            quote!(path),
        ] {
            let out = swimmer(input.clone()).to_string();
            assert!(
                out.contains("compile_error") && !out.contains("Geometry"),
                "`{input}` expanded to {out}"
            );
        }
    }

    #[test]
    fn relative_and_absolute_literals_resolve_to_the_same_expansion() {
        let rel = syn::LitStr::new("specs/three_link_viscous.toml", Span::call_site());
        let a = swimmer_in(&rel, &workspace()).unwrap().to_string();
        let abs_path = workspace().join("specs/three_link_viscous.toml");
        let abs = syn::LitStr::new(abs_path.to_str().unwrap(), Span::call_site());
        let b = swimmer_in(&abs, Path::new("/nonexistent"))
            .unwrap()
            .to_string();
        assert_eq!(a, b);
        assert!(
            a.starts_with("const _ : & [u8] = :: core :: include_bytes !"),
            "{}",
            &a[..80]
        );
        assert!(a.contains(":: gaitspline :: solver :: Geometry < 2 >"));
        assert!(a.contains("pub struct ThreeLinkViscous"));
    }

    #[test]
    fn a_rejected_spec_is_one_compile_error_with_the_front_end_message() {
        let lit = syn::LitStr::new("tests/bad_specs/links_one.toml", Span::call_site());
        let base = Path::new(env!("CARGO_MANIFEST_DIR"));
        let err = swimmer_in(&lit, base).unwrap_err();
        let expected = generate_from_path(
            &base.join("tests/bad_specs/links_one.toml"),
            &EmitOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert_eq!(err.to_string(), expected);
        assert!(expected.contains("body.links"), "{expected}");
        assert_eq!(err.into_iter().count(), 1);
    }
}
