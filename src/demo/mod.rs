//! `gaitspline demo`: the paper's Fig. 3 scenario end to end.
//!
//! Both bundled three-link swimmers, the bundled forward and turning gaits, `points` start
//! points evenly spaced in phase on the forward gait; the viscous swimmer's path-optimal
//! transitions and the perfect-fluid swimmer's acceleration- and torque-optimal ones, all solved
//! in parallel. Each scenario is one forward cycle from phase 0, on to the start point, the
//! transition, then one turning cycle. Results, per-transition samples and figures are written
//! atomically into the output directory.

pub mod body;
pub mod figures;
pub mod landscape_fig;
pub mod output;
pub mod sweep;

use crate::cli::{CostKind, DemoArgs};
use crate::error::CliError;
use crate::systems::{visit_bundled, SystemMeta, SystemVisitor};
use crate::transition_cmd::gait;
use figures::{BodyPicture, BodySnapshot, GaitTrace, MetricGlyph, ProblemPanel, RunTrace, Segment};
use gaitspline_solver::{GaitLibrary, Geometry, GeometryJet, Level};
use indicatif::{ProgressBar, ProgressStyle};
use output::Summary;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use sweep::{Job, SweepSettings, TransitionFile};

/// The scenario's problems: (system, costs).
pub const PROBLEMS: [(&str, &[CostKind]); 2] = [
    ("three_link_viscous", &[CostKind::Path]),
    (
        "three_link_perfect",
        &[CostKind::Acceleration, CostKind::Torque],
    ),
];

/// The shape-space window of the figures (rad): a margin around the specs' ±2.5 rad joint limits.
pub const WINDOW: (f64, f64) = (-2.75, 2.75);

/// What one system contributes: its solved transitions and what the figures need from it.
pub struct SystemOutcome {
    /// Metadata.
    pub meta: SystemMeta,
    /// Solved transitions, in job order.
    pub files: Vec<TransitionFile>,
    /// The metric on a grid.
    pub metric: Vec<MetricGlyph>,
    /// The two gaits, sampled.
    pub gaits: Vec<GaitTrace>,
}

/// Progress reporting: a bar on a terminal, plain lines otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicUsize,
    total: usize,
    lines: Mutex<()>,
}

impl Progress {
    /// A reporter for `total` transitions.
    pub fn new(total: usize) -> Self {
        let bar = if std::io::stderr().is_terminal() {
            let b = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} transitions {msg}",
            ) {
                b.set_style(style);
            }
            Some(b)
        } else {
            None
        };
        Self {
            bar,
            done: AtomicUsize::new(0),
            total,
            lines: Mutex::new(()),
        }
    }

    /// Report one finished transition.
    pub fn finished(&self, f: &TransitionFile) {
        let k = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let r = &f.record;
        let line = format!(
            "[{k:>3}/{}] {} {:<12} phase {:.4}: {}{} T={:.4} cost={:.4e} ({:.2} s)",
            self.total,
            r.swimmer,
            r.cost_kind.name(),
            r.start_phase,
            r.status,
            if r.leaves_joint_limits {
                ", leaves joint limits"
            } else {
                ""
            },
            r.duration,
            r.cost,
            r.wall_seconds
        );
        match &self.bar {
            Some(b) => {
                b.set_message(format!("{} {}", r.swimmer, r.cost_kind.name()));
                b.inc(1);
            }
            None => {
                let _guard = self.lines.lock();
                eprintln!("{line}");
            }
        }
    }

    /// Finish the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

struct SweepVisitor<'a> {
    costs: &'a [CostKind],
    points: usize,
    settings: SweepSettings,
    gaits: &'a GaitLibrary,
    progress: &'a Progress,
    /// Results loaded from an earlier run (`--replot`) instead of solving.
    preloaded: Option<Vec<TransitionFile>>,
}

