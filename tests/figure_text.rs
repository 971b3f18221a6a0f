//! The demo's figures draw their text with the font compiled into the binary: no system font,
//! fontconfig or freetype is needed. Each test renders a figure through the public drawing API
//! and decodes the PNG to check that glyphs were actually rasterized where the title goes.
//!
//! To check the claim on a machine that has fonts installed, hide them from fontconfig:
//! `FONTCONFIG_FILE=/nonexistent cargo test --release --test figure_text` (the binary no longer
//! links fontconfig at all; `ldd target/release/gaitspline` shows it).

use gaitspline::demo::body::BaseFrame;
use gaitspline::demo::figures::{
    write_body, write_overview, BodyPicture, BodySnapshot, GaitTrace, ProblemPanel, RunTrace,
    Segment,
};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "gaitspline-figure-text-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// An RGB(A) image decoded from a PNG file.
struct Image {
    width: usize,
    height: usize,
    channels: usize,
    pixels: Vec<u8>,
}

fn decode(path: &Path) -> Image {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    pixels.truncate(info.buffer_size());
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "expected an RGB image, got {:?}",
        info.color_type
    );
    Image {
        width: info.width as usize,
        height: info.height as usize,
        channels,
        pixels,
    }
}

/// What the dark pixels ("ink") of a horizontal band of rows look like.
#[derive(Debug)]
struct Ink {
    /// Number of dark pixels.
    pixels: usize,
    /// Horizontal extent of the ink, in pixels (0 when there is none).
    width: usize,
    /// The largest number of ink/background changes along one row: text crosses many glyph
    /// strokes, a rule or a filled box only two.
    max_row_changes: usize,
}

fn ink(img: &Image, rows: std::ops::Range<usize>) -> Ink {
    let dark = |x: usize, y: usize| {
        let at = (y * img.width + x) * img.channels;
        let p = &img.pixels[at..at + 3];
        p.iter().map(|&c| u32::from(c)).sum::<u32>() < 3 * 128
    };
    let (mut pixels, mut min_x, mut max_x, mut max_row_changes) = (0, usize::MAX, 0, 0);
    for y in rows.start..rows.end.min(img.height) {
        let mut changes = 0;
        let mut prev = false;
        for x in 0..img.width {
            let d = dark(x, y);
            if d {
                pixels += 1;
                min_x = min_x.min(x);
                max_x = max_x.max(x);
            }
            if d != prev {
                changes += 1;
            }
            prev = d;
        }
        max_row_changes = max_row_changes.max(changes);
    }
    let width = if pixels == 0 { 0 } else { max_x - min_x + 1 };
    Ink {
        pixels,
        width,
        max_row_changes,
    }
}

/// Whether a band of rows holds a line of text at least `min_width` pixels wide.
fn looks_like_text(ink: &Ink, min_width: usize) -> bool {
    ink.pixels >= 200 && ink.width >= min_width && ink.max_row_changes >= 20
}

fn body_picture(title: &str) -> BodyPicture {
    let segments = [Segment::Before, Segment::Transition, Segment::After];
    let mut snapshots = Vec::new();
    let mut path = Vec::new();
    for k in 0..=30 {
        let t = k as f64 / 10.0;
        let segment = segments[(k / 11).min(2)];
        let w = std::f64::consts::TAU * t;
        let pose = [0.3 * t, 0.05 * t * t, 0.1 * t];
        path.push(([pose[0], pose[1]], segment));
        if k % 3 == 0 {
            snapshots.push(BodySnapshot {
                t,
                shape: vec![w.cos(), w.sin()],
                pose,
                segment,
            });
        }
    }
    BodyPicture {
        title: title.to_string(),
        link_lengths: vec![1.0 / 3.0; 3],
        aspect_ratio: 0.1,
        base_frame: BaseFrame::Center,
        snapshots,
        path,
    }
}

#[test]
fn the_ink_check_rejects_a_blank_band_and_a_rule() {
    let mut img = Image {
        width: 400,
        height: 20,
        channels: 3,
        pixels: vec![255; 400 * 20 * 3],
    };
    let blank = ink(&img, 0..20);
    assert_eq!(blank.pixels, 0);
    assert!(!looks_like_text(&blank, 100), "{blank:?}");
    // A solid horizontal rule: plenty of dark pixels, but no glyph strokes.
    for x in 0..400 {
        for y in 8..12 {
            img.pixels[(y * 400 + x) * 3..(y * 400 + x) * 3 + 3].fill(0);
        }
    }
    let rule = ink(&img, 0..20);
    assert_eq!(rule.pixels, 1600);
    assert!(!looks_like_text(&rule, 100), "{rule:?}");
}

#[test]
fn the_body_title_is_rasterized_with_the_bundled_font() {
    let dir = scratch("body");
    let titled = write_body(
        &dir,
        "titled",
        &body_picture("Body motion: forward to turning"),
    )
    .expect("drawing needs no system font");
    let untitled = write_body(&dir, "untitled", &body_picture("")).unwrap();
    // The title band is the top 50 rows of the 1800 × 640 picture.
    let with = ink(&decode(&titled.png), 0..50);
    let without = ink(&decode(&untitled.png), 0..50);
    assert!(looks_like_text(&with, 200), "no title text drawn: {with:?}");
    assert_eq!(
        without.pixels, 0,
        "an empty title draws nothing: {without:?}"
    );
    // The SVG keeps the text as text, in the family the bundled font is registered under.
    let svg = std::fs::read_to_string(&titled.svg).unwrap();
    assert!(
        svg.contains("Body motion: forward to turning"),
        "title missing from SVG"
    );
    assert!(svg.contains("sans-serif"), "font family missing from SVG");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_overview_title_is_rasterized() {
    let dir = scratch("overview");
    let gait = GaitTrace {
        name: "forward".into(),
        points: (0..100)
            .map(|k| {
                let w = std::f64::consts::TAU * k as f64 / 100.0;
                [w.cos(), w.sin()]
            })
            .collect(),
    };
    let t: Vec<f64> = (0..50).map(|k| k as f64 / 10.0).collect();
    let run = RunTrace {
        start_phase: 0.25,
        ok: true,
        start: [0.0, 1.0],
        transition: vec![[0.0, 1.0], [0.5, 1.2], [1.0, 1.4]],
        x: t.iter().map(|t| 0.1 * t).collect(),
        theta: t.iter().map(|t| 0.02 * t * t).collect(),
        cost: t.iter().map(|t| 0.3 * t).collect(),
        t,
        transition_window: Some((1.0, 2.0)),
        touches: Vec::new(),
        bounded: Vec::new(),
    };
    let panel = |title: &str| ProblemPanel {
        title: title.into(),
        cost_label: "accumulated cost".into(),
        window: (-2.5, 2.5),
        joint_limits: Some((-2.5, 2.5)),
        gaits: vec![gait.clone()],
        metric: Vec::new(),
        runs: vec![run.clone()],
        projection: None,
        limit_slice: Vec::new(),
        joints: None,
    };
    let files = write_overview(&dir, "overview", &[panel("left"), panel("right")])
        .expect("drawing needs no system font");
    let img = decode(&files.png);
    assert_eq!(img.width, 2 * 620, "two columns of 620 pixels");
    // The figure title fills the top 56 rows, and nothing else is drawn there.
    let title = ink(&img, 0..56);
    assert!(
        looks_like_text(&title, img.width / 3),
        "no figure title drawn: {title:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
