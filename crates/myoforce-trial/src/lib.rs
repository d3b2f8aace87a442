//! One trial of myoforce, from its description to its frames: the library behind `myoforce
//! run`, `inverse-dynamics`, `batch`, `study` and the Python package.
//!
//! 1. [`TrialSpec`]: where the model ([`ModelSource`]: an `.osim` or `.toml` file, a built-in
//!    subject, or a builder in memory), the motion ([`MotionSource`]: a file, a table in
//!    memory, or a built-in model's demo gait), the external loads and the actuators come
//!    from, and every option ([`TrialSettings`], with its defaults and its validation).
//! 2. [`Trial::assemble`]: the description into the engine's inputs, in the one order every
//!    caller shares (load the model -> loads -> actuators -> build -> motion -> hold the
//!    coordinates an OpenSim motion lacks -> filter -> resample OpenSim loads at the frames).
//! 3. [`run::inverse_dynamics`] or [`run::recruitment`]: the analysis, its frames handed one at a
//!    time to a [`FrameSink`]: the result files ([`ResultWriter`], streamed, each file whole or
//!    not at all), the printed report ([`RunReport`]), everything in memory ([`Collected`]),
//!    or any combination ([`Tee`]).
//!
//! Errors are [`TrialError`]s whose messages name the file, option, body or frame.
//!
//! ```no_run
//! use myoforce_trial::{run, ModelSource, ResultWriter, Trial, TrialSpec};
//! let spec = TrialSpec::new(ModelSource::parse("builtin:HSR"));
//! let trial = Trial::assemble(&spec, None, &mut |w| eprintln!("{w}")).unwrap();
//! let outcome = run::recruitment(&trial, &mut ResultWriter::new("out/run")).unwrap();
//! println!("{} of {} frames solved", outcome.n_solved, outcome.n_frames);
//! ```

pub mod assemble;
pub mod batch;
pub mod error;
pub mod ik;
pub mod manifest;
pub mod opensim;
pub mod report;
pub mod run;
pub mod settings;
pub mod setup_runner;
pub mod sink;
pub mod spec;
pub mod write;

pub use assemble::{load_magnitude, ModelEdit, ModelInput, Prepared, Trial, Warn};
pub use error::TrialError;
pub use report::RunReport;
pub use run::RunOutcome;
pub use settings::{CutSpec, ShiftSpec, TrialSettings};
pub use setup_runner::{run_setup, ToolRun};
pub use sink::{Analysis, Collected, Discard, FrameData, FrameOutcome, FrameSink, Tee, TrialInfo};
pub use spec::{ModelSource, MotionSource, TrialSpec};
pub use write::ResultWriter;

use std::path::Path;

/// What `myoforce run` does: the trial assembled (with `edit`), recruitment over it, its
/// result files written into `out`; the outcome and the report. A trial whose frames all
/// fail is an outcome, not an error.
pub fn run_to_folder(
    spec: &TrialSpec,
    edit: Option<ModelEdit>,
    out: &Path,
    warn: Warn,
) -> Result<(RunOutcome, RunReport), TrialError> {
    run_to_folder_with(spec, edit, out, warn, &mut Discard)
}

/// [`run_to_folder`], the frames also handed to `also` (after the files and the report
/// have them): a progress display.
pub fn run_to_folder_with(
    spec: &TrialSpec,
    edit: Option<ModelEdit>,
    out: &Path,
    warn: Warn,
    also: &mut dyn FrameSink,
) -> Result<(RunOutcome, RunReport), TrialError> {
    let writer = ResultWriter::new(out);
    writer.check()?;
    let trial = Trial::assemble(spec, edit, warn)?;
    let mut sink = Tee(Tee(writer, RunReport::default()), also);
    let outcome = run::recruitment(&trial, &mut sink)?;
    Ok((outcome, sink.0 .1))
}

/// What `myoforce inverse-dynamics` does: [`run_to_folder`] with inverse dynamics (the
/// actuators and recruitment options are not used).
pub fn inverse_dynamics_to_folder(
    spec: &TrialSpec,
    out: &Path,
    warn: Warn,
) -> Result<(RunOutcome, RunReport), TrialError> {
    inverse_dynamics_to_folder_with(spec, out, warn, &mut Discard)
}

/// [`inverse_dynamics_to_folder`], the frames also handed to `also`.
pub fn inverse_dynamics_to_folder_with(
    spec: &TrialSpec,
    out: &Path,
    warn: Warn,
    also: &mut dyn FrameSink,
) -> Result<(RunOutcome, RunReport), TrialError> {
    let writer = ResultWriter::new(out);
    writer.check()?;
    let trial = Trial::assemble(spec, None, warn)?;
    let mut sink = Tee(Tee(writer, RunReport::default()), also);
    let outcome = run::inverse_dynamics(&trial, &mut sink)?;
    Ok((outcome, sink.0 .1))
}
