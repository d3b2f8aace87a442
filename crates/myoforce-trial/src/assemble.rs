//! A trial's description into the engine's inputs, in the one order every caller shares:
//! load the model -> add the external loads -> add the actuators -> (a study's edit) ->
//! build -> read the motion -> hold the coordinates an OpenSim motion lacks -> choose the
//! filter -> resample OpenSim loads at the analysed frames. [`Trial::prepare`] then makes the
//! drivers and samples the loads, as the analyses do before their frame loop.

use crate::error::TrialError;
use crate::settings::{ShiftSpec, TrialSettings};
use crate::spec::{ModelSource, MotionSource, TrialSpec};
use myoforce::analysis::recruitment::Shift;
use myoforce::loads::{self, LoadSampler, LoadTable};
use myoforce::reactions::CuttingPlane;
use myoforce::signal::chunks::DriverChunks;
use myoforce::signal::drivers::{self, CoordinateSeries, Derivatives, DriverOptions, Drivers};
use myoforce::{Model, ModelBuilder};
use myoforce_io::storage::Storage;
use myoforce_io::{builtin, model_toml, motion};
use myoforce_osim::ball::BallSpeeds;
use myoforce_osim::{ConversionOptions, ConversionReport, OsimModel};
use std::path::{Path, PathBuf};

/// A change to the assembled inputs (model, external loads, actuators) before the model is
/// built: how a study varies a trial. Its error becomes the trial's.
pub type ModelEdit<'a> = &'a (dyn Fn(&mut ModelBuilder) -> Result<(), String> + Sync);

/// Where warnings go (a model's unconverted components, coordinates held at their default):
/// one line each, as the command line prints them on stderr.
pub type Warn<'a> = &'a mut dyn FnMut(&str);

/// The model being assembled, before it is built.
pub struct ModelInput {
    pub builder: ModelBuilder,
    /// the file (or `builtin:...`) named in the model's errors
    pub source: PathBuf,
    /// the OpenSim model it was converted from
    pub osim: Option<OsimModel>,
    /// the built-in subject, whose demo gait is the default motion
    pub builtin_subject: Option<String>,
    /// external loads that came from OpenSim ExternalLoads files (by name)
    pub opensim_loads: Vec<String>,
    pub model_report: Option<ConversionReport>,
    pub loads_report: Option<ConversionReport>,
    pub actuator_reports: Vec<ConversionReport>,
    /// the reserves on an OpenSim model's BallJoint and FreeJoint rotations, made torques
    /// about the parent joint frame's axes (`myoforce_osim::ball::reserves_about_parent_axes`)
    pub ball_reserves: Vec<String>,
}

