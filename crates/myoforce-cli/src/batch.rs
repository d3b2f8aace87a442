//! `myoforce batch MANIFEST.toml`: independent trials, each what `run` does
//! (`myoforce_trial::batch`), in parallel on a thread pool of `--jobs` threads; one results folder
//! per trial (`OUT/<name>`), a progress bar on stderr, and `OUT/batch_summary.json`. A trial
//! that fails (or panics) is reported and the others go on. Each trial runs on one thread from
//! start to end, so its results are the same bits whatever `--jobs` is.
//!
//! The manifest (README.md, Commands) is read by `myoforce_trial::manifest`.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use myoforce_trial::batch::{batch_summary, run_batch_trial, write_batch_summary, TrialRecord};
use myoforce_trial::manifest::{read_manifest, BatchTrial};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// Every trial's options and results folder checked before any trial runs
/// (`myoforce_trial::batch::check_trials`): refused with one message naming each.
fn check_trials(manifest: &Path, out: &Path, trials: &[BatchTrial]) -> Result<()> {
    myoforce_trial::batch::check_trials(manifest, out, trials)
        .map_err(|message| crate::Refused(message).into())
}

/// `myoforce batch`; the exit code (3 when a trial has frames that could not be solved).
pub fn run(manifest: &Path, jobs: Option<usize>, out: &Path) -> Result<i32> {
    let start = Instant::now();
    let trials = read_manifest(manifest, out)?;
    if jobs == Some(0) {
        return Err(crate::Refused("--jobs must be at least 1".into()).into());
    }
    check_trials(manifest, out, &trials)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    // an earlier batch's summary would describe folders this batch replaces
    let summary_path = out.join("batch_summary.json");
    if summary_path.exists() {
        std::fs::remove_file(&summary_path)
            .with_context(|| format!("removing {}", summary_path.display()))?;
    }
    let bar = ProgressBar::new(trials.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let records: Vec<TrialRecord> = pool.install(|| {
        trials
            .par_iter()
            .map(|t| {
                let name = &t.name;
                let r = run_batch_trial(t, &mut crate::warn);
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
    let summary = batch_summary(manifest, records, start.elapsed().as_secs_f64());
    let n_failed = summary.n_failed;
    let path = write_batch_summary(out, &summary)
        .with_context(|| format!("writing {}", out.join("batch_summary.json").display()))?;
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
    let unsolved = summary
        .trials
        .iter()
        .filter(|r| r.frames.is_some_and(|n| r.frames_solved < n))
        .count();
    if unsolved > 0 {
        println!(
            "{unsolved} of {} trials have frames that could not be solved (exit code 3); see each trial's summary.json",
            summary.n_trials
        );
        return Ok(crate::EXIT_UNSOLVED);
    }
    Ok(crate::EXIT_OK)
}
