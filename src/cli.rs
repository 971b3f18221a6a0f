//! The command line (clap): `gaitspline inspect | transition | demo | codegen-stats`.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Optimal gait transitions for planar N-link swimmers (Riemannian splines, shooting solver).
#[derive(Debug, Parser)]
#[command(name = "gaitspline", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print a swimmer's local connection and metric (and Γ, R, scalar curvature) at a shape.
    Inspect(InspectArgs),
    /// Solve one optimal gait transition and print the result.
    Transition(TransitionArgs),
    /// Run the paper's Fig. 3 scenario (three-link swimmers; `--links N` for 4 to 6, to 12 with
    /// the feature `large-systems`) and write results + figures.
    Demo(DemoArgs),
    /// Print the instruction counts of every derived quantity of a spec.
    CodegenStats(CodegenStatsArgs),
    /// Draw the value landscape V(t_f, T) of one transition problem with its local optima.
    Landscape(LandscapeArgs),
}

/// `gaitspline inspect SPEC --shape a1,a2,… [--json]`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The swimmer spec file (TOML).
    pub spec: PathBuf,
    /// The shape: comma-separated joint angles in radians (N−1 of them), e.g. `0.5,-0.3`.
    #[arg(long, allow_hyphen_values = true)]
    pub shape: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The three transition problems.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum CostKind {
    /// Path-optimal (geodesic): pathlength ∫|ṙ|_g dt (viscous: dissipated energy).
    Path,
    /// Acceleration-optimal (Riemannian cubic): ∫ g(∇ṙ ṙ, ∇ṙ ṙ) dt.
    Acceleration,
    /// Torque-optimal (effort spline): ∫ |τ|²_g̃ dt.
    Torque,
}

impl CostKind {
    /// The lowercase name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CostKind::Path => "path",
            CostKind::Acceleration => "acceleration",
            CostKind::Torque => "torque",
        }
    }
}

/// Which boundary value problem to solve for the spline costs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FormulationArg {
    /// Minimize J + c·T: a square shooting system with transversality conditions (default).
    #[default]
    WellPosed,
    /// The paper's: minimize boundary error + cost over (t_f, T, initial conditions).
    Paper,
}

