//! `myoforce batch MANIFEST.toml`: independent trials, each what `run` does
//! ([`crate::run_trial`]), in parallel on a thread pool of `--jobs` threads; one results folder
//! per trial (`OUT/<name>`), a progress bar on stderr, and `OUT/batch_summary.json`. A trial
//! that fails (or panics) is reported and the others go on. Each trial runs on one thread from
//! start to end, so its results are the same bits whatever `--jobs` is.
//!
//! The manifest (README.md, Commands): `[defaults]` with any trial key but `name`, and
//! `[[trial]]` tables: `name` (its folder), `model` (a file or `builtin:SUBJECT`), `motion`,
//! `external_loads`, `actuators` (a file or a list), `criterion`, `design`, `scaling`, `shift`
//! (a number or a file), `cut` (a list), `from`, `to`, `step`, `lowpass`, `filter`,
//! `derivatives`, as `run`'s options. Paths are relative to the manifest's folder.

use crate::{DerivativeArg, DesignArg, DriverArgs, FilterArg, RecruitArgs, ScalingArg};
use crate::{TrialOptions, TrialOutcome};
use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    #[serde(default)]
    defaults: toml::Table,
    #[serde(default)]
    trial: Vec<toml::Table>,
}

/// A file or a list of files.
#[derive(Deserialize)]
#[serde(untagged)]
enum Files {
    One(PathBuf),
    Many(Vec<PathBuf>),
}

/// A number, or a file of shifts.
#[derive(Deserialize)]
#[serde(untagged)]
enum ShiftValue {
    Number(f64),
    File(String),
}

/// One `[[trial]]` with the defaults filled in.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrialEntry {
    name: String,
    model: String,
    motion: Option<PathBuf>,
    external_loads: Option<PathBuf>,
    actuators: Option<Files>,
    criterion: Option<String>,
    design: Option<String>,
    scaling: Option<String>,
    shift: Option<ShiftValue>,
    #[serde(default)]
    cut: Vec<String>,
    from: Option<f64>,
    to: Option<f64>,
    step: Option<usize>,
    lowpass: Option<f64>,
    filter: Option<String>,
    derivatives: Option<String>,
}

/// One line of `batch_summary.json`.
#[derive(Serialize)]
struct TrialRecord {
    name: String,
    /// "ok", or "failed" (an error, a panic, or no frame solved)
    status: &'static str,
    /// frames analysed (`None` when the trial failed before solving)
    frames: Option<usize>,
    frames_solved: usize,
    /// wall-clock time of the trial
    seconds: f64,
    error: Option<String>,
}

#[derive(Serialize)]
struct BatchSummary {
    manifest: String,
    n_trials: usize,
    n_ok: usize,
    n_failed: usize,
    /// wall-clock time of the whole batch
    seconds: f64,
    trials: Vec<TrialRecord>,
}

/// A value of a clap value enum by its command-line name.
pub(crate) fn value<T: ValueEnum>(key: &str, s: &str) -> Result<T> {
    T::from_str(s, true).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        anyhow::anyhow!("{key} = \"{s}\": use one of {}", names.join(", "))
    })
}

/// The trial's options: its entry over the defaults, paths resolved against `dir`.
pub(crate) fn trial_options(
    defaults: &toml::Table,
    trial: &toml::Table,
    dir: &Path,
    out: &Path,
) -> Result<TrialOptions> {
    let mut t = defaults.clone();
    for (k, v) in trial {
        t.insert(k.clone(), v.clone());
    }
    let e = TrialEntry::deserialize(toml::Value::Table(t)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let path = |p: PathBuf| dir.join(p);
    let model = if e.model.starts_with("builtin:") || e.model.starts_with("scaled:") {
        e.model
    } else {
        dir.join(&e.model).display().to_string()
    };
    let shift = e.shift.map(|s| match s {
        ShiftValue::Number(x) => format!("{x:?}"),
        ShiftValue::File(f) if f.trim().parse::<f64>().is_ok() => f,
        ShiftValue::File(f) => dir.join(f).display().to_string(),
    });
    Ok(TrialOptions {
        model,
        motion: e.motion.map(path),
        external_loads: e.external_loads.map(path),
        actuators: match e.actuators {
            None => Vec::new(),
            Some(Files::One(p)) => vec![path(p)],
            Some(Files::Many(v)) => v.into_iter().map(path).collect(),
        },
        out: out.join(&e.name),
        drivers: DriverArgs {
            from: e.from,
            to: e.to,
            step: e.step,
            lowpass: e.lowpass,
            filter: e
                .filter
                .map(|s| value::<FilterArg>("filter", &s))
                .transpose()?,
            derivatives: match e.derivatives {
                Some(s) => value::<DerivativeArg>("derivatives", &s)?,
                None => DerivativeArg::Spline,
            },
        },
        recruit: RecruitArgs {
            criterion: e.criterion.unwrap_or_else(|| "quadratic".into()),
            design: match e.design {
                Some(s) => value::<DesignArg>("design", &s)?,
                None => DesignArg::Activation,
            },
            scaling: match e.scaling {
                Some(s) => value::<ScalingArg>("scaling", &s)?,
                None => ScalingArg::Unit,
            },
            shift,
            cut: e.cut,
        },
    })
}

/// Whether a trial name is usable as a folder name.
fn check_name(name: &str) -> Result<()> {
    if name.is_empty()
        || name == "."
        || name == ".."
        || name
            .chars()
            .any(|c| c == '/' || c == '\\' || c == ':' || c.is_control())
    {
        bail!("trial name '{name}' cannot be a folder name: use letters, digits, '-', '_', '.'");
    }
    Ok(())
}

/// The trials of a manifest, checked before any runs.
fn read_manifest(path: &Path, out: &Path) -> Result<Vec<(String, TrialOptions)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let m: Manifest = toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
    if m.defaults.contains_key("name") {
        bail!(
            "{}: [defaults] cannot give a `name`: each trial names its own folder",
            path.display()
        );
    }
    if m.trial.is_empty() {
        bail!(
            "{}: no [[trial]] tables: give at least one (name, model, ...)",
            path.display()
        );
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut trials: Vec<(String, TrialOptions)> = Vec::with_capacity(m.trial.len());
    for (i, t) in m.trial.iter().enumerate() {
        let label = match t.get("name").and_then(|n| n.as_str()) {
            Some(n) => format!("trial '{n}'"),
            None => format!("trial {}", i + 1),
        };
        let o = trial_options(&m.defaults, t, dir, out)
            .with_context(|| format!("{}: {label}", path.display()))?;
        let name = t
            .get("name")
            .and_then(|n| n.as_str())
            .unwrap_or_default()
            .to_string();
        check_name(&name).with_context(|| format!("{}: {label}", path.display()))?;
        if trials.iter().any(|(n, _)| *n == name) {
            bail!(
                "{}: two trials are named '{name}': each needs a folder of its own",
                path.display()
            );
        }
        trials.push((name, o));
    }
    Ok(trials)
}

/// The files `run` writes; a trial's old ones are removed first, so that a failed trial
/// leaves none from an earlier batch.
pub(crate) const RESULT_FILES: [&str; 7] = [
    "activations.sto",
    "forces.sto",
    "joint_reactions.sto",
    "joint_reactions_BW.sto",
    "generalized_forces.sto",
    "internal_loads.sto",
    "summary.json",
];

pub(crate) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic".into()
    }
}

