//! The study's report as data for `myoforce-report`: joint contact force over the trial
//! against the baseline or the measured force (Figs 3.4, 3.6, 3.10, 3.16, 3.18), box plots of
//! the discrepancies per variant and subject (Figs 3.5, 3.9, 3.11, 3.17, 3.19), active
//! muscles over time (Figs 3.7, 3.14) and muscle activity against EMG (Fig 3.15).

use super::{measures, Analysis, Study};
use myoforce_io::storage::Storage;
use myoforce_report::{BoxFigure, Figure, LineFigure, Report, Section, Series, Table};

/// x values of a run's frames: percent of the analysed span, or time (s).
fn x_axis(study: &Study, trial: usize, times: &[f64]) -> (Vec<f64>, String) {
    if study.trials[trial].cycle_axis && times.len() > 1 {
        let (t0, t1) = (times[0], times[times.len() - 1]);
        (
            times.iter().map(|t| (t - t0) / (t1 - t0) * 100.0).collect(),
            "gait cycle (%)".into(),
        )
    } else {
        (times.to_vec(), "time (s)".into())
    }
}

/// Where the first stance phase ends, in x units.
fn stance_end(stance: &[bool], x: &[f64]) -> Option<f64> {
    let first = stance.iter().position(|s| *s)?;
    let end = stance[first..].iter().position(|s| !*s)? + first;
    x.get(end).copied()
}

fn fig_id(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A curve over the solved frames: a frame not solved is a gap in it (NaN), and the legend
/// says how many there are.
fn solved_series(
    label: String,
    x: &[f64],
    y: impl Iterator<Item = f64>,
    solved: &[bool],
) -> Series {
    let ys: Vec<f64> = y
        .zip(solved)
        .map(|(y, s)| if *s { y } else { f64::NAN })
        .collect();
    let missing = solved.iter().filter(|s| !**s).count();
    Series {
        label: if missing > 0 {
            format!("{label} ({missing} frames not solved: gaps)")
        } else {
            label
        },
        x: x[..ys.len().min(x.len())].to_vec(),
        y: ys,
    }
}

/// What the groups of a variation's box plot are.
fn kind_axis(kind: &str) -> &'static str {
    match kind {
        "criteria" => "criterion, design variables",
        "shift" => "shift parameter x_s (-)",
        "grf_scale" => "ground reaction force scaled by (-)",
        "grf_component" => "ground reaction component (lab frame) scaled by (-)",
        "muscle_point" => "path point moved along its body's axis (cm)",
        "pcsa" => "PCSA scaled by (-)",
        "sigma_max" => "sigma_max (MPa)",
        _ => "variant",
    }
}

/// The study's report: the baseline, one section per variation, the tables.
pub fn build(study: &Study, a: &Analysis) -> Report {
    let mut sections = vec![baseline_section(study, a)];
    for vi in 0..study.variations.len() {
        sections.push(variation_section(study, a, vi));
    }
    sections.push(tables_section(study, a));
    Report {
        title: study.title.clone(),
        sections,
    }
}

