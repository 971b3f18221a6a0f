//! Size of the derived expressions: tape instruction counts of (connection, metric) for the
//! bundled N = 3…6 swimmers, snapshotted, and the derivation times (printed; run with
//! `cargo test --release -p gaitspline-codegen --test physics_tape -- --nocapture`).

use std::path::Path;
use std::time::Instant;

use gaitspline_codegen::cas::Ctx;
use gaitspline_codegen::physics::{derive, lower};
use gaitspline_codegen::spec::{Spec, MAX_LINKS};

#[test]
fn tape_sizes_n3_to_n6() {
    let mut rows = Vec::new();
    let mut report = String::new();
    for n in ["three", "four", "five", "six"] {
        for fluid in ["viscous", "perfect"] {
            let name = format!("{n}_link_{fluid}");
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../specs/{name}.toml"));
            let spec = Spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let start = Instant::now();
            let mut ctx = Ctx::new();
            let phys = derive(&mut ctx, &spec).expect("derives");
            let derived = start.elapsed();
            let tape = lower(&ctx, &phys).expect("lowers");
            let total = start.elapsed();
            let stats = tape.stats();
            assert_eq!(
                stats.outputs,
                3 * spec.shape_dim() + spec.shape_dim().pow(2)
            );
            // Guard against a blow-up of the derivation: the tapes grow like N² (about 19·N²
            // instructions when this was written); the snapshot below records the exact counts.
            let n_links = spec.body.links;
            assert!(
                stats.instructions < 40 * n_links * n_links,
                "{name}: {} instructions",
                stats.instructions
            );
            report.push_str(&format!(
                "{name:>20}: {:>6} instructions, {:>5} temporaries, {:>7} arena nodes, derive {:>8.2?}, derive+lower {:>8.2?}\n",
                stats.instructions,
                stats.temporaries,
                ctx.node_count(),
                derived,
                total
            ));
            rows.push(serde_json::json!({
                "spec": name,
                "instructions": stats.instructions,
                "by_kind": stats.by_kind,
                "temporaries": stats.temporaries,
            }));
        }
    }
    println!("{report}");
    insta::assert_json_snapshot!("physics_tape_sizes", rows);
}

#[test]
fn the_largest_allowed_chain_derives_quickly() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/six_link_perfect.toml");
    let text = std::fs::read_to_string(path).expect("readable");
    let text = text
        .replace("links = 6", &format!("links = {MAX_LINKS}"))
        .replace("link_lengths = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]", "");
    let spec = Spec::from_toml_str(&text, "max.toml").unwrap_or_else(|e| panic!("{e}"));
    let start = Instant::now();
    let mut ctx = Ctx::new();
    let phys = derive(&mut ctx, &spec).expect("derives");
    let tape = lower(&ctx, &phys).expect("lowers");
    let elapsed = start.elapsed();
    println!(
        "N = {MAX_LINKS}: {} instructions, derive+lower {elapsed:.2?}",
        tape.stats().instructions
    );
    assert_eq!(
        tape.outputs.len(),
        3 * (MAX_LINKS - 1) + (MAX_LINKS - 1).pow(2)
    );
    assert!(elapsed.as_secs() < 20, "derivation took {elapsed:?}");
}
