//! Constrained transitions (`transition`, which respects the joint limits by default): the best transition whose joint
//! angles stay inside the limits at all times, against the joint-limited reference cases of
//! `tests/data/constrained/three_link.json`, computed independently of gaitspline by direct
//! collocation with the limits as bounds at every node (`tools/reference/constrained.py`).
//!
//! A case passes when the constrained result converges, its value (J + cT) is within 1e-6 of
//! the reference optimum, relatively, or within the reference's own refinement error if larger,
//! its touch points are the reference's active sets (joint, bound, time inside the arc within
//! 2 % of T, multiplier within 3 % of the sum of the node multipliers), and its own samples,
//! read back here at 10 001 times, stay inside the limits.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// The value tolerance (the atlas's), unless the reference's refinement error is larger. The
/// reference imposes the bounds at its nodes only: where one binds its value is a slight
/// relaxation, a few 1e-7 below the exact touch-point optimum even at K = 160.
const VALUE_FLOOR: f64 = 1e-6;
/// A sampled joint angle may lie this far beyond the limit (the touch conditions hold to the
/// residual tolerance).
const SAMPLE_SLACK: f64 = 1e-9;

/// Owned command-line arguments.
fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|x| x.to_string()).collect()
}

fn run(args: &[String]) -> (Value, String, Option<i32>) {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run the binary");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (v, stderr, out.status.code())
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

/// The largest |r_j| over a JSON sample list.
fn max_abs_angle(samples: &Value) -> f64 {
    samples["r"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|r| r.as_array().into_iter().flatten())
        .map(|x| x.as_f64().unwrap_or(f64::NAN).abs())
        .fold(
            f64::NEG_INFINITY,
            |m, x| if x.is_nan() || x > m { x } else { m },
        )
}

fn check(case: &Value) -> Result<(), String> {
    let s = |k: &str| case[k].as_str().unwrap_or_default().to_owned();
    let limit = num(case, "joint_limit");
    let args = args(&[
        "transition",
        "--system",
        &s("system"),
        "--gaits",
        &s("gaits"),
        "--from",
        &s("from"),
        "--to",
        &s("to"),
        "--cost",
        &s("cost"),
        "--start-phase",
        &format!("{:?}", num(case, "t0")),
        "--time-penalty",
        &format!("{:?}", num(case, "time_penalty")),
        &format!("--joint-limits={:?},{:?}", -limit, limit),
        "--samples",
        "10001",
        "--json",
    ]);
    let (got, stderr, code) = run(&args);
    let c = &got["constrained"];
    if c["status"] != "converged" {
        return Err(format!(
            "constrained status {} ({}); exit {code:?}: {stderr}",
            c["status"], c["reason"]
        ));
    }
    let best = &case["best"];
    let v_ref = num(best, "value");
    let tol = num(case, "refinement_error").max(VALUE_FLOOR);
    let rel = (num(c, "value") - v_ref) / v_ref;
    if rel.is_nan() || rel > tol {
        return Err(format!(
            "value {} vs the reference {v_ref}: {rel:+.3e}, beyond its refinement error {tol:.1e}",
            num(c, "value")
        ));
    }
    // lower than the reference (a basin its multistart missed): it counts only verified, that
    // is converged (the recomputed residual below tolerance, every multiplier ≥ 0) and inside
    // the limits at every one of its 10 001 samples; the active sets then need not agree
    let lower = rel < -tol;
    if lower {
        println!(
            "{}: {rel:+.3e} below the reference, verified feasible and stationary below",
            case["id"]
        );
    }
    // the unconstrained optimum is the constrained one where the limit does not bind
    let unconstrained = num(&got, "cost_value") + num(&got, "time_penalty") * num(&got, "duration");
    let binding = case["binding"].as_bool().unwrap_or(false);
    if !binding && ((num(c, "value") - unconstrained) / unconstrained).abs() > 1e-10 {
        return Err(format!(
            "the limit does not bind but the constrained value {} differs from the unconstrained {unconstrained}",
            num(c, "value")
        ));
    }
    // the active sets
    let arcs = if lower {
        Vec::new()
    } else {
        best["active_arcs"].as_array().cloned().unwrap_or_default()
    };
    let touches = c["touches"].as_array().cloned().unwrap_or_default();
    if !lower && arcs.len() != touches.len() {
        return Err(format!(
            "{} touch points, the reference has {} active arcs",
            touches.len(),
            arcs.len()
        ));
    }
    let t_dur = num(c, "duration");
    for (t, a) in touches.iter().zip(&arcs) {
        if t["joint"] != a["joint"] || t["bound"] != a["bound"] {
            return Err(format!(
                "touch {t} on another bound than the reference's {a}"
            ));
        }
        let (t0, t1) = (num(a, "t_entry"), num(a, "t_exit"));
        let time = num(t, "time");
        if !(time >= t0 - 0.02 * t_dur && time <= t1 + 0.02 * t_dur) {
            return Err(format!(
                "touch at t = {time}, the reference's arc [{t0}, {t1}]"
            ));
        }
        let (m, m_ref) = (num(t, "multiplier"), num(a, "multiplier_sum"));
        if !(m > 0.0 && ((m - m_ref) / m_ref).abs() < 0.03) {
            return Err(format!("multiplier {m}, the reference's {m_ref}"));
        }
    }
    // inside the limits at every sample of its own trajectory
    let samples = &c["samples"];
    let n = samples["t"].as_array().map_or(0, Vec::len);
    let worst = max_abs_angle(samples);
    if n != 10_001 || worst.is_nan() || worst > limit + SAMPLE_SLACK {
        return Err(format!(
            "{n} samples, max |α| {worst} against the limit {limit}"
        ));
    }
    Ok(())
}

fn reference_cases(file: &str) -> Vec<Value> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/constrained")
        .join(file);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("reference file"))
        .expect("reference JSON");
    doc["cases"].as_array().expect("cases").clone()
}

