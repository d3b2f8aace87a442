//! A study's runs checked before any of them starts (refused, exit 2, with the study file,
//! its `[[section]]` or key, and what to fix): every run's options and results folder, and per
//! model x trial, assembled once as its baseline run is (model, loads, actuators, motion): the
//! study's `joint`, the `[knee]` joint and body, the trial's `grf` and `stance_loads`, its EMG
//! muscles, every variant's change (muscles, path points, loads), the cutting planes' bodies
//! and a shift file's muscles.

use super::spec::{refuse, Study};
use anyhow::Result;
use myoforce::ModelBuilder;
use std::path::Path;
use std::sync::Mutex;

/// The edit distance of two names (insertions, deletions, substitutions), for suggestions.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(here + 1);
            prev = here;
        }
    }
    row[b.len()]
}

/// Why `name` is not among `names` (a `what` of model `model`): the nearest name, and the
/// names (the first 12 of more).
pub fn unknown(what: &str, name: &str, model: &str, names: &[&str]) -> String {
    not_among(
        &format!("'{name}' is not {what} of model '{model}'"),
        name,
        names,
    )
}

/// `s` (that `name` is unknown) with the nearest of `names` and the names (the first 12 of
/// more).
pub fn not_among(s: &str, name: &str, names: &[&str]) -> String {
    let mut s = s.to_string();
    let lower = name.to_lowercase();
    let containing = names
        .iter()
        .find(|n| !lower.is_empty() && n.to_lowercase().contains(&lower));
    let nearest = names
        .iter()
        .map(|n| (distance(&lower, &n.to_lowercase()), *n))
        .min()
        .filter(|(d, _)| *d <= (name.len() / 3).max(2))
        .map(|(_, n)| n);
    if let Some(n) = containing.copied().or(nearest) {
        s.push_str(&format!("; did you mean '{n}'?"));
    }
    if names.is_empty() {
        s.push_str(" (it has none)");
    } else if names.len() <= 12 {
        s.push_str(&format!(" (it has: {})", names.join(", ")));
    } else {
        s.push_str(&format!(
            " (it has {}: {}, ...)",
            names.len(),
            names[..12].join(", ")
        ));
    }
    s
}

/// The first problem of the study's names on the assembled model `b` of model `mi` and trial
/// `ti`, as (place in the study file, problem).
fn names_on_model(
    study: &Study,
    mi: usize,
    ti: usize,
    b: &ModelBuilder,
) -> Option<(String, String)> {
    let model = &study.models[mi].0;
    let trial = &study.trials[ti];
    let joints: Vec<&str> = b.joints.iter().map(|j| j.name.as_str()).collect();
    let bodies: Vec<&str> = b.bodies.iter().map(|j| j.name.as_str()).collect();
    let loads: Vec<&str> = b.external_loads.iter().map(|l| l.name.as_str()).collect();
    let muscles: Vec<&str> = b.muscles.iter().map(|m| m.name.as_str()).collect();
    let missing = |name: &str, names: &[&str]| !names.contains(&name);
    if missing(&study.joint, &joints) {
        return Some((
            "joint".into(),
            unknown("a joint", &study.joint, model, &joints),
        ));
    }
    if let Some(k) = &study.knee {
        if missing(&k.joint, &joints) {
            return Some((
                "[knee] joint".into(),
                unknown("a joint", &k.joint, model, &joints),
            ));
        }
        if missing(&k.child, &bodies) {
            return Some((
                "[knee] child".into(),
                unknown("a body", &k.child, model, &bodies),
            ));
        }
    }
    let place = format!("[[trial]] '{}'", trial.name);
    for (key, names) in [("grf", &trial.grf), ("stance_loads", &trial.stance_loads)] {
        if let Some(n) = names.iter().find(|n| missing(n, &loads)) {
            return Some((
                format!("{place}, {key}"),
                unknown("an external load", n, model, &loads),
            ));
        }
    }
    if let Some(e) = &trial.emg {
        if let Some(m) = e.muscles.keys().find(|m| missing(m, &muscles)) {
            return Some((
                format!("{place}, emg muscles"),
                unknown("a muscle", m, model, &muscles),
            ));
        }
    }
    for v in &study.variations {
        for k in &v.variants {
            if let Err(e) = k.edit.apply(&mut b.clone(), &trial.grf) {
                return Some((
                    format!("[[variation]] '{}'", v.name),
                    format!("on model '{model}': {e:#}"),
                ));
            }
        }
    }
    None
}

