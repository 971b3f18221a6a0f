//! Synthetic figure data (no solver): ellipse gaits, straight transitions, a made-up metric.

use super::*;

fn ellipse(c: f64, a: f64, b: f64, t: f64) -> [f64; 2] {
    let w = std::f64::consts::TAU * t;
    [c + a * w.cos() + b * w.sin(), c + a * w.cos() - b * w.sin()]
}

pub(crate) fn panels() -> Vec<ProblemPanel> {
    let fwd = |t: f64| ellipse(0.0, 1.0468, 0.89477, t);
    let turn = |t: f64| ellipse(1.44, 0.53033, 0.62933, t);
    let gaits = vec![
        GaitTrace {
            name: "forward".into(),
            points: (0..200).map(|k| fwd(k as f64 / 200.0)).collect(),
        },
        GaitTrace {
            name: "turning".into(),
            points: (0..200).map(|k| turn(k as f64 / 200.0)).collect(),
        },
    ];
    let mut metric = Vec::new();
    for i in 0..11 {
        for j in 0..11 {
            let a = -2.5 + 5.0 * (i as f64 + 0.5) / 11.0;
            let b = -2.5 + 5.0 * (j as f64 + 0.5) / 11.0;
            let g = [
                [2.0 + b.cos(), 0.5 + 0.25 * (a + b).cos()],
                [0.5 + 0.25 * (a + b).cos(), 2.0 + a.cos()],
            ];
            metric.push(MetricGlyph { at: [a, b], g });
        }
    }
    [
        "viscous — path-optimal",
        "perfect — acceleration",
        "perfect — torque",
    ]
    .iter()
    .enumerate()
    .map(|(p, title)| {
        let runs = (0..12)
            .map(|k| {
                let t0 = k as f64 / 12.0;
                let start = fwd(t0);
                let end = turn(0.3 + 0.02 * k as f64);
                let dur = 0.6 + 0.05 * p as f64;
                let transition: Vec<[f64; 2]> = (0..=30)
                    .map(|s| {
                        let f = s as f64 / 30.0;
                        let bow = 0.3 * (std::f64::consts::PI * f).sin();
                        [
                            start[0] + f * (end[0] - start[0]) + bow,
                            start[1] + f * (end[1] - start[1]) - bow,
                        ]
                    })
                    .collect();
                let ts = 1.0 + t0;
                let te = ts + dur;
                let tend = te + 1.0;
                let t: Vec<f64> = (0..=400).map(|s| s as f64 / 400.0 * tend).collect();
                let x = t
                    .iter()
                    .map(|&s| 0.36 * s.min(te) + 0.1 * (s - te).max(0.0))
                    .collect();
                let theta = t.iter().map(|&s| 0.8 * (s - te).max(0.0)).collect();
                let cost = t
                    .iter()
                    .map(|&s| 0.2 * s + 0.05 * (s - ts).clamp(0.0, dur))
                    .collect();
                RunTrace {
                    start_phase: t0,
                    ok: k != 5,
                    start,
                    transition: if k == 5 { vec![] } else { transition.clone() },
                    t,
                    x,
                    theta,
                    cost,
                    transition_window: if k == 5 { None } else { Some((ts, te)) },
                    // one constrained transition, touching a limit halfway
                    touches: if k == 3 {
                        vec![transition[15]]
                    } else {
                        Vec::new()
                    },
                    // and one whose control rides its bound for a while
                    bounded: if k == 1 {
                        vec![transition[4..12].to_vec()]
                    } else {
                        Vec::new()
                    },
                }
            })
            .collect();
        ProblemPanel {
            title: title.to_string(),
            cost_label: "accumulated cost (–)".into(),
            window: (-2.5, 2.5),
            joint_limits: Some((-2.5, 2.5)),
            gaits: gaits.clone(),
            metric: metric.clone(),
            runs,
            projection: None,
            limit_slice: Vec::new(),
            joints: None,
        }
    })
    .collect()
}

pub(crate) fn body() -> BodyPicture {
    let mut snapshots = Vec::new();
    let mut path = Vec::new();
    for k in 0..=300 {
        let t = k as f64 / 100.0;
        let seg = if t < 1.2 {
            Segment::Before
        } else if t < 1.8 {
            Segment::Transition
        } else {
            Segment::After
        };
        let th = 0.5 * (t - 1.8).max(0.0);
        let pose = [0.3 * t, 0.2 * (t - 1.8).max(0.0).powi(2), th];
        path.push(([pose[0], pose[1]], seg));
        if k % 20 == 0 {
            let w = std::f64::consts::TAU * t;
            snapshots.push(BodySnapshot {
                t,
                shape: vec![1.0 * w.cos() + 0.9 * w.sin(), 1.0 * w.cos() - 0.9 * w.sin()],
                pose,
                segment: seg,
            });
        }
    }
    BodyPicture {
        title: "synthetic body motion".into(),
        link_lengths: vec![1.0 / 3.0; 3],
        aspect_ratio: 0.1,
        base_frame: BaseFrame::Center,
        snapshots,
        path,
    }
}

