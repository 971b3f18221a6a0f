//! `gaitspline codegen-stats SPEC [--json]`: instruction counts of every derived quantity.

use crate::cli::CodegenStatsArgs;
use crate::error::CliError;
use crate::json::{write_json, JsonOut};
use crate::systems::{derive_spec, load_spec};
use gaitspline_codegen::cas::TapeStats;
use serde::Serialize;
use std::collections::BTreeMap;

/// The statistics report.
#[derive(Clone, Debug, Serialize)]
pub struct CodegenStats {
    /// The spec's name.
    pub system: String,
    /// Number of links.
    pub links: usize,
    /// The inverse method chosen for g⁻¹ (by instruction count).
    pub inverse_method: String,
    /// Instruction counts of every inverse candidate.
    pub inverse_candidates: BTreeMap<String, usize>,
    /// Per derived quantity (tape) statistics.
    pub stages: BTreeMap<String, TapeStats>,
    /// Sum of the instruction counts of all stages.
    pub total_instructions: usize,
    /// Wall time of the derivation, seconds.
    pub derive_seconds: f64,
}

/// Compute the report.
pub fn stats(args: &CodegenStatsArgs) -> Result<CodegenStats, CliError> {
    let spec = load_spec(&args.spec)?;
    let t = std::time::Instant::now();
    let derived = derive_spec(&spec)?;
    let derive_seconds = t.elapsed().as_secs_f64();
    let stages = derived.stats();
    Ok(CodegenStats {
        system: spec.name.clone(),
        links: spec.body.links,
        inverse_method: format!("{:?}", derived.inverse_method),
        inverse_candidates: derived
            .inverse_candidates
            .iter()
            .map(|(k, v)| (format!("{k:?}"), *v))
            .collect(),
        total_instructions: stages.values().map(|s| s.instructions).sum(),
        stages,
        derive_seconds,
    })
}

/// Run: print a table or JSON.
pub fn run(args: &CodegenStatsArgs) -> Result<(), CliError> {
    let s = stats(args)?;
    if args.json {
        return write_json(JsonOut::Stdout, "codegen statistics", &s);
    }
    println!(
        "{} ({} links): derived in {:.3} s, inverse by {} (candidates: {})",
        s.system,
        s.links,
        s.derive_seconds,
        s.inverse_method,
        s.inverse_candidates
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "{:<14} {:>12} {:>6} {:>7} {:>7}  by kind",
        "quantity", "instructions", "temps", "inputs", "outputs"
    );
    for (name, st) in &s.stages {
        let kinds = st
            .by_kind
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        println!(
            "{:<14} {:>12} {:>6} {:>7} {:>7}  {}",
            name, st.instructions, st.temporaries, st.inputs, st.outputs, kinds
        );
    }
    println!("{:<14} {:>12}", "total", s.total_instructions);
    Ok(())
}
