//! `gaitspline demo`: the paper's Fig. 3 scenario end to end.
//!
//! Both bundled swimmers of one link count (`--links`, three by default: the paper's), the
//! bundled forward and turning gaits for that link count, `points` start points evenly spaced
//! in phase on the forward gait; the viscous swimmer's path-optimal transitions and the
//! perfect-fluid swimmer's acceleration- and torque-optimal ones, all solved in parallel. Each
//! scenario is one forward cycle from phase 0, on to the start point, the transition, then one
//! turning cycle. Results, per-transition samples and figures are written atomically into the
//! output directory. With more than two joints the figures' shape panels show the gaits'
//! principal plane ([`figures::ShapeProjection`]) and a joint-angle panel is added.

pub mod body;
pub mod figure_file;
pub mod figures;
pub mod landscape_fig;
pub mod limits;
pub mod output;
pub mod scenario;
pub mod sweep;

use crate::cli::{CostKind, DemoArgs};
use crate::error::CliError;
use crate::systems::{visit_bundled, Bundled, SystemMeta, SystemVisitor};
use crate::transition_cmd::gait;
use figures::{
    BodyPicture, BodySnapshot, GaitTrace, JointSeries, MetricGlyph, ProblemPanel, RunTrace,
    Segment, ShapeProjection,
};
use gaitspline_solver::{GaitLibrary, Geometry, GeometryJet, Level};
use indicatif::{ProgressBar, ProgressStyle};
use limits::{arc_shapes, limits_in_force, touch_shapes};
use output::Summary;
pub use scenario::{problems, LINKS, PROBLEMS};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use sweep::{Job, SweepSettings, TransitionFile};

/// The shape-space window of the figures (rad): a margin around the specs' ±2.5 rad joint limits.
pub const WINDOW: (f64, f64) = (-2.75, 2.75);

/// Samples per gait period of the gaits drawn in shape space (and of the principal plane).
const GAIT_SAMPLES: usize = 240;

/// Cells per side of the grid of metric ellipses.
const METRIC_CELLS: usize = 11;

/// What one system contributes: its solved transitions and what the figures need from it.
pub struct SystemOutcome {
    /// Metadata.
    pub meta: SystemMeta,
    /// Solved transitions, in job order.
    pub files: Vec<TransitionFile>,
    /// The shape panel's view of this system.
    pub view: ShapeView,
}

/// What a system's shape panels draw besides the transitions.
#[derive(Clone, Debug)]
pub struct ShapeView {
    /// The plane drawn (more than two joints) or None (the two joint angles).
    pub projection: Option<ShapeProjection>,
    /// The panel's window (both axes), in the panel's coordinates.
    pub window: (f64, f64),
    /// The metric on a grid (restricted to the plane when projected).
    pub metric: Vec<MetricGlyph>,
    /// The two gaits, sampled (projected when projected).
    pub gaits: Vec<GaitTrace>,
    /// The joint limits' section by the plane (projected only).
    pub limit_slice: Vec<[f64; 2]>,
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
    type Output = Result<(SystemMeta, Vec<TransitionFile>), CliError>;
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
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
        Ok((meta.clone(), files))
    }
}

/// Samples the metric and the gaits for a system's shape panels.
struct ViewVisitor<'a> {
    gaits: &'a GaitLibrary,
    /// Every transition of the demo (all systems): a projected window covers them all, so the
    /// columns share their axes.
    files: &'a [TransitionFile],
}