/// The baseline against the measured force, per model and trial (Fig 3.6).
fn baseline_section(study: &Study, a: &Analysis) -> Section {
    let j = &study.joint;
    let mut base = Section {
        heading: format!("Baseline: {} {}", study.baseline.criterion, study.baseline.design),
        text: vec![format!(
            "{} contact force (load of the joint on its distal body, lab frame) of every model and trial with the baseline criterion; measured forces where the trial has them.",
            j
        )],
        ..Default::default()
    };
    for (i, r) in study.runs.iter().enumerate() {
        if r.variant.is_some() {
            continue;
        }
        let Some(d) = &a.data[i] else { continue };
        let (x, xl) = x_axis(study, r.trial, &d.times);
        let mut series = Vec::new();
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            series.push(solved_series(
                format!("{c} calculated"),
                &x,
                d.joint_force_bw.iter().map(|v| v[k]),
                &d.solved,
            ));
        }
        series.push(solved_series(
            "magnitude calculated".into(),
            &x,
            d.joint_force_bw.iter().map(measures::norm),
            &d.solved,
        ));
        if let Some(m) = &a.measured[r.model][r.trial] {
            let ok: Vec<bool> = m.iter().map(|v| v.is_some()).collect();
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                series.push(solved_series(
                    format!("{c} measured"),
                    &x,
                    m.iter().map(|v| v.map_or(f64::NAN, |v| v[k])),
                    &ok,
                ));
            }
        }
        base.figures.push(Figure::Line(LineFigure {
            id: fig_id(&format!("baseline_{}", r.id)),
            title: format!(
                "{}: {} contact force, {}",
                r.id, j, study.baseline.criterion
            ),
            x_label: xl,
            y_label: format!("{j} contact force (BW)"),
            series,
            stance_end: stance_end(&a.stance[r.model][r.trial], &x),
        }));
    }
    base
}

/// A variation's section: per model and trial its force (and active muscles, EMG) figures,
/// then its box plots.
fn variation_section(study: &Study, a: &Analysis, vi: usize) -> Section {
    let v = &study.variations[vi];
    let mut sec = Section {
        heading: format!("Variation {} ({})", v.name, v.kind),
        ..Default::default()
    };
    for mi in 0..study.models.len() {
        for ti in 0..study.trials.len() {
            variation_trial_figures(study, a, vi, mi, ti, &mut sec.figures);
        }
    }
    variation_box_figures(study, a, vi, &mut sec.figures);
    sec
}

/// A variation's figures of one model and trial: the contact force magnitude per variant
/// against the measured force (or the baseline), the number of active muscles (criteria and
/// shift), and muscle activity against EMG where the trial has it.
fn variation_trial_figures(
    study: &Study,
    a: &Analysis,
    vi: usize,
    mi: usize,
    ti: usize,
    figures: &mut Vec<Figure>,
) {
    let (v, j) = (&study.variations[vi], &study.joint);
    let (ml, t) = (&study.models[mi].0, &study.trials[ti]);
    let runs: Vec<usize> = (0..study.runs.len())
        .filter(|&i| {
            study.runs[i].model == mi
                && study.runs[i].trial == ti
                && matches!(study.runs[i].variant, Some((w, _)) if w == vi)
        })
        .collect();
    let b = super::baseline_index(study, mi, ti);
    let Some(bd) = &a.data[b] else { return };
    let (x, xl) = x_axis(study, ti, &bd.times);
    let se = stance_end(&a.stance[mi][ti], &x);
    let mut force = Vec::new();
    let mut active = Vec::new();
    if let Some(m) = &a.measured[mi][ti] {
        // a gap where there is no measurement
        force.push(Series {
            label: "measured".into(),
            x: x[..m.len().min(x.len())].to_vec(),
            y: m.iter()
                .take(x.len())
                .map(|v| v.map_or(f64::NAN, |v| measures::norm(&v)))
                .collect(),
        });
    } else {
        force.push(solved_series(
            "baseline".into(),
            &x,
            bd.joint_force_bw.iter().map(measures::norm),
            &bd.solved,
        ));
    }
    for &i in &runs {
        let Some(d) = &a.data[i] else { continue };
        let label = match study.runs[i].variant {
            Some((w, k)) => study.variations[w].variants[k].legend.clone(),
            None => a.runs[i].variant.clone(),
        };
        force.push(solved_series(
            label.clone(),
            &x,
            d.joint_force_bw.iter().map(measures::norm),
            &d.solved,
        ));
        active.push(solved_series(
            label,
            &x,
            d.active_muscles.iter().map(|n| *n as f64),
            &d.solved,
        ));
    }
    let id = fig_id(&format!("{}_{ml}_{}", v.name, t.name));
    figures.push(Figure::Line(LineFigure {
        id: format!("{id}_force"),
        title: format!("{ml} {}: {j} contact force magnitude per variant", t.name),
        x_label: xl.clone(),
        y_label: format!("{j} contact force (BW)"),
        series: force,
        stance_end: se,
    }));
    if matches!(v.kind, "criteria" | "shift") {
        figures.push(Figure::Line(LineFigure {
            id: format!("{id}_active"),
            title: format!("{ml} {}: number of active muscles", t.name),
            x_label: xl.clone(),
            y_label: "active muscles (-)".into(),
            series: active,
            stance_end: se,
        }));
    }
    if let Some(e) = &t.emg {
        if let Some(f) = emg_figure(e, &runs, a, study, &x, &xl, se, &id) {
            figures.push(f);
        }
    }
}