/// `gaitspline transition …`.
#[derive(Debug, Args)]
pub struct TransitionArgs {
    /// A bundled system (see `--system help` in the error message), e.g. `three_link_perfect`.
    #[arg(long, conflicts_with = "spec", required_unless_present = "spec")]
    pub system: Option<String>,
    /// A swimmer spec file instead of a bundled system (geometry built at run time).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// A gaits file (TOML); default: the bundled gaits (`forward`, `turning`) for the system's
    /// number of links, `specs/gaits/<n>_link.toml` (3 to 12 links).
    #[arg(long)]
    pub gaits: Option<PathBuf>,
    /// The cost to minimize.
    #[arg(long, value_enum)]
    pub cost: CostKind,
    /// The current gait's name.
    #[arg(long, default_value = "forward")]
    pub from: String,
    /// The target gait's name.
    #[arg(long, default_value = "turning")]
    pub to: String,
    /// Start phase t₀ on the current gait, in gait periods, in [0, 1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub start_phase: f64,
    /// Time penalty c of the well-posed formulation (default: the target gait's mean cost rate).
    #[arg(long, allow_negative_numbers = true)]
    pub time_penalty: Option<f64>,
    /// Fix the transition duration T instead of penalizing it.
    #[arg(long, conflicts_with = "time_penalty", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Which formulation to solve.
    #[arg(long, value_enum, default_value_t = FormulationArg::WellPosed)]
    pub formulation: FormulationArg,
    /// Number of samples of the trajectory in the JSON output.
    #[arg(long, default_value_t = 101)]
    pub samples: usize,
    /// Number of target-phase starts of the multistart (default: the solver's).
    #[arg(long)]
    pub tf_starts: Option<usize>,
    /// How the free boundary data are searched.
    #[arg(long, value_enum, default_value_t = SearchArg::Ritz)]
    pub search: SearchArg,
    /// Report the best local optimum that stays inside the joint limits (the default for the
    /// path cost; the spline costs solve the constrained problem instead).
    #[arg(long)]
    pub within_limits: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Print JSON (status, t_f, T, cost, residuals, local optima, landscape, samples of t, r,
    /// ṙ, effort, body pose).
    #[arg(long)]
    pub json: bool,
}

/// The joint limits in force and whether they are respected (`transition`, `landscape`, `demo`).
///
/// A spec's joint limits are physical, so by default they are respected: the spline costs
/// solve the constrained problem (the best transition whose joint angles stay inside the
/// limits at all times; touch points on the limits, reported with their times and multipliers
/// under `constrained`), the path cost reports the best local optimum that stays inside.
#[derive(Clone, Copy, Debug, Default, Args)]
pub struct LimitArgs {
    /// Joint limits `LO,HI` (rad) for every joint, instead of the spec's.
    #[arg(long, value_parser = parse_limits, allow_hyphen_values = true, value_name = "LO,HI")]
    pub joint_limits: Option<[f64; 2]>,
    /// Ignore the joint limits: the unconstrained optimum, as the paper solves it, flagged
    /// (`leaves_joint_limits`, ✕ in the figures) where it leaves them.
    #[arg(long, conflicts_with_all = ["joint_limits", "torque_limit", "acceleration_limit"])]
    pub ignore_limits: bool,
    /// A bound on every joint torque, |Fᵢ| ≤ LIMIT (torque cost, identity actuator cometric):
    /// a constraint of the constrained problem, solved with the joint limits.
    #[arg(long, value_name = "LIMIT")]
    pub torque_limit: Option<f64>,
    /// A bound on the covariant acceleration's metric norm, |a|_g ≤ LIMIT (the square root of
    /// the acceleration cost's rate; acceleration cost): a constraint of the constrained
    /// problem, solved with the joint limits.
    #[arg(long, value_name = "LIMIT")]
    pub acceleration_limit: Option<f64>,
}

/// How the solver searches the free boundary data.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SearchArg {
    /// Map the landscape of the direct (Ritz) approximation on a grid, then polish its best
    /// local minima by shooting (default; geodesics scan their shot landscape).
    #[default]
    Ritz,
    /// Map the landscape of shot fixed-end problems on a grid, then polish its best local minima.
    Landscape,
    /// The legacy Hermite multistart with continuations (for comparison).
    Multistart,
}

/// `gaitspline landscape --system S --cost C --start-phase t0 [--out DIR]`.
#[derive(Debug, Args)]
pub struct LandscapeArgs {
    /// A bundled system, e.g. `three_link_perfect`.
    #[arg(long, conflicts_with = "spec", required_unless_present = "spec")]
    pub system: Option<String>,
    /// A swimmer spec file instead of a bundled system.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// A gaits file (TOML); default: the bundled gaits for the system's number of links.
    #[arg(long)]
    pub gaits: Option<PathBuf>,
    /// The cost.
    #[arg(long, value_enum)]
    pub cost: CostKind,
    /// The current gait's name.
    #[arg(long, default_value = "forward")]
    pub from: String,
    /// The target gait's name.
    #[arg(long, default_value = "turning")]
    pub to: String,
    /// Start phase t₀ on the current gait, in gait periods, in [0, 1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub start_phase: f64,
    /// Time penalty c (default: the target gait's mean cost rate).
    #[arg(long, allow_negative_numbers = true)]
    pub time_penalty: Option<f64>,
    /// Output directory for `landscape_<system>_<cost>_<t0>.{svg,png,json}`.
    #[arg(long, default_value = "out/landscape")]
    pub out: PathBuf,
    /// Mark every solved node of the grid on the figure.
    #[arg(long)]
    pub show_nodes: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// `gaitspline demo [--links 3] [--out DIR] [--points 12] [--formulation …] [--jobs N]`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Number of links of the swimmers (3 to 6; 7 to 12 with the feature `large-systems`): the
    /// `<n>_link_viscous` and `<n>_link_perfect` systems with the gaits for that link count. 3 is
    /// the paper's scenario.
    #[arg(long, default_value_t = 3)]
    pub links: usize,
    /// Output directory (default: `out/demo` for three links, `out/demo-<links>-link` otherwise).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Number of start points, evenly spaced in phase on the forward gait.
    #[arg(long, default_value_t = 12)]
    pub points: usize,
    /// Which formulation to solve for the spline costs.
    #[arg(long, value_enum, default_value_t = FormulationArg::WellPosed)]
    pub formulation: FormulationArg,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Number of target-phase starts of each transition's multistart (default: the solver's).
    #[arg(long)]
    pub tf_starts: Option<usize>,
    /// Skip drawing the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Exit with code 1 when any transition did not converge (outputs are still written).
    #[arg(long)]
    pub strict: bool,
    /// Redraw the figures and summary from the transition files of an earlier run in `--out`
    /// instead of solving.
    #[arg(long)]
    pub replot: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
}