impl SystemVisitor for ViewVisitor<'_> {
    type Output = Result<ShapeView, CliError>;
    fn visit<const N: usize, const MG: usize, const MS: usize, G: Geometry<N>>(
        self,
        meta: &SystemMeta,
        geom: &G,
    ) -> Self::Output {
        let from = gait::<N>(self.gaits, "forward")?;
        let to = gait::<N>(self.gaits, "turning")?;
        let sample = |g: &gaitspline_solver::Gait<N>| -> Vec<[f64; N]> {
            (0..GAIT_SAMPLES)
                .map(|k| g.eval(g.period * k as f64 / GAIT_SAMPLES as f64, 0))
                .collect()
        };
        let (fs, ts) = (sample(&from), sample(&to));
        let projection = if N > 2 {
            let all: Vec<Vec<f64>> = fs.iter().chain(&ts).map(|r| r.to_vec()).collect();
            ShapeProjection::principal(&all)
        } else {
            None
        };
        let Some(p) = projection else {
            return Ok(joint_view(geom, &from.name, &fs, &to.name, &ts));
        };
        let gaits = vec![
            GaitTrace {
                name: from.name.clone(),
                points: fs.iter().map(|r| p.project(r)).collect(),
            },
            GaitTrace {
                name: to.name.clone(),
                points: ts.iter().map(|r| p.project(r)).collect(),
            },
        ];
        // A window symmetric about the gaits' mean covering the gaits and every converged
        // transition, with a margin, rounded up to a quarter radian.
        let reach = gaits
            .iter()
            .flat_map(|g| g.points.iter().copied())
            .chain(
                self.files
                    .iter()
                    .filter(|f| f.record.status == "converged")
                    .flat_map(|f| f.transition.r.iter().map(|r| p.project(r))),
            )
            .flat_map(|c| c.into_iter())
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let half = (reach.max(0.25) * 1.12 * 4.0).ceil() / 4.0;
        let window = (-half, half);
        let mut metric = Vec::new();
        for i in 0..METRIC_CELLS {
            for j in 0..METRIC_CELLS {
                let span = window.1 - window.0;
                let a = window.0 + span * (i as f64 + 0.5) / METRIC_CELLS as f64;
                let b = window.0 + span * (j as f64 + 0.5) / METRIC_CELLS as f64;
                let lifted = p.lift([a, b]);
                let mut r = [0.0; N];
                for (d, s) in r.iter_mut().zip(&lifted) {
                    *d = *s;
                }
                let mut jet = GeometryJet::<f64, N>::default();
                if geom.eval(&r, Level::Metric, &mut jet).is_ok() {
                    metric.push(MetricGlyph {
                        at: [a, b],
                        g: p.restrict(|i, j| jet.g[i][j]),
                    });
                }
            }
        }
        let limit_slice = limits_in_force(meta, self.files)
            .map(|l| p.limit_slice(&l, window))
            .unwrap_or_default();
        Ok(ShapeView {
            projection: Some(p),
            window,
            metric,
            gaits,
            limit_slice,
        })
    }
}

