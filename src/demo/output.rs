//! The demo's files (summary.json, summary.csv, one JSON per transition) and its stdout table.

use crate::atomic::write_atomic;
use crate::cli::{CostKind, FormulationArg};
use crate::demo::sweep::{method_label, Record, TransitionFile};
use crate::error::CliError;
use crate::json::{write_json, JsonOut};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One line of the convergence table: a swimmer and a cost.
#[derive(Clone, Debug, Serialize)]
pub struct TableRow {
    /// The swimmer.
    pub swimmer: String,
    /// The cost.
    pub cost_kind: CostKind,
    /// Transitions attempted.
    pub total: usize,
    /// Converged.
    pub converged: usize,
    /// Converged and within the joint limits.
    pub within_limits: usize,
    /// Median duration T of the converged ones.
    pub median_duration: f64,
    /// Max duration T of the converged ones.
    pub max_duration: f64,
    /// Median cost of the converged ones.
    pub median_cost: f64,
    /// Max cost of the converged ones.
    pub max_cost: f64,
    /// Sum of the solves' wall times (CPU-seconds spent in this group).
    pub solve_seconds: f64,
}

/// The whole summary.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The format's version ([`crate::json::SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Number of links of the swimmers (`--links`).
    pub links: usize,
    /// The formulation.
    pub formulation: FormulationArg,
    /// Start points per problem.
    pub points: usize,
    /// Worker threads.
    pub jobs: usize,
    /// Wall time of the whole demo (solving + writing), seconds.
    pub wall_seconds: f64,
    /// Wall time of the solving alone, seconds.
    pub solve_wall_seconds: f64,
    /// The table.
    pub table: Vec<TableRow>,
    /// Every transition.
    pub transitions: Vec<Record>,
    /// The figure files written (relative to the output directory).
    pub figures: Vec<String>,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The convergence table, grouped by (swimmer, cost) in first-appearance order.
pub fn table(records: &[Record]) -> Vec<TableRow> {
    let mut keys: Vec<(String, CostKind)> = Vec::new();
    for r in records {
        let k = (r.swimmer.clone(), r.cost_kind);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(swimmer, cost_kind)| {
            let group: Vec<&Record> = records
                .iter()
                .filter(|r| r.swimmer == swimmer && r.cost_kind == cost_kind)
                .collect();
            let conv: Vec<&&Record> = group.iter().filter(|r| r.status == "converged").collect();
            let mut ts: Vec<f64> = conv.iter().map(|r| r.duration).collect();
            let mut cs: Vec<f64> = conv.iter().map(|r| r.cost).collect();
            let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
            TableRow {
                total: group.len(),
                converged: conv.len(),
                within_limits: conv.iter().filter(|r| !r.leaves_joint_limits).count(),
                max_duration: max(&ts),
                max_cost: max(&cs),
                median_duration: median(&mut ts),
                median_cost: median(&mut cs),
                solve_seconds: group.iter().map(|r| r.wall_seconds).sum(),
                swimmer,
                cost_kind,
            }
        })
        .collect()
}

/// The table as text.
pub fn render_table(rows: &[TableRow], wall_seconds: f64) -> String {
    let mut s = format!(
        "{:<20} {:<13} {:>9} {:>7} {:>9} {:>9} {:>11} {:>11} {:>9}\n",
        "swimmer",
        "cost",
        "converged",
        "limits",
        "median T",
        "max T",
        "median cost",
        "max cost",
        "solve s"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<20} {:<13} {:>6}/{:<2} {:>7} {:>9.4} {:>9.4} {:>11.4e} {:>11.4e} {:>9.2}\n",
            r.swimmer,
            r.cost_kind.name(),
            r.converged,
            r.total,
            r.within_limits,
            r.median_duration,
            r.max_duration,
            r.median_cost,
            r.max_cost,
            r.solve_seconds
        ));
    }
    s.push_str(&format!("wall time: {wall_seconds:.2} s\n"));
    s
}

