//! One spec file plus `regen` is all a bundled swimmer takes: `frontend::regen` on a copy of the
//! workspace's `specs/` with one extra spec writes its module, re-exports it from `lib.rs` and
//! lists it in the generated registry (names, spec files, metadata, `for_each_system!` and
//! `dispatch_system!`), which the command line's `--system`, the generated tests and the
//! benches read. Removing the spec again removes it everywhere.

use gaitspline_codegen::frontend::{self, CodegenError};
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitspline-regen-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Copy the workspace's `specs/*.toml` into `dir/specs`; returns their names (file stems).
fn copy_specs(dir: &Path) -> Vec<String> {
    let to = dir.join("specs");
    std::fs::create_dir_all(&to).expect("specs directory");
    let mut names = Vec::new();
    for path in frontend::bundled_specs(&workspace()).expect("workspace specs") {
        let file = path.file_name().expect("file name");
        std::fs::copy(&path, to.join(file)).expect("copy spec");
        names.push(
            path.file_stem()
                .expect("stem")
                .to_string_lossy()
                .into_owned(),
        );
    }
    names
}

/// A renamed copy of the three-link perfect-fluid spec.
fn extra_spec(name: &str) -> String {
    let text = std::fs::read_to_string(workspace().join("specs/three_link_perfect.toml"))
        .expect("bundled spec");
    let renamed = text.replacen(
        "name = \"three_link_perfect\"",
        &format!("name = \"{name}\""),
        1,
    );
    assert_ne!(renamed, text, "the spec's name line was found");
    renamed
}

fn read(dir: &Path, rel: &str) -> String {
    std::fs::read_to_string(dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The string literals of the registry's `NAMES` array.
fn registry_names(registry: &str) -> Vec<String> {
    let file = syn::parse_file(registry).expect("the registry is Rust");
    for item in file.items {
        if let syn::Item::Const(c) = item {
            if c.ident == "NAMES" {
                if let syn::Expr::Array(a) = *c.expr {
                    return a
                        .elems
                        .iter()
                        .map(|e| match e {
                            syn::Expr::Lit(syn::ExprLit {
                                lit: syn::Lit::Str(s),
                                ..
                            }) => s.value(),
                            _ => panic!("NAMES holds something other than string literals"),
                        })
                        .collect();
                }
            }
        }
    }
    panic!("no NAMES array in the registry");
}

#[test]
fn a_new_spec_reaches_the_module_list_and_the_registry() {
    let ws = scratch("ws");
    let out = scratch("out");
    let mut names = copy_specs(&ws);
    let extra = "three_link_extra";
    std::fs::write(ws.join(format!("specs/{extra}.toml")), extra_spec(extra)).expect("write");

    let report = frontend::regen(&ws, &out).expect("regen accepts the specs");
    assert!(report.unchanged.is_empty() && report.removed.is_empty());
    assert_eq!(report.written.len(), names.len() + 3, "{report:?}");

    let registry = read(&out, "generated/src/registry.rs");
    let lib = read(&out, "generated/src/lib.rs");
    let module = read(&out, &format!("generated/src/{extra}.rs"));
    assert!(module.contains("pub struct ThreeLinkExtra;"));
    assert!(module.contains("name: \"three_link_extra\""));
    assert!(lib.contains(&format!("pub mod {extra};")));
    assert!(lib.contains("pub use three_link_extra::ThreeLinkExtra;"));
    syn::parse_file(&lib).expect("lib.rs is Rust");

    // listed by links, then name: the extra three-link system sorts between the paper's two
    let listed = registry_names(&registry);
    names.push(extra.to_string());
    let mut sorted = listed.clone();
    sorted.sort();
    names.sort();
    assert_eq!(sorted, names);
    assert_eq!(
        &listed[..3],
        [
            "three_link_extra",
            "three_link_perfect",
            "three_link_viscous"
        ]
    );
    assert!(registry.contains(&format!("pub const COUNT: usize = {};", names.len())));
    for needle in [
        "(\"three_link_extra\", \"specs/three_link_extra.toml\", include_str!(\"../../specs/three_link_extra.toml\")),",
        "\"three_link_extra\" => Some(SystemMeta {",
        "$m!(ThreeLinkExtra, \"three_link_extra\", 2);",
        "\"three_link_extra\" => ::core::option::Option::Some($cb!($crate::ThreeLinkExtra, 2)),",
    ] {
        assert!(registry.contains(needle), "registry lacks {needle}");
    }
    // the same input again changes nothing
    let again = frontend::regen(&ws, &out).expect("regen again");
    assert!(
        again.written.is_empty() && again.removed.is_empty(),
        "{again:?}"
    );

    // removing the spec removes its module and its registry entries
    std::fs::remove_file(ws.join(format!("specs/{extra}.toml"))).expect("remove");
    let after = frontend::regen(&ws, &out).expect("regen without the extra spec");
    assert_eq!(
        after.removed,
        vec![PathBuf::from(format!("generated/src/{extra}.rs"))]
    );
    let registry = read(&out, "generated/src/registry.rs");
    assert!(!registry.contains(extra));
    assert!(!read(&out, "generated/src/lib.rs").contains(extra));
    assert!(!out.join(format!("generated/src/{extra}.rs")).exists());

    // and the result is what is committed in the workspace (the drift test's claim)
    for p in after.written.iter().chain(&after.unchanged) {
        let p = p.to_string_lossy().into_owned();
        assert!(
            read(&out, &p) == read(&workspace(), &p),
            "{p} differs from the committed file: run regen"
        );
    }
    let _ = std::fs::remove_dir_all(&ws);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_spec_cannot_take_the_name_of_a_generated_file_or_of_another_spec() {
    for (tag, files) in [
        ("reserved", vec![("a.toml", "registry")]),
        ("lib", vec![("a.toml", "lib")]),
        ("twice", vec![("a.toml", "same"), ("b.toml", "same")]),
    ] {
        let ws = scratch(tag);
        let out = ws.join("out");
        std::fs::create_dir_all(ws.join("specs")).expect("specs");
        for (file, name) in &files {
            std::fs::write(ws.join("specs").join(file), extra_spec(name)).expect("write");
        }
        let e = frontend::regen(&ws, &out).unwrap_err();
        let (_, last) = files.last().expect("one spec");
        assert!(
            matches!(&e, CodegenError::NameClash { name, .. } if name == last),
            "{tag}: {e}"
        );
        assert!(
            e.to_string().contains(&format!("generated/src/{last}.rs")),
            "{e}"
        );
        assert!(
            !out.exists(),
            "{tag}: nothing is written for a rejected bundle"
        );
        let _ = std::fs::remove_dir_all(&ws);
    }
}
