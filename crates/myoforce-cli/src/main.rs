//! The `myoforce` command: its arguments into a trial's description, the trial run by
//! `myoforce-trial`, and what it prints.

mod batch;
mod c3d_cmd;
mod ik;
mod progress;
mod scale;
mod study;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use myoforce::recruit::{Criterion, Design, Scaling};
use myoforce::signal::drivers::{Derivatives, LowpassFilter};
use myoforce_io::model_toml;
use myoforce_osim::ball::BallSpeeds;
use myoforce_trial::{
    CutSpec, ModelInput, ModelSource, MotionSource, RunOutcome, RunReport, ShiftSpec,
    TrialSettings, TrialSpec,
};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "myoforce",
    version,
    about = "Muscle forces and joint contact forces from measured motion"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// A C3D file's markers (.trc) and force plates (GRF .mot and ExternalLoads .xml, each
    /// plate's force on the foot that stands on it), in the model's frame
    C3d(c3d_cmd::C3dArgs),
    /// Muscle forces and joint contact forces of the built-in left lower limb over its demo gait
    /// cycle (no files needed)
    Demo {
        /// subject of the dissertation's Tab A.1
        #[arg(long, default_value = "HSR", value_parser = ["HSR", "PFL", "KWR", "IBL"], ignore_case = true)]
        subject: String,
        /// output folder
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        #[command(flatten)]
        drivers: DriverArgs,
        #[command(flatten)]
        recruit: RecruitArgs,
    },
    /// Muscle recruitment: muscle forces, activations and joint contact forces per frame
    Run {
        /// model file (.toml, or OpenSim .osim), or builtin:HSR|PFL|KWR|IBL
        #[arg(long)]
        model: String,
        /// motion file (.mot/.sto): one column per coordinate (default for a built-in model: its demo gait)
        #[arg(long)]
        motion: Option<PathBuf>,
        /// marker trajectories (.trc or .c3d) in place of --motion: inverse kinematics first
        /// (its motion and marker errors written into --out), then the run on its coordinates
        #[arg(long, conflicts_with = "motion")]
        markers: Option<PathBuf>,
        /// with --markers: an OpenSim IK setup (.xml) giving the tasks, weights, time range and
        /// coordinate file (default: every model marker, weight 1)
        #[arg(long, requires = "markers")]
        ik_setup: Option<PathBuf>,
        /// with --markers FILE.c3d: the model's X, Y, Z axes in lab axes (default x,z,-y)
        #[arg(long, requires = "markers", allow_hyphen_values = true)]
        axes: Option<String>,
        /// external loads (.toml with [[external_load]] tables, or OpenSim ExternalLoads .xml),
        /// added to the model's own
        #[arg(long)]
        external_loads: Option<PathBuf>,
        /// actuators (.toml with [[reserve]] tables, or an OpenSim actuator .xml with
        /// Coordinate-, Point- and TorqueActuators); may be repeated
        #[arg(long)]
        actuators: Vec<PathBuf>,
        /// output folder
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        #[command(flatten)]
        drivers: DriverArgs,
        #[command(flatten)]
        recruit: RecruitArgs,
    },
    /// Classic inverse dynamics: net joint reactions and generalized forces, no muscles
    InverseDynamics {
        /// model file (.toml, or OpenSim .osim), or builtin:HSR|PFL|KWR|IBL
        #[arg(long)]
        model: String,
        /// motion file (.mot/.sto): one column per coordinate (default for a built-in model: its demo gait)
        #[arg(long)]
        motion: Option<PathBuf>,
        /// external loads (.toml with [[external_load]] tables, or OpenSim ExternalLoads .xml),
        /// added to the model's own
        #[arg(long)]
        external_loads: Option<PathBuf>,
        /// output folder
        #[arg(long, default_value = "out/inverse-dynamics")]
        out: PathBuf,
        #[command(flatten)]
        drivers: DriverArgs,
    },
    /// Inverse kinematics as OpenSim's InverseKinematicsTool: coordinates from marker
    /// trajectories (.trc), from a setup file or from --model and --markers
    Ik(ik::IkArgs),
    /// Scaling as OpenSim's ScaleTool from its setup file: scale factors, the scaled model
    /// (TOML), marker placement
    Scale(scale::ScaleArgs),
    /// Writes a model in the TOML model format, to inspect and edit it; its external loads'
    /// data go to a Storage file beside it (OUT's name with `_loads.sto`)
    Convert {
        /// model file (.osim or .toml), or builtin:HSR|PFL|KWR|IBL
        #[arg(long)]
        model: String,
        /// the TOML file to write
        #[arg(long)]
        out: PathBuf,
    },
    /// A study (dissertation chapter 3): models x trials x variations (criteria, x_s, ground
    /// reaction forces, muscle points, PCSA, sigma_max), run in parallel and resumably, with
    /// discrepancy measures, tables and a report (see README.md, Studies)
    Study {
        /// the study file (.toml); or --builtin
        spec: Option<PathBuf>,
        /// a built-in study instead of a file
        #[arg(long, value_parser = ["chapter3", "gait2392", "knee-gc4"])]
        builtin: Option<String>,
        /// runs at once (default: one per core)
        #[arg(long, allow_negative_numbers = true)]
        jobs: Option<usize>,
        /// output folder (default: out/study/<the study file's stem>, or the built-in study's name)
        #[arg(long)]
        out: Option<PathBuf>,
        /// with --builtin gait2392|knee-gc4: the public data folder they read (default:
        /// $MYOFORCE_DATA, else ../shared/data, else shared/data beside the executable's folder
        /// or one above it)
        #[arg(long, requires = "builtin")]
        data: Option<PathBuf>,
    },
    /// Runs an OpenSim tool setup file as OpenSim does: an AnalyzeTool with StaticOptimization
    /// and JointReaction, an InverseDynamicsTool, an InverseKinematicsTool (as `ik`) or a
    /// ScaleTool (as `scale`); OpenSim's output file names and columns
    Opensim {
        /// the setup file (.xml); its paths are relative to it
        setup: PathBuf,
        /// output folder (default: the setup's results_directory)
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Many independent trials (`run` each) from a manifest, in parallel; one results folder
    /// per trial and batch_summary.json (see README.md, Commands)
    Batch {
        /// the manifest (.toml): [defaults] and [[trial]] tables
        manifest: PathBuf,
        /// trials run at once (default: one per core)
        #[arg(long, allow_negative_numbers = true)]
        jobs: Option<usize>,
        /// output folder: one folder per trial, named as the trial
        #[arg(long, default_value = "out/batch")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum DerivativeArg {
    /// quintic interpolating spline (OpenSim's way)
    Spline,
    /// central differences (the dissertation's way)
    Central,
    /// OpenSim's Static Optimization: speeds from the spline through q, accelerations from a
    /// second spline through those speeds
    Opensim,
}

#[derive(Clone, Copy, ValueEnum)]
enum BallSpeedsArg {
    /// the motion's true angular velocity and acceleration
    AngularVelocity,
    /// OpenSim's: the angle rates taken as angular velocity (to reproduce its numbers)
    EulerRates,
}

#[derive(Args, Clone)]
struct DriverArgs {
    /// first time analysed (s)
    #[arg(long, allow_negative_numbers = true)]
    from: Option<f64>,
    /// last time analysed (s)
    #[arg(long, allow_negative_numbers = true)]
    to: Option<f64>,
    /// analyse every N-th frame
    #[arg(long, allow_negative_numbers = true)]
    step: Option<usize>,
    /// low-pass of the coordinates (Hz), see --filter
    #[arg(long, allow_negative_numbers = true)]
    lowpass: Option<f64>,
    /// which low-pass: butterworth (zero-lag 4th order) or opensim (OpenSim's padding and
    /// 3rd-order filter); default: opensim for an .osim model, butterworth otherwise
    #[arg(long, value_enum)]
    filter: Option<FilterArg>,
    /// how coordinate derivatives are computed; default: opensim for an .osim model's
    /// recruitment, spline otherwise (and for inverse dynamics)
    #[arg(long, value_enum)]
    derivatives: Option<DerivativeArg>,
    /// the speeds of an .osim model's BallJoint and FreeJoint rotations (default
    /// angular-velocity; euler-rates reproduces OpenSim's numbers, with a warning)
    #[arg(long, value_enum)]
    ball_speeds: Option<BallSpeedsArg>,
}

#[derive(Clone, Copy, ValueEnum)]
enum FilterArg {
    /// zero-lag 4th-order Butterworth
    Butterworth,
    /// OpenSim's InverseDynamicsTool and AnalyzeTool filter
    Opensim,
}

#[derive(Clone, Copy, ValueEnum)]
enum DesignArg {
    Activation,
    Force,
    Stress,
}

#[derive(Clone, Copy, ValueEnum)]
enum ScalingArg {
    /// z in [0, f_max] (forces) or [0, f_max / max f_max] (activities)
    Natural,
    /// z in [0, 1]
    Unit,
    /// z in [-1, 1]
    Symmetric,
}

#[derive(Args, Clone)]
struct RecruitArgs {
    /// linear, quadratic, polynomial:P, soft-saturation:P, minmax or minmax:EPS
    #[arg(long, default_value = "quadratic")]
    criterion: String,
    /// design variables of the criterion
    #[arg(long, value_enum, default_value = "activation")]
    design: DesignArg,
    /// scaling of the variables (dissertation Tab 2.1)
    #[arg(long, value_enum, default_value = "unit")]
    scaling: ScalingArg,
    /// shift parameter x_s (co-contraction): a number for all muscles, a .sto/.mot with a
    /// `shift` column (a time series), or a .toml table `muscle = x_s` (key `default` for the rest)
    #[arg(long, allow_negative_numbers = true)]
    shift: Option<String>,
    /// internal loads across a plane through a body (2.4.4): NAME=BODY:px,py,pz:nx,ny,nz
    /// (point and normal in the body frame, m); written to internal_loads.sto; repeatable
    #[arg(long)]
    cut: Vec<String>,
    /// muscle physiology: on bounds each muscle by its strength at the frame (OpenSim's
    /// use_muscle_physiology); default: on for a model whose muscles carry physiology (.osim)
    #[arg(long, value_enum)]
    physiology: Option<OnOff>,
}

#[derive(Clone, Copy, ValueEnum)]
enum OnOff {
    On,
    Off,
}

impl DriverArgs {
    /// The time range, filter and derivatives into `s`.
    fn apply(&self, s: &mut TrialSettings) {
        s.from = self.from;
        s.to = self.to;
        s.step = self.step;
        s.lowpass_hz = self.lowpass;
        s.filter = self.filter.map(|f| match f {
            FilterArg::Butterworth => LowpassFilter::ButterworthZeroLag,
            FilterArg::Opensim => LowpassFilter::OpenSim,
        });
        s.derivatives = self.derivatives.map(|d| match d {
            DerivativeArg::Spline => Derivatives::Spline,
            DerivativeArg::Central => Derivatives::Central,
            DerivativeArg::Opensim => Derivatives::OpenSim,
        });
        if let Some(b) = self.ball_speeds {
            s.ball_speeds = match b {
                BallSpeedsArg::AngularVelocity => BallSpeeds::AngularVelocity,
                BallSpeedsArg::EulerRates => BallSpeeds::EulerRates,
            };
        }
    }
}

impl RecruitArgs {
    /// The criterion, design, scaling, shift and cutting planes into `s`.
    fn apply(&self, s: &mut TrialSettings) -> Result<()> {
        s.criterion = Criterion::parse(&self.criterion).map_err(anyhow::Error::msg)?;
        s.design = match self.design {
            DesignArg::Activation => Design::Activation,
            DesignArg::Force => Design::Force,
            DesignArg::Stress => Design::Stress,
        };
        s.scaling = match self.scaling {
            ScalingArg::Natural => Scaling::Natural,
            ScalingArg::Unit => Scaling::Unit,
            ScalingArg::Symmetric => Scaling::Symmetric,
        };
        s.shift = self
            .shift
            .as_deref()
            .map_or(ShiftSpec::None, ShiftSpec::parse);
        s.cuts = self
            .cut
            .iter()
            .map(|c| CutSpec::parse(c))
            .collect::<Result<_, _>>()?;
        s.physiology = self.physiology.map(|p| matches!(p, OnOff::On));
        Ok(())
    }
}

/// `run`'s (and `demo`'s) trial.
fn run_spec(
    model: &str,
    motion: Option<PathBuf>,
    external_loads: Option<PathBuf>,
    actuators: Vec<PathBuf>,
    drivers: &DriverArgs,
    recruit: &RecruitArgs,
) -> Result<TrialSpec> {
    let mut spec = TrialSpec::new(ModelSource::parse(model));
    spec.motion = motion.map_or(MotionSource::Default, MotionSource::File);
    spec.external_loads = external_loads;
    spec.actuators = actuators;
    drivers.apply(&mut spec.settings);
    recruit.apply(&mut spec.settings)?;
    Ok(spec)
}

/// Prints a warning of the trial's assembly on stderr.
fn warn(line: &str) {
    progress::eprint_line(line);
}

/// The exit codes (README.md, Commands): every frame solved; a failure while computing or
/// writing; the inputs or options refused before any computing (also the argument parser's);
/// finished, with frames that could not be solved.
const EXIT_OK: i32 = 0;
const EXIT_FAILED: i32 = 1;
const EXIT_REFUSED: i32 = 2;
const EXIT_UNSOLVED: i32 = 3;

/// An input or option refused before any computing (exit 2).
#[derive(Debug)]
struct Refused(String);

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

/// The exit code of an error: 2 for a refused input or option, 1 otherwise.
fn exit_code(e: &anyhow::Error) -> i32 {
    let refused = e.chain().any(|c| {
        c.downcast_ref::<Refused>().is_some()
            || c.downcast_ref::<myoforce_trial::TrialError>()
                .is_some_and(myoforce_trial::TrialError::is_refusal)
    });
    if refused {
        EXIT_REFUSED
    } else {
        EXIT_FAILED
    }
}

fn main() {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(exit_code(&e));
        }
    }
}

