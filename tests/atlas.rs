//! The reference atlas (`tests/data/atlas/*.json`): optimal transitions computed independently
//! of gaitspline by direct collocation with IPOPT from many starts (`tools/reference/`, see each
//! file's `about`), over cases the search was not tuned on: start phases off the demo grid, time
//! penalties from 0.1× to 10× the default, both directions, other gait pairs, three to six links.
//!
//! A case passes when `gaitspline transition --json` converges (boundary residuals < 1e-9) and
//! its value (`J + c T`, or the length) is within 1e-6 relative of the reference's best optimum,
//! or lower and then stationary: transversality `|∂V/∂T| T / V` and `|∂V/∂t_f| P / V` below
//! 1e-7. Completeness is counted too: of the reference's distinct local optima within 10 % of
//! its best, how many the result's list of local optima contains.
//!
//! By default a CI-sized subset runs (about [`SUBSET`] three-link cases, evenly spread over the
//! file, and the first [`HIGHER_N`] cases of each higher-link file); with
//! `GAITSPLINE_ATLAS=all` every case runs:
//!
//! ```text
//! GAITSPLINE_ATLAS=all cargo test --release --test atlas -- --nocapture
//! ```

use serde_json::Value;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The subset runs about this many three-link cases (every k-th, k = ⌊cases / SUBSET⌋).
const SUBSET: usize = 64;
/// The subset runs this many cases of each four- to six-link file.
const HIGHER_N: usize = 2;
/// The value must be within this of the reference's best, relatively (or lower).
const VALUE_TOL: f64 = 1e-6;
/// Boundary residuals of a converged result.
const BOUNDARY_TOL: f64 = 1e-9;
/// Relative transversality of a result lower than the reference.
const STATIONARY_TOL: f64 = 1e-7;

/// Cases the search is known to miss today, with the excess measured when they were listed:
/// they are reported, not hidden. The test fails when any other case misses, and when a listed
/// case stops missing (so that the list cannot go stale).
const KNOWN_MISSES: &[(&str, &str)] = &[];

struct Case {
    file: String,
    v: Value,
}

/// Cases that were known misses and reach the reference now, in the CI subset whatever the
/// stride:
/// - the flat valley floor resolved on half rows (`refine/flat.rs`): acceleration, 2× c;
/// - branches of the fixed-end problem reached only from longer durations, carried down by the
///   grid's downward sweep from the row past its stop (`grid/sweep.rs`): the torque transition
///   (+0.85 % before), the acceleration transition at 10× c (+0.77 %; at the reference's
///   (t_f, T) = (0.559, 0.301) the Hermite curve's branch has J = 0.606, the one from above
///   0.538) and the five-link one (+4.2 %, the reference's second-best optimum).
const FIXED_MISSES: &[&str] = &[
    "three_link_perfect:forward->turning:acceleration:c2:t0=0.6850",
    "three_link_perfect:turning->turning_right:torque:c1:t0=0.1850",
    "three_link_perfect:forward->turning:acceleration:c10:t0=0.6850",
    "five_link_perfect:forward->turning:acceleration:c1:t0=0.3700",
];

fn cases() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/atlas");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/data/atlas")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    let all = std::env::var("GAITSPLINE_ATLAS").is_ok_and(|v| v == "all");
    let mut out = Vec::new();
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&f).expect("atlas file"))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let list = doc["cases"]
            .as_array()
            .unwrap_or_else(|| panic!("{name}: cases"));
        let three = name.starts_with("three_link");
        let stride = (list.len() / SUBSET).max(1);
        for (k, c) in list.iter().enumerate() {
            let id = c["id"].as_str().unwrap_or_default();
            let keep = all
                || FIXED_MISSES.contains(&id)
                || if three { k % stride == 0 } else { k < HIGHER_N };
            if keep {
                out.push(Case {
                    file: name.clone(),
                    v: c.clone(),
                });
            }
        }
    }
    out
}