/// The view of a swimmer with at most two joints: the joint angles themselves over [`WINDOW`].
fn joint_view<const N: usize, G: Geometry<N>>(
    geom: &G,
    from: &str,
    fs: &[[f64; N]],
    to: &str,
    ts: &[[f64; N]],
) -> ShapeView {
    // The metric field on an 11 × 11 grid (first two joints; others at 0).
    let mut metric = Vec::new();
    let cells = METRIC_CELLS;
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
    let trace = |name: &str, xs: &[[f64; N]]| GaitTrace {
        name: name.to_string(),
        points: xs
            .iter()
            .map(|x| [x[0], if N >= 2 { x[1] } else { 0.0 }])
            .collect(),
    };
    ShapeView {
        projection: None,
        window: WINDOW,
        metric,
        gaits: vec![trace(from, fs), trace(to, ts)],
        limit_slice: Vec::new(),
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
        let limits = limits_in_force(&o.meta, &o.files)
            .and_then(|l| l.first().copied())
            .map(|[lo, hi]| (lo, hi));
        let view = &o.view;
        // A shape in the panel's coordinates.
        let flat = |r: &Vec<f64>| match &view.projection {
            Some(p) => p.project(r),
            None => [r[0], r.get(1).copied().unwrap_or(0.0)],
        };
        for cost in costs {
            let files: Vec<&TransitionFile> = o
                .files
                .iter()
                .filter(|f| f.record.cost_kind == cost)
                .collect();
            let runs = files
                .iter()
                .map(|f| {
                    let s = &f.scenario;
                    let start = f
                        .transition
                        .r
                        .first()
                        .or_else(|| s.r.last())
                        .map(flat)
                        .unwrap_or([f64::NAN; 2]);
                    let ok = f.record.ok();
                    let converged = f.record.status == "converged";
                    RunTrace {
                        start_phase: f.record.start_phase,
                        ok,
                        start,
                        transition: if converged {
                            f.transition.r.iter().map(flat).collect()
                        } else {
                            Vec::new()
                        },
                        t: s.t.clone(),
                        x: s.pose.iter().map(|p| p[0]).collect(),
                        theta: s.pose.iter().map(|p| p[2]).collect(),
                        cost: s.cost.clone(),
                        transition_window: f.transition_window.map(|[a, b]| (a, b)),
                        touches: touch_shapes(f).iter().map(flat).collect(),
                        bounded: arc_shapes(f)
                            .iter()
                            .map(|a| a.iter().map(flat).collect())
                            .collect(),
                    }
                })
                .collect();
            let joints = view.projection.as_ref().and_then(|_| {
                let f = joint_scenario(&files)?;
                Some(JointSeries {
                    start_phase: f.record.start_phase,
                    t: f.scenario.t.clone(),
                    r: f.scenario.r.clone(),
                    transition_window: f.transition_window.map(|[a, b]| (a, b)),
                })
            });
            out.push(ProblemPanel {
                title: panel_title(&o.meta, cost),
                cost_label: cost_label(&o.meta, cost),
                window: view.window,
                joint_limits: limits,
                gaits: view.gaits.clone(),
                metric: view.metric.clone(),
                runs,
                projection: view.projection.clone(),
                limit_slice: view.limit_slice.clone(),
                joints,
            });
        }
    }
    out
}

/// The scenario whose joint angles a panel draws: the one closest to start phase 0.25 that
/// converged within the joint limits, else the closest that converged, else the closest.
fn joint_scenario<'a>(files: &[&'a TransitionFile]) -> Option<&'a TransitionFile> {
    let rank = |f: &TransitionFile| {
        let tier = if f.record.ok() {
            0.0
        } else if f.record.status == "converged" {
            10.0
        } else {
            20.0
        };
        tier + (f.record.start_phase - 0.25).abs()
    };
    files
        .iter()
        .copied()
        .min_by(|a, b| rank(a).total_cmp(&rank(b)))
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
    if !LINKS.contains(&a.links) {
        return Err(CliError::InvalidValue {
            option: "--links",
            message: format!(
                "{} is not in {}..={} (the link counts with bundled gaits)",
                a.links,
                LINKS.start(),
                LINKS.end()
            ),
        });
    }
    if a.points == 0 || a.points > 1000 {
        return Err(CliError::InvalidValue {
            option: "--points",
            message: format!("{} is not in 1..=1000", a.points),
        });
    }
    crate::transition_cmd::check_counts(None, a.tf_starts)?;
    // each bound constrains its own cost's transitions only (checked per cost)
    let torque_only = crate::cli::LimitArgs {
        acceleration_limit: None,
        ..a.limits
    };
    crate::transition_cmd::check_torque_limit(&torque_only, CostKind::Torque)?;
    let acceleration_only = crate::cli::LimitArgs {
        torque_limit: None,
        ..a.limits
    };
    crate::transition_cmd::check_torque_limit(&acceleration_only, CostKind::Acceleration)?;
    if a.jobs == Some(0) {
        return Err(CliError::InvalidValue {
            option: "--jobs",
            message: "0 worker threads".into(),
        });
    }
    let out = a.out_dir();
    if out.exists() && !out.is_dir() {
        return Err(CliError::InvalidValue {
            option: "--out",
            message: format!("{} exists and is not a directory", out.display()),
        });
    }
    Ok(())
}

