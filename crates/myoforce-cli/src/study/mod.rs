//! `myoforce study SPEC.toml`: the dissertation's chapter 3 as one command. Every run (a
//! model x trial x variant, see [`spec`]) is a trial of the usual engine
//! (`myoforce_trial::run_to_folder`) on a modified copy of its inputs, in its own folder
//! `OUT/runs/<model>/<trial>/<variation>/<variant>` with the usual result files. The last
//! file a run writes is `run.json` (atomically): a run whose folder has a `run.json` with the
//! same fingerprint and all its files at their recorded sizes is not redone, so a killed
//! study resumes where it stopped. Then the measures of 2.6.12 ([`measures`]) go into
//! `OUT/study_summary.json` and `OUT/tables/*.csv`, and a report into `OUT/report`
//! ([`report`]).

mod check;
mod emg;
mod inputs_digest;
mod knee;
mod measures;
mod prepare;
mod report;
mod spec;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use measures::RunData;
use myoforce_io::storage::write_atomic;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use spec::{Run, Study};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// A built-in study: its name, its file's text and the files beside it that it names (path
/// relative to models/studies, text).
type BuiltinStudy = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

/// The built-in study files (models/studies) and the files beside them that they name.
const BUILTIN: [BuiltinStudy; 3] = [
    (
        "chapter3",
        include_str!("../../../../models/studies/chapter3.toml"),
        &[],
    ),
    (
        "gait2392",
        include_str!("../../../../models/studies/gait2392.toml"),
        &[],
    ),
    (
        "knee-gc4",
        include_str!("../../../../models/studies/knee-gc4.toml"),
        &[
            (
                "knee-gc4/jw_scale_setup.xml",
                include_str!("../../../../models/studies/knee-gc4/jw_scale_setup.xml"),
            ),
            (
                "knee-gc4/nih_gait2392_markers.xml",
                include_str!("../../../../models/studies/knee-gc4/nih_gait2392_markers.xml"),
            ),
            (
                "knee-gc4/jw_ik_tasks.xml",
                include_str!("../../../../models/studies/knee-gc4/jw_ik_tasks.xml"),
            ),
            (
                "knee-gc4/jw_actuators.xml",
                include_str!("../../../../models/studies/knee-gc4/jw_actuators.xml"),
            ),
        ],
    ),
];

/// How the built-in studies name the public data folder: `shared/data` beside the
/// repository, seen from models/studies (and from a folder below it).
/// (the longer first: it ends in the shorter)
const DATA_PREFIXES: [&str; 2] = ["../../../../shared/data/", "../../../shared/data/"];

/// The public data folder of a built-in study, found when it runs: `--data`, else
/// `$MYOFORCE_DATA`, else `../shared/data` from the current folder, else `shared/data` beside
/// the folder of the executable or one above it (a build in the repository's `target`).
fn data_folder(given: Option<&Path>, study: &str) -> Result<PathBuf> {
    let mut tried: Vec<PathBuf> = Vec::new();
    if let Some(d) = given {
        tried.push(d.to_path_buf());
    } else {
        if let Some(d) = std::env::var_os("MYOFORCE_DATA") {
            tried.push(PathBuf::from(d));
        }
        tried.push(PathBuf::from("../shared/data"));
        if let Ok(exe) = std::env::current_exe() {
            for a in exe.ancestors().skip(1) {
                tried.push(a.join("shared/data"));
            }
        }
    }
    if let Some(d) = tried.iter().find(|d| d.is_dir()) {
        return Ok(std::path::absolute(d)?);
    }
    let places: Vec<String> = tried.iter().map(|d| d.display().to_string()).collect();
    Err(crate::Refused(format!(
        "the built-in study '{study}' reads the public data folder (shared/data, see its SOURCES.md), not found at: {}; give --data DIR or set MYOFORCE_DATA",
        places.join(", ")
    ))
    .into())
}

/// `text` with the built-in studies' data paths pointing into `data`.
fn with_data_folder(text: &str, data: &Path) -> String {
    let mut d = data.display().to_string().replace('\\', "/");
    d.push('/');
    let mut s = text.to_string();
    for p in DATA_PREFIXES {
        s = s.replace(p, &d);
    }
    s
}

