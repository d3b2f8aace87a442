//! Knee contact forces against an instrumented knee's measured loads.
//!
//! Predicted: the knee joint's reaction on the tibia in the tibia's frame (`joint_reactions.sto`,
//! `J_on_C_in_C_*`, about the joint centre). The total axial force is minus its component
//! along the tibia's long axis (compression positive, what the implant's load cells sum).
//! The medial and lateral forces are those of a two-contact-point knee: two axial forces at
//! ±d/2 along the tibia's medio-lateral axis from the joint centre carry the axial force and
//! the frontal-plane moment m (about the antero-posterior axis):
//! F_med + F_lat = F, (d/2) (F_lat - F_med) = s m, so F_med = F/2 - s m/d,
//! F_lat = F/2 + s m/d, with s = +1 when the medio-lateral axis points laterally (the right
//! knee of an OpenSim model: +z lateral) and -1 when it points medially (the left knee).
//!
//! Measured: the Grand Challenge layout (`Time(sec),PM,AM,AL,PL,...` in lbf; total = sum,
//! medial/lateral by the linear split of the AnyBody repository's eKneeData.any) or plain
//! columns; time-aligned by a frame offset at the C3D's point rate.

use super::measures::interpolate;
use anyhow::{bail, Context, Result};
use myoforce_io::storage::Storage;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// N per lbf.
pub const LBF_N: f64 = 4.4482216;

/// The study's `[knee]` table: which joint, the contact geometry, the body weight.
#[derive(Deserialize, Clone, Debug, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KneeSpec {
    pub joint: String,
    pub child: String,
    /// medio-lateral spacing of the two contact points (m)
    pub spacing_m: f64,
    /// +1: the child's z axis points laterally (right knee), -1: medially (left knee)
    #[serde(default = "one")]
    pub lateral_z: f64,
    /// the long axis (0 x, 1 y, 2 z) and the antero-posterior axis of the child frame
    #[serde(default = "axis_y")]
    pub long_axis: usize,
    /// the body weight the errors are expressed in (N); default: each run's own
    pub body_weight_n: Option<f64>,
}

fn one() -> f64 {
    1.0
}
fn axis_y() -> usize {
    1
}

/// A trial's measured knee forces.
#[derive(Deserialize, Clone, Debug, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KneeMeasured {
    pub file: PathBuf,
    /// "grand_challenge" (PM, AM, AL, PL in lbf) or "columns"
    #[serde(default = "gc")]
    pub layout: String,
    /// the file's row k is the C3D's point frame k + frame_offset (0-based)
    #[serde(default)]
    pub frame_offset: i64,
    /// the point rate (Hz) the rows are counted at; default: the file's own time column
    pub rate_hz: Option<f64>,
    /// columns layout: the names of total, medial and lateral, and their unit ("N", "lbf")
    pub columns: Option<[String; 3]>,
    #[serde(default = "newton")]
    pub unit: String,
}

fn gc() -> String {
    "grand_challenge".into()
}
fn newton() -> String {
    "N".into()
}

/// Total, medial, lateral (N) over time (s, the trial's time base).
pub struct KneeSeries {
    pub times: Vec<f64>,
    pub f: [Vec<f64>; 3],
}

pub const COMPONENTS: [&str; 3] = ["total", "medial", "lateral"];

/// Reads a comma-separated table with a header line (`myoforce_io::csv_table`).
pub(super) fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let t = myoforce_io::csv_table::parse(&text, path)?;
    Ok((t.header, t.columns))
}

/// The measured total, medial and lateral knee force (N).
pub fn read_measured(m: &KneeMeasured) -> Result<KneeSeries> {
    let (header, cols) = read_csv(&m.file)?;
    let col = |n: &str| -> Result<&Vec<f64>> {
        let i = header.iter().position(|h| h == n).with_context(|| {
            format!(
                "{}: no column '{n}' (has {})",
                m.file.display(),
                header.join(", ")
            )
        })?;
        Ok(&cols[i])
    };
    let n = cols.first().map_or(0, Vec::len);
    let [total, medial, lateral] = match m.layout.as_str() {
        "grand_challenge" => {
            let (pm, am, al, pl) = (col("PM")?, col("AM")?, col("AL")?, col("PL")?);
            let mut f = [Vec::new(), Vec::new(), Vec::new()];
            for k in 0..n {
                let t = pm[k] + am[k] + al[k] + pl[k];
                // the linear split of eKneeData.any (AnyBody, knee-grand-challenge-4th)
                let med = 0.9871 * am[k] + 0.9683 * pm[k] + 0.0387 * al[k] + 0.0211 * pl[k];
                f[0].push(t * LBF_N);
                f[1].push(med * LBF_N);
                f[2].push((t - med) * LBF_N);
            }
            f
        }
        "columns" => {
            let c = m.columns.as_ref().with_context(|| {
                format!(
                    "{}: layout \"columns\" needs columns = [total, medial, lateral]",
                    m.file.display()
                )
            })?;
            let unit = match m.unit.as_str() {
                "N" => 1.0,
                "lbf" => LBF_N,
                u => bail!("{}: unit '{u}': use \"N\" or \"lbf\"", m.file.display()),
            };
            let g =
                |s: &String| -> Result<Vec<f64>> { Ok(col(s)?.iter().map(|v| v * unit).collect()) };
            [g(&c[0])?, g(&c[1])?, g(&c[2])?]
        }
        l => bail!(
            "{}: layout '{l}': use \"grand_challenge\" or \"columns\"",
            m.file.display()
        ),
    };
    let times = match m.rate_hz {
        Some(r) if r > 0.0 => (0..n)
            .map(|k| (k as i64 + m.frame_offset) as f64 / r)
            .collect(),
        Some(r) => bail!("{}: rate_hz = {r} must be positive", m.file.display()),
        None => col(&header[0])?.clone(),
    };
    Ok(KneeSeries {
        times,
        f: [total, medial, lateral],
    })
}

