//! The native module of the `myoforce` Python package: a thin layer over `myoforce-trial`.
//! Models, motions and trials are assembled and run by the library with the GIL released;
//! results come back as little-endian f64 buffers (turned into named numpy arrays by the
//! Python side) and per-frame diagnostics as JSON (the lines of `summary.json`). Errors are
//! `myoforce.MyoforceError` with the command line's messages.

use myoforce_io::results::{self, FrameSummary, RecruitFrameSummary};
use myoforce_io::storage::Storage;
use myoforce_osim::ConversionReport;
use myoforce_trial::batch::{batch_summary, run_batch_trial, write_batch_summary, TrialRecord};
use myoforce_trial::manifest::{parse_manifest, read_manifest, BatchTrial};
use myoforce_trial::{
    run, Collected, ModelInput, ModelSource, MotionSource, ResultWriter, Tee, Trial, TrialError,
    TrialSpec,
};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

create_exception!(
    _myoforce,
    MyoforceError,
    PyException,
    "A trial that cannot run: a file, option, body or frame named, and what to fix."
);

fn error(e: TrialError) -> PyErr {
    MyoforceError::new_err(e.to_string())
}

fn report_dict<'py>(py: Python<'py>, r: &ConversionReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("source", &r.source)?;
    let unconverted = PyList::empty(py);
    for u in &r.unconverted {
        unconverted.append((u.component.as_str(), u.reason.as_str()))?;
    }
    d.set_item("unconverted", unconverted)?;
    d.set_item("notes", &r.notes)?;
    Ok(d)
}

/// A model: `.osim` (converted, with a report), `.toml`, or `builtin:SUBJECT` /
/// `scaled:SUBJECT`. Read once; trials of it do not read it again.
#[pyclass(module = "myoforce._myoforce", frozen)]
struct Model {
    source: ModelSource,
    label: String,
    reports: Vec<ConversionReport>,
    warnings: Vec<String>,
    bodies: Vec<String>,
    coordinates: Vec<String>,
    muscles: Vec<String>,
}

#[pymethods]
impl Model {
    #[new]
    fn new(py: Python<'_>, model: &str) -> PyResult<Self> {
        let parsed = ModelSource::parse(model);
        py.detach(|| {
            let mut warnings = Vec::new();
            let input = ModelInput::load(&parsed, &mut |w| warnings.push(w.to_string()))?;
            let names = |v: Vec<&String>| v.into_iter().cloned().collect::<Vec<String>>();
            let bodies = names(input.builder.bodies.iter().map(|b| &b.name).collect());
            let coordinates = input
                .builder
                .joints
                .iter()
                .flat_map(|j| j.coordinates.iter().map(|c| c.name.clone()))
                .collect();
            let muscles = names(input.builder.muscles.iter().map(|m| &m.name).collect());
            let reports = input.model_report.iter().cloned().collect();
            let source = match parsed {
                ModelSource::File(path) => ModelSource::Builder {
                    label: path.display().to_string(),
                    builder: Box::new(input.builder),
                    osim: input.osim.map(Box::new),
                },
                other => other,
            };
            Ok(Model {
                label: model.to_string(),
                source,
                reports,
                warnings,
                bodies,
                coordinates,
                muscles,
            })
        })
        .map_err(error)
    }

    /// The model as given (`--model`).
    #[getter]
    fn label(&self) -> &str {
        &self.label
    }
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.bodies.clone()
    }
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.coordinates.clone()
    }
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.muscles.clone()
    }
    /// What the conversion of an OpenSim model left out or noted (None for other models).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.reports.first().map(|r| report_dict(py, r)).transpose()
    }
    /// The warning lines of reading the model (as the command line prints them).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
    fn __repr__(&self) -> String {
        format!(
            "Model({:?}: {} bodies, {} coordinates, {} muscles)",
            self.label,
            self.bodies.len(),
            self.coordinates.len(),
            self.muscles.len()
        )
    }
}

/// A motion: a `.mot`/`.sto` file, or columns in memory.
#[pyclass(module = "myoforce._myoforce", frozen)]
struct Motion {
    source: MotionSource,
}

#[pymethods]
impl Motion {
    /// A motion file (read when a trial runs, as `--motion`).
    #[staticmethod]
    fn file(path: PathBuf) -> Self {
        Motion {
            source: MotionSource::File(path),
        }
    }

