//! The bundled specs load, and valid specs are read with the documented defaults.

use std::path::Path;

use gaitspline_codegen::spec::{BaseFrame, FluidSpec, Spec};

fn specs_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

#[test]
fn bundled_specs_load() {
    let mut n = 0;
    for entry in std::fs::read_dir(specs_dir()).expect("specs/ exists") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let spec = Spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("utf-8 name");
        assert_eq!(spec.name, stem, "file name and spec name agree");
        let total: f64 = spec.body.link_lengths.iter().sum();
        assert!((total - spec.body.total_length).abs() < 1e-12);
        assert_eq!(spec.actuation.cometric.len(), spec.shape_dim());
        n += 1;
    }
    assert!(n >= 6, "expected at least six bundled specs, found {n}");
}

#[test]
fn paper_swimmers_match_the_paper() {
    for (file, model) in [
        ("three_link_viscous", "viscous"),
        ("three_link_perfect", "perfect"),
    ] {
        let spec = Spec::load(&specs_dir().join(format!("{file}.toml"))).expect("loads");
        assert_eq!(spec.body.links, 3);
        assert_eq!(spec.body.link_weights, vec![1.0; 3]);
        assert_eq!(spec.body.total_length, 1.0);
        assert_eq!(spec.body.aspect_ratio, 0.1);
        assert_eq!(spec.body.base_frame, BaseFrame::Center);
        assert_eq!(spec.fluid.model_name(), model);
        match spec.fluid {
            FluidSpec::Viscous {
                drag_coefficient,
                drag_ratio,
            } => {
                assert_eq!((drag_coefficient, drag_ratio), (1.0, 2.0));
            }
            FluidSpec::Perfect {
                fluid_density,
                body_density,
            } => {
                assert_eq!((fluid_density, body_density), (1.0, 1.0));
            }
        }
        assert_eq!(spec.actuation.joint_limits, Some(vec![[-2.5, 2.5]; 2]));
        assert_eq!(
            spec.actuation.cometric,
            vec![vec![1.0, 0.0], vec![0.0, 1.0]]
        );
    }
    let perfect = Spec::load(&specs_dir().join("three_link_perfect.toml")).expect("loads");
    assert_eq!(perfect.type_name(), "ThreeLinkPerfect");
}

/// The number of links of [`MINIMAL`].
const MINIMAL_LINKS: usize = 4;

const MINIMAL: &str = r#"
name = "w"
[body]
links = 4
link_lengths = [1, 2, 3, 4]
total_length = 2.0
aspect_ratio = 0.2
[fluid]
model = "perfect"
fluid_density = 1.5
body_density = 0.5
"#;

#[test]
fn defaults_and_normalisation() {
    let spec = Spec::from_toml_str(MINIMAL, "minimal.toml").expect("valid");
    assert_eq!(spec.description, None);
    assert_eq!(spec.body.base_frame, BaseFrame::Center);
    assert_eq!(spec.body.link_weights, vec![1.0, 2.0, 3.0, 4.0]);
    let expected = [0.2, 0.4, 0.6, 0.8];
    for (l, e) in spec.body.link_lengths.iter().zip(expected) {
        assert!((l - e).abs() < 1e-15, "{l} vs {e}");
    }
    assert_eq!(spec.actuation.cometric.len(), 3);
    assert_eq!(spec.actuation.joint_limits, None);
    assert_eq!(spec.shape_dim(), 3);
    assert_eq!(spec.type_name(), "W");
}

#[test]
fn base_frames_and_per_joint_limits() {
    for (text, frame) in [
        ("\"center\"", BaseFrame::Center),
        ("\"tail\"", BaseFrame::Tail),
        ("\"head\"", BaseFrame::Head),
        ("\"com-mean\"", BaseFrame::ComMean),
        ("1", BaseFrame::Link(1)),
        ("4", BaseFrame::Link(4)),
    ] {
        let src = MINIMAL.replace(
            "aspect_ratio = 0.2",
            &format!("aspect_ratio = 0.2\nbase_frame = {text}"),
        );
        let spec = Spec::from_toml_str(&src, "frames.toml").expect("valid");
        assert_eq!(spec.body.base_frame, frame);
        assert_eq!(spec.body.base_frame.to_string(), text.trim_matches('"'));
    }
    let src = format!(
        "{MINIMAL}[actuation]\ncometric = [[2, 1, 0], [1, 2, 0], [0, 0, 1]]\n\
         joint_limits = [[-1, 1], [-2.0, 0.5], [0, 3]]\n"
    );
    let spec = Spec::from_toml_str(&src, "act.toml").expect("valid");
    assert_eq!(
        spec.actuation.joint_limits,
        Some(vec![[-1.0, 1.0], [-2.0, 0.5], [0.0, 3.0]])
    );
    assert_eq!(spec.actuation.cometric[0], vec![2.0, 1.0, 0.0]);
}

/// `BaseFrame::parse` (the one parser of a base frame's text, shared with the solver) accepts
/// exactly the frames the spec validator accepts — a name as a TOML string, a link index as a
/// TOML integer — and reads them as the same frame, for accepted and rejected candidates alike.
#[test]
fn base_frame_parser_agrees_with_the_validator() {
    let links = MINIMAL_LINKS;
    let names = [
        "center",
        "tail",
        "head",
        "com-mean",
        "centre",
        "centered",
        "Center",
        "CENTER",
        "middle",
        "com_mean",
        "commean",
        "com-mean ",
        " tail",
        "link",
        "link1",
        "",
        "1",
        "4",
        "0",
        "5",
        "-1",
        "1.0",
        "+2",
        "4294967297",
        "99999999999999999999",
    ];
    let validate = |value: &str| {
        let src = MINIMAL.replace(
            "aspect_ratio = 0.2",
            &format!("aspect_ratio = 0.2\nbase_frame = {value}"),
        );
        Spec::from_toml_str(&src, "frame.toml").map(|s| s.body.base_frame)
    };
    let mut accepted = 0;
    for name in names {
        // as a TOML string: the names
        let quoted = validate(&format!("{name:?}")).ok();
        assert_eq!(quoted, BaseFrame::from_name(name), "string {name:?}");
        // as a TOML integer (where it is one): the link indices
        let unquoted = name
            .parse::<i64>()
            .is_ok()
            .then(|| validate(name).ok())
            .flatten();
        if let Ok(k) = name.parse::<i64>() {
            assert_eq!(unquoted, BaseFrame::from_index(k, links), "integer {name}");
        }
        assert_eq!(
            BaseFrame::parse(name, links),
            quoted.or(unquoted),
            "parse({name:?}) and the validator disagree"
        );
        accepted += usize::from(quoted.or(unquoted).is_some());
    }
    // the four names and links 1, 4 and +2
    assert_eq!(accepted, 7);
}

#[test]
fn type_names() {
    for (name, ty) in [
        ("three_link_perfect", "ThreeLinkPerfect"),
        ("a_1", "A1"),
        ("myABC__x", "MyABCX"),
    ] {
        let src = MINIMAL.replace("name = \"w\"", &format!("name = \"{name}\""));
        let spec = Spec::from_toml_str(&src, "names.toml").expect("valid");
        assert_eq!(spec.type_name(), ty);
    }
    // A name whose type name is a keyword is rejected too.
    let src = MINIMAL.replace("name = \"w\"", "name = \"self_\"");
    assert!(Spec::from_toml_str(&src, "names.toml").is_err());
}