/// Run the demo on the swimmers of `B` and return its summary (also written to
/// `args.out_dir()`).
pub fn run_demo<B: Bundled>(args: &DemoArgs) -> Result<Summary, CliError> {
    check_args(args)?;
    let clock = Instant::now();
    let out_dir = args.out_dir();
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .stack_size(gaitspline_solver::worker_stack_bytes(
            args.links.saturating_sub(1),
        ))
        .build()
        .map_err(|e| CliError::InvalidValue {
            option: "--jobs",
            message: e.to_string(),
        })?;
    let problems = problems(args.links).ok_or_else(|| CliError::InvalidValue {
        option: "--links",
        message: format!("no bundled swimmers of {} links", args.links),
    })?;
    let gaits = crate::transition_cmd::gaits_for(None, args.links)?.into_owned();
    let settings = SweepSettings {
        formulation: args.formulation,
        samples: 201,
        gait_samples: 100,
        tf_starts: args.tf_starts,
        parallel_grid: true,
        limits: args.limits,
    };
    let preloaded = if args.replot {
        Some(load_transitions(&out_dir)?)
    } else {
        None
    };
    let total: usize = problems.iter().map(|(_, c)| c.len() * args.points).sum();
    let progress = Progress::new(total);
    let solved: Vec<(SystemMeta, Vec<TransitionFile>)> = pool.install(|| {
        problems
            .iter()
            .map(|(name, costs)| {
                visit_bundled::<B, _>(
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

    let owned: Vec<TransitionFile> = solved
        .iter()
        .flat_map(|(_, files)| files.iter().cloned())
        .collect();
    if !args.replot {
        output::write_transitions(&out_dir, &owned)?;
    }
    let mut figures_written = Vec::new();
    if !args.no_figures {
        let outcomes: Vec<SystemOutcome> = solved
            .into_iter()
            .map(|(meta, files)| {
                let view = visit_bundled::<B, _>(
                    &meta.name,
                    ViewVisitor {
                        gaits: &gaits,
                        files: &owned,
                    },
                )??;
                Ok(SystemOutcome { meta, files, view })
            })
            .collect::<Result<_, CliError>>()?;
        let fig = figures::write_overview(&out_dir, "fig3_transitions", &panels(&outcomes))?;
        for p in [fig.svg, fig.png] {
            figures_written.push(rel(&out_dir, &p));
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
                    landscape_fig::write_landscape(&out_dir, &format!("landscape_{cost}"), pic)?;
                for p in [fig.svg, fig.png] {
                    figures_written.push(rel(&out_dir, &p));
                }
            }
        }
        if let Some((meta, f)) = pick_body_scenario(&outcomes) {
            let pic = body_picture(meta, f, 4);
            let fig = figures::write_body(&out_dir, "body_motion", &pic)?;
            for p in [fig.svg, fig.png] {
                figures_written.push(rel(&out_dir, &p));
            }
        }
    }
    let records: Vec<_> = owned.iter().map(|f| f.record.clone()).collect();
    let summary = Summary {
        schema_version: crate::json::SCHEMA_VERSION,
        links: args.links,
        formulation: args.formulation,
        points: args.points,
        jobs,
        wall_seconds: clock.elapsed().as_secs_f64(),
        solve_wall_seconds,
        table: output::table(&records),
        transitions: records,
        figures: figures_written,
    };
    output::write_summary(&out_dir, &summary)?;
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
pub fn run<B: Bundled>(args: &DemoArgs) -> Result<(), CliError> {
    let summary = run_demo::<B>(args)?;
    print!(
        "{}",
        output::render_table(&summary.table, summary.wall_seconds)
    );
    println!("outputs in {}", args.out_dir().display());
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