    /// Columns in memory: `values` row-major little-endian f64 (`len(times)` rows by
    /// `len(labels)` columns), rotational coordinates in degrees when `in_degrees`.
    #[staticmethod]
    fn columns(
        name: String,
        times: &Bound<'_, PyBytes>,
        labels: Vec<String>,
        values: &Bound<'_, PyBytes>,
        in_degrees: bool,
    ) -> PyResult<Self> {
        let times = f64s(times.as_bytes())?;
        let values = f64s(values.as_bytes())?;
        let (nr, nc) = (times.len(), labels.len());
        if values.len() != nr * nc {
            return Err(MyoforceError::new_err(format!(
                "motion {name}: {} values for {nr} times and {nc} columns",
                values.len()
            )));
        }
        let columns = (0..nc)
            .map(|c| (0..nr).map(|r| values[r * nc + c]).collect())
            .collect();
        Ok(Motion {
            source: MotionSource::Table {
                table: Storage {
                    name: name.clone(),
                    in_degrees: Some(in_degrees),
                    // a table of a version 1 file: its angle unit is `in_degrees` as given
                    file_version: 1,
                    labels,
                    times,
                    columns,
                    // errors name the motion by its name
                    source: std::path::PathBuf::from(&name),
                    labels_line: 1,
                    warnings: Vec::new(),
                },
                name,
                in_degrees,
            },
        })
    }
}

fn f64s(b: &[u8]) -> PyResult<Vec<f64>> {
    if !b.len().is_multiple_of(8) {
        return Err(MyoforceError::new_err(
            "a buffer of f64 values has a length not a multiple of 8",
        ));
    }
    Ok(b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect())
}

fn bytes<'py>(py: Python<'py>, v: impl IntoIterator<Item = f64>) -> Bound<'py, PyBytes> {
    let b: Vec<u8> = v.into_iter().flat_map(f64::to_le_bytes).collect();
    PyBytes::new(py, &b)
}

/// A trial: a model, a motion, loads, actuators and `run`'s options.
#[pyclass(module = "myoforce._myoforce", frozen)]
struct TrialSpecPy {
    spec: TrialSpec,
    /// the conversion report of the model, read before the trial
    model_reports: Vec<ConversionReport>,
}

#[pymethods]
impl TrialSpecPy {
    /// `options`: (name, value) pairs as a batch manifest writes them (`criterion`,
    /// `design`, `from`, `cut`, ...), each value as text.
    #[new]
    #[pyo3(signature = (model, motion=None, external_loads=None, actuators=Vec::new(), options=Vec::new()))]
    fn new(
        model: &Model,
        motion: Option<&Motion>,
        external_loads: Option<PathBuf>,
        actuators: Vec<PathBuf>,
        options: Vec<(String, String)>,
    ) -> PyResult<Self> {
        let mut spec = TrialSpec::new(model.source.clone());
        if let Some(m) = motion {
            spec.motion = m.source.clone();
        }
        spec.external_loads = external_loads;
        spec.actuators = actuators;
        for (k, v) in &options {
            spec.settings.set(k, v).map_err(error)?;
        }
        spec.settings.validate().map_err(error)?;
        Ok(TrialSpecPy {
            spec,
            model_reports: model.reports.clone(),
        })
    }

    /// Muscle recruitment (`myoforce run`); the result files into `out` when given.
    #[pyo3(signature = (out=None))]
    fn recruitment<'py>(
        &self,
        py: Python<'py>,
        out: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        analyse(py, self, out, true)
    }

    /// Inverse dynamics (`myoforce inverse-dynamics`); the result files into `out` when given.
    #[pyo3(signature = (out=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        out: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        analyse(py, self, out, false)
    }
}

/// What an analysis gives, before it becomes Python objects.
struct Analysed {
    trial: Trial,
    collected: Collected,
    outcome: myoforce_trial::RunOutcome,
    cut_names: Vec<String>,
    warnings: Vec<String>,
    /// the library's time: assembly, analysis, files (s)
    library_seconds: f64,
}

fn analyse<'py>(
    py: Python<'py>,
    trial: &TrialSpecPy,
    out: Option<PathBuf>,
    recruitment: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = &trial.spec;
    let a = py
        .detach(|| -> Result<Analysed, TrialError> {
            let start = Instant::now();
            let mut warnings = Vec::new();
            let trial = Trial::assemble(spec, None, &mut |w| warnings.push(w.to_string()))?;
            let mut collected = Collected::default();
            let mut writer = out.as_ref().map(ResultWriter::new);
            let outcome = {
                let mut sink = Tee(&mut collected, OptionalSink(writer.as_mut()));
                if recruitment {
                    run::recruitment(&trial, &mut sink)?
                } else {
                    run::inverse_dynamics(&trial, &mut sink)?
                }
            };
            let cut_names = trial.settings.cuts.iter().map(|c| c.name.clone()).collect();
            Ok(Analysed {
                trial,
                collected,
                outcome,
                cut_names,
                warnings,
                library_seconds: start.elapsed().as_secs_f64(),
            })
        })
        .map_err(error)?;
    to_python(py, &a, &trial.model_reports, recruitment)
}