/// The outcome of one case: `Err` with what failed, `Ok` with `(found, of)` reference optima.
fn check(case: &Value) -> Result<(usize, usize), String> {
    let s = |k: &str| case[k].as_str().unwrap_or_else(|| panic!("{k}")).to_owned();
    let cost = s("cost");
    let mut args = vec![
        "transition".to_owned(),
        "--system".to_owned(),
        s("system"),
        "--gaits".to_owned(),
        s("gaits"),
        "--from".to_owned(),
        s("from"),
        "--to".to_owned(),
        s("to"),
        "--cost".to_owned(),
        cost.clone(),
        "--start-phase".to_owned(),
        format!("{:?}", case["t0"].as_f64().expect("t0")),
        "--samples".to_owned(),
        "3".to_owned(),
        // the reference solves the unconstrained problem
        "--ignore-limits".to_owned(),
        "--json".to_owned(),
    ];
    if let Some(c) = case["time_penalty"].as_f64() {
        args.push("--time-penalty".to_owned());
        args.push(format!("{c:?}"));
    }
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&args)
        .output()
        .expect("run the binary");
    let got: Value = serde_json::from_slice(&out.stdout).map_err(|e| {
        format!(
            "no JSON ({e}); exit {:?}: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        )
    })?;
    if got["status"] != "converged" {
        return Err(format!("status {} ({})", got["status"], got["reason"]));
    }
    let num = |k: &str| got[k].as_f64().unwrap_or(f64::NAN);
    let boundary = num("boundary_error");
    if boundary.is_nan() || boundary >= BOUNDARY_TOL {
        return Err(format!("boundary error {boundary:e}"));
    }
    let path = cost == "path";
    let (t, c) = (num("duration"), num("time_penalty"));
    let value = if path {
        num("cost_value")
    } else {
        num("cost_value") + c * t
    };
    let best = &case["best"];
    let v_ref = best["value"].as_f64().expect("best.value");
    let excess = (value - v_ref) / v_ref.abs();
    if excess.is_nan() || excess > VALUE_TOL {
        return Err(format!(
            "value {value:.10e} exceeds the reference {v_ref:.10e} by {excess:+.3e} \
             (t_f {:.5} T {:.5}; reference t_f {:.5} T {:.5})",
            num("t_f"),
            t,
            best["t_f"].as_f64().unwrap_or(f64::NAN),
            best["T"].as_f64().unwrap_or(f64::NAN),
        ));
    }
    if excess < -VALUE_TOL {
        // lower than the reference: it must be a stationary point of V(t_f, T)
        let tr = got["transversality"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|x| x.as_f64().unwrap_or(f64::NAN))
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default();
        let scales = if path { [0.0, 1.0] } else { [t, 1.0] };
        for (k, (d, sc)) in tr.iter().zip(scales).enumerate() {
            let rel = (d * sc / value).abs();
            if sc > 0.0 && (rel.is_nan() || rel >= STATIONARY_TOL) {
                return Err(format!(
                    "value {excess:+.3e} below the reference but transversality[{k}] {rel:e}"
                ));
            }
        }
    }
    // completeness: the reference's optima within 10 % of its best among ours
    let ours: Vec<(f64, f64, f64)> = got["local_optima"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|o| {
                    (
                        o["t_f"].as_f64().unwrap_or(f64::NAN),
                        o["duration"].as_f64().unwrap_or(f64::NAN),
                        o["value"].as_f64().unwrap_or(f64::NAN),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let period = 1.0;
    let mut of = 0;
    let mut found = 0;
    for o in case["optima"].as_array().into_iter().flatten() {
        let ov = o["value"].as_f64().unwrap_or(f64::NAN);
        if ov.is_nan() || ov > 1.1 * v_ref {
            continue;
        }
        of += 1;
        let otf = o["t_f"].as_f64().unwrap_or(f64::NAN);
        let hit = ours.iter().any(|&(tf, _, v)| {
            let d = (tf - otf).rem_euclid(period);
            d.min(period - d) < 1e-3 && ((v - ov) / ov).abs() < 1e-5
        });
        found += usize::from(hit);
    }
    Ok((found, of))
}

#[test]
fn atlas_cases_reach_the_reference_optimum() {
    let cases = cases();
    assert!(
        cases.len() >= 60,
        "the atlas subset has {} cases, fewer than 60",
        cases.len()
    );
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(k) else { break };
                let start = std::time::Instant::now();
                let r = check(&case.v);
                let secs = start.elapsed().as_secs_f64();
                results.lock().unwrap().push((k, r, secs));
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    let (mut failures, mut found, mut of, mut known) = (Vec::new(), 0, 0, 0);
    let mut slowest: Vec<(String, f64)> = Vec::new();
    for (k, r, secs) in &results {
        let file = &cases[*k].file;
        match slowest.iter_mut().find(|(f, _)| f == file) {
            Some(e) => e.1 = e.1.max(*secs),
            None => slowest.push((file.clone(), *secs)),
        }
        let raw_id = cases[*k].v["id"].as_str().unwrap_or_default();
        let id = format!("{}: {raw_id}", cases[*k].file);
        let listed = KNOWN_MISSES.iter().find(|(m, _)| *m == raw_id);
        match (r, listed) {
            (Ok((f, o)), None) => {
                found += f;
                of += o;
            }
            (Ok(_), Some((_, was))) => failures.push(format!(
                "{id}: listed as a known miss ({was}) but reaches the reference now: remove it from KNOWN_MISSES"
            )),
            (Err(e), Some((_, was))) => {
                known += 1;
                println!("known miss {id} (listed at {was}): {e}");
            }
            (Err(e), None) => failures.push(format!("{id}: {e}")),
        }
    }
    println!(
        "atlas: {} of {} cases at the reference optimum ({known} known misses); local optima within 10 %: {found} of {of} listed",
        results.len() - failures.len() - known,
        results.len()
    );
    // wall time of one `transition` process, for information only (speed is claimed from the
    // benchmarks): two run at once
    for (file, secs) in &slowest {
        println!("atlas: slowest case of {file}: {secs:.2} s wall");
    }
    assert_eq!(results.len(), cases.len());
    assert!(failures.is_empty(), "{failures:#?}");
}