#[test]
fn constrained_cases_reach_the_reference() {
    let mut cases = reference_cases("three_link.json");
    assert!(cases.len() >= 14);
    // tighter limits, where the best inside the limits is another basin that touches nothing
    // (the branch that rides the limit costs 23–90 % more there)
    let tight = reference_cases("three_link_tight.json");
    assert!(tight.len() >= 4);
    cases.extend(tight);
    let binding = cases.iter().filter(|c| c["binding"] == true).count();
    assert!(binding >= 4, "the reference must include binding cases");
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|c| check(c).err().map(|e| format!("{}: {e}", c["id"])))
        .collect();
    println!(
        "constrained: {} of {} reference cases reached ({binding} with an active limit)",
        cases.len() - failures.len(),
        cases.len()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The five-link demo's one transition that leaves the spec's ±2.5 rad (torque-optimal from
/// t₀ = 1/6: it touches joint 0 once), and a start where they do not bind, out of sample: the
/// touch loop was built on the three-link cases.
#[test]
fn five_link_constrained_cases_reach_the_reference() {
    let cases = reference_cases("five_link.json");
    assert!(cases.iter().any(|c| c["binding"] == true));
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|c| check(c).err().map(|e| format!("{}: {e}", c["id"])))
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The six-link demo's torque-optimal transitions whose unconstrained optimum leaves the spec's
/// ±2.5 rad, out of sample: t₀ = 1/3 and 5/12 (one touch of joint 0 each, in the reference as in
/// the solver) and 2/12, where the solver's answer is an unconstrained optimum inside the limits,
/// 0.28 % below the reference's best (one touch): a basin its multistart did not find, so it
/// counts only verified (see `check`). About 70 s for the three on this project's 2-core
/// machine (they took several minutes each before the touch homotopy ran on the multiple
/// shot), so not in CI: `cargo test --release --test constrained -- --ignored six_link`.
#[test]
#[ignore = "six-link constrained transitions take over 20 s each"]
fn six_link_constrained_cases_reach_the_reference() {
    let cases = reference_cases("six_link.json");
    assert!(cases.iter().all(|c| c["binding"] == true));
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|c| check(c).err().map(|e| format!("{}: {e}", c["id"])))
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// With the spec's own limits (±2.5 rad) no three-link demo transition leaves them, so the
/// constrained optimum is the unconstrained one, to 1e-10, with no touch point (24 spline
/// transitions), and the path cost's choice inside the limits is the unconstrained optimum (12).
#[test]
fn inactive_limits_return_the_unconstrained_optimum() {
    let mut checked = 0;
    for system in ["three_link_perfect"] {
        for cost in ["acceleration", "torque"] {
            for k in 0..12 {
                let args = args(&[
                    "transition",
                    "--system",
                    system,
                    "--cost",
                    cost,
                    "--start-phase",
                    &format!("{:?}", k as f64 / 12.0),
                    "--samples",
                    "3",
                    "--json",
                ]);
                let (got, stderr, code) = run(&args);
                let c = &got["constrained"];
                let what = format!("{cost} t0 = {k}/12 (exit {code:?}: {stderr})");
                assert_eq!(got["status"], "converged", "{what}");
                assert_eq!(
                    got["limits"], "constrained",
                    "{what}: the default respects them"
                );
                assert_eq!(got["leaves_joint_limits"], false, "{what}");
                assert_eq!(c["status"], "converged", "{what}: {}", c["reason"]);
                let v = num(&got, "cost_value") + num(&got, "time_penalty") * num(&got, "duration");
                let vc = num(c, "value");
                assert!(((vc - v) / v).abs() < 1e-10, "{what}: {vc} vs {v}");
                assert!((num(c, "t_f") - num(&got, "t_f")).abs() < 1e-10, "{what}");
                assert_eq!(c["touches"].as_array().map(Vec::len), Some(0), "{what}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 24);
    // the path cost chooses the best optimum inside the limits: the unconstrained one here
    for k in 0..12 {
        let base = [
            "transition",
            "--system",
            "three_link_viscous",
            "--cost",
            "path",
            "--start-phase",
            &format!("{:?}", k as f64 / 12.0),
            "--samples",
            "3",
            "--json",
        ];
        let (inside, _, _) = run(&args(&base));
        let mut free = args(&base);
        free.push("--ignore-limits".into());
        let (free, stderr, code) = run(&free);
        let what = format!("path t0 = {k}/12 (exit {code:?}: {stderr})");
        assert_eq!(inside["limits"], "selected", "{what}");
        assert_eq!(inside["status"], "converged", "{what}");
        let (a, b) = (num(&inside, "cost_value"), num(&free, "cost_value"));
        assert!(((a - b) / b).abs() < 1e-10, "{what}: {a} vs {b}");
    }
}

/// Limits that cannot be limits are bad input, named as such.
#[test]
fn malformed_joint_limits_are_rejected() {
    for bad in ["2.3,-2.3", "1", "a,b", "-1,NaN"] {
        let args = args(&[
            "transition",
            "--system",
            "three_link_perfect",
            "--cost",
            "acceleration",
            &format!("--joint-limits={bad}"),
        ]);
        let (_, stderr, code) = run(&args);
        assert_eq!(code, Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("joint-limits"), "{bad}: {stderr}");
    }
}

/// `--ignore-limits` gives the paper's answer: the unconstrained optimum, flagged where it
/// leaves the limits, with no constrained object; it cannot be combined with `--joint-limits`.
/// Without it the same start (where ±2.3 rad binds) answers inside the limits, and the path
/// cost chooses the best optimum inside them.
#[test]
fn ignore_limits_gives_the_unconstrained_answer() {
    let base = [
        "transition",
        "--system",
        "three_link_perfect",
        "--cost",
        "acceleration",
        "--start-phase",
        "0.5",
        "--samples",
        "3",
        "--json",
    ];
    let with = |extra: &[&str]| {
        let mut a = args(&base);
        a.extend(args(extra));
        run(&a)
    };
    // the spec's ±2.5 rad: ignored, still flagged by them
    let (free, stderr, code) = with(&["--ignore-limits"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(free["limits"], "ignored");
    assert!(free["constrained"].is_null());
    assert_eq!(free["joint_limits"][0], serde_json::json!([-2.5, 2.5]));
    // ±2.3 rad binds here: respected by default, the answer costs more and stays inside
    let (tight, stderr, code) = with(&["--joint-limits=-2.3,2.3"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(tight["limits"], "constrained");
    assert_eq!(
        tight["leaves_joint_limits"], true,
        "the unconstrained optimum leaves ±2.3"
    );
    let c = &tight["constrained"];
    assert_eq!(c["status"], "converged", "{}", c["reason"]);
    let v_free = num(&free, "cost_value") + num(&free, "time_penalty") * num(&free, "duration");
    assert!(num(c, "value") > v_free, "{} vs {v_free}", num(c, "value"));
    assert!(!c["touches"].as_array().unwrap().is_empty());
    let (_, stderr, code) = with(&["--ignore-limits", "--joint-limits=-2.3,2.3"]);
    assert_eq!(code, Some(2), "{stderr}");
    // the path cost: the best optimum inside the limits
    let mut a = args(&base);
    a[4] = "path".into();
    a[2] = "three_link_viscous".into();
    let (path, stderr, code) = run(&a);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(path["limits"], "selected");
    assert!(path["constrained"].is_null());
}

/// `landscape` respects the limits as `transition` does: with ±2.3 rad binding, its JSON
/// carries the same constrained optimum (the answer, costlier than every unconstrained optimum
/// it started from) and the figure is drawn with it; `--ignore-limits` drops it.
#[test]
fn the_landscape_shows_the_constrained_optimum() {
    let dir = std::env::temp_dir().join(format!("gaitspline-land-limits-{}", std::process::id()));
    let common = [
        "--system",
        "three_link_perfect",
        "--cost",
        "acceleration",
        "--start-phase",
        "0.25",
    ];
    let land = |extra: &str, out: &Path| {
        let mut a = args(&["landscape"]);
        a.extend(args(&common));
        a.extend(args(&[extra, "--out", out.to_str().unwrap()]));
        let o = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
            .args(&a)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stem = "landscape_three_link_perfect_acceleration_0.2500";
        assert!(out.join(format!("{stem}.png")).exists());
        let json = std::fs::read(out.join(format!("{stem}.json"))).unwrap();
        serde_json::from_slice::<Value>(&json).unwrap()
    };
    let tight = land("--joint-limits=-2.3,2.3", &dir.join("tight"));
    assert_eq!(tight["limits"], "constrained");
    assert_eq!(tight["joint_limits"][1], serde_json::json!([-2.3, 2.3]));
    let c = &tight["constrained"];
    assert_eq!(c["status"], "converged", "{}", c["reason"]);
    assert!(!c["touches"].as_array().unwrap().is_empty(), "{c}");
    let best_free = tight["local_optima"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| num(o, "value"))
        .fold(f64::INFINITY, f64::min);
    assert!(
        num(c, "value") > best_free,
        "{} vs {best_free}",
        num(c, "value")
    );
    // the same problem through `transition`: the same constrained optimum
    let mut a = args(&["transition"]);
    a.extend(args(&common));
    a.extend(args(&[
        "--joint-limits=-2.3,2.3",
        "--samples",
        "3",
        "--json",
    ]));
    let (tr, stderr, code) = run(&a);
    assert_eq!(code, Some(0), "{stderr}");
    let v = num(&tr["constrained"], "value");
    assert!(
        (num(c, "value") - v).abs() <= 1e-9 * v,
        "{} vs {v}",
        num(c, "value")
    );
    let free = land("--ignore-limits", &dir.join("free"));
    assert_eq!(free["limits"], "ignored");
    assert!(free["constrained"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `demo --joint-limits` answers inside the limits where they bind: the record is the
/// constrained optimum's (touch points counted and listed, samples inside the limits), the
/// figures are drawn with them; `--ignore-limits` gives the paper's answer, marked as leaving.
#[test]
fn the_demo_respects_tightened_limits() {
    let dir = std::env::temp_dir().join(format!("gaitspline-demo-limits-{}", std::process::id()));
    let demo = |extra: &str, out: &Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["demo", "--points", "2", "--jobs", "2", extra, "--out"])
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        summary["transitions"].as_array().unwrap().clone()
    };
    let tight = demo("--joint-limits=-2.3,2.3", &dir.join("tight"));
    let free = demo("--ignore-limits", &dir.join("free"));
    let pick = |v: &[Value]| {
        v.iter()
            .find(|r| r["cost_kind"] == "acceleration" && r["point"] == 1)
            .unwrap()
            .clone()
    };
    let (t, f) = (pick(&tight), pick(&free));
    assert_eq!(t["limits"], "constrained");
    assert_eq!(t["status"], "converged", "{}", t["reason"]);
    assert_eq!(t["leaves_joint_limits"], false);
    assert!(t["touches"].as_u64().unwrap() >= 1, "{t}");
    assert_eq!(f["limits"], "ignored");
    // the spec's ±2.5 rad are not left, so the ignored run's flag is about them: inside
    assert_eq!(f["leaves_joint_limits"], false);
    let value = |r: &Value| num(r, "cost") + num(r, "time_penalty") * num(r, "duration");
    assert!(value(&t) > value(&f), "the constrained answer costs more");
    assert!((num(&t, "unconstrained_value") - value(&f)).abs() < 1e-9 * value(&f));
    let file: Value = serde_json::from_slice(
        &std::fs::read(dir.join("tight/transitions/three_link_perfect_acceleration_01.json"))
            .unwrap(),
    )
    .unwrap();
    assert_eq!(file["joint_limits"][0], serde_json::json!([-2.3, 2.3]));
    assert_eq!(file["touch_points"][0]["bound"], "upper");
    for r in file["transition"]["r"].as_array().unwrap() {
        for a in r.as_array().unwrap() {
            let a = a.as_f64().unwrap();
            assert!(a.abs() <= 2.3 + SAMPLE_SLACK, "sample {a} outside ±2.3");
        }
    }
    assert!(dir.join("tight/fig3_transitions.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `demo --torque-limit` solves the torque-bounded problem: the records converge, and each
/// transition file lists the arcs on which the torque rides its bound, inside the transition
/// (the Fig. 3 sheet draws them); the other costs are not bounded.
#[test]
fn the_demo_reports_its_control_arcs() {
    let dir = std::env::temp_dir().join(format!("gaitspline-demo-arcs-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "demo",
            "--points",
            "2",
            "--jobs",
            "2",
            "--torque-limit",
            "0.03",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |name: &str| -> Value {
        serde_json::from_slice(&std::fs::read(dir.join("transitions").join(name)).unwrap()).unwrap()
    };
    let mut arcs_seen = 0;
    for k in ["00", "01"] {
        let torque = read(&format!("three_link_perfect_torque_{k}.json"));
        assert_eq!(torque["record"]["status"], "converged");
        let duration = num(&torque["record"], "duration");
        for arc in torque["control_arcs"].as_array().unwrap() {
            let (entry, exit) = (arc[0].as_f64().unwrap(), arc[1].as_f64().unwrap());
            assert!(
                0.0 <= entry && entry <= exit && exit <= duration + 1e-12,
                "{arc}"
            );
            arcs_seen += 1;
        }
        let accel = read(&format!("three_link_perfect_acceleration_{k}.json"));
        assert!(accel["control_arcs"].as_array().unwrap().is_empty());
    }
    assert!(
        arcs_seen >= 1,
        "τ = 0.03 binds on the demo's torque transitions"
    );
    assert!(dir.join("fig3_transitions.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reference's active torque intervals merged per joint and bound where they are less
/// than `gap` apart (it reports them node by node): `(joint, bound, entry, exit)`.
fn merged_arcs(arcs: &[Value], gap: f64) -> Vec<(u64, String, f64, f64)> {
    let mut v: Vec<(u64, String, f64, f64)> = arcs
        .iter()
        .map(|a| {
            (
                a["joint"].as_u64().unwrap(),
                a["bound"].as_str().unwrap().to_owned(),
                num(a, "t_first"),
                num(a, "t_last"),
            )
        })
        .collect();
    v.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)).then(a.2.total_cmp(&b.2)));
    let mut out: Vec<(u64, String, f64, f64)> = Vec::new();
    for a in v {
        match out.last_mut() {
            Some(l) if l.0 == a.0 && l.1 == a.1 && a.2 - l.3 < gap => l.3 = l.3.max(a.3),
            _ => out.push(a),
        }
    }
    out
}

/// Which control bound a reference file holds.
#[derive(Clone, Copy)]
enum Bound {
    /// `--torque-limit`: every |Fᵢ| ≤ τ, intervals per joint and sign.
    Torque,
    /// `--acceleration-limit`: |a|_g ≤ A, one scalar bound.
    Acceleration,
}

impl Bound {
    /// (option, the case's limit field, ours: the JSON's arcs field)
    fn keys(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Bound::Torque => ("--torque-limit", "torque_limit", "torque_arcs"),
            Bound::Acceleration => (
                "--acceleration-limit",
                "acceleration_limit",
                "acceleration_arcs",
            ),
        }
    }

    /// Our clamped intervals as `(joint, bound, entry, exit)` (the scalar bound as joint 0).
    fn ours(self, c: &Value) -> Vec<(u64, String, f64, f64)> {
        let arcs = c[self.keys().2].as_array().cloned().unwrap_or_default();
        let mut v: Vec<(u64, String, f64, f64)> = arcs
            .iter()
            .map(|a| match self {
                Bound::Torque => (
                    a["joint"].as_u64().unwrap(),
                    a["bound"].as_str().unwrap().to_owned(),
                    num(a, "entry"),
                    num(a, "exit"),
                ),
                Bound::Acceleration => (
                    0,
                    "norm".into(),
                    a[0].as_f64().unwrap_or(f64::NAN),
                    a[1].as_f64().unwrap_or(f64::NAN),
                ),
            })
            .collect();
        v.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)).then(a.2.total_cmp(&b.2)));
        v
    }

    /// The largest sampled value of the bounded quantity: |Fᵢ|, or |a|_g = √(cost rate).
    fn peak(self, c: &Value) -> f64 {
        let values: Vec<f64> = match self {
            Bound::Torque => c["samples"]["effort"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|r| {
                    r.as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap_or(f64::NAN).abs())
                })
                .collect(),
            Bound::Acceleration => c["samples"]["cost_rate"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap_or(f64::NAN).sqrt())
                .collect(),
        };
        values
            .into_iter()
            .fold(0.0_f64, |m, x| if x.is_nan() { f64::NAN } else { m.max(x) })
    }
}

/// Control-bounded transitions against the reference with the bound as NLP constraints at every
/// collocation node and interval end: the value within the reference's refinement error (at
/// least 1e-6), the same clamped intervals (joint, bound, entry and exit within 2 % of T), every
/// sampled value within the bound.
fn bounded_cases_reach_the_reference(file: &str, bound: Bound) {
    let cases = reference_cases(file);
    assert!(cases.len() >= 3);
    let (option, limit_key, _) = bound.keys();
    let mut failures = Vec::new();
    for case in &cases {
        let s = |k: &str| case[k].as_str().unwrap().to_owned();
        let limit = num(case, limit_key);
        let args = args(&[
            "transition",
            "--system",
            &s("system"),
            "--gaits",
            &s("gaits"),
            "--from",
            &s("from"),
            "--to",
            &s("to"),
            "--cost",
            &s("cost"),
            "--start-phase",
            &format!("{:?}", num(case, "t0")),
            "--time-penalty",
            &format!("{:?}", num(case, "time_penalty")),
            &format!("{option}={limit:?}"),
            "--samples",
            "2001",
            "--json",
        ]);
        let (got, stderr, code) = run(&args);
        let c = &got["constrained"];
        let id = case["id"].as_str().unwrap_or("?");
        if c["status"] != "converged" || code != Some(0) {
            failures.push(format!(
                "{id}: {} ({}), exit {code:?}: {stderr}",
                c["status"], c["reason"]
            ));
            continue;
        }
        let v_ref = num(&case["best"], "value");
        let tol = num(case, "refinement_error").max(VALUE_FLOOR);
        let rel = (num(c, "value") - v_ref) / v_ref;
        if rel.is_nan() || rel.abs() > tol {
            failures.push(format!(
                "{id}: value {} vs {v_ref}: {rel:+.3e}",
                num(c, "value")
            ));
        }
        let t_dur = num(c, "duration");
        let ref_arcs = match bound {
            Bound::Torque => case["best"]["torque_arcs"].as_array().unwrap().clone(),
            Bound::Acceleration => case["best"]["acceleration_arcs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| {
                    let mut a = a.clone();
                    a["joint"] = serde_json::json!(0);
                    a["bound"] = serde_json::json!("norm");
                    a
                })
                .collect(),
        };
        let want = merged_arcs(&ref_arcs, 0.02 * t_dur);
        let have = bound.ours(c);
        let same = want.len() == have.len()
            && want.iter().zip(&have).all(|(w, h)| {
                w.0 == h.0
                    && w.1 == h.1
                    && (w.2 - h.2).abs() < 0.02 * t_dur
                    && (w.3 - h.3).abs() < 0.02 * t_dur
            });
        if !same {
            failures.push(format!(
                "{id}: clamped intervals {have:?}, the reference's {want:?}"
            ));
        }
        let peak = bound.peak(c);
        if peak.is_nan() || peak > limit * (1.0 + 1e-9) {
            failures.push(format!(
                "{id}: a sampled value {peak} above the bound {limit}"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// `--torque-limit` against `tests/data/constrained/three_link_torque_bounded.json`.
#[test]
fn torque_bounded_cases_reach_the_reference() {
    bounded_cases_reach_the_reference("three_link_torque_bounded.json", Bound::Torque);
}

/// `--acceleration-limit` against `tests/data/constrained/three_link_acceleration_bounded.json`.
#[test]
fn acceleration_bounded_cases_reach_the_reference() {
    bounded_cases_reach_the_reference("three_link_acceleration_bounded.json", Bound::Acceleration);
}

/// A control bound is a constraint of its own cost only, and must be a number > 0.
#[test]
fn control_limits_are_checked() {
    for (option, cost, bad) in [
        ("torque-limit", "torque", "0"),
        ("torque-limit", "torque", "-1"),
        ("torque-limit", "torque", "NaN"),
        ("torque-limit", "acceleration", "0.02"),
        ("acceleration-limit", "acceleration", "0"),
        ("acceleration-limit", "acceleration", "inf"),
        ("acceleration-limit", "torque", "0.7"),
    ] {
        let args = args(&[
            "transition",
            "--system",
            "three_link_perfect",
            "--cost",
            cost,
            &format!("--{option}={bad}"),
        ]);
        let (_, stderr, code) = run(&args);
        assert_eq!(code, Some(2), "{option} {cost} {bad}: {stderr}");
        assert!(stderr.contains(option), "{option} {cost} {bad}: {stderr}");
    }
}
