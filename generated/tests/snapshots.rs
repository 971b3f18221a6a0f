//! insta snapshots of every system's instruction statistics and of the emitted code of the
//! three-link systems, so expression swell and emission changes show up in review.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

mod support;
use gaitspline_codegen::emit::EmitOptions;
use gaitspline_codegen::frontend;
use gaitspline_generated::for_each_system;

fn generated(spec: &str) -> frontend::Generated {
    let path = support::root().join("specs").join(format!("{spec}.toml"));
    frontend::generate_from_path(
        &path,
        &EmitOptions::default().with_spec_label(format!("specs/{spec}.toml")),
    )
    .expect("bundled spec generates")
}

macro_rules! stats_snapshot {
    ($ty:ident, $spec:literal, $n:literal) => {
        #[allow(non_snake_case)]
        mod $ty {
            #[test]
            fn instruction_statistics() {
                let g = super::generated($spec);
                insta::assert_json_snapshot!(concat!($spec, "_stats"), g.stats);
            }
        }
    };
}
for_each_system!(stats_snapshot);

#[test]
fn three_link_viscous_code() {
    insta::assert_snapshot!(
        "three_link_viscous_code",
        generated("three_link_viscous").code
    );
}

#[test]
fn three_link_perfect_code() {
    insta::assert_snapshot!(
        "three_link_perfect_code",
        generated("three_link_perfect").code
    );
}
