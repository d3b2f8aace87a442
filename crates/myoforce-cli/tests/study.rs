//! `myoforce study`: the chapter-3 findings on the built-in study's numbers (not only its
//! drawing), and resuming a killed study to the same results, byte for byte (but the timing
//! fields: `solve_us` and `recruit_us` of each run's summary.json, `cpu_seconds` of run.json and
//! study_summary.json, and the CPU-time tables, which the report's page also shows).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

mod common;
use common::{files, temp_dir, without};

/// The built-in chapter-3 study, run once for all tests here.
fn chapter3() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let out = temp_dir("chapter3");
        let o = Command::new(env!("CARGO_BIN_EXE_myoforce"))
            .args(["study", "--builtin", "chapter3", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "study failed:\n{}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        out
    })
}

/// A Storage file's columns by label.
struct Sto {
    labels: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Sto {
    fn read(p: &Path) -> Sto {
        let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let mut lines = text.lines().skip_while(|l| *l != "endheader").skip(1);
        let labels = lines
            .next()
            .unwrap()
            .split('\t')
            .map(str::to_string)
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split('\t').map(|x| x.parse().unwrap()).collect())
            .collect();
        Sto { labels, rows }
    }
    fn col(&self, l: &str) -> Vec<f64> {
        let i = self
            .labels
            .iter()
            .position(|x| x == l)
            .unwrap_or_else(|| panic!("no column {l}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

const SUBJECTS: [&str; 4] = ["HSR", "PFL", "KWR", "IBL"];

fn run_dir(subject: &str, run: &str) -> PathBuf {
    chapter3().join("runs").join(subject).join("WN").join(run)
}

/// |hip contact force| per frame (BW).
fn hip(subject: &str, run: &str) -> Vec<f64> {
    let t = Sto::read(&run_dir(subject, run).join("joint_reactions_BW.sto"));
    let c: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| t.col(&format!("hip_on_thigh_in_ground_f{a}")))
        .collect();
    (0..c[0].len())
        .map(|f| (c[0][f].powi(2) + c[1][f].powi(2) + c[2][f].powi(2)).sqrt())
        .collect()
}

fn summary(subject: &str, run: &str) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(run_dir(subject, run).join("summary.json")).unwrap(),
    )
    .unwrap()
}

/// Stance frames of the demo gait: the vertical GRF of the built-in data above 0.05 BW.
fn stance(subject: &str) -> Vec<bool> {
    loaded(subject, 0.05)
}

/// Frames whose vertical GRF is above `bw` body weights.
fn loaded(subject: &str, bw_fraction: f64) -> Vec<bool> {
    let grf = Sto::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/demo_grf_{subject}.mot")),
    );
    let s = summary(subject, "baseline");
    let bw = s["body_weight_N"].as_f64().unwrap();
    grf.col("ground_force_vz")
        .iter()
        .map(|f| *f > bw_fraction * bw)
        .collect()
}

/// Frames without any ground reaction force (swing).
fn swing(subject: &str) -> Vec<bool> {
    let grf = Sto::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/demo_grf_{subject}.mot")),
    );
    let c: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| grf.col(&format!("ground_force_v{a}")))
        .collect();
    (0..c[0].len())
        .map(|f| c.iter().all(|v| v[f] == 0.0))
        .collect()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// 3.2: with the linear criterion as many muscles are active as there are degrees of freedom
