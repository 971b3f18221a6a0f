//! A reduced `gaitspline demo` (3 start points) run through the built binary, with its outputs
//! checked for content: every converged transition meets its boundary conditions (recomputed
//! here from the saved samples and the gaits, not read from a flag), costs are positive, the
//! files parse, the figures exist and are not trivial, and the forward gait's net displacement
//! matches the independent values of `docs/physics.md` §6.3.

mod support;

use gaitspline_solver::shoot::newton::max_abs;
use gaitspline_solver::{GaitLibrary, Geometry, GeometryJet, Level};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use support::max_abs_diff;

fn out_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitspline-demo-reduced-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().map(num).collect())
        .unwrap_or_default()
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} does not parse: {e}", p.display()))
}

/// The largest |a − b|, NaN when any entry is NaN (a NaN must fail the check it feeds).
fn metric_inner(g: &[[f64; 2]; 2], u: &[f64], v: &[f64]) -> f64 {
    (0..2)
        .flat_map(|i| (0..2).map(move |j| (i, j)))
        .map(|(i, j)| g[i][j] * u[i] * v[j])
        .sum()
}

/// Boundary conditions of one converged transition, from its file.
fn check_boundary(file: &Value, gaits: &GaitLibrary) {
    let rec = &file["record"];
    let name = format!(
        "{} {} point {}",
        rec["swimmer"], rec["cost_kind"], rec["point"]
    );
    let from = gaits.get::<2>("forward").unwrap();
    let to = gaits.get::<2>("turning").unwrap();
    let t0 = num(&file["t0"]);
    let t_f = num(&rec["t_f"]);
    let duration = num(&rec["duration"]);
    let tr = &file["transition"];
    let t = vec_of(&tr["t"]);
    let r: Vec<Vec<f64>> = tr["r"].as_array().unwrap().iter().map(vec_of).collect();
    let rdot: Vec<Vec<f64>> = tr["rdot"].as_array().unwrap().iter().map(vec_of).collect();
    assert!(
        t.len() >= 2 && r.len() == t.len() && rdot.len() == t.len(),
        "{name}"
    );
    assert!(t[0].abs() < 1e-15, "{name}: starts at {}", t[0]);
    assert!(
        (t[t.len() - 1] - duration).abs() <= 1e-12 * duration.max(1.0),
        "{name}: last sample {} vs T {duration}",
        t[t.len() - 1]
    );
    assert!(
        duration > 0.0 && duration.is_finite(),
        "{name}: T = {duration}"
    );
    let cost = num(&rec["cost"]);
    assert!(cost > 0.0 && cost.is_finite(), "{name}: cost {cost}");
    // Start on the current gait at t0, end on the target gait at t_f.
    let (r0, rt) = (&r[0], &r[r.len() - 1]);
    let e0 = max_abs_diff(r0, &from.eval(t0, 0));
    let e1 = max_abs_diff(rt, &to.eval(t_f, 0));
    assert!(e0 < 1e-8, "{name}: |r(0) - φ₀(t₀)| = {e0:e}");
    assert!(e1 < 1e-8, "{name}: |r(T) - φ_d(t_f)| = {e1:e}");
    let (v0, vt) = (&rdot[0], &rdot[rdot.len() - 1]);
    let vd = to.eval(t_f, 1);
    match rec["cost_kind"].as_str() {
        Some("path") => {
            // The shortest path meets the target gait g-orthogonally.
            let mut jet = GeometryJet::<f64, 2>::default();
            gaitspline_generated::ThreeLinkViscous
                .eval(&[rt[0], rt[1]], Level::Metric, &mut jet)
                .unwrap();
            let cosine = metric_inner(&jet.g, vt, &vd)
                / (metric_inner(&jet.g, vt, vt).sqrt() * metric_inner(&jet.g, &vd, &vd).sqrt());
            assert!(
                cosine.abs() < 1e-8,
                "{name}: g-cosine with the gait {cosine:e}"
            );
        }
        Some("acceleration") | Some("torque") => {
            let vs = from.eval(t0, 1);
            let scale = 1.0 + max_abs(vs.iter().chain(&vd).copied());
            let e2 = max_abs_diff(v0, &vs);
            let e3 = max_abs_diff(vt, &vd);
            assert!(e2 < 1e-8 * scale, "{name}: |ṙ(0) - φ̇₀(t₀)| = {e2:e}");
            assert!(e3 < 1e-8 * scale, "{name}: |ṙ(T) - φ̇_d(t_f)| = {e3:e}");
        }
        other => panic!("{name}: unknown cost kind {other:?}"),
    }
    // The reported cost is the integral of the sampled cost rate (trapezoid, 1e-3 relative).
    let rate = vec_of(&tr["cost_rate"]);
    let quad: f64 = (1..t.len())
        .map(|k| 0.5 * (rate[k] + rate[k - 1]) * (t[k] - t[k - 1]))
        .sum();
    assert!(
        (quad - cost).abs() <= 1e-3 * cost,
        "{name}: ∫ rate = {quad} vs cost {cost}"
    );
}

