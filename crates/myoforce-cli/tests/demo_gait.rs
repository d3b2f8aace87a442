//! The built-in demo gait (models/demo_gait_S.mot, demo_grf_S.mot) is what
//! `tools/kneegc4_demo_gait.py` derives from the public Knee Grand Challenge data: the tool run
//! again, with this build's `myoforce` for the knee study's scaling and IK, writes the same
//! bytes. Skipped, with a message, where the data or python3 with numpy are absent.

use std::path::Path;
use std::process::Command;

#[test]
fn the_demo_gait_is_rederived_from_the_knee_grand_challenge_data() {
    let Some(_) = myoforce_testkit::data("kneeGC4-AnyBody/jw_ngait_og3/jw_ngait_og3.c3d") else {
        return;
    };
    let numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .output();
    if !numpy.is_ok_and(|o| o.status.success()) {
        myoforce_testkit::skip("python3 with numpy (pip install numpy) cannot be run");
        return;
    }
    let repo = myoforce_testkit::workspace();
    let out = repo.join("target/tmp/demo_gait_rederived");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let o = Command::new("python3")
        .arg(repo.join("tools/kneegc4_demo_gait.py"))
        .arg("--myoforce")
        .arg(env!("CARGO_BIN_EXE_myoforce"))
        .arg("--out")
        .arg(&out)
        .arg("--work")
        .arg(out.join("work"))
        .env("MYOFORCE_SHARED_DATA", myoforce_testkit::shared_data())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for s in ["HSR", "PFL", "KWR", "IBL"] {
        for kind in ["gait", "grf"] {
            let name = format!("demo_{kind}_{s}.mot");
            let shipped = std::fs::read(Path::new(&repo).join("models").join(&name)).unwrap();
            let again = std::fs::read(out.join(&name)).unwrap();
            assert!(
                shipped == again,
                "{name}: the tool writes other bytes than models/ holds"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `tools/demo_gait_limits.py` maps two gait2392 walks (JW's og3 and OpenSim's healthy
/// subject01) onto the four limbs, by angles (the built-in mapping: its og3 files must equal
/// models/'s, or the tool fails) and keeping the walker's hip-to-ankle vector. The mapping
/// keeps the walker's own inverse-dynamics moments (og3: this build's, subject01: OpenSim's
/// std_subject01_InverseDynamics.sto) scaled by the leg-length ratio, except the sagittal hip
/// moment under the angle mapping, which the limb's thigh/shank proportions change (README,
/// "What sets the peak hip force"). Stance peaks, relative to the walker's, measured:
/// abduction within 6.6 %, plantarflexion 4.0 %, dorsiflexion 6.3 %, and with the
/// hip-to-ankle mapping hip extension 5.7 %; with angles on og3 HSR +22.5 %, IBL +24.6 %.
#[test]
fn the_demo_mapping_keeps_the_walkers_moments() {
    let (Some(_), Some(_)) = (
        myoforce_testkit::data("kneeGC4-AnyBody/jw_ngait_og3/jw_ngait_og3.c3d"),
        myoforce_testkit::data("osc-ID-tests/std_subject01_InverseDynamics.sto"),
    ) else {
        return;
    };
    let Some(python) = myoforce_testkit::python_with("numpy") else {
        return;
    };
    let repo = myoforce_testkit::workspace();
    let work = repo.join("target/tmp/demo_gait_limits_test");
    let _ = std::fs::remove_dir_all(&work);
    let o = Command::new(python)
        .arg(repo.join("tools/demo_gait_limits.py"))
        .arg("--myoforce")
        .arg(env!("CARGO_BIN_EXE_myoforce"))
        .arg("--work")
        .arg(&work)
        .env("MYOFORCE_SHARED_DATA", myoforce_testkit::shared_data())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(work.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let peak = |v: &serde_json::Value, moment: &str| v[moment][0].as_f64().unwrap();
    let mut variants = 0;
    for walk in ["og3", "subject01"] {
        let own = &summary[walk]["own_moments"];
        for mapping in ["angles", "hip-ankle"] {
            for s in ["HSR", "PFL", "KWR", "IBL"] {
                let limb = &summary[walk][format!("{mapping} {s}")]["moments_over_k"];
                let rel = |m: &str| peak(limb, m) / peak(own, m) - 1.0;
                let at = format!("{walk}, {mapping}, {s}");
                assert!(
                    rel("hip abd").abs() < 0.10,
                    "{at}: hip abduction {}",
                    rel("hip abd")
                );
                assert!(
                    rel("ankle PF").abs() < 0.08,
                    "{at}: plantarflexion {}",
                    rel("ankle PF")
                );
                assert!(
                    rel("ankle DF").abs() < 0.12,
                    "{at}: dorsiflexion {}",
                    rel("ankle DF")
                );
                if mapping == "hip-ankle" {
                    assert!(
                        rel("hip ext").abs() < 0.10,
                        "{at}: hip extension {}",
                        rel("hip ext")
                    );
                } else if walk == "og3" && (s == "HSR" || s == "IBL") {
                    assert!(
                        rel("hip ext") > 0.15,
                        "{at}: hip extension {}",
                        rel("hip ext")
                    );
                }
                variants += 1;
            }
        }
    }
    assert_eq!(variants, 16);
    let _ = std::fs::remove_dir_all(&work);
}