/// Runs a command; its exit code.
fn run(cli: Cli) -> Result<i32> {
    match cli.command {
        Command::Demo {
            subject,
            out,
            drivers,
            recruit,
        } => {
            let model = format!("builtin:{subject}");
            let spec = run_spec(&model, None, None, Vec::new(), &drivers, &recruit)?;
            run_and_report(&spec, &out)
        }
        Command::Run {
            model,
            motion,
            markers,
            ik_setup,
            axes,
            external_loads,
            actuators,
            out,
            drivers,
            recruit,
        } => {
            let mut spec = run_spec(
                &model,
                motion,
                external_loads,
                actuators,
                &drivers,
                &recruit,
            )?;
            let mut markers_ik = None;
            if let Some(m) = &markers {
                let (motion, ik) =
                    ik::markers_motion(&model, m, ik_setup.as_deref(), axes.as_deref(), &out)?;
                spec.motion = motion;
                markers_ik = Some(ik);
            }
            let code = run_and_report(&spec, &out)?;
            if let Some(ik) = markers_ik {
                ik.write()?;
            }
            Ok(code)
        }
        Command::Convert { model, out } => convert(&model, &out).map(|()| EXIT_OK),
        Command::Ik(args) => ik::run(&args).map(|()| EXIT_OK),
        Command::Scale(args) => scale::run(&args).map(|()| EXIT_OK),
        Command::C3d(args) => c3d_cmd::run(&args).map(|()| EXIT_OK),
        Command::Study {
            spec,
            builtin,
            jobs,
            out,
            data,
        } => study::run(
            spec.as_deref(),
            builtin.as_deref(),
            out.as_deref(),
            jobs,
            data.as_deref(),
        )
        .map(|()| EXIT_OK),
        Command::Batch {
            manifest,
            jobs,
            out,
        } => batch::run(&manifest, jobs, &out),
        Command::Opensim { setup, out } => opensim_setup(&setup, out.as_deref()),
        Command::InverseDynamics {
            model,
            motion,
            external_loads,
            out,
            drivers,
        } => {
            let mut spec = TrialSpec::new(ModelSource::parse(&model));
            spec.motion = motion.map_or(MotionSource::Default, MotionSource::File);
            spec.external_loads = external_loads;
            drivers.apply(&mut spec.settings);
            let (outcome, report) = myoforce_trial::inverse_dynamics_to_folder_with(
                &spec,
                &out,
                &mut warn,
                &mut progress::Progress::new(),
            )?;
            print_report(&outcome, &report, &out);
            check_solved(&outcome, &out)?;
            Ok(unsolved_code(&outcome))
        }
    }
}

