//! The command line's JSON outputs against their schemas in `docs/schemas/`, and the demo's
//! `summary.csv` header against the column list of `docs/formats.md`.
//!
//! Every output checked here is real: the built binary runs `inspect`, `transition` (a cheap
//! path-optimal one that converges and one that fails on its duration limit), `landscape` and a
//! one-point demo. Each schema must also reject broken copies of those outputs — a field
//! removed, an unknown field added, a wrong enum value — so a schema that accepts anything
//! fails here too.

mod support;

use gaitspline_solver::transition::FailureReason;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use support::schema::{Schema, Violation, ViolationKind};

const SCHEMAS: [&str; 5] = [
    "inspect",
    "transition",
    "landscape",
    "demo-summary",
    "demo-transition",
];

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

/// Run the binary; (stdout, stderr, exit code).
fn run(args: &[&str]) -> (String, String, Option<i32>) {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("run the binary");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

/// Run the binary and parse its stdout as JSON, expecting exit code `code`.
fn run_json(args: &[&str], code: i32) -> Value {
    let (out, err, got) = run(args);
    assert_eq!(got, Some(code), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?} stdout is not JSON: {e}"))
}

fn temp_dir(what: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "gaitspline-output-schemas-{what}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// One value of every `FailureReason` case (with finite fields). The `match` makes a new case a
/// compile error here until it is listed, and so checked against the schemas.
fn every_failure_reason() -> Vec<FailureReason> {
    use gaitspline_solver::shoot::IntegratorFailure;
    let all = vec![
        FailureReason::IterationLimit,
        FailureReason::ResidualAboveTolerance {
            norm: 1e-3,
            tol: 1e-9,
        },
        FailureReason::NonPositiveDuration { duration: -0.5 },
        FailureReason::DurationTooLong {
            duration: 200.0,
            limit: 8.0,
        },
        FailureReason::NoOptimumWithinLimits,
        FailureReason::BoundaryError {
            error: 1e-3,
            tol: 1e-6,
        },
        FailureReason::MinimizerStopped {
            why: "the iteration limit".into(),
        },
        FailureReason::SingularJacobian,
        FailureReason::LineSearchFailed,
        FailureReason::Stalled { window: 4 },
        FailureReason::BudgetExhausted { budget: 2_000_000 },
        FailureReason::Integrator(IntegratorFailure::StepSizeTooSmall { t: 0.5, h: 1e-14 }),
        FailureReason::ConstraintViolation {
            what: "joint limits".into(),
        },
        FailureReason::NonFinite,
        FailureReason::TouchOrder {
            index: 1,
            time: 0.4,
        },
        FailureReason::Geometry {
            message: "metric is not positive definite".into(),
        },
    ];
    for r in &all {
        match r {
            FailureReason::IterationLimit
            | FailureReason::ResidualAboveTolerance { .. }
            | FailureReason::NonPositiveDuration { .. }
            | FailureReason::DurationTooLong { .. }
            | FailureReason::NoOptimumWithinLimits
            | FailureReason::BoundaryError { .. }
            | FailureReason::MinimizerStopped { .. }
            | FailureReason::SingularJacobian
            | FailureReason::LineSearchFailed
            | FailureReason::Stalled { .. }
            | FailureReason::BudgetExhausted { .. }
            | FailureReason::Integrator(_)
            | FailureReason::ConstraintViolation { .. }
            | FailureReason::NonFinite
            | FailureReason::TouchOrder { .. }
            | FailureReason::Geometry { .. } => {}
        }
    }
    all
}

fn show(v: &[Violation]) -> Vec<String> {
    v.iter().map(ToString::to_string).collect()
}

fn assert_valid(s: &Schema, doc: &Value, what: &str) {
    let v = s.validate(doc);
    assert!(v.is_empty(), "{what} violates its schema: {:#?}", show(&v));
}

/// `doc` changed by `edit` must be rejected, with a violation that `expect` recognizes.
fn assert_rejected(
    s: &Schema,
    doc: &Value,
    what: &str,
    edit: impl FnOnce(&mut Value),
    expect: impl Fn(&Violation) -> bool,
) {
    let mut broken = doc.clone();
    edit(&mut broken);
    assert_ne!(&broken, doc, "{what}: the edit changed nothing");
    let v = s.validate(&broken);
    assert!(
        v.iter().any(&expect),
        "{what} was not rejected as expected: {:#?}",
        show(&v)
    );
}

/// `doc` changed by `edit` must still be valid (a case the schema allows that the run did not
/// produce).
fn assert_still_valid(s: &Schema, doc: &Value, what: &str, edit: impl FnOnce(&mut Value)) {
    let mut changed = doc.clone();
    edit(&mut changed);
    assert_valid(s, &changed, what);
}

fn obj(v: &mut Value) -> &mut serde_json::Map<String, Value> {
    v.as_object_mut().expect("an object")
}

fn required(name: &'static str) -> impl Fn(&Violation) -> bool {
    move |v| matches!(&v.kind, ViolationKind::Required { property } if property == name)
}

fn additional(name: &'static str) -> impl Fn(&Violation) -> bool {
    move |v| matches!(&v.kind, ViolationKind::Additional { property } if property == name)
}

fn at(instance: &'static str) -> impl Fn(&Violation) -> bool {
    move |v| v.instance == instance
}

/// The negative cases every document format gets: a required top-level field removed, an
/// unknown field added, and another version number.
fn common_rejections(s: &Schema, doc: &Value, what: &str, field: &'static str) {
    assert_rejected(
        s,
        doc,
        &format!("{what} without `{field}`"),
        |d| {
            obj(d).remove(field);
        },
        required(field),
    );
    assert_rejected(
        s,
        doc,
        &format!("{what} with an unknown field"),
        |d| {
            obj(d).insert("debug".into(), json!("SolveMethod { .. }"));
        },
        additional("debug"),
    );
    assert_rejected(
        s,
        doc,
        &format!("{what} of version 2"),
        |d| d["schema_version"] = json!(2),
        at("/schema_version"),
    );
}

/// All the schemas: usable by the validator, draft 2020-12, and strict and documented
/// throughout — every object with `properties` lists them all as required, forbids others, and
/// every property has a description.
#[test]
fn schemas_are_strict_and_describe_every_field() {
    fn walk(v: &Value, at: &str, problems: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                if let Some(Value::Object(props)) = m.get("properties") {
                    let req: Vec<&str> = m
                        .get("required")
                        .and_then(Value::as_array)
                        .map(|a| a.iter().filter_map(Value::as_str).collect())
                        .unwrap_or_default();
                    let is_branch = !m.contains_key("type");
                    if !is_branch {
                        if m.get("additionalProperties") != Some(&Value::Bool(false)) {
                            problems.push(format!("{at}: additionalProperties is not false"));
                        }
                        for name in props.keys() {
                            if !req.contains(&name.as_str()) {
                                problems.push(format!("{at}: `{name}` is not required"));
                            }
                        }
                        for (name, p) in props {
                            let d = p.get("description").and_then(Value::as_str);
                            if d.is_none_or(|d| d.trim().len() < 3) {
                                problems.push(format!("{at}: `{name}` has no description"));
                            }
                        }
                    }
                }
                for (k, sub) in m {
                    walk(sub, &format!("{at}/{k}"), problems);
                }
            }
            Value::Array(a) => {
                for (k, sub) in a.iter().enumerate() {
                    walk(sub, &format!("{at}/{k}"), problems);
                }
            }
            _ => {}
        }
    }
    let formats = std::fs::read_to_string(root().join("docs/formats.md")).unwrap();
    let mut problems = Vec::new();
    for name in SCHEMAS {
        let path = root().join(format!("docs/schemas/{name}.schema.json"));
        let doc = read_json(&path);
        Schema::new(doc.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            doc["$schema"], "https://json-schema.org/draft/2020-12/schema",
            "{name}"
        );
        assert!(
            doc["description"].as_str().is_some_and(|d| !d.is_empty()),
            "{name}"
        );
        assert!(
            formats.contains(&format!("(schemas/{name}.schema.json)")),
            "docs/formats.md does not link {name}.schema.json"
        );
        walk(&doc, name, &mut problems);
    }
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn inspect_json_matches_its_schema() {
    let s = schema("inspect");
    for (spec, shape) in [
        ("specs/three_link_viscous.toml", "0.3,-0.2"),
        ("specs/three_link_perfect.toml", "-1.1,0.4"),
    ] {
        let doc = run_json(&["inspect", spec, "--shape", shape, "--json"], 0);
        assert_valid(&s, &doc, spec);
        common_rejections(&s, &doc, spec, "riemann");
        assert_rejected(
            &s,
            &doc,
            "a connection of two rows",
            |d| {
                d["connection"].as_array_mut().unwrap().pop();
            },
            |v| matches!(v.kind, ViolationKind::MinItems { min: 3, len: 2 }),
        );
        assert_rejected(
            &s,
            &doc,
            "a metric entry written as text",
            |d| d["metric"][0][1] = json!("0.5"),
            at("/metric/0/1"),
        );
        assert_rejected(
            &s,
            &doc,
            "a non-finite curvature (null)",
            |d| d["scalar_curvature"] = Value::Null,
            at("/scalar_curvature"),
        );
    }
}

#[test]
fn transition_json_matches_its_schema() {
    let s = schema("transition");
    let ok = run_json(
        &[
            "transition",
            "--system",
            "three_link_viscous",
            "--cost",
            "path",
            "--json",
        ],
        0,
    );
    assert_eq!(ok["status"], "converged");
    assert_valid(&s, &ok, "a converged path transition");
    // A fixed duration beyond the limit fails without a solve, with a reason that carries data
    // and non-finite numbers written as null.
    let failed = run_json(
        &[
            "transition",
            "--system",
            "three_link_perfect",
            "--cost",
            "torque",
            "--duration",
            "200",
            "--search",
            "multistart",
            "--tf-starts",
            "1",
            "--json",
        ],
        1,
    );
    assert_eq!(failed["status"], "not_converged");
    assert!(failed["failure"].is_object(), "{}", failed["failure"]);
    assert_valid(&s, &failed, "a transition over its duration limit");

    // A constrained transition whose limit binds: the `constrained` object with a touch point.
    let cons = run_json(
        &[
            "transition",
            "--system",
            "three_link_perfect",
            "--cost",
            "acceleration",
            "--start-phase",
            "0.5",
            "--joint-limits=-2.3,2.3",
            "--samples",
            "5",
            "--json",
        ],
        0,
    );
    assert_eq!(cons["constrained"]["status"], "converged");
    assert_eq!(cons["constrained"]["touches"][0]["bound"], "upper");
    assert_valid(&s, &cons, "a constrained transition");
    assert_rejected(
        &s,
        &cons,
        "an unknown bound of a touch point",
        |d| d["constrained"]["touches"][0]["bound"] = json!("Upper"),
        |v| v.instance.starts_with("/constrained"),
    );
    assert_rejected(
        &s,
        &cons,
        "a constrained optimum without its touches",
        |d| {
            d["constrained"]
                .as_object_mut()
                .expect("object")
                .remove("touches");
        },
        |v| v.instance.starts_with("/constrained"),
    );

    common_rejections(&s, &ok, "transition", "boundary_error");
    common_rejections(&s, &failed, "failed transition", "failure");
    assert_rejected(
        &s,
        &ok,
        "an unknown status",
        |d| d["status"] = json!("done"),
        |v| v.instance == "/status" && matches!(v.kind, ViolationKind::Enum { .. }),
    );
    assert_rejected(
        &s,
        &ok,
        "the cost as a Rust variant name",
        |d| d["cost"] = json!("Path"),
        at("/cost"),
    );
    assert_rejected(
        &s,
        &ok,
        "the method as a debug string",
        |d| d["method"] = json!("SolveMethod { strategy: Landscape, iteration: Newton, start: 1 }"),
        at("/method"),
    );
    assert_rejected(
        &s,
        &ok,
        "an unknown strategy",
        |d| d["method"]["strategy"] = json!("Bogus"),
        at("/method"),
    );
    assert_rejected(
        &s,
        &ok,
        "an unknown field in a local optimum",
        |d| d["local_optima"][0]["note"] = json!(1),
        |v| v.instance == "/local_optima/0/note",
    );
    assert_rejected(
        &s,
        &ok,
        "a landscape without its counters",
        |d| {
            obj(&mut d["landscape"]).remove("nodes_failed");
        },
        at("/landscape"),
    );
    assert_rejected(
        &s,
        &ok,
        "a converged transition with a failure reason",
        |d| d["failure"] = json!("IterationLimit"),
        |v| v.instance == "/failure" && v.schema.starts_with("#/then/"),
    );
    assert_rejected(
        &s,
        &failed,
        "a failed transition without a reason",
        |d| d["failure"] = Value::Null,
        |v| v.instance == "/failure" && v.schema.starts_with("#/else/"),
    );
    assert_rejected(
        &s,
        &failed,
        "an unknown failure reason",
        |d| d["failure"] = json!("NoSuchReason"),
        at("/failure"),
    );
    assert_rejected(
        &s,
        &failed,
        "a failure reason with a misspelt field",
        |d| d["failure"] = json!({"DurationTooLong": {"duration": 200.0, "limits": 8.0}}),
        at("/failure"),
    );
    // Other reasons the schema must accept (the runs above do not produce them).
    for reason in [
        json!("IterationLimit"),
        json!("LineSearchFailed"),
        json!({"ResidualAboveTolerance": {"norm": 1e-3, "tol": 1e-9}}),
        json!({"NonPositiveDuration": {"duration": null}}),
        json!({"Integrator": {"StepSizeTooSmall": {"t": 0.5, "h": 1e-14}}}),
        json!({"MinimizerStopped": {"why": "the iteration limit"}}),
    ] {
        assert_still_valid(&s, &failed, &format!("failure {reason}"), |d| {
            d["failure"] = reason.clone()
        });
    }
    // Every failure reason the solver can give, serialized as the command line writes it.
    for reason in every_failure_reason() {
        let value = serde_json::to_value(&reason).expect("a failure reason serializes");
        assert_still_valid(&s, &failed, &format!("failure {reason:?}"), |d| {
            d["failure"] = value
        });
    }
    assert_rejected(
        &s,
        &failed,
        "an integrator failure of an unknown kind",
        |d| d["failure"] = json!({"Integrator": {"Exploded": {"t": 0.5}}}),
        at("/failure"),
    );
}

#[test]
fn landscape_json_matches_its_schema() {
    let dir = temp_dir("landscape");
    let out = dir.to_str().expect("utf-8 temp dir");
    let (stdout, err, code) = run(&[
        "landscape",
        "--system",
        "three_link_viscous",
        "--cost",
        "path",
        "--out",
        out,
    ]);
    assert_eq!(code, Some(0), "{stdout}{err}");
    let files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let doc = read_json(&files[0]);
    let s = schema("landscape");
    assert_valid(&s, &doc, "landscape");
    common_rejections(&s, &doc, "landscape", "local_optima");
    assert_rejected(
        &s,
        &doc,
        "a start phase of one period",
        |d| d["start_phase"] = json!(1.0),
        |v| matches!(v.kind, ViolationKind::ExclusiveMaximum { .. }),
    );
    assert_rejected(
        &s,
        &doc,
        "a landscape value written as text",
        |d| d["landscape"]["value"][0][0] = json!("NaN"),
        at("/landscape/value/0/0"),
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The CSV label `search/iteration/candidate k` of a JSON method object (empty for null), with
/// the words of `docs/formats.md`.
fn method_label(m: &Value) -> String {
    if m.is_null() {
        return String::new();
    }
    let search = match m["strategy"].as_str().unwrap() {
        "Landscape" => "landscape",
        "Direct" => "multistart",
        "FixedDuration" => "fixed-duration",
        "PenaltyContinuation" => "penalty-continuation",
        "MetricHomotopy" => "metric-homotopy",
        "CostHomotopy" => "cost-homotopy",
        "PaperPenalty" => "paper",
        other => panic!("unknown strategy {other}"),
    };
    let iteration = match m["iteration"].as_str().unwrap() {
        "Newton" => "newton",
        "LevenbergMarquardt" => "levenberg-marquardt",
        "Bfgs" => "bfgs",
        other => panic!("unknown iteration {other}"),
    };
    format!("{search}/{iteration}/candidate {}", m["start"])
}

/// One line of CSV split into fields (quotes as `summary.csv` writes them).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// The column names of the table in the `summary.csv` section of `docs/formats.md`.
fn documented_csv_columns() -> Vec<String> {
    let text = std::fs::read_to_string(root().join("docs/formats.md")).unwrap();
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with("Demo: `summary.csv`"))
        .expect("docs/formats.md has a `summary.csv` section");
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`').map(|(name, _)| name.to_string()))
        .collect()
}

#[test]
fn csv_field_splitting() {
    assert_eq!(csv_fields("a,,b"), ["a", "", "b"]);
    assert_eq!(csv_fields("\"x, \"\"y\"\"\",z"), ["x, \"y\"", "z"]);
}

#[test]
fn demo_outputs_match_their_schemas_and_the_documented_columns() {
    let dir = temp_dir("demo");
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .args([
            "demo",
            "--points",
            "1",
            "--jobs",
            "2",
            "--no-figures",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("run the binary");
    assert!(
        out.status.success(),
        "demo failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let summary = read_json(&dir.join("summary.json"));
    let s = schema("demo-summary");
    assert_valid(&s, &summary, "summary.json");
    let records = summary["transitions"].as_array().expect("transitions");
    assert_eq!(records.len(), 3, "one start point of three problems");
    common_rejections(&s, &summary, "summary.json", "table");
    assert_rejected(
        &s,
        &summary,
        "the formulation as a Rust debug string",
        |d| d["formulation"] = json!("WellPosed"),
        at("/formulation"),
    );
    assert_rejected(
        &s,
        &summary,
        "a record with an unknown status",
        |d| d["transitions"][0]["status"] = json!("done"),
        at("/transitions/0/status"),
    );
    assert_rejected(
        &s,
        &summary,
        "a record without net_x",
        |d| {
            obj(&mut d["transitions"][1]).remove("net_x");
        },
        |v| v.instance == "/transitions/1" && required("net_x")(v),
    );
    assert_rejected(
        &s,
        &summary,
        "a method as a label instead of an object",
        |d| d["transitions"][0]["method"] = json!("landscape/newton/candidate 0"),
        at("/transitions/0/method"),
    );
    assert_rejected(
        &s,
        &summary,
        "a method without its candidate",
        |d| d["transitions"][0]["method"] = json!({"strategy": "Landscape", "iteration": "Newton"}),
        at("/transitions/0/method"),
    );
    assert_rejected(
        &s,
        &summary,
        "a converged record with a reason",
        |d| {
            d["transitions"][0]["status"] = json!("converged");
            d["transitions"][0]["reason"] = json!("the iteration limit was reached");
        },
        at("/transitions/0/reason"),
    );
    assert_rejected(
        &s,
        &summary,
        "an unknown field in a table row",
        |d| d["table"][0]["mean_cost"] = json!(1.0),
        at("/table/0/mean_cost"),
    );

    let t = schema("demo-transition");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("transitions"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    files.sort();
    assert_eq!(files.len(), 3, "{files:?}");
    for f in &files {
        let doc = read_json(f);
        let name = f.display().to_string();
        assert_valid(&t, &doc, &name);
        // The file's record is the summary's.
        assert!(
            records.contains(&doc["record"]),
            "{name}: its record is not in summary.json"
        );
        common_rejections(&t, &doc, &name, "scenario");
        assert_rejected(
            &t,
            &doc,
            "an unknown scenario segment",
            |d| d["scenario"]["segment"][0] = json!("during"),
            at("/scenario/segment/0"),
        );
        assert_rejected(
            &t,
            &doc,
            "a pose of two coordinates",
            |d| {
                d["scenario"]["pose"][0].as_array_mut().unwrap().pop();
            },
            at("/scenario/pose/0"),
        );
        assert_rejected(
            &t,
            &doc,
            "one gait name",
            |d| {
                d["gaits"].as_array_mut().unwrap().pop();
            },
            at("/gaits"),
        );
    }

    // summary.csv: the documented columns, one row per record, agreeing with summary.json.
    let columns = documented_csv_columns();
    assert_eq!(columns.len(), 25, "{columns:?}");
    let csv = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        csv_fields(lines[0]),
        columns,
        "summary.csv header vs docs/formats.md"
    );
    assert_eq!(lines.len(), 1 + records.len());
    for (line, rec) in lines[1..].iter().zip(records) {
        let fields = csv_fields(line);
        assert_eq!(fields.len(), columns.len(), "{line}");
        for (k, column) in columns.iter().enumerate() {
            let text = match &rec[column.as_str()] {
                Value::String(s) => Some(s.clone()),
                Value::Number(n) if n.is_u64() => Some(n.to_string()),
                Value::Bool(b) => Some(b.to_string()),
                _ => None,
            };
            if let Some(text) = text {
                assert_eq!(fields[k], text, "column {column} of {line}");
            }
            if column == "method" {
                assert_eq!(fields[k], method_label(&rec["method"]), "method of {line}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