/// balanced by muscles (5), but where muscles saturate: muscles strictly between their bounds
/// are at most the DOF (a basic solution of the LP), and exactly the DOF when none saturates.
#[test]
fn linear_criterion_activates_as_many_muscles_as_dof_but_at_saturation() {
    for s in SUBJECTS {
        for run in [
            "criteria/polynomial1_force",
            "criteria/polynomial1_activation",
        ] {
            let sum = summary(s, run);
            let dof = sum["n_dof"].as_u64().unwrap() as usize;
            assert_eq!(dof, 5);
            let act = Sto::read(&run_dir(s, run).join("activations.sto"));
            let muscles: Vec<String> = act.labels[1..47 + 1].to_vec();
            let (mut plain, mut saturated, mut degenerate) = (0, 0, 0);
            for (f, fr) in sum["frames"].as_array().unwrap().iter().enumerate() {
                assert_eq!(fr["status"], "solved", "{s} {run} frame {f}");
                let a: Vec<f64> = muscles.iter().map(|m| act.col(m)[f]).collect();
                let at_max = a.iter().filter(|x| **x >= 1.0 - 1e-6).count();
                let between = a.iter().filter(|x| **x > 1e-6 && **x < 1.0 - 1e-6).count();
                let active = fr["active_muscles"].as_u64().unwrap() as usize;
                assert!(
                    between <= dof,
                    "{s} {run} frame {f}: {between} muscles inside their bounds"
                );
                if at_max == 0 {
                    // fewer only where the LP's basic solution is degenerate
                    assert!(
                        active <= dof,
                        "{s} {run} frame {f}: no saturation but {active} active"
                    );
                    degenerate += usize::from(active < dof);
                    plain += 1;
                } else {
                    assert!(
                        active > dof && active <= dof + at_max,
                        "{s} {run} frame {f}: {active} active, {at_max} saturated"
                    );
                    saturated += 1;
                }
            }
            assert!(
                plain > 50,
                "{s} {run}: only {plain} frames without saturation ({saturated} with)"
            );
            // (PFL frame 179 has 4: one degenerate frame per run at most)
            assert!(
                degenerate <= 1,
                "{s} {run}: {degenerate} frames with fewer active muscles than DOF"
            );
        }
        // the non-linear criteria share the load among many more muscles (Fig 3.7)
        let n = summary(s, "criteria/polynomial2_activation")["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["active_muscles"].as_u64().unwrap())
            .max()
            .unwrap();
        assert!(n >= 20, "{s}: p = 2 activates at most {n} muscles");
    }
}

/// 3.2: a larger exponent gives larger hip contact forces, in the peak and in the mean over
/// the cycle; min/max the largest mean (Fig 3.4).
#[test]
fn hip_contact_force_rises_with_p_and_minmax_is_highest() {
    for s in SUBJECTS {
        let p2 = max(&hip(s, "criteria/polynomial2_activation"));
        let p3 = max(&hip(s, "criteria/polynomial3_activation"));
        let mm = max(&hip(s, "criteria/minmax_activation"));
        let all: Vec<f64> = [
            "polynomial1_force",
            "polynomial1_activation",
            "polynomial2_activation",
            "polynomial3_activation",
            "soft-saturation2_activation",
            "soft-saturation3_activation",
        ]
        .iter()
        .map(|r| max(&hip(s, &format!("criteria/{r}"))))
        .collect();
        assert!(p3 > p2, "{s}: peak p = 3 {p3:.3} BW <= p = 2 {p2:.3} BW");
        // min/max's peak is not always the highest on the measured walk: HSR's 3.651 BW and
        // IBL's 3.86 are below p = 3's 3.659 and 3.90 (PFL, KWR: highest by 0.04-0.05 BW); it
        // is above the p <= 2 criteria's, and its mean over the cycle the highest of all
        assert!(
            [0, 1, 2, 4].iter().all(|&k| mm > all[k]),
            "{s}: min/max peak {mm:.3} BW is not above the p <= 2 criteria's {all:?}"
        );
        // the mean over the cycle rises with p, min/max the highest (HSR: 1.651, 1.689,
        // 1.726, 1.774 BW for p = 1, 2, 3, min/max)
        let cycle_mean = |r: &str| {
            let h = hip(s, &format!("criteria/{r}"));
            h.iter().sum::<f64>() / h.len() as f64
        };
        let means: Vec<f64> = [
            "polynomial1_activation",
            "polynomial2_activation",
            "polynomial3_activation",
            "minmax_activation",
        ]
        .iter()
        .map(|r| cycle_mean(r))
        .collect();
        assert!(
            means.windows(2).all(|w| w[1] > w[0]),
            "{s}: cycle means for p = 1, 2, 3, min/max {means:?} do not rise"
        );
        // and frame by frame over stance, on average
        let h2 = hip(s, "criteria/polynomial2_activation");
        let h3 = hip(s, "criteria/polynomial3_activation");
        let st = stance(s);
        let mean = |h: &[f64]| h.iter().zip(&st).filter(|x| *x.1).map(|x| x.0).sum::<f64>();
        assert!(
            mean(&h3) > mean(&h2),
            "{s}: stance mean p = 3 not above p = 2"
        );
    }
}

/// 3.2: soft saturation differs little from the polynomial of the same p where activities are
/// low (here every frame whose largest activity is below 0.3).
#[test]
fn soft_saturation_is_close_to_the_polynomial_where_activities_are_low() {
    for s in SUBJECTS {
        for p in [2, 3] {
            let poly = hip(s, &format!("criteria/polynomial{p}_activation"));
            let soft = hip(s, &format!("criteria/soft-saturation{p}_activation"));
            let sum = summary(s, &format!("criteria/polynomial{p}_activation"));
            let frames = sum["frames"].as_array().unwrap();
            let mut n = 0;
            for f in 0..poly.len() {
                if frames[f]["max_activation"].as_f64().unwrap() < 0.3 {
                    let rel = (soft[f] - poly[f]).abs() / poly[f];
                    assert!(
                        rel < 0.03,
                        "{s} p = {p} frame {f}: soft saturation differs by {:.1} %",
                        rel * 100.0
                    );
                    n += 1;
                }
            }
            assert!(n > 20, "{s} p = {p}: only {n} frames with low activities");
        }
    }
}

/// 3.4: x_s > 0 raises the hip contact force and recruits more muscles (Figs 3.10, 3.14).
#[test]
fn shift_raises_hip_force_and_active_muscles() {
    let values = [
        "0", "0.005", "0.01", "0.015", "0.02", "0.025", "0.03", "0.035",
    ];
    for s in SUBJECTS {
        let peaks: Vec<f64> = values
            .iter()
            .map(|v| max(&hip(s, &format!("shift/xs={v}"))))
            .collect();
        for k in 1..peaks.len() {
            assert!(
                peaks[k] > peaks[k - 1],
                "{s}: peak hip force does not rise from x_s = {} to {}: {peaks:?}",
                values[k - 1],
                values[k]
            );
        }
        let active = |v: &str| -> f64 {
            let f = summary(s, &format!("shift/xs={v}"))["frames"]
                .as_array()
                .unwrap()
                .clone();
            f.iter()
                .map(|x| x["active_muscles"].as_f64().unwrap())
                .sum::<f64>()
                / f.len() as f64
        };
        assert!(
            active("0.02") > active("0") + 5.0,
            "{s}: mean active muscles {} at x_s = 0.02 vs {} at 0",
            active("0.02"),
            active("0")
        );
        // the swing phase sees the larger relative rise (3.4)
        let (h0, h2) = (hip(s, "shift/xs=0"), hip(s, "shift/xs=0.02"));
        let st = stance(s);
        let mean = |h: &[f64], want: bool| {
            let v: Vec<f64> = h
                .iter()
                .zip(&st)
                .filter(|x| *x.1 == want)
                .map(|x| *x.0)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        for phase in [true, false] {
            assert!(
                mean(&h2, phase) > mean(&h0, phase),
                "{s}: x_s = 0.02 does not raise the mean hip force (stance: {phase})"
            );
        }
        // the swing phase sees the larger relative rise (3.4)
        let rise = |phase: bool| mean(&h2, phase) / mean(&h0, phase);
        assert!(
            rise(false) > rise(true),
            "{s}: relative rise swing {} <= stance {}",
            rise(false),
            rise(true)
        );
    }
}

/// 3.5: the hip contact force is linear in the GRF magnitude (+-40 %) during loaded stance
/// (R^2 > 0.99 frame by frame from the first frame above 0.2 BW to the last above 0.6 BW,
/// frames 3-77 of the measured walk: least R^2 0.9988, IBL frame 77) and unchanged in swing
/// (no GRF; Fig 3.16). In the pre-swing unloading (frames 78-82, 0.54 to 0.22 BW) it is not
/// linear: the hip moments pass through zero as the GRF is scaled (HSR frame 81 at 0.29 BW:
/// R^2 = 0.02; on the former synthetic cycle the limit was 0.2 BW).
#[test]
fn hip_force_is_linear_in_grf_scaling_in_stance_and_unchanged_in_swing() {
    let factors = [0.6, 0.8, 1.0, 1.2, 1.4];
    for s in SUBJECTS {
        let h: Vec<Vec<f64>> = ["0.6", "0.8", "1", "1.2", "1.4"]
            .iter()
            .map(|k| hip(s, &format!("grf_scale/grf_x{k}")))
            .collect();
        let heavy = loaded(s, 0.6);
        let last_heavy = heavy.iter().rposition(|h| *h).unwrap();
        let st: Vec<bool> = loaded(s, 0.2)
            .iter()
            .enumerate()
            .map(|(f, l)| *l && f <= last_heavy)
            .collect();
        let grf_zero = swing(s);
        let mx = factors.iter().sum::<f64>() / 5.0;
        let (mut n_stance, mut n_swing) = (0, 0);
        for f in 0..st.len() {
            let y: Vec<f64> = h.iter().map(|v| v[f]).collect();
            if st[f] {
                let my = y.iter().sum::<f64>() / 5.0;
                let sxy: f64 = factors
                    .iter()
                    .zip(&y)
                    .map(|(x, y)| (x - mx) * (y - my))
                    .sum();
                let sxx: f64 = factors.iter().map(|x| (x - mx).powi(2)).sum();
                let syy: f64 = y.iter().map(|y| (y - my).powi(2)).sum();
                let r2 = sxy * sxy / (sxx * syy);
                assert!(
                    r2 > 0.99,
                    "{s} frame {f}: R^2 = {r2:.4} of the hip force over the GRF scaling {y:?}"
                );
                assert!(sxy > 0.0, "{s} frame {f}: hip force falls with the GRF");
                n_stance += 1;
            } else {
                if grf_zero[f] {
                    for k in 0..5 {
                        assert!(
                            (h[k][f] - h[2][f]).abs() < 1e-6,
                            "{s} swing frame {f}: factor {} changes the hip force {} -> {}",
                            factors[k],
                            h[2][f],
                            h[k][f]
                        );
                    }
                    n_swing += 1;
                }
            }
        }
        assert!(
            n_stance >= 75 && n_swing >= 48,
            "{s}: {n_stance} stance, {n_swing} swing frames"
        );
    }
}

/// The study's tables hold what they say: Tab 3.2 of the criteria against the baseline is
/// zero for the baseline's own row, Tab 3.3 has the seven rows, and study_summary.json every
/// run.
#[test]
fn tables_and_summary() {
    let out = chapter3();
    let t32 = std::fs::read_to_string(out.join("tables/tab3_2_criteria.csv")).unwrap();
    let rows: Vec<&str> = t32.lines().collect();
    assert_eq!(rows[0], "criterion,design,HSR,PFL,KWR,IBL");
    assert_eq!(rows.len(), 8);
    assert!(
        rows[3].starts_with("polynomial:2,activation,0.000000,0.000000,0.000000,0.000000"),
        "{}",
        rows[3]
    );
    let t33 = std::fs::read_to_string(out.join("tables/tab3_3_cpu_time_criteria.csv")).unwrap();
    assert_eq!(t33.lines().count(), 8);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study_summary.json")).unwrap())
            .unwrap();
    assert!(out.join("tables/active_muscles_shift_WN.csv").exists());
    assert_eq!(s["n_runs"], 4 * 37);
    assert_eq!(s["n_failed"], 0);
    for r in s["runs"].as_array().unwrap() {
        assert_eq!(r["frames_solved"], 136, "{}", r["id"]);
    }
}

// ---- resuming ------------------------------------------------------------------------

/// A file's content with the timing fields blanked.
fn comparable(p: &Path) -> Vec<u8> {
    let bytes = std::fs::read(p).unwrap();
    if p.extension().is_some_and(|e| e == "json") {
        let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        // run.json records the byte sizes of the files, and summary.json's size changes with its
        // timings
        without(&mut v, &["solve_us", "recruit_us", "cpu_seconds", "files"]);
        serde_json::to_vec(&v).unwrap()
    } else {
        bytes
    }
}

const RESUME_STUDY: &str = r#"
title = "resume"
models = ["KWR", "HSR"]
[baseline]
criterion = "minmax"
step = 2
[[trial]]
name = "WN"
[[variation]]
kind = "shift"
name = "shift"
values = [0.0, 0.01, 0.02]
[[variation]]
kind = "grf_scale"
name = "grf"
factors = [0.8, 1.2]
"#;

#[test]
fn a_killed_study_resumes_to_the_same_results() {
    let dir = temp_dir("resume");
    let spec = dir.join("resume.toml");
    std::fs::write(&spec, RESUME_STUDY).unwrap();
    let study = |out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_myoforce"));
        c.arg("study")
            .arg(&spec)
            .args(["--jobs", "1", "--out"])
            .arg(out);
        c
    };
    let whole = dir.join("whole");
    let o = study(&whole).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n_runs = 2 * 6;
    let finished = |out: &Path| {
        files(out)
            .iter()
            .filter(|p| p.ends_with("run.json"))
            .count()
    };
    assert_eq!(finished(&whole), n_runs);

    // start again in a fresh folder, kill it once some runs have finished
    let part = dir.join("part");
    let mut child = study(&part)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if part.exists() && finished(&part) >= 3 {
            break;
        }
        if let Some(s) = child.try_wait().unwrap() {
            panic!("the study ended ({s}) before it could be killed; make it longer");
        }
        assert!(start.elapsed().as_secs() < 120, "no runs finished");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let n_before = finished(&part);
    assert!(n_before < n_runs, "all runs finished before the kill");
    assert!(!part.join("study_summary.json").exists());
    let o = study(&part).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("{n_before} of {n_runs} runs already finished")),
        "{err}"
    );

    let (a, b) = (files(&whole), files(&part));
    assert_eq!(a, b);
    for f in &a {
        if f.to_string_lossy().contains("cpu_time") {
            continue;
        }
        assert!(
            comparable(&whole.join(f)) == comparable(&part.join(f)),
            "{} differs",
            f.display()
        );
    }
}