/// A variation's box plots of the discrepancies against the baseline and the measured force:
/// per variant (all models), and per model where there are several.
fn variation_box_figures(study: &Study, a: &Analysis, vi: usize, figures: &mut Vec<Figure>) {
    let (v, j) = (&study.variations[vi], &study.joint);
    for against in ["baseline", "measured"] {
        let pick = |r: &super::RunMeasures| {
            if against == "baseline" {
                r.abs_vs_baseline.clone()
            } else {
                r.abs_vs_measured.clone()
            }
        };
        let groups: Vec<(String, Vec<f64>)> = v
            .variants
            .iter()
            .enumerate()
            .map(|(ki, k)| {
                let s: Vec<f64> = (0..study.runs.len())
                    .filter(|&i| study.runs[i].variant == Some((vi, ki)))
                    .flat_map(|i| pick(&a.runs[i]))
                    .collect();
                (k.legend.clone(), s)
            })
            .filter(|g| !g.1.is_empty())
            .collect();
        if groups.is_empty() {
            continue;
        }
        figures.push(Figure::Box(BoxFigure {
            id: fig_id(&format!("{}_box_{against}", v.name)),
            title: format!("{}: discrepancy of the {j} contact force against the {against} (all models and trials)", v.name),
            x_label: kind_axis(v.kind).into(),
            y_label: "absolute difference, Eqn 2.41 (BW)".into(),
            groups,
        }));
        let per_model: Vec<(String, Vec<f64>)> = study
            .models
            .iter()
            .enumerate()
            .map(|(mi, (ml, _))| {
                let s: Vec<f64> = (0..study.runs.len())
                    .filter(|&i| {
                        study.runs[i].model == mi
                            && matches!(study.runs[i].variant, Some((w, _)) if w == vi)
                    })
                    .flat_map(|i| pick(&a.runs[i]))
                    .collect();
                (ml.clone(), s)
            })
            .filter(|g| !g.1.is_empty())
            .collect();
        if per_model.len() > 1 {
            figures.push(Figure::Box(BoxFigure {
                id: fig_id(&format!("{}_box_{against}_by_model", v.name)),
                title: format!(
                    "{}: discrepancy against the {against} per subject (all variants)",
                    v.name
                ),
                x_label: "subject".into(),
                y_label: "absolute difference, Eqn 2.41 (BW)".into(),
                groups: per_model,
            }));
        }
    }
}

/// The study's tables (those of its CSV files but the runs and the active muscles).
fn tables_section(study: &Study, a: &Analysis) -> Section {
    let mut tsec = Section {
        heading: "Tables".into(),
        ..Default::default()
    };
    for t in super::tables(study, a) {
        if t.id == "runs" || t.id.starts_with("active_muscles_") {
            continue;
        }
        tsec.tables.push(Table {
            id: t.id,
            title: t.title,
            header: t.header,
            rows: t.rows,
        });
    }
    tsec
}