fn run_one(name: &str, t: &TrialOptions) -> TrialRecord {
    let start = Instant::now();
    for f in RESULT_FILES {
        let _ = std::fs::remove_file(t.out.join(f));
    }
    let result: Result<TrialOutcome> =
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| crate::run_trial(t))) {
            Ok(r) => r,
            Err(p) => Err(anyhow::anyhow!("panicked: {}", panic_message(p.as_ref()))),
        };
    let seconds = start.elapsed().as_secs_f64();
    match result {
        Ok(o) => {
            let error = o.check(&t.out).err().map(|e| format!("{e:#}"));
            TrialRecord {
                name: name.to_string(),
                status: if error.is_none() { "ok" } else { "failed" },
                frames: Some(o.n_frames),
                frames_solved: o.n_solved,
                seconds,
                error,
            }
        }
        Err(e) => TrialRecord {
            name: name.to_string(),
            status: "failed",
            frames: None,
            frames_solved: 0,
            seconds,
            error: Some(format!("{e:#}")),
        },
    }
}

/// `myoforce batch`.
pub fn run(manifest: &Path, jobs: Option<usize>, out: &Path) -> Result<()> {
    let start = Instant::now();
    let trials = read_manifest(manifest, out)?;
    if jobs == Some(0) {
        bail!("--jobs must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let bar = ProgressBar::new(trials.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let records: Vec<TrialRecord> = pool.install(|| {
        trials
            .par_iter()
            .map(|(name, t)| {
                let r = run_one(name, t);
                if let Some(e) = &r.error {
                    let line = format!("trial {name}: failed: {e}");
                    if bar.is_hidden() {
                        eprintln!("{line}");
                    } else {
                        bar.println(line);
                    }
                }
                bar.set_message(name.clone());
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let n_failed = records.iter().filter(|r| r.status != "ok").count();
    let summary = BatchSummary {
        manifest: manifest.display().to_string(),
        n_trials: records.len(),
        n_ok: records.len() - n_failed,
        n_failed,
        seconds: start.elapsed().as_secs_f64(),
        trials: records,
    };
    let path = out.join("batch_summary.json");
    let json = serde_json::to_string_pretty(&summary)?;
    myoforce_io::storage::write_atomic(&path, json.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    let width = summary
        .trials
        .iter()
        .map(|r| r.name.len())
        .max()
        .unwrap_or(0);
    for r in &summary.trials {
        println!(
            "  {:<width$}  {:<6}  {:>5} of {:>5} frames  {:7.2} s{}",
            r.name,
            r.status,
            r.frames_solved,
            r.frames.map_or("-".to_string(), |n| n.to_string()),
            r.seconds,
            r.error
                .as_deref()
                .map_or(String::new(), |e| format!("  {e}"))
        );
    }
    println!(
        "{} of {} trials ok in {:.1} s; results in {}, summary in {}",
        summary.n_ok,
        summary.n_trials,
        summary.seconds,
        out.display(),
        path.display()
    );
    if n_failed > 0 {
        bail!(
            "{n_failed} of {} trials failed; see {}",
            summary.n_trials,
            path.display()
        );
    }
    Ok(())
}