/// The predicted total, medial and lateral force (N) of a run, with its solved frames.
pub fn predicted(dir: &Path, k: &KneeSpec) -> Result<(KneeSeries, Vec<bool>)> {
    let t = Storage::read_results(&dir.join("joint_reactions.sto"))?;
    let base = format!("{}_on_{}_in_{}_", k.joint, k.child, k.child);
    let axis = ["x", "y", "z"];
    let get = |s: &str| {
        t.column(&format!("{base}{s}")).with_context(|| {
            format!(
                "{}: no column {base}{s}",
                dir.join("joint_reactions.sto").display()
            )
        })
    };
    let along = get(&format!("f{}", axis[k.long_axis]))?;
    // the frontal-plane moment: about the axis that is neither the long nor the z axis
    let ap = (0..3).find(|&a| a != k.long_axis && a != 2).unwrap_or(0);
    let m = get(&format!("m{}", axis[ap]))?;
    let mut f = [Vec::new(), Vec::new(), Vec::new()];
    for i in 0..t.times.len() {
        let total = -along[i];
        let half = k.lateral_z * m[i] / k.spacing_m;
        f[0].push(total);
        f[1].push(total / 2.0 - half);
        f[2].push(total / 2.0 + half);
    }
    let sp = dir.join("summary.json");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sp)?)?;
    let solved = s["frames"]
        .as_array()
        .map(|a| a.iter().map(|f| f["status"] == "solved").collect())
        .unwrap_or_default();
    Ok((
        KneeSeries {
            times: t.times.clone(),
            f,
        },
        solved,
    ))
}

/// Agreement of one component: RMS error (N), R^2 (squared Pearson correlation), the peak
/// error (predicted peak minus measured peak, N), over `n` compared frames.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Agreement {
    pub rms_n: f64,
    pub r2: f64,
    pub peak_error_n: f64,
    pub peak_predicted_n: f64,
    pub peak_measured_n: f64,
    pub n: usize,
}

/// Compares the solved frames that lie in the measurement's span.
pub fn agreement(p: &KneeSeries, solved: &[bool], m: &KneeSeries) -> [Option<Agreement>; 3] {
    let mut out = [None; 3];
    for (c, slot) in out.iter_mut().enumerate() {
        let pairs: Vec<(f64, f64)> = (0..p.times.len())
            .filter(|&i| solved.get(i).copied().unwrap_or(false))
            .filter_map(|i| Some((p.f[c][i], interpolate(&m.times, &m.f[c], p.times[i])?)))
            .collect();
        *slot = agreement_of(&pairs);
    }
    out
}

/// RMS, R^2 and peak error of (predicted, measured) pairs; None with fewer than two.
pub fn agreement_of(pairs: &[(f64, f64)]) -> Option<Agreement> {
    let n = pairs.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let rms_n = (pairs.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / nf).sqrt();
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / nf,
        pairs.iter().map(|p| p.1).sum::<f64>() / nf,
    );
    let sab: f64 = pairs.iter().map(|(a, b)| (a - ma) * (b - mb)).sum();
    let saa: f64 = pairs.iter().map(|(a, _)| (a - ma).powi(2)).sum();
    let sbb: f64 = pairs.iter().map(|(_, b)| (b - mb).powi(2)).sum();
    let r2 = if saa > 0.0 && sbb > 0.0 {
        sab * sab / (saa * sbb)
    } else {
        f64::NAN
    };
    let pp = pairs.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let pm = pairs.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    Some(Agreement {
        rms_n,
        r2,
        peak_error_n: pp - pm,
        peak_predicted_n: pp,
        peak_measured_n: pm,
        n,
    })
}