impl SystemVisitor for SweepVisitor<'_> {
    type Output = Result<SystemOutcome, CliError>;
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N> + Sync>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output {
        let from = gait::<N>(self.gaits, "forward")?;
        let to = gait::<N>(self.gaits, "turning")?;
        let jobs: Vec<Job> = self
            .costs
            .iter()
            .flat_map(|&cost| (0..self.points).map(move |point| (cost, point)))
            .enumerate()
            .map(|(index, (cost, point))| Job {
                index,
                point,
                start_phase: point as f64 / self.points as f64,
                cost,
            })
            .collect();
        let progress = self.progress;
        let files = match self.preloaded {
            Some(files) => files,
            None => sweep::run_jobs::<N, MG, MS, G>(
                geom,
                meta,
                &from,
                &to,
                None,
                &jobs,
                self.settings,
                &|f| progress.finished(f),
            ),
        };
        // The metric field on an 11 × 11 grid (first two joints; others at 0).
        let mut metric = Vec::new();
        let cells = 11;
        for i in 0..cells {
            for j in 0..cells {
                let span = WINDOW.1 - WINDOW.0;
                let a = WINDOW.0 + span * (i as f64 + 0.5) / cells as f64;
                let b = WINDOW.0 + span * (j as f64 + 0.5) / cells as f64;
                let mut r = [0.0; N];
                if N >= 2 {
                    r[0] = a;
                    r[1] = b;
                }
                let mut jet = GeometryJet::<f64, N>::default();
                if N >= 2 && geom.eval(&r, Level::Metric, &mut jet).is_ok() {
                    metric.push(MetricGlyph {
                        at: [a, b],
                        g: [[jet.g[0][0], jet.g[0][1]], [jet.g[1][0], jet.g[1][1]]],
                    });
                }
            }
        }
        let trace = |g: &gaitspline_solver::Gait<N>| GaitTrace {
            name: g.name.clone(),
            points: (0..240)
                .map(|k| {
                    let x = g.eval(g.period * k as f64 / 240.0, 0);
                    [x[0], if N >= 2 { x[1] } else { 0.0 }]
                })
                .collect(),
        };
        Ok(SystemOutcome {
            meta: meta.clone(),
            files,
            metric,
            gaits: vec![trace(&from), trace(&to)],
        })
    }
}

fn panel_title(meta: &SystemMeta, cost: CostKind) -> String {
    let fluid = match meta.fluid {
        gaitspline_solver::Fluid::Viscous => "viscous",
        gaitspline_solver::Fluid::Perfect => "perfect fluid",
        gaitspline_solver::Fluid::Synthetic => "synthetic",
    };
    let problem = match cost {
        CostKind::Path => "path-optimal (geodesics)",
        CostKind::Acceleration => "acceleration-optimal (cubics)",
        CostKind::Torque => "torque-optimal (effort splines)",
    };
    format!("{fluid}: {problem}")
}

fn cost_label(meta: &SystemMeta, cost: CostKind) -> String {
    match (cost, meta.fluid) {
        (CostKind::Path, gaitspline_solver::Fluid::Viscous) => {
            "accumulated pathlength ∫|ṙ|_D dt".into()
        }
        (CostKind::Path, _) => "accumulated pathlength ∫|ṙ|_g dt".into(),
        (CostKind::Acceleration, _) => "accumulated ∫ g(∇ṙ ṙ, ∇ṙ ṙ) dt".into(),
        (CostKind::Torque, _) => "accumulated torque cost ∫|τ|² dt".into(),
    }
}

/// Build the overview figure's panels (one per problem, in [`PROBLEMS`] order).
pub fn panels(outcomes: &[SystemOutcome]) -> Vec<ProblemPanel> {
    let mut out = Vec::new();
    for o in outcomes {
        let costs: Vec<CostKind> = {
            let mut c: Vec<CostKind> = Vec::new();
            for f in &o.files {
                if !c.contains(&f.record.cost_kind) {
                    c.push(f.record.cost_kind);
                }
            }
            c
        };
        let limits = o
            .meta
            .joint_limits
            .as_ref()
            .and_then(|l| l.first().copied())
            .map(|[lo, hi]| (lo, hi));
        for cost in costs {
            let runs = o
                .files
                .iter()
                .filter(|f| f.record.cost_kind == cost)
                .map(|f| {
                    let s = &f.scenario;
                    let start = f
                        .transition
                        .r
                        .first()
                        .or_else(|| s.r.last())
                        .map(|r| [r[0], r.get(1).copied().unwrap_or(0.0)])
                        .unwrap_or([f64::NAN; 2]);
                    let ok = f.record.ok();
                    let converged = f.record.status == "converged";
                    RunTrace {
                        start_phase: f.record.start_phase,
                        ok,
                        start,
                        transition: if converged {
                            f.transition
                                .r
                                .iter()
                                .map(|r| [r[0], r.get(1).copied().unwrap_or(0.0)])
                                .collect()
                        } else {
                            Vec::new()
                        },
                        t: s.t.clone(),
                        x: s.pose.iter().map(|p| p[0]).collect(),
                        theta: s.pose.iter().map(|p| p[2]).collect(),
                        cost: s.cost.clone(),
                        transition_window: f.transition_window.map(|[a, b]| (a, b)),
                    }
                })
                .collect();
            out.push(ProblemPanel {
                title: panel_title(&o.meta, cost),
                cost_label: cost_label(&o.meta, cost),
                window: WINDOW,
                joint_limits: limits,
                gaits: o.gaits.clone(),
                metric: o.metric.clone(),
                runs,
            });
        }
    }
    out
}

