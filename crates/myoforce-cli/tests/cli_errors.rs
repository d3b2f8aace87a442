//! The `myoforce` command on bad input: exit code 1, a message on stderr that names the file,
//! no panic. And one good run of `inverse-dynamics` on a pendulum.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{temp_dir, PENDULUM};

/// The pendulum swinging: `n` rows at 100 Hz, theta in degrees.
fn motion(n: usize) -> String {
    let mut s = String::from("swing\nversion=1\ninDegrees=yes\nendheader\ntime\ttheta\n");
    for i in 0..n {
        let t = 0.01 * i as f64;
        s.push_str(&format!("{t:.2}\t{:.6}\n", 30.0 * (2.0 * t).sin()));
    }
    s
}

fn inverse_dynamics(model: &Path, motion: &Path, out: &Path) -> Output {
    inverse_dynamics_with(model, motion, out, &[])
}

fn inverse_dynamics_with(model: &Path, motion: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_myoforce"))
        .arg("inverse-dynamics")
        .arg("--model")
        .arg(model)
        .arg("--motion")
        .arg(motion)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("the myoforce binary runs")
}

/// Checks a failed run: exit code 1, no panic, every part in stderr; returns stderr.
fn failed(o: &Output, parts: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    println!("{stderr}");
    assert_eq!(o.status.code(), Some(1), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "a panic: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    for p in parts {
        assert!(stderr.contains(p), "'{p}' missing from stderr: {stderr}");
        // said once: an error chain must not repeat the inner message
        assert_eq!(
            stderr.matches(p).count(),
            1,
            "'{p}' repeated in stderr: {stderr}"
        );
    }
    stderr
}

#[test]
fn missing_model_file() {
    let dir = temp_dir("missing-model");
    std::fs::write(dir.join("swing.mot"), motion(20)).unwrap();
    let model = dir.join("no_such_model.toml");
    let o = inverse_dynamics(&model, &dir.join("swing.mot"), &dir.join("out"));
    failed(&o, &[&model.display().to_string(), "cannot read"]);
    assert!(!dir.join("out").exists(), "no output for a failed run");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_motion_file() {
    let dir = temp_dir("missing-motion");
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    let motion = dir.join("no_such_motion.mot");
    let o = inverse_dynamics(&dir.join("pendulum.toml"), &motion, &dir.join("out"));
    failed(&o, &[&motion.display().to_string(), "cannot read"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn model_with_an_unknown_body() {
    let dir = temp_dir("unknown-body");
    let model = dir.join("pendulum.toml");
    std::fs::write(
        &model,
        PENDULUM.replace("child = \"rod\"", "child = \"rood\""),
    )
    .unwrap();
    std::fs::write(dir.join("swing.mot"), motion(20)).unwrap();
    let o = inverse_dynamics(&model, &dir.join("swing.mot"), &dir.join("out"));
    failed(
        &o,
        &[
            &model.display().to_string(),
            "joint 'pin'",
            "'rood'",
            "bodies: rod",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn model_with_a_syntax_error() {
    let dir = temp_dir("syntax");
    let model = dir.join("pendulum.toml");
    std::fs::write(&model, PENDULUM.replace("mass = 1.0", "mass = 1.0.0")).unwrap();
    std::fs::write(dir.join("swing.mot"), motion(20)).unwrap();
    let o = inverse_dynamics(&model, &dir.join("swing.mot"), &dir.join("out"));
    failed(&o, &[&model.display().to_string(), "line 7"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn motion_with_nan() {
    let dir = temp_dir("nan");
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    let mot = dir.join("swing.mot");
    // the row at t = 0.04 s is line 10 of the file
    let text: Vec<String> = motion(20)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 9 {
                "0.04\tnan".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&mot, text.join("\n")).unwrap();
    let o = inverse_dynamics(&dir.join("pendulum.toml"), &mot, &dir.join("out"));
    failed(
        &o,
        &[
            &format!("{}, line 10", mot.display()),
            "column 'theta'",
            "finite",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn motion_without_the_coordinate() {
    let dir = temp_dir("no-column");
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    let mot = dir.join("swing.mot");
    std::fs::write(&mot, motion(20).replace("time\ttheta", "time\ttheta_r")).unwrap();
    let o = inverse_dynamics(&dir.join("pendulum.toml"), &mot, &dir.join("out"));
    failed(
        &o,
        &[
            &mot.display().to_string(),
            "coordinate 'theta'",
            "joint 'pin'",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn motion_too_short() {
    let dir = temp_dir("short");
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    let mot = dir.join("swing.mot");
    std::fs::write(&mot, motion(2)).unwrap();
    let o = inverse_dynamics(&dir.join("pendulum.toml"), &mot, &dir.join("out"));
    failed(
        &o,
        &[&mot.display().to_string(), "2 frame(s)", "at least 3"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn lowpass_above_nyquist() {
    let dir = temp_dir("lowpass");
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    let mot = dir.join("swing.mot");
    std::fs::write(&mot, motion(40)).unwrap();
    let o = inverse_dynamics_with(
        &dir.join("pendulum.toml"),
        &mot,
        &dir.join("out"),
        &["--lowpass", "60"],
    );
    failed(
        &o,
        &[
            &mot.display().to_string(),
            "coordinate 'theta'",
            "Nyquist frequency 50 Hz",
            "lower the cutoff",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn inverse_dynamics_of_a_pendulum() {
    let dir = temp_dir("good");
    let model = dir.join("pendulum.toml");
    let mot = dir.join("swing.mot");
    let out = dir.join("out");
    let n = 21;
    std::fs::write(&model, PENDULUM).unwrap();
    std::fs::write(&mot, motion(n)).unwrap();
    let o = inverse_dynamics(&model, &mot, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for f in [
        "joint_reactions.sto",
        "generalized_forces.sto",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} not written");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["n_frames"].as_u64(), Some(n as u64), "{summary}");
    assert_eq!(summary["n_solved"].as_u64(), Some(n as u64), "{summary}");
    assert_eq!(summary["frames"].as_array().map(Vec::len), Some(n));
    assert_eq!(summary["model"], "pendulum");
    let forces = std::fs::read_to_string(out.join("generalized_forces.sto")).unwrap();
    assert!(forces.contains("time\ttheta"), "{forces}");
    // one line per frame after the names
    let rows = forces
        .lines()
        .skip_while(|l| !l.starts_with("time"))
        .skip(1)
        .count();
    assert_eq!(rows, n);
    let _ = std::fs::remove_dir_all(&dir);
}