impl DemoArgs {
    /// The output directory: `--out`, or the default for the number of links.
    pub fn out_dir(&self) -> PathBuf {
        match &self.out {
            Some(p) => p.clone(),
            None if self.links == 3 => PathBuf::from("out/demo"),
            None => PathBuf::from(format!("out/demo-{}-link", self.links)),
        }
    }
}

/// `gaitspline codegen-stats SPEC [--json]`.
#[derive(Debug, Args)]
pub struct CodegenStatsArgs {
    /// The swimmer spec file (TOML).
    pub spec: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `LO,HI` as two finite numbers with `LO < HI`.
fn parse_limits(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [lo, hi] = parts[..] else {
        return Err(format!("expected LO,HI (two numbers), got {s:?}"));
    };
    let num = |x: &str| {
        x.parse::<f64>()
            .map_err(|e| format!("{x:?} is not a number: {e}"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(format!(
            "the limits must be finite with LO < HI, got {lo}, {hi}"
        ));
    }
    Ok([lo, hi])
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn transition_flags_parse() {
        let cli = Cli::try_parse_from([
            "gaitspline",
            "transition",
            "--system",
            "three_link_perfect",
            "--cost",
            "torque",
            "--from",
            "forward",
            "--to",
            "turning",
            "--start-phase",
            "0.25",
            "--time-penalty",
            "0.1",
            "--formulation",
            "paper",
            "--json",
        ])
        .unwrap();
        let Command::Transition(t) = cli.command else {
            panic!("not a transition")
        };
        assert_eq!(t.cost, CostKind::Torque);
        assert_eq!(t.start_phase, 0.25);
        assert_eq!(t.formulation, FormulationArg::Paper);
        assert!(t.json);
        // --system and --spec are exclusive; one is required.
        assert!(Cli::try_parse_from(["gaitspline", "transition", "--cost", "path"]).is_err());
        let shape = Cli::try_parse_from(["gaitspline", "inspect", "s.toml", "--shape", "-0.5,0.2"]);
        assert!(shape.is_ok(), "{shape:?}");
    }

    #[test]
    fn demo_links_choose_the_default_output_directory() {
        let demo = |args: &[&str]| {
            let cli = Cli::try_parse_from(["gaitspline", "demo"].iter().chain(args)).unwrap();
            let Command::Demo(d) = cli.command else {
                panic!("not a demo")
            };
            d
        };
        let three = demo(&[]);
        assert_eq!(three.links, 3);
        assert_eq!(three.out_dir(), PathBuf::from("out/demo"));
        assert_eq!(
            demo(&["--links", "5"]).out_dir(),
            PathBuf::from("out/demo-5-link")
        );
        assert_eq!(
            demo(&["--links", "5", "--out", "x"]).out_dir(),
            PathBuf::from("x")
        );
    }
}
