//! The study file (README.md, Studies): models, trials and variations, expanded into runs.
//!
//! ```toml
//! title = "..."
//! joint = "hip"                       # the joint whose contact force is compared
//! models = ["HSR", "KWR"]             # built-in subjects, scaled:SUBJECT, or model files
//! [baseline]                          # run options of every run (as a batch [[trial]])
//! criterion = "polynomial:2"
//! [[trial]]
//! name = "WN"                         # and motion, external_loads, actuators, from, to, ...
//! grf = ["grf"]                       # the external loads that are ground reactions
//! measured = { file = "hip.sto", columns = ["fx", "fy", "fz"], unit = "BW" }
//! [[variation]]
//! kind = "shift"                      # criteria, shift, grf_scale, grf_component,
//! name = "xs"                         # muscle_point, pcsa, sigma_max
//! values = [0.0, 0.01, 0.02]
//! ```
//!
//! Paths are relative to the study file. Every run is one model x trial x variant (or the
//! baseline); variants change the immutable inputs only by editing a copy of the assembled
//! model before it is built ([`Edit::apply`]).

use super::knee::{KneeMeasured, KneeSpec};
use super::prepare::{self, ScaledModel, TrialMarkers};
use anyhow::{bail, Context, Result};
use myoforce::ModelBuilder;
use myoforce_trial::manifest::{trial_entry, BatchTrial};
use myoforce_trial::settings::{named, ShiftSpec, DESIGNS};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    title: Option<String>,
    #[serde(default = "default_joint")]
    joint: String,
    models: Vec<ModelEntry>,
    #[serde(default)]
    baseline: toml::Table,
    trial: Vec<toml::Table>,
    #[serde(default)]
    variation: Vec<VariationSpec>,
    /// folder of OrthoLoad peak hip contact forces (H*_LW.xml) to compare peaks with
    orthoload: Option<PathBuf>,
    /// the knee's contact geometry for total, medial and lateral forces (knee.rs)
    knee: Option<KneeSpec>,
}

/// A model: a name (built-in subject, scaled:SUBJECT, or a path) or `{ name, path }`, the
/// name labelling its folders.
#[derive(Deserialize)]
#[serde(untagged)]
enum ModelEntry {
    Plain(String),
    Named {
        name: String,
        path: String,
    },
    /// scaled to the subject from a static trial before the runs (prepare.rs)
    Scaled(ScaledModel),
}

fn default_joint() -> String {
    "hip".into()
}

/// A joint force measured over a trial: three columns of a Storage file, N or BW, lab frame.
#[derive(Deserialize, Clone, Debug, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    pub file: PathBuf,
    pub columns: [String; 3],
    #[serde(default = "default_unit")]
    pub unit: String,
}

fn default_unit() -> String {
    "BW".into()
}

/// Measured muscle activity (EMG, normalised 0..1) per muscle: `muscle = "column"`.
#[derive(Deserialize, Clone, Debug, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Emg {
    pub file: PathBuf,
    pub muscles: std::collections::BTreeMap<String, String>,
    /// a muscle is "on" above this fraction of its peak (emg.rs, timing agreement)
    #[serde(default = "super::emg::quarter")]
    pub on_fraction: f64,
}

/// One row of Tab 3.3: a criterion and its design variables.
#[derive(Deserialize, Clone, Debug, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CriterionRow {
    pub criterion: String,
    #[serde(default = "default_design")]
    pub design: String,
}

fn default_design() -> String {
    "activation".into()
}

/// The seven rows of Tab 3.3.
pub fn tab3_3_rows() -> Vec<CriterionRow> {
    [
        ("polynomial:1", "force"),
        ("polynomial:1", "activation"),
        ("polynomial:2", "activation"),
        ("polynomial:3", "activation"),
        ("soft-saturation:2", "activation"),
        ("soft-saturation:3", "activation"),
        ("minmax", "activation"),
    ]
    .iter()
    .map(|(c, d)| CriterionRow {
        criterion: c.to_string(),
        design: d.to_string(),
    })
    .collect()
}

#[derive(Deserialize, Clone, Debug)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum VariationSpec {
    /// criteria and design variables: the seven rows of Tab 3.3 (`tab3_3 = true`) and `rows`
    Criteria {
        name: String,
        #[serde(default)]
        tab3_3: bool,
        #[serde(default)]
        rows: Vec<CriterionRow>,
    },
    /// the shift parameter x_s (Figs 3.10-3.14)
    Shift { name: String, values: Vec<f64> },
    /// every ground reaction force (and free torque) times a factor (Fig 3.16)
    GrfScale { name: String, factors: Vec<f64> },
    /// one component (x, y or z, lab frame) of the ground reaction forces times a factor
    /// (Fig 3.17)
    GrfComponent {
        name: String,
        components: Vec<String>,
        factors: Vec<f64>,
    },
    /// a path point (1-based along the muscle's path) moved along axes of its body's frame
    /// (Figs 3.18-3.19)
    MusclePoint {
        name: String,
        muscle: String,
        point: usize,
        axes: Vec<String>,
        offsets_m: Vec<f64>,
    },
    /// PCSA of the named muscles (all when none are named) times a factor
    Pcsa {
        name: String,
        factors: Vec<f64>,
        #[serde(default)]
        muscles: Vec<String>,
    },
    /// sigma_max (Pa)
    SigmaMax { name: String, values_pa: Vec<f64> },
}

/// A change of a run's inputs against the baseline.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub enum Edit {
    None,
    GrfScale(f64),
    GrfComponent {
        axis: usize,
        factor: f64,
    },
    MusclePoint {
        muscle: String,
        point: usize,
        axis: usize,
        offset_m: f64,
    },
    Pcsa {
        factor: f64,
        muscles: Vec<String>,
    },
    SigmaMax(f64),
}