/// The body-motion picture of one scenario: `per_period` snapshots over the last forward cycle
/// before the transition, five over the transition and `per_period` over the turning cycle.
pub fn body_picture(meta: &SystemMeta, f: &TransitionFile, per_period: usize) -> BodyPicture {
    let s = &f.scenario;
    let n = per_period.max(1);
    let mut targets: Vec<(f64, Segment)> = Vec::new();
    if let Some([a, b]) = f.transition_window {
        for k in 0..n {
            targets.push((a - 1.0 + k as f64 / n as f64, Segment::Before));
        }
        for k in 0..=4 {
            targets.push((a + (b - a) * k as f64 / 4.0, Segment::Transition));
        }
        for k in 1..=n {
            targets.push((b + k as f64 / n as f64, Segment::After));
        }
    } else if let Some(&end) = s.t.last() {
        for k in 0..=n {
            targets.push((end - 1.0 + k as f64 / n as f64, Segment::Before));
        }
    }
    let snapshots = targets
        .iter()
        .filter_map(|&(t, seg)| {
            // The sample of this segment nearest to t.
            let k = (0..s.t.len())
                .filter(|&k| s.segment[k] == seg)
                .min_by(|&i, &j| (s.t[i] - t).abs().total_cmp(&(s.t[j] - t).abs()))?;
            Some(BodySnapshot {
                t: s.t[k],
                shape: s.r[k].clone(),
                pose: s.pose[k],
                segment: seg,
            })
        })
        .collect();
    BodyPicture {
        title: format!(
            "Body motion in the world frame: {} swimmer, {}-optimal transition from start phase {:.3}",
            meta.name,
            f.record.cost_kind.name(),
            f.record.start_phase
        ),
        link_lengths: meta.link_lengths.clone(),
        aspect_ratio: meta.aspect_ratio,
        base_frame: meta.base_frame,
        snapshots,
        path: s
            .pose
            .iter()
            .zip(&s.segment)
            .map(|(p, seg)| ([p[0], p[1]], *seg))
            .collect(),
    }
}

/// Validate the demo's arguments.
fn check_args(a: &DemoArgs) -> Result<(), CliError> {
    if a.points == 0 || a.points > 1000 {
        return Err(CliError::InvalidValue {
            option: "--points",
            message: format!("{} is not in 1..=1000", a.points),
        });
    }
    if a.tf_starts == Some(0) {
        return Err(CliError::InvalidValue {
            option: "--tf-starts",
            message: "0 starts".into(),
        });
    }
    if a.jobs == Some(0) {
        return Err(CliError::InvalidValue {
            option: "--jobs",
            message: "0 worker threads".into(),
        });
    }
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::InvalidValue {
            option: "--out",
            message: format!("{} exists and is not a directory", a.out.display()),
        });
    }
    Ok(())
}