/// A sink or none.
struct OptionalSink<'a>(Option<&'a mut ResultWriter>);

impl myoforce_trial::FrameSink for OptionalSink<'_> {
    fn begin(&mut self, t: &myoforce_trial::TrialInfo) -> Result<(), TrialError> {
        self.0.as_mut().map_or(Ok(()), |s| s.begin(t))
    }
    fn frame(
        &mut self,
        t: &myoforce_trial::TrialInfo,
        f: &myoforce_trial::FrameData,
    ) -> Result<(), TrialError> {
        self.0.as_mut().map_or(Ok(()), |s| s.frame(t, f))
    }
    fn finish(&mut self, t: &myoforce_trial::TrialInfo) -> Result<(), TrialError> {
        self.0.as_mut().map_or(Ok(()), |s| s.finish(t))
    }
}

fn to_python<'py>(
    py: Python<'py>,
    a: &Analysed,
    model_reports: &[ConversionReport],
    recruitment: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &a.trial.model;
    let c = &a.collected;
    let d = PyDict::new(py);
    let nj = m.joints.len();
    let mut reactions = Vec::with_capacity(c.times.len() * nj * 27);
    for (f, solved) in c.solved.iter().enumerate() {
        results::push_joint_reaction_row(
            &mut reactions,
            &c.joint_loads[f * nj..(f + 1) * nj],
            *solved,
            1.0,
        );
    }
    d.set_item("model", &m.name)?;
    d.set_item(
        "analysis",
        if recruitment {
            "muscle-recruitment"
        } else {
            "inverse-dynamics"
        },
    )?;
    d.set_item("motion", &a.trial.motion_name)?;
    d.set_item("body_weight", m.body_weight())?;
    d.set_item("times", bytes(py, c.times.iter().copied()))?;
    d.set_item("joint_reaction_labels", results::joint_reaction_labels(m))?;
    d.set_item("joint_reactions", bytes(py, reactions))?;
    let coordinates: Vec<&str> = m.coordinates.iter().map(|x| x.name.as_str()).collect();
    d.set_item("coordinates", coordinates)?;
    d.set_item(
        "generalized_forces",
        bytes(py, c.generalized_forces.iter().copied()),
    )?;
    d.set_item("actuators", results::actuator_labels(m))?;
    d.set_item("forces", bytes(py, c.forces.iter().copied()))?;
    d.set_item("activations", bytes(py, c.activations.iter().copied()))?;
    d.set_item(
        "internal_load_labels",
        results::internal_load_labels(&a.cut_names),
    )?;
    d.set_item(
        "internal_loads",
        bytes(py, c.internal_loads.iter().flatten().copied()),
    )?;
    d.set_item("solved", c.solved.clone())?;
    let frames = if recruitment {
        let v: Vec<RecruitFrameSummary> = c
            .reports
            .iter()
            .map(|r| RecruitFrameSummary::new(m, r))
            .collect();
        serde_json::to_string(&v)
    } else {
        let v: Vec<FrameSummary> = c
            .times
            .iter()
            .zip(&c.statuses)
            .map(|(t, (s, r))| FrameSummary::new(*t, s, *r))
            .collect();
        serde_json::to_string(&v)
    }
    .map_err(|e| MyoforceError::new_err(e.to_string()))?;
    d.set_item("frames_json", frames)?;
    d.set_item("n_frames", a.outcome.n_frames)?;
    d.set_item("n_solved", a.outcome.n_solved)?;
    d.set_item("seconds", a.outcome.seconds)?;
    d.set_item("cpu_seconds", a.outcome.cpu_seconds)?;
    d.set_item("library_seconds", a.library_seconds)?;
    d.set_item("warnings", a.warnings.clone())?;
    d.set_item("held_coordinates", a.trial.held_coordinates.clone())?;
    let reports = PyList::empty(py);
    for r in model_reports
        .iter()
        .chain(&a.trial.model_report)
        .chain(&a.trial.loads_report)
        .chain(&a.trial.actuator_reports)
    {
        reports.append(report_dict(py, r)?)?;
    }
    d.set_item("reports", reports)?;
    Ok(d)
}