/// `opensim`: the setup run, its files and notes printed; the exit code.
fn opensim_setup(setup: &Path, out: Option<&Path>) -> Result<i32> {
    // InverseKinematicsTool and ScaleTool setups: what `ik` and `scale` do with them
    match myoforce_osim::setup::tool_name(setup)?.as_str() {
        "InverseKinematicsTool" => return ik::run_setup(setup, out).map(|()| EXIT_OK),
        "ScaleTool" => return scale::run_setup(setup, out).map(|()| EXIT_OK),
        _ => {}
    }
    let started = std::time::Instant::now();
    let run = myoforce_trial::run_setup(setup, out)?;
    for n in &run.notes {
        if n.starts_with("warning:") || n.starts_with("note:") {
            eprintln!("{n}");
        } else {
            eprintln!("note: {n}");
        }
    }
    for w in &run.written {
        println!("wrote {}", w.display());
    }
    println!(
        "{}: done in {:.3} s",
        setup.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(EXIT_OK)
}

/// Runs one trial and prints its report (`demo`, `run`); the exit code.
fn run_and_report(spec: &TrialSpec, out: &Path) -> Result<i32> {
    let (outcome, report) = myoforce_trial::run_to_folder_with(
        spec,
        None,
        out,
        &mut warn,
        &mut progress::Progress::new(),
    )?;
    print_report(&outcome, &report, out);
    check_solved(&outcome, out)?;
    Ok(unsolved_code(&outcome))
}

fn print_report(outcome: &RunOutcome, report: &RunReport, out: &Path) {
    print!("{}", report.text(outcome.seconds, out));
    println!("results in {}", out.display());
}

/// Exit 3 when some frames were not solved.
fn unsolved_code(outcome: &RunOutcome) -> i32 {
    if outcome.n_solved < outcome.n_frames {
        EXIT_UNSOLVED
    } else {
        EXIT_OK
    }
}

/// An error when no frame was solved.
fn check_solved(outcome: &RunOutcome, out: &Path) -> Result<()> {
    if outcome.n_solved == 0 {
        bail!(
            "no frame could be solved; see {}/summary.json",
            out.display()
        );
    }
    Ok(())
}

/// `convert`: the model in the TOML format; its external loads' data in `<out>_loads.sto`.
fn convert(model: &str, out: &Path) -> Result<()> {
    let input = ModelInput::load(&ModelSource::parse(model), &mut warn)?;
    let b = &input.builder;
    if !b.couplers.is_empty() {
        let names: Vec<&str> = b.couplers.iter().map(|c| c.name.as_str()).collect();
        bail!(
            "{model}: the model format cannot hold coordinate couplers yet ({}); run this model from its .osim file",
            names.join(", ")
        );
    }
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    {
        return Err(Refused(format!(
            "--out {}: convert writes the TOML model format; give a .toml file (e.g. model.toml)",
            out.display()
        ))
        .into());
    }
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .context("--out needs a file name, e.g. model.toml")?;
    let data_name = format!("{stem}_loads.sto");
    let (text, files) = model_toml::write_model_with_loads(b, &data_name);
    let dir = out.parent().unwrap_or(Path::new(""));
    if !dir.as_os_str().is_empty() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    for (name, contents) in &files {
        let p = dir.join(name);
        myoforce_io::storage::write_atomic(&p, contents.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    myoforce_io::storage::write_atomic(out, text.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} bodies, {} joints, {} muscles, {} wrap objects, {} reserves, {} point/torque actuators, {} external loads written to {}",
        model,
        b.bodies.len(),
        b.joints.len(),
        b.muscles.len(),
        b.wrap_objects.len(),
        b.reserves.len(),
        b.body_actuators.len(),
        b.external_loads.len(),
        out.display()
    );
    for (name, _) in &files {
        println!("  external load data in {}", dir.join(name).display());
    }
    if let Err(e) = model_toml::build(b, &input.source) {
        eprintln!("warning: the model does not build yet (edit the file to repair it): {e}");
    }
    Ok(())
}