#[test]
fn reduced_demo_writes_consistent_results_and_figures() {
    let dir = out_dir();
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .args(["demo", "--points", "3", "--jobs", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("run the binary");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "demo failed: {stdout}\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The table names every problem and a wall time.
    for needle in [
        "three_link_viscous",
        "three_link_perfect",
        "torque",
        "wall time",
    ] {
        assert!(stdout.contains(needle), "table lacks {needle}: {stdout}");
    }

    let summary = read_json(&dir.join("summary.json"));
    let transitions = summary["transitions"].as_array().expect("transitions");
    assert_eq!(transitions.len(), 9, "3 problems x 3 start points");
    let csv = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 10, "header + 9 rows");
    let header: Vec<&str> = lines[0].split(',').collect();
    for col in [
        "swimmer",
        "cost_kind",
        "start_phase",
        "status",
        "reason",
        "t_f",
        "duration",
        "cost",
        "residuals",
        "leaves_joint_limits",
        "net_x",
        "net_y",
        "net_theta",
    ] {
        assert!(header.contains(&col), "csv lacks column {col}");
    }

    let gaits = GaitLibrary::bundled_three_link();
    let mut converged = 0;
    for rec in transitions {
        let file_name = format!(
            "{}_{}_{:02}.json",
            rec["swimmer"].as_str().unwrap(),
            rec["cost_kind"].as_str().unwrap(),
            rec["point"].as_u64().unwrap()
        );
        let file = read_json(&dir.join("transitions").join(&file_name));
        assert_eq!(
            &file["record"], rec,
            "{file_name}: summary and file disagree"
        );
        // The CSV row carries the same status.
        let row = lines
            .iter()
            .find(|l| {
                l.starts_with(&format!(
                    "{},{},{},",
                    rec["swimmer"].as_str().unwrap(),
                    rec["cost_kind"].as_str().unwrap(),
                    rec["point"]
                ))
            })
            .unwrap_or_else(|| panic!("no csv row for {file_name}"));
        assert!(row.contains(rec["status"].as_str().unwrap()));
        if rec["status"] != "converged" {
            continue;
        }
        converged += 1;
        check_boundary(&file, &gaits);
        // The scenario: its last pose is the net displacement, its cost never decreases.
        let s = &file["scenario"];
        let poses = s["pose"].as_array().unwrap();
        let last = vec_of(poses.last().unwrap());
        for (k, key) in ["net_x", "net_y", "net_theta"].iter().enumerate() {
            assert_eq!(last[k], num(&rec[key]), "{file_name}: {key}");
        }
        let acc = vec_of(&s["cost"]);
        assert!(
            acc.windows(2).all(|w| w[1] >= w[0]),
            "{file_name}: cost decreases"
        );
        // After one forward cycle (t = 1) the swimmer has moved straight ahead by the
        // independently computed displacement per cycle (docs/physics.md §6.3).
        let t = vec_of(&s["t"]);
        let k = t
            .iter()
            .position(|&x| (x - 1.0).abs() < 1e-9)
            .unwrap_or_else(|| panic!("{file_name}: no sample at t = 1"));
        let p = vec_of(&poses[k]);
        let expected = if rec["swimmer"] == "three_link_viscous" {
            0.08197
        } else {
            0.35928
        };
        assert!(
            (p[0] - expected).abs() < 5e-4 && p[1].abs() < 1e-9 && p[2].abs() < 1e-9,
            "{file_name}: pose after one forward cycle {p:?}, expected x = {expected}"
        );
    }
    assert!(
        converged >= 6,
        "only {converged} of 9 transitions converged"
    );

    // Figures: present, of the right format, not blank.
    for (f, magic) in [
        ("fig3_transitions.png", &b"\x89PNG"[..]),
        ("body_motion.png", &b"\x89PNG"[..]),
        ("fig3_transitions.svg", &b"<svg"[..]),
        ("body_motion.svg", &b"<svg"[..]),
        ("landscape_path.png", &b"\x89PNG"[..]),
        ("landscape_acceleration.png", &b"\x89PNG"[..]),
        ("landscape_torque.png", &b"\x89PNG"[..]),
        ("landscape_torque.svg", &b"<svg"[..]),
    ] {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 50_000, "{f} is only {} bytes", bytes.len());
        let head = &bytes[..bytes.len().min(400)];
        assert!(
            head.windows(magic.len()).any(|w| w == magic),
            "{f} does not look like its format"
        );
    }
    let listed = summary["figures"].as_array().unwrap();
    // the overview, the body motion and one landscape per cost, each as SVG and PNG
    assert_eq!(listed.len(), 10, "{listed:?}");
    // every per-transition file carries its local optima, exactly one of them chosen when
    // the transition converged
    for entry in std::fs::read_dir(dir.join("transitions"))
        .unwrap()
        .flatten()
    {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(entry.path()).unwrap()).unwrap();
        if v["record"]["status"] == "converged" {
            let optima = v["local_optima"].as_array().expect("local_optima");
            let chosen = optima.iter().filter(|o| o["chosen"] == true).count();
            assert_eq!(chosen, 1, "{}", entry.path().display());
        }
    }
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