fn csv_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The summary CSV: one row per transition.
pub fn summary_csv(records: &[Record]) -> String {
    let mut s = String::from(
        "swimmer,cost_kind,point,start_phase,status,reason,t_f,duration,cost,time_penalty,\
         boundary_error,residuals,transversality_T,transversality_tf,leaves_joint_limits,\
         limits,touches,unconstrained_value,net_x,net_y,net_theta,iterations,rhs_evals,method,wall_seconds\n",
    );
    for r in records {
        let residuals = r
            .residuals
            .iter()
            .map(|v| format!("{v:e}"))
            .collect::<Vec<_>>()
            .join(";");
        let row = [
            csv_text(&r.swimmer),
            r.cost_kind.name().to_string(),
            r.point.to_string(),
            format!("{}", r.start_phase),
            r.status.clone(),
            csv_text(&r.reason),
            csv_num(r.t_f),
            csv_num(r.duration),
            csv_num(r.cost),
            csv_num(r.time_penalty),
            csv_num(r.boundary_error),
            residuals,
            csv_num(r.transversality[0]),
            csv_num(r.transversality[1]),
            r.leaves_joint_limits.to_string(),
            r.limits.word().to_string(),
            r.touches.to_string(),
            csv_num(r.unconstrained_value),
            csv_num(r.net_x),
            csv_num(r.net_y),
            csv_num(r.net_theta),
            r.iterations.to_string(),
            r.rhs_evals.to_string(),
            csv_text(&r.method.map(method_label).unwrap_or_default()),
            format!("{:.4}", r.wall_seconds),
        ];
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// The file name of one transition's JSON.
pub fn transition_file_name(r: &Record) -> String {
    format!("{}_{}_{:02}.json", r.swimmer, r.cost_kind.name(), r.point)
}

/// Write every transition's JSON into `dir/transitions/`; returns the paths.
pub fn write_transitions(dir: &Path, files: &[TransitionFile]) -> Result<Vec<PathBuf>, CliError> {
    let sub = dir.join("transitions");
    files
        .iter()
        .map(|f| {
            let p = sub.join(transition_file_name(&f.record));
            write_json(JsonOut::File(&p), "transition", f)?;
            Ok(p)
        })
        .collect()
}

/// Write summary.json and summary.csv.
pub fn write_summary(dir: &Path, summary: &Summary) -> Result<(), CliError> {
    write_json(JsonOut::File(&dir.join("summary.json")), "summary", summary)?;
    write_atomic(
        &dir.join("summary.csv"),
        summary_csv(&summary.transitions).as_bytes(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(cost: f64, status: &str) -> Record {
        Record {
            swimmer: "s".into(),
            cost_kind: CostKind::Path,
            point: 0,
            start_phase: 0.0,
            status: status.into(),
            reason: "a, \"b\"".into(),
            t_f: 0.5,
            duration: cost * 2.0,
            cost,
            time_penalty: 0.0,
            residuals: vec![1e-12, -2e-12],
            boundary_error: 2e-12,
            transversality: [0.0, 1e-13],
            leaves_joint_limits: false,
            limits: crate::transition_cmd::LimitMode::Ignored,
            touches: 0,
            unconstrained_value: cost,
            net_x: 0.1,
            net_y: f64::NAN,
            net_theta: 0.2,
            transition_displacement: [0.0; 3],
            iterations: 3,
            rhs_evals: 10,
            method: None,
            wall_seconds: 0.5,
        }
    }

    #[test]
    fn table_counts_and_medians() {
        let rs = vec![
            rec(1.0, "converged"),
            rec(3.0, "converged"),
            rec(2.0, "converged"),
            rec(9.0, "not_converged"),
        ];
        let t = table(&rs);
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].total, t[0].converged), (4, 3));
        assert_eq!(t[0].median_cost, 2.0);
        assert_eq!(t[0].max_cost, 3.0);
        assert_eq!(t[0].max_duration, 6.0);
        assert!((t[0].solve_seconds - 2.0).abs() < 1e-12);
    }

    #[test]
    fn csv_quotes_and_blanks() {
        let csv = summary_csv(&[rec(1.0, "converged")]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 2);
        assert!(lines[1].contains("\"a, \"\"b\"\"\""));
        // NaN net_y is written as an empty field.
        assert!(lines[1].contains("1e-1,,2e-1"), "{}", lines[1]);
    }
}