fn is_ext(path: &Path, ext: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// A conversion report's unconverted components (and notes) as warning lines.
pub fn warn_conversion(report: &ConversionReport, warn: Warn) {
    if !report.unconverted.is_empty() {
        warn(&format!(
            "warning: {}: {} component(s) not converted:",
            report.source,
            report.unconverted.len()
        ));
        for u in &report.unconverted {
            warn(&format!("warning:   {u}"));
        }
    }
    for n in &report.notes {
        warn(&format!("note: {n}"));
    }
}

impl ModelInput {
    fn new(builder: ModelBuilder, source: PathBuf) -> Self {
        ModelInput {
            builder,
            source,
            osim: None,
            builtin_subject: None,
            opensim_loads: Vec::new(),
            model_report: None,
            loads_report: None,
            actuator_reports: Vec::new(),
            ball_reserves: Vec::new(),
        }
    }

    /// Reads a model: `.osim` through the OpenSim converter, anything else as the TOML model
    /// format, or a built-in one.
    pub fn load(model: &ModelSource, warn: Warn) -> Result<ModelInput, TrialError> {
        Ok(match model {
            ModelSource::Scaled(subject) => {
                let mut m = ModelInput::new(
                    builtin::scaled_lower_limb(subject)?,
                    PathBuf::from(model.label()),
                );
                m.builtin_subject = Some(subject.clone());
                m
            }
            ModelSource::Builtin(subject) => {
                let mut m =
                    ModelInput::new(builtin::lower_limb(subject)?, PathBuf::from(model.label()));
                m.builtin_subject = Some(subject.clone());
                m
            }
            ModelSource::File(path) if is_ext(path, "osim") => {
                let (builder, report, osim) =
                    myoforce_osim::load_model(path, &ConversionOptions::default())?;
                warn_conversion(&report, warn);
                let mut m = ModelInput::new(builder, path.clone());
                m.osim = Some(osim);
                m.model_report = Some(report);
                m
            }
            ModelSource::File(path) => ModelInput::new(model_toml::read_model(path)?, path.clone()),
            ModelSource::Builder {
                builder,
                label,
                osim,
            } => {
                let mut m = ModelInput::new((**builder).clone(), PathBuf::from(label));
                m.osim = osim.as_deref().cloned();
                m
            }
        })
    }

    /// Adds external loads: an OpenSim ExternalLoads `.xml` (its data file relative to it), or
    /// a TOML file of `[[external_load]]` tables.
    pub fn add_external_loads(&mut self, path: &Path, warn: Warn) -> Result<(), TrialError> {
        if is_ext(path, "xml") {
            let bodies: Vec<String> = self.builder.bodies.iter().map(|b| b.name.clone()).collect();
            let (specs, report) = myoforce_osim::load_external_loads(path, None, &bodies)?;
            warn_conversion(&report, warn);
            for l in specs {
                self.opensim_loads.push(l.name.clone());
                self.builder.external_load(l);
            }
            self.loads_report = Some(report);
        } else {
            for l in model_toml::read_external_loads(path)? {
                self.builder.external_load(l);
            }
        }
        Ok(())
    }

    /// Adds actuators: an OpenSim actuator file (`.xml`, a ForceSet of CoordinateActuators,
    /// PointActuators and TorqueActuators; other forces are reported as not converted), or a
    /// TOML file of `[[reserve]]` tables.
    pub fn add_actuators(&mut self, path: &Path, warn: Warn) -> Result<(), TrialError> {
        if is_ext(path, "xml") {
            let (file, report) = myoforce_osim::read_actuators(path)?;
            warn_conversion(&report, warn);
            file.add_to(&mut self.builder);
            self.actuator_reports.push(report);
        } else {
            for r in model_toml::read_actuators(path)? {
                self.builder.reserve(r);
            }
        }
        Ok(())
    }

    /// The model, its loads and its actuators, with `edit` applied.
    pub fn assemble(
        spec: &TrialSpec,
        edit: Option<ModelEdit>,
        warn: Warn,
    ) -> Result<ModelInput, TrialError> {
        let mut input = ModelInput::load(&spec.model, warn)?;
        if spec.settings.replace_force_set {
            let b = &mut input.builder;
            b.muscles.clear();
            b.path_wraps.clear();
            b.reserves.clear();
            b.body_actuators.clear();
        }
        if let Some(path) = &spec.external_loads {
            input.add_external_loads(path, warn)?;
        }
        for path in &spec.actuators {
            input.add_actuators(path, warn)?;
        }
        if let Some(osim) = &input.osim {
            input.ball_reserves =
                myoforce_osim::ball::reserves_about_parent_axes(osim, &mut input.builder);
        }
        if let Some(edit) = edit {
            edit(&mut input.builder).map_err(TrialError::Edit)?;
        }
        Ok(input)
    }

    pub fn build(&self) -> Result<Model, TrialError> {
        Ok(model_toml::build(&self.builder, &self.source)?)
    }
}

/// A trial ready for an analysis: the built model (OpenSim loads resampled at the analysed
/// frames), its coordinates and options, and what the assembly reported.
pub struct Trial {
    pub model: Model,
    pub series: CoordinateSeries,
    pub driver_options: DriverOptions,
    /// the motion as named in messages (its file, or `builtin:demo_gait_HSR.mot`)
    pub motion_name: String,
    pub settings: TrialSettings,
    /// the coordinates the motion lacks, held at their default value (rad, m)
    pub held_coordinates: Vec<(String, f64)>,
    /// the OpenSim model as read
    pub osim: Option<OsimModel>,
    /// what the conversion of the model, its loads and each actuator file left out or noted
    pub model_report: Option<ConversionReport>,
    pub loads_report: Option<ConversionReport>,
    pub actuator_reports: Vec<ConversionReport>,
    /// see [`ModelInput::ball_reserves`]
    pub ball_reserves: Vec<String>,
    /// the OpenSim model's BallJoints and FreeJoints whose speeds are angle rates
    /// (`--ball-speeds euler-rates`)
    pub euler_rate_joints: Vec<String>,
}

/// The drivers and loads at the analysed frames.
pub struct Prepared {
    pub drivers: Drivers,
    pub loads: LoadTable,
}

impl Trial {
    /// Assembles a trial (the settings are validated first).
    pub fn assemble(
        spec: &TrialSpec,
        edit: Option<ModelEdit>,
        warn: Warn,
    ) -> Result<Trial, TrialError> {
        spec.settings.validate()?;
        let mut input = ModelInput::assemble(spec, edit, warn)?;
        let skeleton = input.build()?;
        if input.opensim_loads.is_empty() {
            // the model has the load data now; only OpenSim's loads are rebuilt below
            input.builder.external_loads.clear();
        }
        let (table, motion_name, degrees) = read_motion(spec, &input, warn)?;
        let mut series = motion::coordinate_series(&skeleton, &table, degrees)?;
        drop(table);
        let mut held_coordinates = Vec::new();
        if let Some(osim) = &input.osim {
            held_coordinates =
                myoforce_osim::trial::hold_missing_coordinates(osim, &skeleton, &mut series);
            for (name, value) in &held_coordinates {
                warn(&format!(
                    "warning: the motion has no column '{name}': held at its default value {value} (as OpenSim does)"
                ));
            }
        }
        let mut euler_rate_joints = Vec::new();
        if let (Some(osim), BallSpeeds::EulerRates) = (&input.osim, spec.settings.ball_speeds) {
            euler_rate_joints = myoforce_osim::ball::ball_rotations(osim)
                .into_iter()
                .map(|(j, _)| j)
                .collect();
            if !euler_rate_joints.is_empty() {
                warn(&myoforce_osim::ball::euler_rates_warning(
                    &euler_rate_joints,
                ));
            }
        }
        let driver_options = spec.settings.driver_options(input.osim.is_some());
        let model = with_opensim_loads_at_frames(&input, skeleton, &series, &driver_options)?;
        Ok(Trial {
            model,
            series,
            driver_options,
            motion_name,
            settings: spec.settings.clone(),
            held_coordinates,
            osim: input.osim,
            model_report: input.model_report,
            loads_report: input.loads_report,
            actuator_reports: input.actuator_reports,
            ball_reserves: input.ball_reserves,
            euler_rate_joints,
        })
    }

    /// The drivers and the loads at the analysed frames, as recruitment uses them; an error
    /// names the motion.
    pub fn prepare(&self) -> Result<Prepared, TrialError> {
        self.prepare_with(&self.driver_options)
    }

    /// [`Trial::prepare`] for inverse dynamics: unless the derivatives are set, q' and q'' of
    /// the one spline (OpenSim's InverseDynamicsTool; its Static Optimization differs).
    pub fn prepare_inverse_dynamics(&self) -> Result<Prepared, TrialError> {
        self.prepare_with(&self.inverse_dynamics_options())
    }

    /// The driver options of inverse dynamics (see [`Trial::prepare_inverse_dynamics`]).
    pub fn inverse_dynamics_options(&self) -> DriverOptions {
        let mut opts = self.driver_options.clone();
        if self.settings.derivatives.is_none() {
            opts.derivatives = Derivatives::Spline;
        }
        opts
    }

    /// The drivers for `opts` chunk by chunk ([`Trial::chunk`]); an error names the motion.
    pub fn driver_chunks(&self, opts: &DriverOptions) -> Result<DriverChunks<'_>, TrialError> {
        DriverChunks::new(&self.model, &self.series, opts).map_err(|e| self.motion_error(e))
    }

    fn motion_error(&self, error: drivers::DriverError) -> TrialError {
        TrialError::Motion {
            motion: self.motion_name.clone(),
            error,
        }
    }

    /// The drivers (a BallJoint's speeds as the settings say) and the loads of `frames` into
    /// `drivers` and `loads`, as [`Trial::prepare_with`] makes them for the whole trial.
    pub fn chunk(
        &self,
        chunks: &DriverChunks,
        frames: std::ops::Range<usize>,
        sampler: &mut LoadSampler,
        drivers: &mut Drivers,
        loads: &mut LoadTable,
    ) -> Result<(), TrialError> {
        chunks
            .chunk(frames, drivers)
            .map_err(|e| self.motion_error(e))?;
        if !self.euler_rate_joints.is_empty() {
            myoforce_osim::ball::euler_rate_speeds(&self.model, &self.euler_rate_joints, drivers);
        }
        sampler.sample(&self.model, &drivers.times, loads)?;
        Ok(())
    }

    /// The drivers (a BallJoint's speeds as the settings say) and loads for `opts`.
    pub fn prepare_with(&self, opts: &DriverOptions) -> Result<Prepared, TrialError> {
        let mut drivers =
            drivers::prepare(&self.model, &self.series, opts).map_err(|e| self.motion_error(e))?;
        if !self.euler_rate_joints.is_empty() {
            myoforce_osim::ball::euler_rate_speeds(
                &self.model,
                &self.euler_rate_joints,
                &mut drivers,
            );
        }
        let loads = loads::sample(&self.model, &drivers.times)?;
        Ok(Prepared { drivers, loads })
    }

    /// Per actuator: whether OpenSim applies it as a mobility force of a joint (a
    /// CoordinateActuator, or a reserve on a BallJoint rotation), whose load OpenSim's
    /// JointReaction counts in that joint's reaction.
    pub fn mobility_actuators(&self) -> Vec<bool> {
        let m = &self.model;
        (0..m.n_actuators())
            .map(|a| match a.checked_sub(m.muscles.len()) {
                None => false,
                Some(r) => {
                    matches!(
                        m.reserves[r].kind,
                        myoforce::model::muscle::ReserveKind::Coordinate(_)
                    ) || self.ball_reserves.contains(&m.reserves[r].name)
                }
            })
            .collect()
    }

    /// The shift parameter for this model (a `--shift` file read now).
    pub fn shift(&self) -> Result<Shift, TrialError> {
        resolve_shift(&self.settings.shift, &self.model)
    }

    /// The cutting planes, their bodies found in the model.
    pub fn cuts(&self) -> Result<Vec<(String, CuttingPlane)>, TrialError> {
        self.settings
            .cuts
            .iter()
            .map(|c| {
                let body = self.model.body_index(&c.body).ok_or_else(|| {
                    TrialError::option(format!(
                        "--cut {}: '{}' is not a body of the model",
                        c.spec, c.body
                    ))
                })?;
                Ok((
                    c.name.clone(),
                    CuttingPlane {
                        body,
                        point_in_body: c.point_in_body,
                        normal_in_body: c.normal_in_body,
                    },
                ))
            })
            .collect()
    }
}