/// The trials of a batch manifest: their names and folders (checked as `myoforce batch`
/// checks them, before any runs).
#[pyfunction]
fn manifest_trials(
    py: Python<'_>,
    manifest: PathBuf,
    out: PathBuf,
) -> PyResult<Vec<(String, PathBuf)>> {
    let trials = py
        .detach(|| read_manifest(&manifest, &out))
        .map_err(error)?;
    myoforce_trial::batch::check_trials(&manifest, &out, &trials)
        .map_err(MyoforceError::new_err)?;
    Ok(trials.into_iter().map(|t| (t.name, t.out)).collect())
}

fn record_json(r: &TrialRecord) -> PyResult<String> {
    serde_json::to_string(r).map_err(|e| MyoforceError::new_err(e.to_string()))
}

/// The manifest this process parsed last: its path, the results folder, its text and its
/// trials. A Dask worker runs many trials of one manifest; each task reads the file and
/// parses it again only where its text (or the path or folder) is not the one parsed last.
type ParsedManifest = (PathBuf, PathBuf, String, Arc<Vec<BatchTrial>>);
static LAST_MANIFEST: Mutex<Option<ParsedManifest>> = Mutex::new(None);

/// [`read_manifest`], the parse reused while the manifest's text is the same.
fn cached_manifest(manifest: &Path, out: &Path) -> Result<Arc<Vec<BatchTrial>>, TrialError> {
    let text = std::fs::read_to_string(manifest)
        .map_err(|e| TrialError::Manifest(format!("reading {}: {e}", manifest.display())))?;
    let mut last = LAST_MANIFEST.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((p, o, t, trials)) = last.as_ref() {
        if p == manifest && o == out && *t == text {
            return Ok(trials.clone());
        }
    }
    let trials = Arc::new(parse_manifest(&text, manifest, out)?);
    *last = Some((
        manifest.to_path_buf(),
        out.to_path_buf(),
        text,
        trials.clone(),
    ));
    Ok(trials)
}

/// Runs the trial `name` of a manifest as `myoforce batch` does (its old files removed, its
/// files into OUT/NAME); its record as JSON (a failure is a record, not an exception).
#[pyfunction]
fn run_manifest_trial(
    py: Python<'_>,
    manifest: PathBuf,
    out: PathBuf,
    name: String,
) -> PyResult<String> {
    let record = py
        .detach(|| -> Result<TrialRecord, TrialError> {
            let trials = cached_manifest(&manifest, &out)?;
            let t = trials.iter().find(|t| t.name == name).ok_or_else(|| {
                TrialError::Manifest(format!("{}: no trial named '{name}'", manifest.display()))
            })?;
            Ok(run_batch_trial(t, &mut |w| eprintln!("{w}")))
        })
        .map_err(error)?;
    record_json(&record)
}

/// Writes `OUT/batch_summary.json` from the trials' records (JSON, in manifest order), as
/// `myoforce batch` writes it; its path.
#[pyfunction]
fn write_manifest_summary(
    manifest: PathBuf,
    out: PathBuf,
    records_json: Vec<String>,
    seconds: f64,
) -> PyResult<PathBuf> {
    let records = records_json
        .iter()
        .map(|j| {
            let v: serde_json::Value =
                serde_json::from_str(j).map_err(|e| MyoforceError::new_err(e.to_string()))?;
            Ok(TrialRecord {
                name: v["name"].as_str().unwrap_or_default().to_string(),
                status: if v["status"] == "ok" { "ok" } else { "failed" },
                frames: v["frames"].as_u64().map(|n| n as usize),
                frames_solved: v["frames_solved"].as_u64().unwrap_or(0) as usize,
                seconds: v["seconds"].as_f64().unwrap_or(0.0),
                error: v["error"].as_str().map(str::to_string),
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    std::fs::create_dir_all(&out)
        .map_err(|e| MyoforceError::new_err(format!("creating {}: {e}", out.display())))?;
    let summary = batch_summary(&manifest, records, seconds);
    write_batch_summary(&out, &summary).map_err(|e| {
        MyoforceError::new_err(format!(
            "writing {}: {e}",
            Path::new(&out).join("batch_summary.json").display()
        ))
    })
}

#[pymodule]
fn _myoforce(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MyoforceError", m.py().get_type::<MyoforceError>())?;
    m.add_class::<Model>()?;
    m.add_class::<Motion>()?;
    m.add_class::<TrialSpecPy>()?;
    m.add_function(wrap_pyfunction!(manifest_trials, m)?)?;
    m.add_function(wrap_pyfunction!(run_manifest_trial, m)?)?;
    m.add_function(wrap_pyfunction!(write_manifest_summary, m)?)?;
    Ok(())
}