fn axis_index(s: &str) -> Result<usize> {
    match s {
        "x" | "X" => Ok(0),
        "y" | "Y" => Ok(1),
        "z" | "Z" => Ok(2),
        _ => bail!("axis '{s}': use x, y or z"),
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl Edit {
    /// Applies the change to the assembled model (`grf`: the names of its ground-reaction
    /// loads; empty: every external load).
    pub fn apply(&self, b: &mut ModelBuilder, grf: &[String]) -> Result<()> {
        let is_grf = |n: &str| grf.is_empty() || grf.iter().any(|g| g == n);
        if !grf.is_empty() {
            for g in grf {
                if !b.external_loads.iter().any(|l| &l.name == g) {
                    let names: Vec<&str> =
                        b.external_loads.iter().map(|l| l.name.as_str()).collect();
                    bail!(
                        "grf: '{g}' is not an external load of the trial (it has: {})",
                        names.join(", ")
                    );
                }
            }
        }
        match self {
            Edit::None => {}
            Edit::GrfScale(k) => {
                for l in b.external_loads.iter_mut().filter(|l| is_grf(&l.name)) {
                    for f in l.force.iter_mut().chain(l.torque.iter_mut()) {
                        for x in f.iter_mut() {
                            *x *= k;
                        }
                    }
                }
            }
            Edit::GrfComponent { axis, factor } => {
                for l in b.external_loads.iter_mut().filter(|l| is_grf(&l.name)) {
                    if l.force_expressed_in != "ground" {
                        bail!(
                            "external load '{}': its force is expressed in '{}'; a lab-frame component can be varied only for forces in ground",
                            l.name, l.force_expressed_in
                        );
                    }
                    for f in l.force.iter_mut() {
                        f[*axis] *= factor;
                    }
                }
            }
            Edit::MusclePoint {
                muscle,
                point,
                axis,
                offset_m,
            } => {
                let names: Vec<String> = b.muscles.iter().map(|m| m.name.clone()).collect();
                let m = b
                    .muscles
                    .iter_mut()
                    .find(|m| &m.name == muscle)
                    .with_context(|| unknown_muscle("muscle_point: muscle", muscle, &names))?;
                let n: usize = m.strands.first().map_or(0, |s| s.len());
                if *point == 0 || *point > n {
                    bail!("muscle_point: muscle '{muscle}' has {n} path points; point = {point} must be 1..{n}");
                }
                // the same point of every strand (strands share their path's points)
                for s in m.strands.iter_mut() {
                    if let Some(p) = s.get_mut(point - 1) {
                        p.location[*axis] += offset_m;
                    }
                }
            }
            Edit::Pcsa { factor, muscles } => {
                let names: Vec<String> = b.muscles.iter().map(|m| m.name.clone()).collect();
                for name in muscles {
                    if !names.contains(name) {
                        bail!("{}", unknown_muscle("pcsa: muscles", name, &names));
                    }
                }
                for m in b.muscles.iter_mut() {
                    if muscles.is_empty() || muscles.contains(&m.name) {
                        m.pcsa = m.pcsa.map(|a| a * factor);
                        m.max_force = m.max_force.map(|f| f * factor);
                    }
                }
            }
            Edit::SigmaMax(s) => {
                if !(s.is_finite() && *s > 0.0) {
                    bail!("sigma_max = {s} Pa must be positive");
                }
                b.sigma_max = Some(*s);
            }
        }
        Ok(())
    }
}

/// `key = 'name'` is not a muscle of the model, with the nearest muscle's name.
fn unknown_muscle(key: &str, name: &str, muscles: &[String]) -> String {
    let names: Vec<&str> = muscles.iter().map(String::as_str).collect();
    super::check::not_among(
        &format!("{key}: '{name}' is not a muscle of the model"),
        name,
        &names,
    )
}

/// One variant of a variation.
#[derive(Clone, Debug)]
pub struct Variant {
    /// folder name
    pub label: String,
    /// legend entry and box label
    pub legend: String,
    /// the varied number (x_s, factor, offset in m, Pa), where there is one
    pub value: Option<f64>,
    pub edit: Edit,
    pub criterion: Option<CriterionRow>,
    pub shift: Option<f64>,
}

/// A variation: its variants, each run on every model and trial.
#[derive(Clone, Debug)]
pub struct Variation {
    pub name: String,
    pub kind: &'static str,
    pub variants: Vec<Variant>,
}

/// A trial of the study, as the study file gives it.
#[derive(Clone, Debug)]
pub struct TrialInfo {
    pub name: String,
    pub grf: Vec<String>,
    /// the loads whose presence marks stance in figures (default: `grf`)
    pub stance_loads: Vec<String>,
    pub measured: Option<Measured>,
    pub emg: Option<Emg>,
    /// x axis of figures: percent of the analysed span ("cycle") or time (s)
    pub cycle_axis: bool,
    /// measured knee forces: total, medial, lateral (knee.rs)
    pub knee: Option<KneeMeasured>,
    /// markers (and plates) the motion and ground reactions are made from (prepare.rs)
    pub markers: Option<TrialMarkers>,
}

/// One run: a model, a trial and a variant (None: the baseline).
#[derive(Clone)]
pub struct Run {
    /// folder below OUT/runs, also the run's id
    pub id: String,
    pub model: usize,
    pub trial: usize,
    /// (variation, variant) indices
    pub variant: Option<(usize, usize)>,
    pub entry: BatchTrial,
    pub edit: Edit,
    /// what the run is, written into run.json; a finished run is redone when it changes
    pub fingerprint: String,
}

pub struct Study {
    pub title: String,
    pub joint: String,
    /// (label, model string)
    pub models: Vec<(String, String)>,
    pub trials: Vec<TrialInfo>,
    pub variations: Vec<Variation>,
    pub runs: Vec<Run>,
    pub baseline: CriterionRow,
    pub orthoload: Option<PathBuf>,
    pub knee: Option<KneeSpec>,
}

fn check_label(what: &str, s: &str) -> Result<()> {
    if s.is_empty()
        || !s
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.+=".contains(c))
        || s.starts_with('.')
    {
        bail!("{what} '{s}' cannot be a folder name: use letters, digits and - _ . + =");
    }
    Ok(())
}

fn label_number(x: f64) -> String {
    let s = format!("{x}");
    s.replace('-', "m")
}

/// "p = 2, activities", "soft sat. p = 3, activities", "min/max, activities" (Tab 3.3).
pub fn criterion_legend(r: &CriterionRow) -> String {
    let c = &r.criterion;
    let name = if let Some(p) = c.strip_prefix("polynomial:") {
        format!("p = {p}")
    } else if let Some(p) = c.strip_prefix("soft-saturation:") {
        format!("soft sat. p = {p}")
    } else if c == "linear" {
        "p = 1".into()
    } else if c == "quadratic" {
        "p = 2".into()
    } else if c.starts_with("minmax") {
        "min/max".into()
    } else {
        c.clone()
    };
    let design = match r.design.as_str() {
        "force" => "forces",
        "activation" => "activities",
        "stress" => "stresses",
        d => d,
    };
    format!("{name}, {design}")
}

fn legend_of(edit: &Edit, label: &str) -> String {
    match edit {
        Edit::GrfScale(k) => format!("GRF x {k}"),
        Edit::GrfComponent { axis, factor } => format!("GRF {} x {factor}", AXES[*axis]),
        Edit::MusclePoint { axis, offset_m, .. } => {
            format!("{} {:+} cm", AXES[*axis], offset_m * 100.0)
        }
        Edit::Pcsa { factor, .. } => format!("PCSA x {factor}"),
        Edit::SigmaMax(s) => format!("sigma_max {} MPa", s * 1e-6),
        Edit::None => label.to_string(),
    }
}

fn variants(v: &VariationSpec) -> Result<(String, &'static str, Vec<Variant>)> {
    let plain = |label: String, value: Option<f64>, edit: Edit| Variant {
        legend: legend_of(&edit, &label),
        label,
        value,
        edit,
        criterion: None,
        shift: None,
    };
    Ok(match v {
        VariationSpec::Criteria { name, tab3_3, rows } => {
            let mut all = if *tab3_3 { tab3_3_rows() } else { Vec::new() };
            all.extend(rows.iter().cloned());
            if all.is_empty() {
                bail!("variation '{name}': give tab3_3 = true or rows = [{{ criterion = ..., design = ... }}]");
            }
            let vs = all
                .into_iter()
                .map(|r| {
                    myoforce::recruit::Criterion::parse(&r.criterion)
                        .map_err(|e| anyhow::anyhow!("variation '{name}': {e}"))?;
                    Ok(Variant {
                        label: format!("{}_{}", r.criterion.replace(':', ""), r.design),
                        legend: criterion_legend(&r),
                        value: None,
                        edit: Edit::None,
                        criterion: Some(r),
                        shift: None,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            (name.clone(), "criteria", vs)
        }
        VariationSpec::Shift { name, values } => (
            name.clone(),
            "shift",
            values
                .iter()
                .map(|x| Variant {
                    label: format!("xs={}", label_number(*x)),
                    legend: format!("x_s = {x}"),
                    value: Some(*x),
                    edit: Edit::None,
                    criterion: None,
                    shift: Some(*x),
                })
                .collect(),
        ),
        VariationSpec::GrfScale { name, factors } => (
            name.clone(),
            "grf_scale",
            factors
                .iter()
                .map(|k| {
                    plain(
                        format!("grf_x{}", label_number(*k)),
                        Some(*k),
                        Edit::GrfScale(*k),
                    )
                })
                .collect(),
        ),
        VariationSpec::GrfComponent {
            name,
            components,
            factors,
        } => {
            let mut vs = Vec::new();
            for c in components {
                let axis = axis_index(c).with_context(|| format!("variation '{name}'"))?;
                for k in factors {
                    vs.push(plain(
                        format!("grf_{}_x{}", AXES[axis], label_number(*k)),
                        Some(*k),
                        Edit::GrfComponent { axis, factor: *k },
                    ));
                }
            }
            (name.clone(), "grf_component", vs)
        }
        VariationSpec::MusclePoint {
            name,
            muscle,
            point,
            axes,
            offsets_m,
        } => {
            let mut vs = Vec::new();
            for a in axes {
                let axis = axis_index(a).with_context(|| format!("variation '{name}'"))?;
                for d in offsets_m {
                    vs.push(plain(
                        format!("{}{}m", AXES[axis], label_number(*d)),
                        Some(*d),
                        Edit::MusclePoint {
                            muscle: muscle.clone(),
                            point: *point,
                            axis,
                            offset_m: *d,
                        },
                    ));
                }
            }
            (name.clone(), "muscle_point", vs)
        }
        VariationSpec::Pcsa {
            name,
            factors,
            muscles,
        } => (
            name.clone(),
            "pcsa",
            factors
                .iter()
                .map(|k| {
                    plain(
                        format!("pcsa_x{}", label_number(*k)),
                        Some(*k),
                        Edit::Pcsa {
                            factor: *k,
                            muscles: muscles.clone(),
                        },
                    )
                })
                .collect(),
        ),
        VariationSpec::SigmaMax { name, values_pa } => (
            name.clone(),
            "sigma_max",
            values_pa
                .iter()
                .map(|s| {
                    plain(
                        format!("sigma{}Pa", label_number(*s)),
                        Some(*s),
                        Edit::SigmaMax(*s),
                    )
                })
                .collect(),
        ),
    })
}

/// A problem of the study file (`path`) refused before anything runs (exit 2), at `place`
/// (`models`, `[[trial]] 'WN'`, `[[variation]] 'p'`, ...).
pub fn refuse(path: &Path, place: &str, problem: impl std::fmt::Display) -> anyhow::Error {
    // `#`: an anyhow error with its causes
    crate::Refused(format!("{}: {place}: {problem:#}", path.display())).into()
}

/// An input file named by the study at `place` (its key `key`), which must exist.
fn check_file(p: &Path, path: &Path, place: &str, key: &str) -> Result<()> {
    if p.is_file() {
        return Ok(());
    }
    Err(refuse(
        path,
        place,
        format!(
            "{key} = \"{}\": no such file ({}; paths are relative to the study file)",
            p.strip_prefix(path.parent().unwrap_or(Path::new("")))
                .unwrap_or(p)
                .display(),
            p.display()
        ),
    ))
}

/// A model of `models = [...]`: its label and model string (a built-in subject, scaled:, or a
/// file, which must exist).
fn model_entry(m: &str, dir: &Path, path: &Path) -> Result<(String, String)> {
    let subjects = myoforce_io::builtin::SUBJECTS;
    let up = m.to_ascii_uppercase();
    if subjects.contains(&up.as_str()) {
        return Ok((up.clone(), format!("builtin:{up}")));
    }
    for (prefix, label) in [("builtin:", ""), ("scaled:", "-scaled")] {
        if let Some(s) = m.strip_prefix(prefix) {
            let s = s.to_ascii_uppercase();
            if !subjects.contains(&s.as_str()) {
                return Err(refuse(
                    path,
                    "models",
                    format!(
                        "'{m}': no built-in subject '{s}'; the subjects are {}",
                        subjects.join(", ")
                    ),
                ));
            }
            return Ok((format!("{s}{label}"), m.to_string()));
        }
    }
    let p = dir.join(m);
    if !p.is_file() {
        let hint = if Path::new(m).extension().is_none() {
            format!(
                "neither a built-in subject ({}) nor a file",
                subjects.join(", ")
            )
        } else {
            "no such file".to_string()
        };
        return Err(refuse(
            path,
            "models",
            format!(
                "'{m}': {hint} ({}; paths are relative to the study file)",
                p.display()
            ),
        ));
    }
    let label = Path::new(m)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("model")
        .to_string();
    Ok((label, p.display().to_string()))
}

/// The study file read and checked, before anything is made or run.
struct Parsed {
    f: StudyFile,
    /// (label, model string; None for a model still to be scaled)
    models: Vec<(String, Option<String>)>,
    trials: Vec<TrialInfo>,
    /// each trial's table without the study's own keys, as a batch [[trial]]
    trial_tables: Vec<toml::Table>,
    /// each trial's raw EMG, to be processed into `emg`
    emg_raw: Vec<Option<super::emg::EmgRaw>>,
    variations: Vec<Variation>,
}

/// The lists and `[baseline]` of the study file checked.
fn check_lists(f: &StudyFile, path: &Path) -> Result<()> {
    if f.models.is_empty() {
        return Err(refuse(
            path,
            "models",
            "the list is empty: name at least one model",
        ));
    }
    if f.trial.is_empty() {
        return Err(refuse(path, "[[trial]]", "no [[trial]] tables"));
    }
    for k in ["name", "model"] {
        if f.baseline.contains_key(k) {
            return Err(refuse(path, "[baseline]", format!("cannot give `{k}`")));
        }
    }
    Ok(())
}

/// The models' labels and model strings, checked (labels as folder names, each once).
fn models_of(f: &StudyFile, path: &Path, dir: &Path) -> Result<Vec<(String, Option<String>)>> {
    let mut models: Vec<(String, Option<String>)> = Vec::new();
    for m in &f.models {
        let (label, model) = match m {
            ModelEntry::Plain(m) => {
                let (l, s) = model_entry(m, dir, path)?;
                (l, Some(s))
            }
            ModelEntry::Named { name, path: p } => {
                (name.clone(), Some(model_entry(p, dir, path)?.1))
            }
            ModelEntry::Scaled(s) => {
                check_file(&dir.join(&s.scale), path, "models", "scale")?;
                check_file(&dir.join(&s.static_c3d), path, "models", "static_c3d")?;
                (s.name.clone(), None)
            }
        };
        check_label("model", &label).map_err(|e| refuse(path, "models", e))?;
        if models.iter().any(|(o, _)| *o == label) {
            return Err(refuse(
                path,
                "models",
                format!("model '{label}' is listed twice"),
            ));
        }
        models.push((label, model));
    }
    Ok(models)
}

/// A value of a trial's table read as `T`; `form` says what it should look like.
fn take<T: serde::de::DeserializeOwned>(
    t: &mut toml::Table,
    key: &str,
    path: &Path,
    place: &str,
    form: &str,
) -> Result<Option<T>> {
    match t.remove(key) {
        None => Ok(None),
        Some(v) => v
            .try_into()
            .map(Some)
            .map_err(|e| refuse(path, place, format!("{key}: {form} ({e})"))),
    }
}

/// The files a trial names (with `[baseline]`'s) checked to exist.
fn check_trial_files(
    t: &toml::Table,
    baseline: &toml::Table,
    info: &TrialInfo,
    emg_raw: Option<&super::emg::EmgRaw>,
    path: &Path,
    dir: &Path,
    place: &str,
) -> Result<()> {
    let value = |k: &str| t.get(k).or_else(|| baseline.get(k));
    for key in ["motion", "external_loads", "actuators", "shift"] {
        let files: Vec<&str> = match value(key) {
            Some(toml::Value::String(s)) => vec![s.as_str()],
            Some(toml::Value::Array(a)) => a.iter().filter_map(|v| v.as_str()).collect(),
            _ => Vec::new(),
        };
        for f in files {
            // a shift given as text may be a number
            if key == "shift" && f.trim().parse::<f64>().is_ok() {
                continue;
            }
            check_file(&dir.join(f), path, place, key)?;
        }
    }
    let mut named: Vec<(&str, PathBuf)> = Vec::new();
    if let Some(m) = &info.measured {
        named.push(("measured.file", m.file.clone()));
    }
    if let Some(e) = &info.emg {
        named.push(("emg.file", e.file.clone()));
    }
    if let Some(e) = emg_raw {
        named.push(("emg_raw.file", e.file.clone()));
    }
    if let Some(k) = &info.knee {
        named.push(("knee_measured.file", k.file.clone()));
    }
    if let Some(mk) = &info.markers {
        for (k, f) in [
            ("markers.c3d", &mk.c3d),
            ("markers.trc", &mk.trc),
            ("markers.ik_weights", &mk.ik_weights),
        ] {
            if let Some(f) = f {
                named.push((k, dir.join(f)));
            }
        }
    }
    for (key, f) in named {
        check_file(&f, path, place, key)?;
    }
    Ok(())
}

/// Trial `i` of the study file: what the study reads of it, its table for the runs (as a
/// batch [[trial]]) and its raw EMG.
fn trial_of(
    t: &toml::Table,
    i: usize,
    f: &StudyFile,
    path: &Path,
    dir: &Path,
    earlier: &[TrialInfo],
) -> Result<(TrialInfo, toml::Table, Option<super::emg::EmgRaw>)> {
    let mut t = t.clone();
    let name = t
        .get("name")
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .ok_or_else(|| {
            refuse(
                path,
                &format!("[[trial]] number {}", i + 1),
                "has no name = \"...\"",
            )
        })?;
    let place = format!("[[trial]] '{name}'");
    check_label("trial", &name).map_err(|e| refuse(path, &place, e))?;
    if earlier.iter().any(|x| x.name == name) {
        return Err(refuse(path, &place, "two trials have this name"));
    }
    let p = place.as_str();
    let grf: Vec<String> =
        take(&mut t, "grf", path, p, "a list of load names")?.unwrap_or_default();
    let stance_loads: Vec<String> = take(&mut t, "stance_loads", path, p, "a list of load names")?
        .unwrap_or_else(|| grf.clone());
    let measured: Option<Measured> = take(
        &mut t,
        "measured",
        path,
        p,
        "{ file, columns = [x, y, z], unit = \"BW\" | \"N\" }",
    )?;
    let measured = match measured {
        Some(mut m) => {
            m.file = dir.join(&m.file);
            if m.unit != "BW" && m.unit != "N" {
                return Err(refuse(
                    path,
                    p,
                    format!("measured.unit = \"{}\": use \"BW\" or \"N\"", m.unit),
                ));
            }
            Some(m)
        }
        None => None,
    };
    let emg: Option<Emg> = take(
        &mut t,
        "emg",
        path,
        p,
        "{ file, muscles = { muscle = \"column\" } }",
    )?;
    let emg = emg.map(|mut e| {
        e.file = dir.join(&e.file);
        e
    });
    let emg_raw: Option<super::emg::EmgRaw> = take(&mut t, "emg_raw", path, p,
        "{ file, time_offset_s, band_hz = [lo, hi], envelope_hz, on_fraction, muscles = { muscle = \"column\" } }")?;
    let emg_raw = emg_raw.map(|mut r| {
        r.file = dir.join(&r.file);
        r
    });
    if emg.is_some() && emg_raw.is_some() {
        return Err(refuse(path, p, "give emg or emg_raw, not both"));
    }
    let cycle_axis = match t.remove("x_axis").as_ref().map(|v| v.as_str()) {
        None | Some(Some("cycle")) => true,
        Some(Some("time")) => false,
        Some(o) => {
            return Err(refuse(
                path,
                p,
                format!(
                    "x_axis = {}: use \"cycle\" or \"time\"",
                    o.unwrap_or("(not text)")
                ),
            ))
        }
    };
    let knee: Option<KneeMeasured> = take(&mut t, "knee_measured", path, p,
        "{ file, layout = \"grand_challenge\" | \"columns\", frame_offset, rate_hz, columns, unit }")?;
    let knee = knee.map(|mut k| {
        k.file = dir.join(&k.file);
        k
    });
    let markers: Option<TrialMarkers> = take(
        &mut t,
        "markers",
        path,
        p,
        "{ c3d = \"FILE.c3d\" | trc = \"FILE.trc\", axes, ik_weights }",
    )?;
    if markers.is_some() && t.contains_key("motion") {
        return Err(refuse(path, p, "give markers or motion, not both"));
    }
    let info = TrialInfo {
        name,
        grf,
        stance_loads,
        measured,
        emg,
        cycle_axis,
        knee,
        markers,
    };
    check_trial_files(&t, &f.baseline, &info, emg_raw.as_ref(), path, dir, p)?;
    Ok((info, t, emg_raw))
}

/// The variations, their variants expanded and checked (names as folder names, each once).
fn variations_of(f: &StudyFile, path: &Path) -> Result<Vec<Variation>> {
    let mut variations: Vec<Variation> = Vec::new();
    for v in &f.variation {
        let (name, kind, vs) = variants(v).map_err(|e| refuse(path, "[[variation]]", e))?;
        let place = format!("[[variation]] '{name}'");
        check_label("variation", &name).map_err(|e| refuse(path, &place, e))?;
        if vs.is_empty() {
            let lists = match v {
                VariationSpec::Criteria { .. } => "rows",
                VariationSpec::Shift { .. } => "values",
                VariationSpec::GrfScale { .. } | VariationSpec::Pcsa { .. } => "factors",
                VariationSpec::GrfComponent { .. } => "components or factors",
                VariationSpec::MusclePoint { .. } => "axes or offsets_m",
                VariationSpec::SigmaMax { .. } => "values_pa",
            };
            return Err(refuse(
                path,
                &place,
                format!("{lists} = []: the variation has no variants; give at least one value"),
            ));
        }
        if variations.iter().any(|x| x.name == name) || name == "baseline" {
            return Err(refuse(
                path,
                &place,
                "the name is used twice (or is 'baseline')",
            ));
        }
        for (i, x) in vs.iter().enumerate() {
            if vs[..i].iter().any(|o| o.label == x.label) {
                return Err(refuse(
                    path,
                    &place,
                    format!("has the variant '{}' twice", x.label),
                ));
            }
        }
        variations.push(Variation {
            name,
            kind,
            variants: vs,
        });
    }
    Ok(variations)
}

/// The `[knee]` table's numbers checked (its names are checked on the model, check.rs).
fn check_knee(k: &KneeSpec, path: &Path) -> Result<()> {
    let problem = if k.long_axis > 1 {
        format!(
            "long_axis = {}: the child's long axis is 0 (x) or 1 (y); z is the medio-lateral axis (lateral_z)",
            k.long_axis
        )
    } else if !(k.spacing_m.is_finite() && k.spacing_m > 0.0) {
        format!(
            "spacing_m = {}: give the contact points' spacing in m (> 0)",
            k.spacing_m
        )
    } else if k.lateral_z != 1.0 && k.lateral_z != -1.0 {
        format!(
            "lateral_z = {}: 1 where the child's z axis points laterally (a right knee), -1 where medially",
            k.lateral_z
        )
    } else if let Some(w) = k.body_weight_n.filter(|w| !(w.is_finite() && *w > 0.0)) {
        format!("body_weight_n = {w}: give the body weight in N (> 0)")
    } else {
        return Ok(());
    };
    Err(refuse(path, "[knee]", problem))
}

/// Reads and checks the study file; nothing is made or run.
fn read(text: &str, path: &Path, dir: &Path) -> Result<Parsed> {
    let f: StudyFile =
        toml::from_str(text).map_err(|e| crate::Refused(format!("{}: {e}", path.display())))?;
    check_lists(&f, path)?;
    if let Some(k) = &f.knee {
        check_knee(k, path)?;
    }
    let models = models_of(&f, path, dir)?;
    let mut trials = Vec::new();
    let mut trial_tables = Vec::new();
    let mut emg_raw = Vec::new();
    for (i, t) in f.trial.iter().enumerate() {
        let (info, table, raw) = trial_of(t, i, &f, path, dir, &trials)?;
        trials.push(info);
        trial_tables.push(table);
        emg_raw.push(raw);
    }
    let variations = variations_of(&f, path)?;
    for (ti, t) in trials.iter().enumerate() {
        for (ml, ms) in &models {
            let built_in = ms
                .as_deref()
                .is_some_and(|s| s.starts_with("builtin:") || s.starts_with("scaled:"));
            if t.markers.is_some() && built_in {
                return Err(refuse(
                    path,
                    &format!("[[trial]] '{}'", trials[ti].name),
                    format!("it has markers, but model '{ml}' is built in: IK needs a model file with markers"),
                ));
            }
        }
    }
    Ok(Parsed {
        f,
        models,
        trials,
        trial_tables,
        emg_raw,
        variations,
    })
}

/// What is made before the runs (below `out/prep`): the scaled models and the EMG envelopes.
fn prepare_models_and_emg(p: &mut Parsed, path: &Path, dir: &Path, out: &Path) -> Result<()> {
    for (entry, (_, model)) in p.f.models.iter().zip(p.models.iter_mut()) {
        if let ModelEntry::Scaled(s) = entry {
            let made = prepare::scaled_model(s, dir, out)
                .with_context(|| format!("{}: models", path.display()))?;
            *model = Some(made.display().to_string());
        }
    }
    for (t, raw) in p.trials.iter_mut().zip(&p.emg_raw) {
        if let Some(raw) = raw {
            let target = std::path::absolute(out)?
                .join("prep")
                .join(format!("{}_emg_envelopes.sto", t.name));
            t.emg = Some(
                super::emg::process(raw, &target)
                    .with_context(|| format!("{}: trial '{}'", path.display(), t.name))?,
            );
        }
    }
    Ok(())
}

/// The variants of a study's runs: the baseline, then every variant of every variation.
fn cases(variations: &[Variation]) -> Vec<(Option<(usize, usize)>, String)> {
    let mut cases = vec![(None, "baseline".to_string())];
    for (vi, v) in variations.iter().enumerate() {
        for (ki, k) in v.variants.iter().enumerate() {
            cases.push((Some((vi, ki)), format!("{}/{}", v.name, k.label)));
        }
    }
    cases
}

/// One run of a model (its table `table`, the trial's with the model) and a variant.
#[allow(clippy::too_many_arguments)]
fn run_of(
    p: &Parsed,
    (mi, ti): (usize, usize),
    table: &toml::Table,
    (variant, sub): &(Option<(usize, usize)>, String),
    path: &Path,
    dir: &Path,
    runs_dir: &Path,
    digests: &mut super::inputs_digest::Digests,
) -> Result<Run> {
    let ml = &p.models[mi].0;
    let ms = table
        .get("model")
        .and_then(|v| v.as_str())
        .unwrap_or_default();
    let trial = &p.trials[ti];
    let id = format!("{ml}/{}/{sub}", trial.name);
    let mut tab = table.clone();
    tab.insert("name".into(), toml::Value::String(id.clone()));
    let place = format!("[[trial]] '{}'", trial.name);
    let mut o =
        trial_entry(&p.f.baseline, &tab, dir, runs_dir).map_err(|e| refuse(path, &place, e))?;
    let mut edit = Edit::None;
    if let Some((vi, ki)) = *variant {
        let k = &p.variations[vi].variants[ki];
        if let Some(c) = &k.criterion {
            o.criterion = c.criterion.clone();
            o.spec.settings.design = named("design", &c.design, DESIGNS).map_err(|e| {
                refuse(
                    path,
                    &format!("[[variation]] '{}'", p.variations[vi].name),
                    e,
                )
            })?;
            match myoforce::recruit::Criterion::parse(&c.criterion) {
                Ok(criterion) => o.spec.settings.criterion = criterion,
                Err(e) => o.problem = Some(e),
            }
        }
        if let Some(x) = k.shift {
            o.spec.settings.shift = ShiftSpec::Uniform(x);
        }
        edit = k.edit.clone();
    }
    let fingerprint = serde_json::to_string(&serde_json::json!({
        "program": concat!("myoforce ", env!("CARGO_PKG_VERSION")),
        "inputs": digests.run_inputs(&o.spec).map_err(|e| refuse(path, &place, format!("{e:#}")))?,
        "model": ms,
        "trial": toml::Value::Table(tab.clone()).to_string(),
        "baseline": toml::Value::Table(p.f.baseline.clone()).to_string(),
        "criterion": o.criterion,
        "design": format!("{:?}", design_number(o.spec.settings.design)),
        "shift": shift_text(&o.spec.settings.shift),
        "edit": edit,
        "grf": trial.grf,
    }))?;
    Ok(Run {
        id,
        model: mi,
        trial: ti,
        variant: *variant,
        entry: o,
        edit,
        fingerprint,
    })
}

/// Every model x trial x variant as a run (a trial of markers first made into its motion and
/// loads, below `out/prep`).
fn runs_of(p: &Parsed, path: &Path, dir: &Path, out: &Path) -> Result<Vec<Run>> {
    let runs_dir = out.join("runs");
    let cases = cases(&p.variations);
    let mut runs = Vec::new();
    let mut digests = super::inputs_digest::Digests::default();
    for (mi, (ml, ms)) in p.models.iter().enumerate() {
        let ms = ms.as_deref().unwrap_or_default();
        for (ti, ttab) in p.trial_tables.iter().enumerate() {
            let mut table = ttab.clone();
            table.insert("model".into(), toml::Value::String(ms.to_string()));
            if let Some(mk) = &p.trials[ti].markers {
                let (motion, loads) =
                    prepare::trial_inputs(mk, Path::new(ms), ml, &p.trials[ti].name, dir, out)?;
                table.insert(
                    "motion".into(),
                    toml::Value::String(motion.display().to_string()),
                );
                if let Some(l) = loads {
                    table.insert(
                        "external_loads".into(),
                        toml::Value::String(l.display().to_string()),
                    );
                }
            }
            for case in &cases {
                runs.push(run_of(
                    p,
                    (mi, ti),
                    &table,
                    case,
                    path,
                    dir,
                    &runs_dir,
                    &mut digests,
                )?);
            }
        }
    }
    Ok(runs)
}

/// Reads a study file (`text` from `path`; `dir` resolves its relative paths) and expands it
/// into runs with their result folders below `out`. A problem of the file itself (an unknown
/// key, subject, criterion, a missing file, ...) is refused ([`refuse`]) before anything is
/// made; the scaled models, EMG envelopes and IK motions are made below `out/prep`.
pub fn parse(text: &str, path: &Path, dir: &Path, out: &Path) -> Result<Study> {
    let mut p = read(text, path, dir)?;
    prepare_models_and_emg(&mut p, path, dir, out)?;
    let runs = runs_of(&p, path, dir, out)?;
    let baseline = CriterionRow {
        criterion: p
            .f
            .baseline
            .get("criterion")
            .and_then(|v| v.as_str())
            .unwrap_or("quadratic")
            .to_string(),
        design: p
            .f
            .baseline
            .get("design")
            .and_then(|v| v.as_str())
            .unwrap_or("activation")
            .to_string(),
    };
    let models = p
        .models
        .into_iter()
        .map(|(l, m)| (l, m.unwrap_or_default()))
        .collect();
    Ok(Study {
        title: p.f.title.unwrap_or_else(|| path.display().to_string()),
        joint: p.f.joint,
        models,
        trials: p.trials,
        variations: p.variations,
        runs,
        baseline,
        orthoload: p.f.orthoload.map(|o| dir.join(o)),
        knee: p.f.knee,
    })
}

/// The number a design stood for in the fingerprints of earlier studies (their order on the
/// command line: activation, force, stress), so that their finished runs are not redone.
fn design_number(d: myoforce::recruit::Design) -> u8 {
    DESIGNS.iter().position(|(_, x)| *x == d).unwrap_or(0) as u8
}

/// The shift as the fingerprints of earlier studies wrote it (a number in Rust's debug form,
/// or the file).
fn shift_text(s: &ShiftSpec) -> Option<String> {
    match s {
        ShiftSpec::None => None,
        ShiftSpec::Uniform(x) => Some(format!("{x:?}")),
        ShiftSpec::File(p) => Some(p.display().to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use myoforce::model::ExternalLoadSpec;
    use myoforce::model::{MuscleSpec, PathPointSpec};

    fn builder() -> ModelBuilder {
        let mut b = ModelBuilder::new("m");
        let load = |name: &str| ExternalLoadSpec {
            name: name.into(),
            applied_to: "foot".into(),
            force_expressed_in: "ground".into(),
            point_expressed_in: "ground".into(),
            torque_expressed_in: "ground".into(),
            times: vec![0.0, 1.0],
            force: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
            point: vec![[0.1, 0.2, 0.0], [0.3, 0.2, 0.0]],
            torque: vec![[0.0, 0.0, 0.5], [0.0, 0.0, 1.0]],
        };
        b.external_load(load("grf"));
        b.external_load(load("other"));
        b.muscle(MuscleSpec {
            name: "rf".into(),
            strands: vec![vec![
                PathPointSpec::fixed("pelvis", [0.01, 0.02, 0.03]),
                PathPointSpec::fixed("shank", [0.0, 0.04, 0.0]),
            ]],
            pcsa: Some(0.004),
            max_force: None,
            min_force: 0.0,
            physiology: None,
        });
        b
    }

    #[test]
    fn edits_change_only_what_they_say() {
        let grf = vec!["grf".to_string()];
        let mut b = builder();
        Edit::GrfScale(1.4).apply(&mut b, &grf).unwrap();
        assert_eq!(
            b.external_loads[0].force[1],
            [4.0 * 1.4, 5.0 * 1.4, 6.0 * 1.4]
        );
        assert_eq!(b.external_loads[0].torque[1][2], 1.4);
        assert_eq!(b.external_loads[0].point, builder().external_loads[0].point);
        assert_eq!(b.external_loads[1].force, builder().external_loads[1].force);

        let mut b = builder();
        Edit::GrfComponent {
            axis: 2,
            factor: 0.9,
        }
        .apply(&mut b, &grf)
        .unwrap();
        assert_eq!(b.external_loads[0].force[0], [1.0, 2.0, 3.0 * 0.9]);
        assert_eq!(b.external_loads[1].force[0], [1.0, 2.0, 3.0]);

        let mut b = builder();
        let e = Edit::MusclePoint {
            muscle: "rf".into(),
            point: 1,
            axis: 0,
            offset_m: -0.02,
        };
        e.apply(&mut b, &grf).unwrap();
        assert_eq!(
            b.muscles[0].strands[0][0].location,
            [0.01 - 0.02, 0.02, 0.03]
        );
        assert_eq!(b.muscles[0].strands[0][1].location, [0.0, 0.04, 0.0]);
        let e = Edit::MusclePoint {
            muscle: "rf".into(),
            point: 3,
            axis: 0,
            offset_m: 0.02,
        };
        let err = e.apply(&mut builder(), &grf).unwrap_err().to_string();
        assert!(err.contains("'rf' has 2 path points"), "{err}");

        let mut b = builder();
        Edit::Pcsa {
            factor: 1.2,
            muscles: vec![],
        }
        .apply(&mut b, &grf)
        .unwrap();
        assert!((b.muscles[0].pcsa.unwrap() - 0.0048).abs() < 1e-15);
        let err = Edit::GrfScale(1.1)
            .apply(&mut builder(), &["plate".to_string()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("'plate' is not an external load"), "{err}");
    }

    /// The study reader has no fuzz target (it is in the command's crate, which has no
    /// library); instead random edits of the repository's study files (deletions, repeated
    /// lines, inserted TOML tokens), read as `study` reads them before anything is made: each
    /// is read or refused with the file's name, never a panic.
    #[test]
    fn edited_study_files_are_read_or_refused_never_a_panic() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/studies");
        let tokens = [
            "[",
            "]",
            "=",
            "\"",
            "\n",
            ",",
            "0",
            "-1",
            "1e309",
            "nan",
            "inf",
            "{",
            "}",
            "[[trial]]\nname = \"WN\"\n",
            "[[variation]]\n",
            "kind = \"shift\"\n",
            "values = []\n",
            "name = \"baseline\"\n",
            "models = []\n",
            "point = 0\n",
            "x_axis = 3\n",
            "grf = 1\n",
            "[knee]\n",
            "emg_raw = {}\n",
            "\u{e9}",
        ];
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = move |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n.max(1) as u64) as usize
        };
        let (mut read_ok, mut refused) = (0, 0);
        for name in ["chapter3", "gait2392", "knee-gc4"] {
            let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
            for _ in 0..400 {
                let mut t: Vec<char> = text.chars().collect();
                for _ in 0..1 + next(4) {
                    let at = next(t.len() + 1);
                    match next(3) {
                        0 => {
                            let end = (at + 1 + next(40)).min(t.len());
                            t.drain(at.min(end)..end);
                        }
                        1 => {
                            let tok = tokens[next(tokens.len())];
                            t.splice(at..at, tok.chars());
                        }
                        _ => {
                            let line: String = t[at..].iter().take_while(|c| **c != '\n').collect();
                            t.splice(at..at, format!("{line}\n").chars());
                        }
                    }
                }
                let edited: String = t.into_iter().collect();
                match read(&edited, Path::new("edited.toml"), &dir) {
                    Ok(_) => read_ok += 1,
                    Err(e) => {
                        let m = format!("{e:#}");
                        assert!(m.starts_with("edited.toml: "), "{m}\n{edited}");
                        refused += 1;
                    }
                }
            }
        }
        // both outcomes occur: the edits are neither all harmless nor all fatal
        assert!(
            read_ok > 50 && refused > 50,
            "{read_ok} read, {refused} refused"
        );
    }

    #[test]
    fn tab3_3_has_seven_rows() {
        let rows = tab3_3_rows();
        assert_eq!(rows.len(), 7);
        assert_eq!(criterion_legend(&rows[0]), "p = 1, forces");
        assert_eq!(criterion_legend(&rows[6]), "min/max, activities");
    }
}