/// A built-in study: its text, the path naming it in messages, and the folder its relative
/// paths are in (its side files written below `out/prep/study_files`, their data paths
/// pointing into the data folder).
fn builtin_study(
    name: &str,
    data: Option<&Path>,
    out: &Path,
) -> Result<(String, PathBuf, PathBuf)> {
    let names: Vec<&str> = BUILTIN.iter().map(|b| b.0).collect();
    let (_, text, files) = BUILTIN.iter().find(|(n, _, _)| *n == name).ok_or_else(|| {
        crate::Refused(format!(
            "no built-in study '{name}' (there are: {})",
            names.join(", ")
        ))
    })?;
    let path = PathBuf::from(format!("models/studies/{name}.toml"));
    let needs_data = std::iter::once(*text)
        .chain(files.iter().map(|f| f.1))
        .any(|t| DATA_PREFIXES.iter().any(|p| t.contains(p)));
    if !needs_data {
        return Ok((text.to_string(), path, PathBuf::new()));
    }
    let data = data_folder(data, name)?;
    let dir = std::path::absolute(out)?.join("prep").join("study_files");
    for (rel, contents) in files.iter() {
        let p = dir.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        write_atomic(&p, with_data_folder(contents, &data).as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok((with_data_folder(text, &data), path, dir))
}

/// The record a finished run leaves, written last.
#[derive(Serialize, Deserialize)]
struct RunRecord {
    fingerprint: String,
    frames: usize,
    frames_solved: usize,
    /// CPU time of the recruitment over all frames (s)
    cpu_seconds: f64,
    /// (file, bytes) of the run's result files
    files: Vec<(String, u64)>,
}

const RECORD: &str = "run.json";

fn finished(run: &Run) -> Option<RunRecord> {
    let dir = &run.entry.out;
    let text = std::fs::read_to_string(dir.join(RECORD)).ok()?;
    let r: RunRecord = serde_json::from_str(&text).ok()?;
    if r.fingerprint != run.fingerprint || r.files.is_empty() {
        return None;
    }
    for (f, n) in &r.files {
        if std::fs::metadata(dir.join(f)).ok()?.len() != *n {
            return None;
        }
    }
    Some(r)
}

/// One run: its old files removed, the trial run, `run.json` written last.
fn run_one(study: &Study, run: &Run, warnings: &mut Vec<String>) -> Result<RunRecord> {
    let dir = &run.entry.out;
    let _ = std::fs::remove_file(dir.join(RECORD));
    for f in myoforce_trial::batch::RESULT_FILES {
        let _ = std::fs::remove_file(dir.join(f));
    }
    let grf = study.trials[run.trial].grf.clone();
    let edit =
        |b: &mut myoforce::ModelBuilder| run.edit.apply(b, &grf).map_err(|e| format!("{e:#}"));
    let outcome = myoforce_trial::batch::run_trial(&run.entry, Some(&edit), &mut |l: &str| {
        warnings.push(l.to_string())
    })?;
    crate::check_solved(&outcome, dir)?;
    let mut files = Vec::new();
    for f in myoforce_trial::batch::RESULT_FILES {
        if let Ok(m) = std::fs::metadata(dir.join(f)) {
            files.push((f.to_string(), m.len()));
        }
    }
    let r = RunRecord {
        fingerprint: run.fingerprint.clone(),
        frames: outcome.n_frames,
        frames_solved: outcome.n_solved,
        cpu_seconds: outcome.cpu_seconds,
        files,
    };
    write_atomic(
        &dir.join(RECORD),
        serde_json::to_string_pretty(&r)?.as_bytes(),
    )
    .with_context(|| format!("writing {}", dir.join(RECORD).display()))?;
    Ok(r)
}

/// The runs' warnings, each distinct line once in the order first given, with the number of
/// runs that gave it where more than one did (a continuation line, `warning:   ...`, only
/// where its count differs from the line before).
fn warnings_once(per_run: &[&[String]]) -> String {
    let mut lines: Vec<(&str, usize)> = Vec::new();
    let mut index: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for run in per_run {
        let mut this_run = std::collections::HashSet::new();
        for l in run.iter().filter(|l| this_run.insert(l.as_str())) {
            match index.get(l.as_str()) {
                Some(&k) => lines[k].1 += 1,
                None => {
                    index.insert(l, lines.len());
                    lines.push((l, 1));
                }
            }
        }
    }
    let mut s = String::new();
    let mut last = 0;
    for (l, n) in lines {
        let continued = l.starts_with("warning:   ") && n == last;
        if n > 1 && !continued {
            let _ = writeln!(s, "{l} ({n} runs)");
        } else {
            let _ = writeln!(s, "{l}");
        }
        last = n;
    }
    s
}

/// The runs `todo` on `pool`, with a progress bar on a terminal (piped: a line per run
/// finished) and, when they are done, their warnings once each; per run its index, its result
/// and its warnings.
fn run_all(
    study: &Study,
    todo: &[usize],
    pool: &rayon::ThreadPool,
) -> Vec<(usize, Result<RunRecord>, Vec<String>)> {
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let n_finished = AtomicUsize::new(0);
    let fresh: Vec<(usize, Result<RunRecord>, Vec<String>)> = pool.install(|| {
        todo.par_iter()
            .map(|&i| {
                let started = Instant::now();
                let mut warnings = Vec::new();
                let r = run_one(study, &study.runs[i], &mut warnings);
                let k = n_finished.fetch_add(1, Ordering::Relaxed) + 1;
                let id = &study.runs[i].id;
                let line = match &r {
                    Err(e) => Some(format!("run {id}: failed: {e:#}")),
                    // piped, one line per run finished (no bar is drawn)
                    Ok(_) if bar.is_hidden() => Some(format!(
                        "run {id}: done in {:.1} s ({k} of {})",
                        started.elapsed().as_secs_f64(),
                        todo.len()
                    )),
                    Ok(_) => None,
                };
                if let Some(line) = line {
                    if bar.is_hidden() {
                        eprintln!("{line}");
                    } else {
                        bar.println(line);
                    }
                }
                bar.set_message(id.clone());
                bar.inc(1);
                (i, r, warnings)
            })
            .collect()
    });
    bar.finish_and_clear();
    let per_run: Vec<&[String]> = fresh.iter().map(|f| f.2.as_slice()).collect();
    eprint!("{}", warnings_once(&per_run));
    fresh
}

/// `myoforce study`.
pub fn run(
    spec_path: Option<&Path>,
    builtin: Option<&str>,
    out: Option<&Path>,
    jobs: Option<usize>,
    data: Option<&Path>,
) -> Result<()> {
    let refused = |m: &str| -> anyhow::Error { crate::Refused(m.to_string()).into() };
    if jobs == Some(0) {
        return Err(refused("--jobs must be at least 1"));
    }
    let stem = match (spec_path, builtin) {
        (Some(_), Some(_)) => return Err(refused("give a study file or --builtin, not both")),
        (None, None) => {
            return Err(refused(
                "give a study file (SPEC.toml) or --builtin chapter3|gait2392|knee-gc4",
            ))
        }
        (None, Some(b)) => b.to_string(),
        (Some(p), None) => p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("study")
            .to_string(),
    };
    if data.is_some() && builtin.is_none() {
        return Err(refused(
            "--data is for a built-in study; a study file names its files itself",
        ));
    }
    let out = out.map_or_else(|| Path::new("out/study").join(&stem), Path::to_path_buf);
    let (text, path, dir) = match (spec_path, builtin) {
        (Some(p), _) => (
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
            p.to_path_buf(),
            p.parent().unwrap_or(Path::new("")).to_path_buf(),
        ),
        (None, b) => builtin_study(b.unwrap_or_default(), data, &out)?,
    };
    let study = spec::parse(&text, &path, &dir, &out)?;
    check::check(&study, &path, &out)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let done: Vec<Option<RunRecord>> = study.runs.iter().map(finished).collect();
    let todo: Vec<usize> = (0..study.runs.len())
        .filter(|&i| done[i].is_none())
        .collect();
    let n_resumed = study.runs.len() - todo.len();
    if n_resumed > 0 {
        eprintln!(
            "{}: {n_resumed} of {} runs already finished, not redone",
            out.display(),
            study.runs.len()
        );
    }
    let fresh = run_all(&study, &todo, &pool);
    let mut records: Vec<Option<RunRecord>> = done;
    let mut errors: Vec<Option<String>> = vec![None; study.runs.len()];
    for (i, r, _) in fresh {
        match r {
            Ok(r) => records[i] = Some(r),
            Err(e) => errors[i] = Some(format!("{e:#}")),
        }
    }
    let n_failed = errors.iter().filter(|e| e.is_some()).count();
    let mut analysis = analyse(&study, &records, &errors)?;
    write_outputs(&study, &analysis, &out)?;
    let (knee_results, knee_measured, knee_table, knee_text) = knee::evaluate(&study, &analysis)?;
    if !knee_table.rows.is_empty() {
        let p = out.join("tables").join("knee_contact.csv");
        write_atomic(&p, knee_table.text().as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
        analysis.text.push_str(&knee_text);
    }
    let timing = emg::timing_table(&study, &analysis);
    if !timing.rows.is_empty() {
        let p = out.join("tables").join("emg_timing.csv");
        write_atomic(&p, timing.text().as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let mut rep = report::build(&study, &analysis);
    report::knee_figures(&study, &analysis, &knee_results, &knee_measured, &mut rep);
    match myoforce_report::write_report(&rep, &out.join("report")) {
        Ok(p) => println!("report in {}", p.display()),
        Err(e) => eprintln!(
            "report not written: {e} (the numeric results are in {}/tables and study_summary.json)",
            out.display()
        ),
    }
    print!("{}", analysis.text);
    println!(
        "{} runs ({} finished before, {} run now, {} failed); results in {}",
        study.runs.len(),
        n_resumed,
        todo.len() - n_failed,
        n_failed,
        out.display()
    );
    if n_failed > 0 {
        bail!(
            "{n_failed} of {} runs failed; see {}/study_summary.json",
            study.runs.len(),
            out.display()
        );
    }
    Ok(())
}

/// The measures of one run.
#[derive(Serialize, Clone)]
pub struct RunMeasures {
    pub id: String,
    pub model: String,
    pub trial: String,
    pub variation: String,
    pub variant: String,
    pub value: Option<f64>,
    pub criterion: String,
    pub design: String,
    pub status: String,
    pub error: Option<String>,
    pub frames: usize,
    pub frames_solved: usize,
    /// frames that could not be solved: missing values in every measure (left out of the
    /// peaks, the active muscles and the discrepancies)
    pub frames_unsolved: usize,
    pub cpu_seconds: Option<f64>,
    /// peak contact force magnitude per joint over the solved frames (BW)
    pub peak_bw: Vec<(String, f64)>,
    pub active_muscles_min: usize,
    pub active_muscles_max: usize,
    pub active_muscles_mean: f64,
    /// against the baseline run of the same model and trial: Eqn 2.41 five numbers (BW) and
    /// Eqn 2.43
    pub vs_baseline_abs_bw: Option<[f64; 5]>,
    pub vs_baseline_rel_rms: Option<f64>,
    /// against the measured joint force, where the trial has one
    pub vs_measured_abs_bw: Option<[f64; 5]>,
    pub vs_measured_rel_rms: Option<f64>,
    #[serde(skip)]
    pub abs_vs_baseline: Vec<f64>,
    #[serde(skip)]
    pub abs_vs_measured: Vec<f64>,
}

/// A measured joint force at a run's frames (BW; None where the measurement has no value).
pub type MeasuredForce = Vec<Option<[f64; 3]>>;

pub struct Analysis {
    pub runs: Vec<RunMeasures>,
    /// the run data, per run (None where the run failed)
    pub data: Vec<Option<RunData>>,
    /// per (model, trial): the measured force at the baseline's frames (BW)
    pub measured: Vec<Vec<Option<MeasuredForce>>>,
    /// per (model, trial): whether each baseline frame is in stance
    pub stance: Vec<Vec<Vec<bool>>>,
    pub orthoload: Option<Vec<(String, f64)>>,
    pub text: String,
}

fn baseline_index(study: &Study, model: usize, trial: usize) -> usize {
    study
        .runs
        .iter()
        .position(|r| r.model == model && r.trial == trial && r.variant.is_none())
        .unwrap_or(0)
}

fn analyse(
    study: &Study,
    records: &[Option<RunRecord>],
    errors: &[Option<String>],
) -> Result<Analysis> {
    let mut data: Vec<Option<RunData>> = Vec::with_capacity(study.runs.len());
    for (i, r) in study.runs.iter().enumerate() {
        data.push(match &records[i] {
            Some(_) => Some(measures::read_run(&r.entry.out, &study.joint)?),
            None => None,
        });
    }
    let nm = study.models.len();
    let nt = study.trials.len();
    let mut measured = vec![vec![None; nt]; nm];
    let mut stance = vec![vec![Vec::new(); nt]; nm];
    for mi in 0..nm {
        for ti in 0..nt {
            let b = baseline_index(study, mi, ti);
            let Some(d) = &data[b] else { continue };
            if let Some(m) = &study.trials[ti].measured {
                measured[mi][ti] = Some(measures::read_measured(m, &d.times, d.body_weight_n)?);
            }
            let run = &study.runs[b];
            let grf = &study.trials[ti].stance_loads;
            let mag = myoforce_trial::load_magnitude(
                &run.entry.spec,
                None,
                grf,
                &d.times,
                // the runs gave the assembly's warnings already
                &mut |_| {},
            )?;
            stance[mi][ti] = mag.iter().map(|f| *f > 0.01 * d.body_weight_n).collect();
        }
    }
    let mut runs = Vec::new();
    for (i, r) in study.runs.iter().enumerate() {
        let (variation, variant, value) = match r.variant {
            None => ("baseline".to_string(), "baseline".to_string(), None),
            Some((vi, ki)) => {
                let v = &study.variations[vi];
                (
                    v.name.clone(),
                    v.variants[ki].label.clone(),
                    v.variants[ki].value,
                )
            }
        };
        let b = baseline_index(study, r.model, r.trial);
        let mut m = RunMeasures {
            id: r.id.clone(),
            model: study.models[r.model].0.clone(),
            trial: study.trials[r.trial].name.clone(),
            variation,
            variant,
            value,
            criterion: r.entry.criterion.clone(),
            design: myoforce_io::results::design_label(r.entry.spec.settings.design).to_string(),
            status: if records[i].is_some() {
                "ok".into()
            } else {
                "failed".into()
            },
            error: errors[i].clone(),
            frames: records[i].as_ref().map_or(0, |x| x.frames),
            frames_solved: records[i].as_ref().map_or(0, |x| x.frames_solved),
            frames_unsolved: records[i]
                .as_ref()
                .map_or(0, |x| x.frames - x.frames_solved),
            cpu_seconds: records[i].as_ref().map(|x| x.cpu_seconds),
            peak_bw: Vec::new(),
            active_muscles_min: 0,
            active_muscles_max: 0,
            active_muscles_mean: 0.0,
            vs_baseline_abs_bw: None,
            vs_baseline_rel_rms: None,
            vs_measured_abs_bw: None,
            vs_measured_rel_rms: None,
            abs_vs_baseline: Vec::new(),
            abs_vs_measured: Vec::new(),
        };
        if let Some(d) = &data[i] {
            m.peak_bw = d.peaks_bw.clone();
            let act: Vec<usize> = (0..d.times.len())
                .filter(|&f| d.solved[f])
                .map(|f| d.active_muscles[f])
                .collect();
            m.active_muscles_min = act.iter().copied().min().unwrap_or(0);
            m.active_muscles_max = act.iter().copied().max().unwrap_or(0);
            m.active_muscles_mean = act.iter().sum::<usize>() as f64 / act.len().max(1) as f64;
            if let Some(bd) = &data[b] {
                let reference: Vec<Option<[f64; 3]>> =
                    bd.joint_force_bw.iter().map(|v| Some(*v)).collect();
                let (abs, rel) = measures::discrepancies(d, &reference, &bd.solved);
                m.vs_baseline_abs_bw = measures::five_numbers(&abs);
                m.vs_baseline_rel_rms = measures::rel_rms(&rel);
                m.abs_vs_baseline = abs;
            }
            if let Some(meas) = &measured[r.model][r.trial] {
                let all = vec![true; meas.len()];
                let (abs, rel) = measures::discrepancies(d, meas, &all);
                m.vs_measured_abs_bw = measures::five_numbers(&abs);
                m.vs_measured_rel_rms = measures::rel_rms(&rel);
                m.abs_vs_measured = abs;
            }
        }
        runs.push(m);
    }
    let orthoload = match &study.orthoload {
        Some(dir) => Some(measures::orthoload_peaks(dir)?),
        None => None,
    };
    let mut a = Analysis {
        runs,
        data,
        measured,
        stance,
        orthoload,
        text: String::new(),
    };
    a.text = summary_text(study, &a);
    Ok(a)
}

fn peak_of(m: &RunMeasures, joint: &str) -> Option<f64> {
    m.peak_bw.iter().find(|(n, _)| n == joint).map(|p| p.1)
}

/// What the command prints: peak contact force per criterion and model, and the OrthoLoad
/// comparison.
fn summary_text(study: &Study, a: &Analysis) -> String {
    let mut s = String::new();
    for (vi, v) in study.variations.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} ({}): peak {} contact force (BW), max active muscles, over the solved frames",
            v.name, v.kind, study.joint
        );
        for (ki, k) in v.variants.iter().enumerate() {
            let mut line = format!("  {:<28}", k.label);
            for (i, r) in study.runs.iter().enumerate() {
                if r.variant == Some((vi, ki)) {
                    let m = &a.runs[i];
                    let _ = write!(
                        line,
                        " {}/{}: {:5.2} ({:2})",
                        m.model,
                        m.trial,
                        peak_of(m, &study.joint).unwrap_or(f64::NAN),
                        m.active_muscles_max
                    );
                    if m.frames_unsolved > 0 {
                        let _ = write!(line, " [{} of {} not solved]", m.frames_unsolved, m.frames);
                    }
                }
            }
            let _ = writeln!(s, "{line}");
        }
    }
    if let Some(o) = &a.orthoload {
        let v: Vec<f64> = o.iter().map(|x| x.1).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "OrthoLoad level walking, {} patients: peak hip contact force {lo:.2}..{hi:.2} BW",
            v.len()
        );
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

pub(crate) fn num(x: Option<f64>) -> String {
    x.filter(|v| v.is_finite())
        .map_or(String::new(), |v| format!("{v:.6}"))
}

/// A CSV table: header and rows.
pub struct Csv {
    pub id: String,
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    fn text(&self) -> String {
        let mut s = String::new();
        let line = |v: &[String]| v.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(",");
        let _ = writeln!(s, "{}", line(&self.header));
        for r in &self.rows {
            let _ = writeln!(s, "{}", line(r));
        }
        s
    }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

/// The study's tables (also shown in the report).
pub fn tables(study: &Study, a: &Analysis) -> Vec<Csv> {
    let mut out = vec![runs_table(a)];
    for (vi, v) in study.variations.iter().enumerate() {
        if v.kind == "criteria" {
            criteria_tables(study, a, vi, &mut out);
        }
        active_muscles_tables(study, a, vi, &mut out);
        out.push(discrepancy_table(study, a, vi));
    }
    out
}

/// The measures of the runs of variant `ki` of variation `vi`.
fn variant_runs<'a>(study: &Study, a: &'a Analysis, vi: usize, ki: usize) -> Vec<&'a RunMeasures> {
    study
        .runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.variant == Some((vi, ki)))
        .map(|(i, _)| &a.runs[i])
        .collect()
}

/// `runs.csv`: one line per run.
fn runs_table(a: &Analysis) -> Csv {
    let joints: Vec<String> = a
        .runs
        .iter()
        .find(|r| !r.peak_bw.is_empty())
        .map(|r| r.peak_bw.iter().map(|p| p.0.clone()).collect())
        .unwrap_or_default();
    let mut header: Vec<String> = [
        "run",
        "model",
        "trial",
        "variation",
        "variant",
        "value",
        "criterion",
        "design",
        "status",
        "frames",
        "frames_solved",
        "frames_unsolved",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for j in &joints {
        header.push(format!("peak_{j}_BW"));
    }
    for h in [
        "active_muscles_min",
        "active_muscles_max",
        "active_muscles_mean",
        "vs_baseline_abs_median_BW",
        "vs_baseline_abs_max_BW",
        "vs_baseline_rel_rms",
        "vs_measured_abs_median_BW",
        "vs_measured_abs_max_BW",
        "vs_measured_rel_rms",
    ] {
        header.push(h.into());
    }
    let rows = a
        .runs
        .iter()
        .map(|r| {
            let mut row = vec![
                r.id.clone(),
                r.model.clone(),
                r.trial.clone(),
                r.variation.clone(),
                r.variant.clone(),
                num(r.value),
                r.criterion.clone(),
                r.design.clone(),
                r.status.clone(),
                r.frames.to_string(),
                r.frames_solved.to_string(),
                r.frames_unsolved.to_string(),
            ];
            for j in &joints {
                row.push(num(peak_of(r, j)));
            }
            row.push(r.active_muscles_min.to_string());
            row.push(r.active_muscles_max.to_string());
            row.push(num(Some(r.active_muscles_mean)));
            row.push(num(r.vs_baseline_abs_bw.map(|q| q[2])));
            row.push(num(r.vs_baseline_abs_bw.map(|q| q[4])));
            row.push(num(r.vs_baseline_rel_rms));
            row.push(num(r.vs_measured_abs_bw.map(|q| q[2])));
            row.push(num(r.vs_measured_abs_bw.map(|q| q[4])));
            row.push(num(r.vs_measured_rel_rms));
            row
        })
        .collect();
    Csv {
        id: "runs".into(),
        title: "Every run: peak contact forces, active muscles, discrepancies (2.6.12), over the solved frames (frames_unsolved: left out of every measure)".into(),
        header,
        rows,
    }
}

/// A criteria variation's tables: Tab 3.2 (mean relative RMS per criterion and model), Tab
/// 3.3 (CPU time per run) and, with OrthoLoad data, the peak force against it.
fn criteria_tables(study: &Study, a: &Analysis, vi: usize, out: &mut Vec<Csv>) {
    let v = &study.variations[vi];
    let of = |ki: usize| variant_runs(study, a, vi, ki);
    let has_measured = study.trials.iter().any(|t| t.measured.is_some());
    // each variant's criterion (the baseline's where it names none) and its runs
    let criteria: Vec<(&spec::CriterionRow, Vec<&RunMeasures>)> = v
        .variants
        .iter()
        .enumerate()
        .map(|(ki, k)| (k.criterion.as_ref().unwrap_or(&study.baseline), of(ki)))
        .collect();
    // Tab 3.2: mean over trials of the relative RMS, per criterion and model
    let mut header = vec!["criterion".to_string(), "design".to_string()];
    header.extend(study.models.iter().map(|m| m.0.clone()));
    let rows = criteria
        .iter()
        .map(|(c, rs)| {
            let mut row = vec![c.criterion.clone(), c.design.clone()];
            for (ml, _) in &study.models {
                let vals: Vec<f64> = rs
                    .iter()
                    .filter(|r| &r.model == ml)
                    .filter_map(|r| {
                        if has_measured {
                            r.vs_measured_rel_rms
                        } else {
                            r.vs_baseline_rel_rms
                        }
                    })
                    .collect();
                row.push(num((!vals.is_empty()).then(|| mean_std(&vals).0)));
            }
            row
        })
        .collect();
    out.push(Csv {
        id: format!("tab3_2_{}", v.name),
        title: format!(
            "Tab 3.2: mean relative RMS (Eqn 2.43) of the {} contact force against {}",
            study.joint,
            if has_measured {
                "the measured force".to_string()
            } else {
                format!(
                    "the baseline run ({} {})",
                    study.baseline.criterion, study.baseline.design
                )
            }
        ),
        header,
        rows,
    });
    // Tab 3.3: CPU time per run
    let rows = criteria
        .iter()
        .map(|(c, rs)| {
            let t: Vec<f64> = rs.iter().filter_map(|r| r.cpu_seconds).collect();
            let frames: Vec<usize> = rs.iter().map(|r| r.frames).collect();
            let (m, s) = mean_std(&t);
            vec![
                c.criterion.clone(),
                c.design.clone(),
                t.len().to_string(),
                frames.iter().max().copied().unwrap_or(0).to_string(),
                format!("{m:.4}"),
                format!("{s:.4}"),
            ]
        })
        .collect();
    out.push(Csv {
        id: format!("tab3_3_cpu_time_{}", v.name),
        title: "Tab 3.3: CPU time of the recruitment per run (s), mean and std over the runs"
            .into(),
        header: [
            "criterion",
            "design",
            "runs",
            "frames_per_run",
            "cpu_mean_s",
            "cpu_std_s",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    });
    if let Some(o) = &a.orthoload {
        let v5: Vec<f64> = o.iter().map(|x| x.1).collect();
        let q = measures::five_numbers(&v5).unwrap_or([f64::NAN; 5]);
        let rows = v
            .variants
            .iter()
            .enumerate()
            .flat_map(|(ki, k)| {
                let c = k
                    .criterion
                    .clone()
                    .unwrap_or_else(|| study.baseline.clone());
                of(ki)
                    .into_iter()
                    .map(|r| {
                        let p = peak_of(r, &study.joint);
                        vec![
                            c.criterion.clone(),
                            c.design.clone(),
                            r.model.clone(),
                            r.trial.clone(),
                            num(p),
                            format!("{:.4}", q[0]),
                            format!("{:.4}", q[2]),
                            format!("{:.4}", q[4]),
                            p.map_or(String::new(), |p| (p >= q[0] && p <= q[4]).to_string()),
                        ]
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        out.push(Csv {
            id: format!("peak_vs_orthoload_{}", v.name),
            title: format!("Peak {} contact force per criterion against the in vivo level-walking peaks of {} OrthoLoad patients (BW)", study.joint, o.len()),
            header: ["criterion", "design", "model", "trial", "peak_BW", "orthoload_min_BW", "orthoload_median_BW", "orthoload_max_BW", "within_range"].iter().map(|s| s.to_string()).collect(),
            rows,
        });
    }
}

/// Active muscles over time of a variation's runs, one table per trial (Figs 3.7, 3.14).
fn active_muscles_tables(study: &Study, a: &Analysis, vi: usize, out: &mut Vec<Csv>) {
    let v = &study.variations[vi];
    for (ti, t) in study.trials.iter().enumerate() {
        let cols: Vec<usize> = (0..study.runs.len())
            .filter(|&i| {
                study.runs[i].trial == ti
                    && matches!(study.runs[i].variant, Some((w, _)) if w == vi)
                    && a.data[i].is_some()
            })
            .collect();
        let Some(first) = cols.first().and_then(|&i| a.data[i].as_ref()) else {
            continue;
        };
        let mut header = vec!["time_s".to_string()];
        header.extend(
            cols.iter()
                .map(|&i| format!("{} {}", a.runs[i].model, a.runs[i].variant)),
        );
        let rows = (0..first.times.len())
            .map(|f| {
                let mut row = vec![format!("{:.6}", first.times[f])];
                for &i in &cols {
                    let d = a.data[i].as_ref().expect("filtered above");
                    row.push(match (d.solved.get(f), d.active_muscles.get(f)) {
                        (Some(true), Some(n)) => n.to_string(),
                        _ => String::new(),
                    });
                }
                row
            })
            .collect();
        out.push(Csv {
            id: format!("active_muscles_{}_{}", v.name, t.name),
            title: format!(
                "{}: number of active muscles per frame, trial {} (empty: frame not solved)",
                v.name, t.name
            ),
            header,
            rows,
        });
    }
}

/// A variation's discrepancies per variant and model (Figs 3.5, 3.11, 3.17, 3.19).
fn discrepancy_table(study: &Study, a: &Analysis, vi: usize) -> Csv {
    let v = &study.variations[vi];
    let of = |ki: usize| variant_runs(study, a, vi, ki);
    let mut rows = Vec::new();
    for (ki, k) in v.variants.iter().enumerate() {
        for (ml, _) in &study.models {
            for (what, pick) in [("baseline", 0), ("measured", 1)] {
                let runs = of(ki);
                let runs: Vec<_> = runs.iter().filter(|r| &r.model == ml).collect();
                let unsolved: usize = runs.iter().map(|r| r.frames_unsolved).sum();
                let abs: Vec<f64> = runs
                    .iter()
                    .flat_map(|r| {
                        if pick == 0 {
                            r.abs_vs_baseline.clone()
                        } else {
                            r.abs_vs_measured.clone()
                        }
                    })
                    .collect();
                if let Some(q) = measures::five_numbers(&abs) {
                    let mut row = vec![
                        k.label.clone(),
                        num(k.value),
                        ml.clone(),
                        what.to_string(),
                        abs.len().to_string(),
                        unsolved.to_string(),
                    ];
                    row.extend(q.iter().map(|x| format!("{x:.6}")));
                    rows.push(row);
                }
            }
        }
    }
    Csv {
        id: format!("discrepancy_{}", v.name),
        title: format!("{}: absolute discrepancy (Eqn 2.41) of the {} contact force against the baseline or the measured force, BW, over the frames both solved (frames_unsolved: the runs' frames not solved, left out)", v.name, study.joint),
        header: ["variant", "value", "model", "against", "frames", "frames_unsolved", "min_BW", "q25_BW", "median_BW", "q75_BW", "max_BW"].iter().map(|s| s.to_string()).collect(),
        rows,
    }
}

#[derive(Serialize)]
struct StudySummary<'a> {
    title: &'a str,
    joint: &'a str,
    baseline: &'a spec::CriterionRow,
    models: Vec<&'a str>,
    trials: Vec<&'a str>,
    n_runs: usize,
    n_failed: usize,
    orthoload_peaks_bw: Option<&'a Vec<(String, f64)>>,
    runs: &'a [RunMeasures],
}

fn write_outputs(study: &Study, a: &Analysis, out: &Path) -> Result<()> {
    let tdir = out.join("tables");
    std::fs::create_dir_all(&tdir).with_context(|| format!("creating {}", tdir.display()))?;
    for t in tables(study, a) {
        let p = tdir.join(format!("{}.csv", t.id));
        write_atomic(&p, t.text().as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let s = StudySummary {
        title: &study.title,
        joint: &study.joint,
        baseline: &study.baseline,
        models: study.models.iter().map(|m| m.0.as_str()).collect(),
        trials: study.trials.iter().map(|t| t.name.as_str()).collect(),
        n_runs: a.runs.len(),
        n_failed: a.runs.iter().filter(|r| r.status != "ok").count(),
        orthoload_peaks_bw: a.orthoload.as_ref(),
        runs: &a.runs,
    };
    let p = out.join("study_summary.json");
    write_atomic(&p, serde_json::to_string_pretty(&s)?.as_bytes())
        .with_context(|| format!("writing {}", p.display()))
}