/// The motion's table, its name in messages, and whether it is in degrees.
/// What the file's header says that its data contradict goes to `warn`.
fn read_motion(
    spec: &TrialSpec,
    input: &ModelInput,
    warn: Warn,
) -> Result<(Storage, String, bool), TrialError> {
    Ok(match &spec.motion {
        MotionSource::File(p) => {
            let table = Storage::read(p)?;
            for w in &table.warnings {
                warn(&format!("warning: {w}"));
            }
            let d = motion::in_degrees(&table, p);
            (table, p.display().to_string(), d)
        }
        MotionSource::Table {
            name,
            table,
            in_degrees,
        } => (table.clone(), name.clone(), *in_degrees),
        MotionSource::Default => match &input.builtin_subject {
            Some(subject) => {
                let table = builtin::demo_motion(subject)?;
                let d = table.in_degrees.unwrap_or(true);
                (
                    table,
                    format!("builtin:demo_gait_{}.mot", subject.to_ascii_uppercase()),
                    d,
                )
            }
            None => return Err(TrialError::NoMotion),
        },
    })
}

/// The model with its OpenSim loads resampled at the analysed frames the way OpenSim
/// interpolates them (natural cubic splines), so that the engine's linear interpolation
/// reproduces OpenSim's loads; the model itself when it has none.
fn with_opensim_loads_at_frames(
    input: &ModelInput,
    model: Model,
    series: &CoordinateSeries,
    opts: &DriverOptions,
) -> Result<Model, TrialError> {
    if input.opensim_loads.is_empty() {
        return Ok(model);
    }
    let times = match drivers::frame_times(series, opts) {
        Ok(t) => t,
        Err(_) => return Ok(model), // the analysis reports the motion's error itself
    };
    let mut b = input.builder.clone();
    myoforce_osim::trial::resample_loads_at_frames(&mut b, &input.opensim_loads, &times)
        .map_err(TrialError::Resample)?;
    Ok(model_toml::build(&b, &input.source)?)
}