/// Every run's options and results folder, each problem once with the runs it concerns.
fn options(study: &Study, path: &Path) -> Result<()> {
    let mut problems: Vec<(String, Vec<&str>)> = Vec::new();
    for r in &study.runs {
        let problem = match &r.entry.problem {
            Some(p) => Some(p.clone()),
            None => r
                .entry
                .spec
                .settings
                .validate()
                .err()
                .map(|e| e.to_string())
                .or_else(|| {
                    myoforce_io::results_folder::check(&r.entry.out)
                        .err()
                        .map(|e| e.to_string())
                }),
        };
        if let Some(p) = problem {
            match problems.iter_mut().find(|(q, _)| *q == p) {
                Some((_, ids)) => ids.push(&r.id),
                None => problems.push((p, vec![&r.id])),
            }
        }
    }
    if problems.is_empty() {
        return Ok(());
    }
    let text: Vec<String> = problems
        .iter()
        .map(|(p, ids)| match ids.len() {
            1 => format!("{p} (run {})", ids[0]),
            n => format!("{p} ({n} runs: {}, ...)", ids[0]),
        })
        .collect();
    Err(refuse(path, "the runs' options", text.join("; ")))
}

/// Checks the study's runs; writes nothing.
pub fn check(study: &Study, path: &Path, out: &Path) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(refuse(
            path,
            "--out",
            format!("{} is a file, not a folder", out.display()),
        ));
    }
    options(study, path)?;
    for (mi, (ml, _)) in study.models.iter().enumerate() {
        for (ti, t) in study.trials.iter().enumerate() {
            let Some(run) = study
                .runs
                .iter()
                .find(|r| r.model == mi && r.trial == ti && r.variant.is_none())
            else {
                continue;
            };
            let found: Mutex<Option<(String, String)>> = Mutex::new(None);
            let edit = |b: &mut ModelBuilder| match names_on_model(study, mi, ti, b) {
                None => Ok(()),
                Some(p) => {
                    let text = p.1.clone();
                    if let Ok(mut f) = found.lock() {
                        *f = Some(p);
                    }
                    Err(text)
                }
            };
            let assembled =
                myoforce_trial::Trial::assemble(&run.entry.spec, Some(&edit), &mut |_| {});
            if let Some((place, problem)) = found.lock().ok().and_then(|mut f| f.take()) {
                return Err(refuse(path, &place, problem));
            }
            let here = format!("model '{ml}', [[trial]] '{}'", t.name);
            let trial = assembled.map_err(|e| refuse(path, &here, e))?;
            trial.cuts().map_err(|e| refuse(path, &here, e))?;
            trial.shift().map_err(|e| refuse(path, &here, e))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_name_is_suggested_and_the_names_listed() {
        assert_eq!(distance("hipp", "hip"), 1);
        assert_eq!(distance("", "knee"), 4);
        assert_eq!(distance("kitten", "sitting"), 3);
        let s = unknown("a joint", "hipp", "HSR", &["pelvis_ground", "hip", "knee"]);
        assert_eq!(
            s,
            "'hipp' is not a joint of model 'HSR'; did you mean 'hip'? (it has: pelvis_ground, hip, knee)"
        );
        let s = unknown("a joint", "elbow", "HSR", &["hip", "knee"]);
        assert!(!s.contains("did you mean"), "{s}");
    }
}
