//! `myoforce ik` and `myoforce scale` as commands, on the shared data's gait2392 files (skipped,
//! with a message, where ../shared/data is absent): the files they write, and their messages
//! on bad input (a marker the setup names but the marker file lacks; markers of the file that
//! the model lacks).

use myoforce_io::markers::{LengthUnit, MarkerTable};
use myoforce_io::storage::Storage;
use std::path::Path;

mod common;
use common::{myoforce, s, temp_dir};

#[test]
fn ik_from_a_setup_writes_opensims_files() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let out = temp_dir("ik-setup");
    let o = myoforce(&[
        "ik",
        s(&d.join("subject01_Setup_IK.xml")),
        "--model",
        s(&d.join("OutputReference/subject01_simbody.osim")),
        "--markers",
        s(&d.join("subject01_walk1.trc")),
        "--out",
        s(&out),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // the file's markers the model lacks are noted
    assert!(
        stderr.contains("marker 'R.Bicep' of")
            && stderr.contains("is not a marker of model 'subject01': ignored"),
        "{stderr}"
    );
    let motion = Storage::read(&out.join("subject01_walk1_ik.mot")).unwrap();
    assert_eq!(motion.times.len(), 121);
    assert!(motion.labels.iter().any(|l| l == "knee_angle_r"));
    let errors = Storage::read(&out.join("subject01_ik_marker_errors.sto")).unwrap();
    assert_eq!(
        errors.labels,
        [
            "total_squared_error",
            "marker_error_RMS",
            "marker_error_max"
        ]
    );
    assert_eq!(errors.times, motion.times);
}

#[test]
fn ik_names_a_setup_marker_the_file_lacks() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let out = temp_dir("ik-missing-marker");
    // the walk without R.Heel, which the setup tracks
    let t = myoforce_io::trc::read(&d.join("subject01_walk1.trc")).unwrap();
    let keep: Vec<usize> = (0..t.n_markers())
        .filter(|&m| t.names[m] != "R.Heel")
        .collect();
    let mut cut = MarkerTable::new(
        keep.iter().map(|&m| t.names[m].clone()).collect(),
        t.times.clone(),
        t.rate_hz,
    );
    for f in 0..t.n_frames() {
        for (i, &m) in keep.iter().enumerate() {
            cut.set_position_m(f, i, t.position_m(f, m));
        }
    }
    let trc = out.join("walk_without_heel.trc");
    myoforce_io::trc::write(&trc, &cut, LengthUnit::Millimetre).unwrap();
    let o = myoforce(&[
        "ik",
        s(&d.join("subject01_Setup_IK.xml")),
        "--model",
        s(&d.join("OutputReference/subject01_simbody.osim")),
        "--markers",
        s(&trc),
        "--out",
        s(&out),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("walk_without_heel.trc")
            && stderr.contains("marker task 'R.Heel'")
            && stderr.contains("has no column in this file"),
        "{stderr}"
    );
    assert!(!out.join("subject01_walk1_ik.mot").exists());
}

#[test]
fn ik_without_a_setup_tracks_every_model_marker() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait10dof18musc");
    let out = temp_dir("ik-no-setup");
    let o = myoforce(&[
        "ik",
        "--model",
        s(&d.join("subject01.osim")),
        "--markers",
        s(&d.join("subject01_walk.trc")),
        "--out",
        s(&out),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 31 of the model's 39 markers are in the walk's file
    assert!(
        stdout.contains("151 frames, 31 markers, 0 coordinate tasks"),
        "{stdout}"
    );
    let motion = Storage::read(&out.join("subject01_walk_ik.mot")).unwrap();
    assert_eq!(motion.times.len(), 151);
}

#[test]
fn scale_writes_the_scale_set_and_the_scaled_model() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let out = temp_dir("scale");
    let o = myoforce(&[
        "scale",
        s(&d.join("subject01_Setup_Scale.xml")),
        "--model",
        s(&root.join("osm-Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim")),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let set = std::fs::read_to_string(out.join("subject01_scaleSet_applied.xml")).unwrap();
    assert!(set.contains("<segment>pelvis</segment>"), "{set}");
    let builder = myoforce_io::model_toml::read_model(&out.join("subject01_scaled.toml")).unwrap();
    let model = builder.build().unwrap();
    assert_eq!(model.markers.len(), 39);
    // the subject's mass, 72.6 kg, kept in the model's distribution
    let total: f64 = model.bodies.iter().map(|b| b.mass).sum();
    assert!((total - 72.6).abs() < 1e-9, "{total}");
    assert!(out.join("subject01_static_output.mot").exists());
}

/// `ik --markers FILE.c3d`: the gait2392 walk written as a Z-up lab's C3D file by ezc3d
/// (`tools/c3d_references.py`, labels with a subject prefix, gaps as invalid samples), read
/// and turned into the model's axes by the default `--axes x,z,-y`, gives the IK of the TRC
/// file (itself compared with OpenSim 4.6 in crates/myoforce-osim/tests/inverse_kinematics.rs)
/// up to the C3D's float32 storage of the positions.
#[test]
fn ik_reads_c3d_markers_in_lab_axes() {
    let Some(root) = common::data_root() else {
        return;
    };
    let Some(refs) = common::c3d_references() else {
        return;
    };
    let Some(c3d) = common::present(
        refs.join("gait2392_walk1.c3d"),
        "the gait2392 walk as C3D, made by `python3 tools/c3d_references.py`",
    ) else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let run = |markers: &Path, name: &str| {
        let out = temp_dir(name);
        let o = myoforce(&[
            "ik",
            s(&d.join("subject01_Setup_IK.xml")),
            "--model",
            s(&d.join("OutputReference/subject01_simbody.osim")),
            "--markers",
            s(markers),
            "--out",
            s(&out),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        Storage::read(&out.join("subject01_walk1_ik.mot")).unwrap()
    };
    let from_c3d = run(&c3d, "ik-c3d");
    let from_trc = run(&d.join("subject01_walk1.trc"), "ik-trc");
    assert_eq!(from_c3d.labels, from_trc.labels);
    assert_eq!(from_c3d.times.len(), 121);
    let mut worst = 0.0f64;
    for (a, b) in from_c3d.columns.iter().zip(&from_trc.columns) {
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
    }
    // measured: 3.2e-6 (degrees or m)
    common::agreement(
        "ik on the walk's C3D (lab axes) vs on its TRC",
        "deg or m",
        worst,
        3e-5,
        121,
        from_c3d.labels.len(),
    );
    // the lab axes not turned: the fit is far off, so the rotation is what makes them agree
    let out = temp_dir("ik-c3d-axes");
    let o = myoforce(&[
        "ik",
        s(&d.join("subject01_Setup_IK.xml")),
        "--model",
        s(&d.join("OutputReference/subject01_simbody.osim")),
        "--markers",
        s(&c3d),
        "--axes",
        "x,y,z",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let unrotated = Storage::read(&out.join("subject01_walk1_ik.mot")).unwrap();
    let tilt = |t: &Storage| t.column("pelvis_tilt").unwrap()[0];
    assert!((tilt(&unrotated) - tilt(&from_trc)).abs() > 30.0);
}

/// A coordinate task of value_type from_file with no coordinate_file in the setup: the
/// message names the setup, the task and its line.
#[test]
fn ik_names_a_from_file_task_without_a_coordinate_file() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let out = temp_dir("ik-from-file");
    let text = std::fs::read_to_string(d.join("subject01_Setup_IK.xml")).unwrap();
    let text = text
        .replacen(
            "<value_type>default_value</value_type>",
            "<value_type>from_file</value_type>",
            1,
        )
        .replace(
            "<marker_file>subject01_walk1.trc</marker_file>",
            &format!(
                "<marker_file>{}</marker_file>",
                s(&d.join("subject01_walk1.trc"))
            ),
        );
    let setup = out.join("setup_from_file.xml");
    std::fs::write(&setup, text).unwrap();
    let o = myoforce(&[
        "ik",
        s(&setup),
        "--model",
        s(&d.join("OutputReference/subject01_simbody.osim")),
        "--out",
        s(&out),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("setup_from_file.xml")
            && stderr.contains("coordinate task 'subtalar_angle_r' (line 203)")
            && stderr.contains("<coordinate_file> names none"),
        "{stderr}"
    );
}

/// `myoforce opensim SETUP.xml` with an InverseKinematicsTool or a ScaleTool setup does what
/// `ik` and `scale` do with it: the same files, to the byte.
#[test]
fn opensim_runs_ik_and_scale_setups_as_ik_and_scale() {
    let Some(root) = common::data_root() else {
        return;
    };
    let d = root.join("osm-Gait2392-pipeline");
    let dir = temp_dir("opensim-setups");
    // the IK setup with its model and marker file by absolute paths
    same_as_opensim(
        &dir,
        &d.join("subject01_Setup_IK.xml"),
        &[
            (
                "<model_file>subject01_simbody.osim</model_file>",
                "model_file",
                &d.join("OutputReference/subject01_simbody.osim"),
            ),
            (
                "<marker_file>subject01_walk1.trc</marker_file>",
                "marker_file",
                &d.join("subject01_walk1.trc"),
            ),
        ],
        "ik",
        &["subject01_walk1_ik.mot", "subject01_ik_marker_errors.sto"],
    );
    // the scale setup: the generic model given as the setup names it
    same_as_opensim(
        &dir,
        &d.join("subject01_Setup_Scale.xml"),
        &[
            (
                "<model_file> gait2392_simbody.osim </model_file>",
                "model_file",
                &root.join("osm-Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim"),
            ),
            (
                "<marker_set_file> gait2392_Scale_MarkerSet.xml </marker_set_file>",
                "marker_set_file",
                &d.join("gait2392_Scale_MarkerSet.xml"),
            ),
            (
                "<marker_file> subject01_static.trc </marker_file>",
                "marker_file",
                &d.join("subject01_static.trc"),
            ),
        ],
        "scale",
        &[
            "subject01_simbody.osim",
            "subject01_scaledOnly.osim",
            "subject01_scaled.toml",
            "subject01_scaleSet_applied.xml",
            "subject01_static_output.mot",
        ],
    );
}

/// The setup file `setup` with each `(element as written, tag, file)` replaced by the tag
/// holding the file's absolute path, run by `myoforce opensim` and by `myoforce <command>`:
/// the files `same` of the two runs are equal byte for byte.
fn same_as_opensim(
    dir: &Path,
    setup: &Path,
    files: &[(&str, &str, &Path)],
    command: &str,
    same: &[&str],
) {
    let mut text = std::fs::read_to_string(setup).unwrap();
    for (written, tag, file) in files {
        assert!(text.contains(written), "{}: no {written}", setup.display());
        text = text.replace(written, &format!("<{tag}>{}</{tag}>", s(file)));
    }
    let edited = dir.join(format!("{command}_setup.xml"));
    std::fs::write(&edited, text).unwrap();
    let (a, b) = (dir.join(format!("opensim-{command}")), dir.join(command));
    for (command, out) in [("opensim", &a), (command, &b)] {
        let o = myoforce(&[command, s(&edited), "--out", s(out)]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read = |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    for f in same {
        assert!(read(&a.join(f)) == read(&b.join(f)), "{f}");
    }
}