/// Run the demo and return its summary (also written to `args.out`).
pub fn run_demo(args: &DemoArgs) -> Result<Summary, CliError> {
    check_args(args)?;
    let clock = Instant::now();
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::InvalidValue {
            option: "--jobs",
            message: e.to_string(),
        })?;
    let gaits = GaitLibrary::bundled_three_link();
    let settings = SweepSettings {
        formulation: args.formulation,
        samples: 201,
        gait_samples: 100,
        tf_starts: args.tf_starts,
    };
    let preloaded = if args.replot {
        Some(load_transitions(&args.out)?)
    } else {
        None
    };
    let total: usize = PROBLEMS.iter().map(|(_, c)| c.len() * args.points).sum();
    let progress = Progress::new(total);
    let outcomes: Vec<SystemOutcome> = pool.install(|| {
        PROBLEMS
            .iter()
            .map(|(name, costs)| {
                visit_bundled(
                    name,
                    SweepVisitor {
                        costs,
                        points: args.points,
                        settings,
                        gaits: &gaits,
                        progress: &progress,
                        preloaded: preloaded.as_ref().map(|all| {
                            all.iter()
                                .filter(|f| f.record.swimmer == *name)
                                .cloned()
                                .collect()
                        }),
                    },
                )?
            })
            .collect::<Result<_, CliError>>()
    })?;
    progress.finish();
    let solve_wall_seconds = clock.elapsed().as_secs_f64();

    let owned: Vec<TransitionFile> = outcomes
        .iter()
        .flat_map(|o| o.files.iter().cloned())
        .collect();
    if !args.replot {
        output::write_transitions(&args.out, &owned)?;
    }
    let mut figures_written = Vec::new();
    if !args.no_figures {
        let fig = figures::write_overview(&args.out, "fig3_transitions", &panels(&outcomes))?;
        for p in [fig.svg, fig.png] {
            figures_written.push(rel(&args.out, &p));
        }
        // one landscape per cost: the scenario with the most local optima (earliest on ties)
        for cost in ["path", "acceleration", "torque"] {
            let pick = owned
                .iter()
                .filter(|f| {
                    f.record.cost_kind.name() == cost
                        && f.landscape
                            .as_ref()
                            .is_some_and(|l| l.value.iter().flatten().any(|v| v.is_finite()))
                })
                .max_by_key(|f| (f.local_optima.len(), std::cmp::Reverse(f.record.point)));
            if let Some(pic) = pick.and_then(|f| f.landscape.as_ref()) {
                let fig =
                    landscape_fig::write_landscape(&args.out, &format!("landscape_{cost}"), pic)?;
                for p in [fig.svg, fig.png] {
                    figures_written.push(rel(&args.out, &p));
                }
            }
        }
        if let Some((meta, f)) = pick_body_scenario(&outcomes) {
            let pic = body_picture(meta, f, 4);
            let fig = figures::write_body(&args.out, "body_motion", &pic)?;
            for p in [fig.svg, fig.png] {
                figures_written.push(rel(&args.out, &p));
            }
        }
    }
    let records: Vec<_> = owned.iter().map(|f| f.record.clone()).collect();
    let summary = Summary {
        schema_version: crate::transition_cmd::SCHEMA_VERSION,
        formulation: args.formulation,
        points: args.points,
        jobs,
        wall_seconds: clock.elapsed().as_secs_f64(),
        solve_wall_seconds,
        table: output::table(&records),
        transitions: records,
        figures: figures_written,
    };
    output::write_summary(&args.out, &summary)?;
    Ok(summary)
}

/// Read every `transitions/*.json` of an earlier run in `dir` (sorted by file name).
pub fn load_transitions(dir: &Path) -> Result<Vec<TransitionFile>, CliError> {
    let sub = dir.join("transitions");
    let read_err = |source| CliError::Read {
        path: sub.clone(),
        source,
    };
    let mut paths: Vec<_> = std::fs::read_dir(&sub)
        .map_err(read_err)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).map_err(|source| CliError::Read {
                path: p.clone(),
                source,
            })?;
            serde_json::from_str(&text).map_err(|e| CliError::InvalidValue {
                option: "--replot",
                message: format!("{}: {e}", p.display()),
            })
        })
        .collect()
}

fn rel(base: &Path, p: &Path) -> String {
    p.strip_prefix(base).unwrap_or(p).display().to_string()
}

/// The scenario drawn in the body-motion picture: the perfect-fluid torque-optimal transition
/// closest to phase 0.25 that converged within limits (else any converged one).
pub fn pick_body_scenario(outcomes: &[SystemOutcome]) -> Option<(&SystemMeta, &TransitionFile)> {
    let mut best: Option<(f64, &SystemMeta, &TransitionFile)> = None;
    for o in outcomes {
        for f in &o.files {
            if f.record.status != "converged" {
                continue;
            }
            let pref = match (o.meta.fluid, f.record.cost_kind) {
                (gaitspline_solver::Fluid::Perfect, CostKind::Torque) => 0.0,
                _ => 10.0,
            } + if f.record.ok() { 0.0 } else { 5.0 }
                + (f.record.start_phase - 0.25).abs();
            if best.as_ref().is_none_or(|(b, _, _)| pref < *b) {
                best = Some((pref, &o.meta, f));
            }
        }
    }
    best.map(|(_, m, f)| (m, f))
}

/// Run the demo: write the outputs, print the table.
pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    let summary = run_demo(args)?;
    print!(
        "{}",
        output::render_table(&summary.table, summary.wall_seconds)
    );
    println!("outputs in {}", args.out.display());
    let failed = summary
        .transitions
        .iter()
        .filter(|r| r.status != "converged")
        .count();
    if args.strict && failed > 0 {
        return Err(CliError::DemoIncomplete {
            failed,
            total: summary.transitions.len(),
        });
    }
    Ok(())
}