/// A bad study file is refused before any run, with the file and the entry named.
#[test]
fn bad_study_files_are_named() {
    let dir = temp_dir("bad");
    for (name, text, want) in [
        ("kind.toml", "models = [\"HSR\"]\n[[trial]]\nname = \"WN\"\n[[variation]]\nkind = \"wobble\"\nname = \"w\"\n", "wobble"),
        ("muscle.toml", "models = [\"HSR\"]\n[[trial]]\nname = \"WN\"\n[[variation]]\nkind = \"muscle_point\"\nname = \"m\"\nmuscle = \"no_such\"\npoint = 1\naxes = [\"x\"]\noffsets_m = [0.01]\n", "no_such"),
        ("axis.toml", "models = [\"HSR\"]\n[[trial]]\nname = \"WN\"\n[[variation]]\nkind = \"grf_component\"\nname = \"g\"\ncomponents = [\"w\"]\nfactors = [1.1]\n", "axis 'w'"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_myoforce"))
            .arg("study")
            .arg(&p)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        assert!(err.contains(want) && (err.contains(name) || err.contains("run ")), "{name}: {err}");
    }
}

// ---- frames that cannot be solved; resuming after edited inputs ----------------------

/// Runs `myoforce study SPEC --out OUT --jobs 1`; (exit code, stdout, stderr).
fn study_in(spec: &Path, out: &Path) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_myoforce"))
        .arg("study")
        .arg(spec)
        .args(["--jobs", "1", "--out"])
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A CSV table's rows of fields, the header first.
fn csv(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The GRF tripled leaves frames of HSR's stance that the muscles cannot balance. The study
/// finishes (it stopped, reading its own NaN rows back, and did so again when started again):
/// the frames not solved are missing values in every measure, counted in the tables, gaps in
/// the figures (their legend says how many).
#[test]
fn frames_not_solved_are_missing_values_counted_and_marked() {
    let dir = temp_dir("unsolved");
    let spec = dir.join("unsolved.toml");
    std::fs::write(
        &spec,
        "title = \"unsolved\"\nmodels = [\"HSR\"]\n[baseline]\ncriterion = \"polynomial:2\"\nstep = 4\n\
         [[trial]]\nname = \"WN\"\n[[variation]]\nkind = \"grf_scale\"\nname = \"grf\"\nfactors = [3.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    for attempt in 0..2 {
        let (code, stdout, stderr) = study_in(&spec, &out);
        assert!(!stderr.contains("is NaN"), "attempt {attempt}: {stderr}");
        assert!(
            matches!(code, Some(0) | Some(3)),
            "attempt {attempt}: exit {code:?}\n{stdout}\n{stderr}"
        );
        assert!(stdout.contains("over the solved frames"), "{stdout}");
        assert!(stdout.contains("of 35 not solved]"), "{stdout}"); // 136 frames, every 4th and the last
    }
    let runs = csv(&out.join("tables/runs.csv"));
    let col = |name: &str| runs[0].iter().position(|h| h == name).unwrap();
    let row = runs.iter().find(|r| r[0] == "HSR/WN/grf/grf_x3").unwrap();
    let unsolved: usize = row[col("frames_unsolved")].parse().unwrap();
    let solved: usize = row[col("frames_solved")].parse().unwrap();
    assert!(unsolved > 0 && solved + unsolved == 35, "{row:?}");
    // every measure has a value, over the solved frames
    for c in ["peak_hip_BW", "active_muscles_mean", "vs_baseline_rel_rms"] {
        let v: f64 = row[col(c)]
            .parse()
            .unwrap_or_else(|_| panic!("{c}: {row:?}"));
        assert!(v.is_finite() && v > 0.0, "{c} = {v}");
    }
    // each joint's peak once (peak_pelvis_ground_BW was there twice)
    let mut header = runs[0].clone();
    header.sort();
    header.dedup();
    assert_eq!(header.len(), runs[0].len(), "{:?}", runs[0]);
    let d = csv(&out.join("tables/discrepancy_grf.csv"));
    let fu = d[0].iter().position(|h| h == "frames_unsolved").unwrap();
    let fr = d[0].iter().position(|h| h == "frames").unwrap();
    assert_eq!(d[1][fu], unsolved.to_string(), "{d:?}");
    assert_eq!(d[1][fr], solved.to_string(), "{d:?}");
    let svg = std::fs::read_to_string(out.join("report/figures/grf_HSR_WN_force.svg")).unwrap();
    assert!(svg.contains(&format!("({unsolved} frames not")), "legend");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Resuming compares the inputs' contents, not their paths, and the program's version: an
/// edited model file (thigh 7.72 -> 17.72 kg), motion or load data file makes the runs run
/// again; unchanged inputs do not.
#[test]
fn edited_inputs_are_run_again() {
    let dir = temp_dir("edited");
    let o = Command::new(env!("CARGO_BIN_EXE_myoforce"))
        .args(["convert", "--model", "builtin:HSR", "--out"])
        .arg(dir.join("m.toml"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(repo.join("models/demo_gait_HSR.mot"), dir.join("walk.mot")).unwrap();
    let spec = dir.join("edited.toml");
    std::fs::write(
        &spec,
        "title = \"edited\"\nmodels = [{ name = \"S\", path = \"m.toml\" }]\n[baseline]\n\
         criterion = \"polynomial:2\"\nstep = 20\n[[trial]]\nname = \"WN\"\nmotion = \"walk.mot\"\n\
         [[variation]]\nkind = \"shift\"\nname = \"shift\"\nvalues = [0.01]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let run = |what: &str| {
        let (code, stdout, stderr) = study_in(&spec, &out);
        assert_eq!(code, Some(0), "{what}: {stdout}\n{stderr}");
        let rec: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("runs/S/WN/baseline/run.json")).unwrap(),
        )
        .unwrap();
        (stderr.contains("2 of 2 runs already finished"), rec)
    };
    let (resumed, first) = run("first");
    assert!(!resumed);
    let fp = first["fingerprint"].as_str().unwrap();
    assert!(
        fp.contains(concat!("myoforce ", env!("CARGO_PKG_VERSION"))),
        "{fp}"
    );
    assert!(
        fp.contains("m_loads.sto"),
        "the model's load data file: {fp}"
    );
    assert!(run("unchanged").0, "unchanged inputs are not run again");
    let edit = |file: &str, from: &str, to: &str| {
        let p = dir.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{file}: {from}");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    };
    edit("m.toml", "mass = 7.72", "mass = 17.72");
    let (resumed, rec) = run("model edited");
    assert!(!resumed, "an edited model is run again");
    assert_ne!(rec["fingerprint"], first["fingerprint"]);
    edit("walk.mot", "\t23.88115332\t", "\t31.0\t");
    assert!(!run("motion edited").0, "an edited motion is run again");
    edit(
        "m_loads.sto",
        "\n0.00833334\t44.77659094",
        "\n0.00833334\t54.77659094",
    );
    assert!(!run("load data edited").0, "edited load data are run again");
    assert!(run("unchanged again").0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Piped (stderr not a terminal), a study prints a line per run finished (it printed nothing
/// while it worked), and the conversion notes that every run of an .osim model gives once each,
/// with the number of runs (they were printed once per run, 17 times for gait2392).
#[test]
fn piped_a_study_prints_each_run_and_its_warnings_once() {
    let d = "osm-JointReactionTutorial-gait2392";
    let Some(model) = common::data(format!("{d}/subject01_simbody_adjusted_StaticOp.osim")) else {
        return;
    };
    let f = |n: &str| model.parent().unwrap().join(n).display().to_string();
    let dir = temp_dir("piped");
    let spec = dir.join("piped.toml");
    std::fs::write(
        &spec,
        format!(
            "joint = \"hip_r\"\nmodels = [{{ name = \"s01\", path = \"{}\" }}]\n\
             [baseline]\nfrom = 0.5\nto = 0.6\nstep = 10\n[[trial]]\nname = \"walk1\"\n\
             motion = \"{}\"\nexternal_loads = \"{}\"\nactuators = \"{}\"\n\
             grf = [\"right_foot\", \"left_foot\"]\n\
             [[variation]]\nkind = \"shift\"\nname = \"shift\"\nvalues = [0.0, 0.01]\n",
            model.display(),
            f("subject01_walk1_Kinematics.sto"),
            f("foot_floor_loads.xml"),
            f("gait2392_SO_weak_Residual_Actuators.xml"),
        ),
    )
    .unwrap();
    let (code, _, err) = study_in(&spec, &dir.join("out"));
    assert_eq!(code, Some(0), "{err}");
    for id in [
        "s01/walk1/baseline",
        "s01/walk1/shift/xs=0",
        "s01/walk1/shift/xs=0.01",
    ] {
        let line = format!("run {id}: done in ");
        assert_eq!(err.matches(&line).count(), 1, "{line}\n{err}");
    }
    let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("note: ")).collect();
    assert!(!notes.is_empty(), "{err}");
    for n in &notes {
        assert_eq!(
            err.matches(*n).count(),
            1,
            "printed more than once: {n}\n{err}"
        );
        assert!(n.ends_with(" (3 runs)"), "{n}");
    }
}

/// The built-in gait2392 study finds the data folder when it runs (its path was fixed when the
/// program was built): here MYOFORCE_DATA names an empty folder, and the study says which
/// file it looked for there, before anything is made.
#[test]
fn a_builtin_study_reads_the_data_folder_it_is_given() {
    let dir = temp_dir("builtin_data");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_myoforce"))
        .args(["study", "--builtin", "gait2392", "--out"])
        .arg(dir.join("out"))
        .env("MYOFORCE_DATA", &data)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let want =
        data.join("osm-JointReactionTutorial-gait2392/subject01_simbody_adjusted_StaticOp.osim");
    assert!(err.contains(&want.display().to_string()), "{err}");
    assert!(
        err.contains("models/studies/gait2392.toml: models:"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
}