/// Panels of a made-up swimmer with `n` > 2 joints: travelling-wave gaits (the turning one
/// biased), projected onto their principal plane, with a joint-angle panel each.
pub(crate) fn projected_panels(n: usize) -> Vec<ProblemPanel> {
    let wave = |bias: f64, t: f64| -> Vec<f64> {
        (0..n)
            .map(|j| {
                bias + 0.9 * (std::f64::consts::TAU * t - 1.5 * j as f64 / (n - 1) as f64).sin()
            })
            .collect()
    };
    let fwd: Vec<Vec<f64>> = (0..240).map(|k| wave(0.0, k as f64 / 240.0)).collect();
    let turn: Vec<Vec<f64>> = (0..240).map(|k| wave(1.0, k as f64 / 240.0)).collect();
    let all: Vec<Vec<f64>> = fwd.iter().chain(&turn).cloned().collect();
    let Some(p) = ShapeProjection::principal(&all) else {
        return Vec::new();
    };
    let window = (-2.5, 2.5);
    let limits = vec![[-2.5, 2.5]; n];
    let gaits = vec![
        GaitTrace {
            name: "forward".into(),
            points: fwd.iter().map(|r| p.project(r)).collect(),
        },
        GaitTrace {
            name: "turning".into(),
            points: turn.iter().map(|r| p.project(r)).collect(),
        },
    ];
    let metric: Vec<MetricGlyph> = (0..121)
        .map(|k| {
            let span = window.1 - window.0;
            let c = [
                window.0 + span * ((k / 11) as f64 + 0.5) / 11.0,
                window.0 + span * ((k % 11) as f64 + 0.5) / 11.0,
            ];
            let r = p.lift(c);
            MetricGlyph {
                at: c,
                g: p.restrict(|i, j| {
                    if i == j {
                        2.0 + r[i].cos()
                    } else {
                        0.2 * (r[i] - r[j]).cos()
                    }
                }),
            }
        })
        .collect();
    let scenario = |t0: f64| {
        let (ts, te, tend) = (1.0 + t0, 1.6 + t0, 2.6 + t0);
        let t: Vec<f64> = (0..=400).map(|s| s as f64 / 400.0 * tend).collect();
        let r: Vec<Vec<f64>> = t
            .iter()
            .map(|&s| {
                let f = ((s - ts) / (te - ts)).clamp(0.0, 1.0);
                wave(f, s)
            })
            .collect();
        (t, r, (ts, te))
    };
    [
        "viscous — path-optimal",
        "perfect — acceleration",
        "perfect — torque",
    ]
    .iter()
    .map(|title| {
        let runs: Vec<RunTrace> = (0..4)
            .map(|k| {
                let t0 = k as f64 / 4.0;
                let (t, r, (ts, te)) = scenario(t0);
                let transition = t
                    .iter()
                    .zip(&r)
                    .filter(|(s, _)| (ts..=te).contains(*s))
                    .map(|(_, r)| p.project(r))
                    .collect::<Vec<_>>();
                RunTrace {
                    start_phase: t0,
                    ok: true,
                    start: transition.first().copied().unwrap_or([0.0; 2]),
                    transition,
                    x: t.iter().map(|s| 0.3 * s).collect(),
                    theta: t.iter().map(|s| 0.5 * (s - te).max(0.0)).collect(),
                    cost: t.iter().map(|s| 0.2 * s).collect(),
                    t,
                    transition_window: Some((ts, te)),
                    touches: Vec::new(),
                    bounded: Vec::new(),
                }
            })
            .collect();
        let (t, r, window_t) = scenario(0.25);
        ProblemPanel {
            title: title.to_string(),
            cost_label: "accumulated cost (–)".into(),
            window,
            joint_limits: Some((-2.5, 2.5)),
            gaits: gaits.clone(),
            metric: metric.clone(),
            runs,
            limit_slice: p.limit_slice(&limits, window),
            projection: Some(p.clone()),
            joints: Some(JointSeries {
                start_phase: 0.25,
                t,
                r,
                transition_window: Some(window_t),
            }),
        }
    })
    .collect()
}