/// The shift for a model: a number for all muscles, a `.toml` table `muscle = x_s` (key
/// `default` for the rest), or a time series (a Storage file's `shift` column).
fn resolve_shift(spec: &ShiftSpec, model: &Model) -> Result<Shift, TrialError> {
    let nm = model.muscles.len();
    let path = match spec {
        ShiftSpec::None => return Ok(Shift::none(nm)),
        ShiftSpec::Uniform(x) => return Ok(Shift::uniform(nm, *x)),
        ShiftSpec::File(p) => p,
    };
    let s = path.display().to_string();
    if is_ext(path, "toml") {
        let text = std::fs::read_to_string(path)
            .map_err(|e| TrialError::Shift(format!("reading {s}: {e}")))?;
        let table: std::collections::BTreeMap<String, f64> =
            toml::from_str(&text).map_err(|e| {
                TrialError::Shift(format!("{s}: expected lines `muscle_name = x_s`: {e}"))
            })?;
        let default = table.get("default").copied().unwrap_or(0.0);
        for (k, x) in &table {
            if k != "default" && !model.muscles.iter().any(|m| &m.name == k) {
                return Err(TrialError::Shift(format!(
                    "{s}: '{k}' is not a muscle of the model"
                )));
            }
            crate::settings::check_shift(*x)
                .map_err(|e| TrialError::Shift(format!("{s}: {k} = {x}: {e}")))?;
        }
        return Ok(Shift::PerMuscle(
            model
                .muscles
                .iter()
                .map(|m| table.get(&m.name).copied().unwrap_or(default))
                .collect(),
        ));
    }
    let table = Storage::read(path)?;
    let values = table.column("shift").ok_or_else(|| {
        TrialError::Shift(format!(
            "{s}: a shift time series needs a column named 'shift'"
        ))
    })?;
    for (t, x) in table.times.iter().zip(values) {
        crate::settings::check_shift(*x)
            .map_err(|e| TrialError::Shift(format!("{s}: shift at t = {t} s: {e}")))?;
    }
    Ok(Shift::Series {
        times: table.times.clone(),
        values: values.to_vec(),
    })
}

/// The summed magnitude of the named external loads (all when `names` is empty) at `times`
/// (N), from the trial's assembled model after `edit` (OpenSim loads as given, not
/// resampled): where a trial's foot is on the ground.
pub fn load_magnitude(
    spec: &TrialSpec,
    edit: Option<ModelEdit>,
    names: &[String],
    times: &[f64],
    warn: Warn,
) -> Result<Vec<f64>, TrialError> {
    let loads_only = TrialSpec {
        actuators: Vec::new(),
        ..spec.clone()
    };
    let input = ModelInput::assemble(&loads_only, edit, warn)?;
    let m = input.build()?;
    let table = loads::sample(&m, times)?;
    Ok((0..times.len())
        .map(|f| {
            table
                .frame(f)
                .iter()
                .zip(&m.external_loads)
                .filter(|(_, l)| names.is_empty() || names.contains(&l.name))
                .map(|(s, _)| s.force.norm())
                .sum()
        })
        .collect())
}