/// Activity of the EMG's muscles per variant against the measured EMG (Fig 3.15).
#[allow(clippy::too_many_arguments)]
fn emg_figure(
    e: &super::spec::Emg,
    runs: &[usize],
    a: &Analysis,
    study: &Study,
    x: &[f64],
    xl: &str,
    se: Option<f64>,
    id: &str,
) -> Option<Figure> {
    let emg = match Storage::read(&e.file) {
        Ok(t) => t,
        Err(err) => {
            eprintln!("warning: EMG not shown: {err}");
            return None;
        }
    };
    let mut series = Vec::new();
    let t0 = a.data[runs[0]].as_ref()?.times.clone();
    for (muscle, column) in &e.muscles {
        if let Some(c) = emg.column(column) {
            let y: Vec<f64> = t0
                .iter()
                .map(|t| measures::interpolate(&emg.times, c, *t).unwrap_or(f64::NAN))
                .collect();
            let ok: Vec<bool> = y.iter().map(|v| v.is_finite()).collect();
            series.push(solved_series(
                format!("{muscle} EMG"),
                x,
                y.into_iter(),
                &ok,
            ));
        } else {
            eprintln!("warning: {}: no EMG column '{column}'", e.file.display());
        }
        for &i in runs {
            let r = &study.runs[i];
            let Ok(act) = Storage::read_results(&r.entry.out.join("activations.sto")) else {
                continue;
            };
            if let (Some(c), Some(d)) = (act.column(muscle), &a.data[i]) {
                series.push(solved_series(
                    format!("{muscle} {}", a.runs[i].variant),
                    x,
                    c.iter().copied(),
                    &d.solved,
                ));
            }
        }
    }
    Some(Figure::Line(LineFigure {
        id: format!("{id}_emg"),
        title: "muscle activity against EMG".into(),
        x_label: xl.to_string(),
        y_label: "activity (-)".into(),
        series,
        stance_end: se,
    }))
}

/// Per baseline run of a trial with measured knee forces: predicted and measured total,
/// medial and lateral knee force (BW) over time, stance marked; a section in the report.
pub fn knee_figures(
    study: &Study,
    a: &Analysis,
    results: &[super::knee::KneeResult],
    measured: &[(usize, super::knee::KneeSeries)],
    rep: &mut Report,
) {
    let Some(k) = &study.knee else { return };
    let mut sec = Section {
        heading: "Knee contact force against the implant's measured loads".into(),
        text: vec![format!(
            "Total axial force (minus the {} reaction on the {} along its long axis) and the medial and lateral forces of a two-contact-point knee ({} mm apart), predicted with the baseline criterion, against the measured loads. Errors of every run are in tables/knee_contact.csv.",
            k.joint, k.child, k.spacing_m * 1000.0
        )],
        ..Default::default()
    };
    for res in results {
        let r = &study.runs[res.run];
        if r.variant.is_some() {
            continue;
        }
        let Some((_, m)) = measured.iter().find(|(ti, _)| *ti == r.trial) else {
            continue;
        };
        let bw = k.body_weight_n.unwrap_or(
            a.data[res.run]
                .as_ref()
                .map_or(f64::NAN, |d| d.body_weight_n),
        );
        let p = &res.predicted;
        let (t0, t1) = (p.times[0], p.times[p.times.len() - 1]);
        let mut series = Vec::new();
        for (c, name) in super::knee::COMPONENTS.iter().enumerate() {
            series.push(solved_series(
                format!("{name} predicted"),
                &p.times,
                p.f[c].iter().map(|v| v / bw),
                &res.solved,
            ));
            let keep: Vec<bool> = m.times.iter().map(|t| *t >= t0 && *t <= t1).collect();
            series.push(solved_series(
                format!("{name} measured"),
                &m.times,
                m.f[c].iter().map(|v| v / bw),
                &keep,
            ));
        }
        let x_stance = a.stance[r.model][r.trial].clone();
        sec.figures.push(Figure::Line(LineFigure {
            id: fig_id(&format!("knee_{}", r.id)),
            title: format!("{}: knee contact force, {}", r.id, study.baseline.criterion),
            x_label: "time (s)".into(),
            y_label: "knee contact force (BW)".into(),
            series,
            stance_end: stance_end(&x_stance, &p.times),
        }));
    }
    rep.sections.push(sec);
}
