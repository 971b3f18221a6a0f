//! `gaitspline demo --links 4` with one start phase per cost, through the built binary: the
//! three four-link transitions converge and meet their boundary conditions (recomputed here
//! from the saved samples and the bundled four-link gaits), the JSON outputs are valid against
//! `docs/schemas/`, and the figures are written, with the projected layout (a joint-angle row
//! added to the overview), and `--replot` redraws the same overview from the files.

mod support;

use gaitspline_solver::GaitLibrary;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use support::max_abs_diff;
use support::schema::Schema;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} does not parse: {e}", p.display()))
}

fn schema(name: &str) -> Schema {
    let path = root().join(format!("docs/schemas/{name}.schema.json"));
    Schema::new(read_json(&path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_valid(s: &Schema, doc: &Value, what: &str) {
    let v = s.validate(doc);
    let shown: Vec<String> = v.iter().map(ToString::to_string).collect();
    assert!(v.is_empty(), "{what} violates its schema: {shown:#?}");
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().map(num).collect())
        .unwrap_or_default()
}

/// The largest |a − b|, NaN when any entry is NaN (a NaN must fail the check it feeds).
/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    let be = |k: usize| u32::from_be_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    (be(16), be(20))
}

fn out_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitspline-demo-links-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn four_link_demo_converges_and_writes_valid_outputs_and_figures() {
    let dir = out_dir();
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .args([
            "demo", "--links", "4", "--points", "1", "--jobs", "2", "--out",
        ])
        .arg(&dir)
        .output()
        .expect("run the binary");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "demo failed: {stdout}\n{stderr}");
    for needle in ["four_link_viscous", "four_link_perfect", "wall time"] {
        assert!(stdout.contains(needle), "table lacks {needle}: {stdout}");
    }

    let summary = read_json(&dir.join("summary.json"));
    assert_valid(&schema("demo-summary"), &summary, "summary.json");
    assert_eq!(summary["links"], 4);
    let records = summary["transitions"].as_array().expect("transitions");
    let problems: Vec<(&str, &str)> = records
        .iter()
        .map(|r| {
            (
                r["swimmer"].as_str().unwrap_or(""),
                r["cost_kind"].as_str().unwrap_or(""),
            )
        })
        .collect();
    assert_eq!(
        problems,
        [
            ("four_link_viscous", "path"),
            ("four_link_perfect", "acceleration"),
            ("four_link_perfect", "torque"),
        ],
        "one start phase per cost"
    );

    let gaits = GaitLibrary::bundled(4).expect("bundled four-link gaits");
    let from = gaits.get::<3>("forward").unwrap();
    let to = gaits.get::<3>("turning").unwrap();
    let t_schema = schema("demo-transition");
    for rec in records {
        let name = format!(
            "{}_{}_{:02}.json",
            rec["swimmer"].as_str().unwrap(),
            rec["cost_kind"].as_str().unwrap(),
            rec["point"].as_u64().unwrap()
        );
        assert_eq!(rec["status"], "converged", "{name}: {}", rec["reason"]);
        let file = read_json(&dir.join("transitions").join(&name));
        assert_valid(&t_schema, &file, &name);
        assert_eq!(&file["record"], rec, "{name}: summary and file disagree");
        // Three joint angles everywhere; the transition starts on the forward gait at t0 and
        // ends on the turning gait at t_f.
        let tr = &file["transition"];
        let r: Vec<Vec<f64>> = tr["r"].as_array().unwrap().iter().map(vec_of).collect();
        assert!(r.len() >= 2 && r.iter().all(|x| x.len() == 3), "{name}");
        let (t0, t_f) = (num(&file["t0"]), num(&rec["t_f"]));
        let e0 = max_abs_diff(&r[0], &from.eval(t0, 0));
        let e1 = max_abs_diff(&r[r.len() - 1], &to.eval(t_f, 0));
        assert!(e0 < 1e-8, "{name}: |r(0) - φ₀(t₀)| = {e0:e}");
        assert!(e1 < 1e-8, "{name}: |r(T) - φ_d(t_f)| = {e1:e}");
        let cost = num(&rec["cost"]);
        assert!(cost > 0.0 && cost.is_finite(), "{name}: cost {cost}");
        let scenario = &file["scenario"];
        assert!(
            scenario["r"]
                .as_array()
                .unwrap()
                .iter()
                .all(|x| vec_of(x).len() == 3),
            "{name}: scenario shapes"
        );
        // The forward gait moves the body forward (net x over one cycle from phase 0).
        let t = vec_of(&scenario["t"]);
        let k = t
            .iter()
            .position(|&x| (x - 1.0).abs() < 1e-9)
            .unwrap_or_else(|| panic!("{name}: no sample at t = 1"));
        let p = vec_of(&scenario["pose"][k]);
        assert!(p[0] > 0.0, "{name}: pose after a forward cycle {p:?}");
    }

    // The figures: the overview (with a joint-angle row: taller than the three-link layout's
    // 56 + 640 + 3 · 340 + 130 rows), the body motion and one landscape per cost.
    let listed: Vec<&str> = summary["figures"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(listed.len(), 10, "{listed:?}");
    for f in [
        "fig3_transitions.png",
        "fig3_transitions.svg",
        "body_motion.png",
        "body_motion.svg",
        "landscape_path.png",
        "landscape_acceleration.png",
        "landscape_torque.png",
    ] {
        assert!(listed.contains(&f), "{f} not listed in {listed:?}");
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 50_000, "{f} is only {} bytes", bytes.len());
        let magic: &[u8] = if f.ends_with(".png") {
            b"\x89PNG"
        } else {
            b"<svg"
        };
        let head = &bytes[..bytes.len().min(400)];
        assert!(
            head.windows(magic.len()).any(|w| w == magic),
            "{f} is not a {}",
            if f.ends_with(".png") { "PNG" } else { "SVG" }
        );
    }
    let overview = std::fs::read(dir.join("fig3_transitions.png")).unwrap();
    assert_eq!(png_size(&overview), (3 * 620, 56 + 640 + 4 * 340 + 130));
    let svg = std::fs::read_to_string(dir.join("fig3_transitions.svg")).unwrap();
    for text in ["four-link swimmers", "principal plane", "joint angles"] {
        assert!(svg.contains(text), "the overview SVG lacks {text:?}");
    }
    // --replot redraws from the transition files (whose landscapes hold nulls for unsolved
    // nodes) the same overview.
    let replot = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .args(["demo", "--links", "4", "--points", "1", "--replot", "--out"])
        .arg(&dir)
        .output()
        .expect("run the binary");
    assert!(
        replot.status.success(),
        "replot failed: {}",
        String::from_utf8_lossy(&replot.stderr)
    );
    assert_eq!(
        std::fs::read(dir.join("fig3_transitions.png")).unwrap(),
        overview,
        "the replotted overview differs"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn links_outside_the_bundled_range_are_rejected() {
    for links in ["2", "9"] {
        let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
            .args(["demo", "--links", links, "--out"])
            .arg(std::env::temp_dir().join("gaitspline-demo-links-never-written"))
            .output()
            .expect("run the binary");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--links {links}: {stderr}");
        assert!(stderr.contains("--links"), "{stderr}");
    }
}