/// A run's knee agreement: the run's index and its three components' agreement.
pub struct KneeResult {
    pub run: usize,
    pub predicted: KneeSeries,
    pub solved: Vec<bool>,
}

/// What [`evaluate`] gives: the runs' results, the measured series per trial, the table, the
/// closing lines of the summary.
pub type Evaluation = (
    Vec<KneeResult>,
    Vec<(usize, KneeSeries)>,
    super::Csv,
    String,
);

/// Every finished run of a trial with measured knee forces against them; the table
/// (`tables/knee_contact.csv`) and the closing lines of the summary.
pub fn evaluate(study: &super::spec::Study, a: &super::Analysis) -> Result<Evaluation> {
    let mut results = Vec::new();
    let mut measured = Vec::new();
    let mut header: Vec<String> = [
        "model",
        "trial",
        "variation",
        "variant",
        "criterion",
        "design",
        "value",
        "frames",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for c in COMPONENTS {
        for q in [
            "rms_N",
            "rms_BW",
            "r2",
            "peak_error_N",
            "peak_error_BW",
            "peak_predicted_N",
            "peak_measured_N",
        ] {
            header.push(format!("{c}_{q}"));
        }
    }
    let mut rows = Vec::new();
    let Some(k) = &study.knee else {
        return Ok((
            results,
            measured,
            super::Csv {
                id: "knee_contact".into(),
                title: String::new(),
                header,
                rows,
            },
            String::new(),
        ));
    };
    for (ti, t) in study.trials.iter().enumerate() {
        if let Some(m) = &t.knee {
            measured.push((ti, read_measured(m)?));
        }
    }
    let mut text = String::new();
    for (i, r) in study.runs.iter().enumerate() {
        let Some((_, m)) = measured.iter().find(|(ti, _)| *ti == r.trial) else {
            continue;
        };
        if a.data[i].is_none() {
            continue;
        }
        let (p, solved) = predicted(&r.entry.out, k)?;
        let ag = agreement(&p, &solved, m);
        let rm = &a.runs[i];
        let bw = k
            .body_weight_n
            .unwrap_or(a.data[i].as_ref().map_or(f64::NAN, |d| d.body_weight_n));
        let mut row = vec![
            rm.model.clone(),
            rm.trial.clone(),
            rm.variation.clone(),
            rm.variant.clone(),
            rm.criterion.clone(),
            rm.design.clone(),
            super::num(rm.value),
            ag[0].map_or(0, |x| x.n).to_string(),
        ];
        for x in &ag {
            match x {
                Some(x) => row.extend([
                    super::num(Some(x.rms_n)),
                    super::num(Some(x.rms_n / bw)),
                    super::num(Some(x.r2)),
                    super::num(Some(x.peak_error_n)),
                    super::num(Some(x.peak_error_n / bw)),
                    super::num(Some(x.peak_predicted_n)),
                    super::num(Some(x.peak_measured_n)),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), 7)),
            }
        }
        rows.push(row);
        if let [Some(t), Some(me), Some(la)] = ag {
            use std::fmt::Write;
            let _ = writeln!(
                text,
                "  knee {} {} {}/{}: RMS total {:.0} N ({:.2} BW, R^2 {:.2}), medial {:.0} N ({:.2} BW, R^2 {:.2}), lateral {:.0} N ({:.2} BW, R^2 {:.2}); peak error total {:+.0} N",
                rm.model, rm.trial, rm.variation, rm.variant,
                t.rms_n, t.rms_n / bw, t.r2, me.rms_n, me.rms_n / bw, me.r2, la.rms_n, la.rms_n / bw, la.r2, t.peak_error_n
            );
        }
        results.push(KneeResult {
            run: i,
            predicted: p,
            solved,
        });
    }
    Ok((
        results,
        measured,
        super::Csv {
            id: "knee_contact".into(),
            title: "Knee contact force against the measured implant loads".into(),
            header,
            rows,
        },
        text,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_closed_form() {
        // predicted = 2 x measured + 10: R^2 = 1, RMS = sqrt(mean((m + 10)^2))
        let pairs: Vec<(f64, f64)> = (0..5).map(|i| (2.0 * i as f64 + 10.0, i as f64)).collect();
        let a = agreement_of(&pairs).unwrap();
        assert!((a.r2 - 1.0).abs() < 1e-12);
        let rms = ((100.0 + 121.0 + 144.0 + 169.0 + 196.0) / 5.0f64).sqrt();
        assert!((a.rms_n - rms).abs() < 1e-12);
        assert!((a.peak_error_n - 14.0).abs() < 1e-12);
        assert!(agreement_of(&pairs[..1]).is_none());
    }
}
