//! Wrapped muscle paths of the converted Rajagopal2016 model (WrapCylinders with and without
//! quadrants, point ranges, a muscle over two cylinders) against OpenSim 4.6: lengths and
//! moment arms of every right-side muscle that wraps, at the default pose and along a sweep
//! of the right hip, knee and ankle. OpenSim's values are made on the test machine by
//! `tools/opensim_wrapping_references.py` (called by `tools/opensim_references.py`); skipped,
//! with a message, where they or `../shared/data` are absent.

use myoforce::{kinematics, muscles, Workspace};
use myoforce_io::storage::Storage;
use myoforce_osim::{load_model, ConversionOptions};
use std::path::{Path, PathBuf};

mod common;

/// m: lengths and moment arms (OpenSim's MomentArmSolver) to 0.1 mm. The moment arm is the
/// generalized force of a unit tension through the tangent points held on the wrap object's
/// body, as OpenSim's; its cylinder tangent points are not those of the shortest path, so
/// -dl/dq (central differences of OpenSim's lengths, also in the results) differs from it by
/// up to ~1 mm and is only reported.
const TOLERANCE: f64 = 1e-4;

#[test]
fn rajagopal_wrapped_lengths_and_moment_arms_match_opensim() {
    let Some(case) = common::paths::path_case(
        "rajagopal2016_wrapping_opensim4.6.sto",
        "osm-Models/Rajagopal/Rajagopal2016.osim",
    ) else {
        return;
    };
    let (model, reference, muscle_names) = (&case.model, &case.reference, &case.muscle_names);
    let (mut ws, mut arms) = case.workspace();
    assert!(muscle_names.len() >= 15, "{muscle_names:?}");
    let index = |name: &str| {
        let m = model
            .muscles
            .iter()
            .position(|x| x.name == name)
            .unwrap_or_else(|| panic!("muscle '{name}' converted"));
        assert!(!model.muscle_wraps[m].is_empty(), "{name} wraps");
        m
    };
    let (mut worst_length, mut worst_arm) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut failures = Vec::new();
    // per muscle: worst length and moment arm errors
    let mut per_muscle: Vec<(String, f64, f64, f64)> = muscle_names
        .iter()
        .map(|n| (n.clone(), 0.0, 0.0, 0.0))
        .collect();
    let mut compared = 0;
    for row in 0..reference.times.len() {
        case.pose(&mut ws, row);
        for name in muscle_names {
            let m = index(name);
            let want = reference.column(&format!("{name}_length")).unwrap()[row];
            let err = (ws.muscle_length[m] - want).abs();
            let e = per_muscle.iter_mut().find(|x| &x.0 == name).unwrap();
            e.1 = e.1.max(err);
            if err > worst_length.0 {
                worst_length = (err, format!("{name} at row {row}"));
            }
            if err >= TOLERANCE {
                failures.push(format!(
                    "row {row}: {name} length {} vs OpenSim {want}",
                    ws.muscle_length[m]
                ));
            }
        }
        for label in &reference.labels {
            let Some((name, coord)) = label.split_once("_arm_") else {
                continue;
            };
            let c = model.coordinate_index(coord).unwrap();
            muscles::moment_arms(&mut ws, c, &mut arms);
            let m = index(name);
            let dl_dq = reference.column(label).unwrap()[row];
            let want = reference.column(&format!("{name}_solver_{coord}")).unwrap()[row];
            let err = (arms[m] - want).abs();
            let e = per_muscle.iter_mut().find(|x| x.0 == name).unwrap();
            e.2 = e.2.max(err);
            e.3 = e.3.max((arms[m] - dl_dq).abs());
            if err > worst_arm.0 {
                worst_arm = (err, format!("{name} about {coord} at row {row}"));
            }
            if err >= TOLERANCE {
                failures.push(format!(
                    "row {row}: {name} moment arm about {coord} {} vs OpenSim {want}",
                    arms[m]
                ));
            }
            compared += 1;
        }
    }
    println!(
        "{} poses, {} muscles, {compared} moment arms: worst length error {:.2e} m ({}), worst moment arm error {:.2e} m ({})",
        reference.times.len(),
        muscle_names.len(),
        worst_length.0,
        worst_length.1,
        worst_arm.0,
        worst_arm.1
    );
    for (name, l, a, solver) in &per_muscle {
        println!(
            "  {name}: worst length error {l:.2e} m, moment arm {a:.2e} m (vs -dl/dq: {solver:.2e} m)"
        );
    }
    assert!(
        failures.is_empty(),
        "{} of the values differ from OpenSim beyond their tolerance:\n{}",
        failures.len(),
        failures[..failures.len().min(40)].join("\n")
    );
}

/// A pin about z at the origin, a path from ground to the arm over each of seven wrap objects
/// on ground (spheres and cylinders, with and without quadrants, tilted), the model written by
/// OpenSim 4.6 itself (`tools/opensim_wrapping_references.py`), over a full turn of the pin:
/// lengths and moment arms (OpenSim's MomentArmSolver) per muscle, to 0.1 mm.
#[test]
fn pulley_wraps_over_spheres_and_cylinders_match_opensim() {
    let refs = std::env::var_os("MYOFORCE_OPENSIM_REFERENCES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/opensim-references")
        });
    let (osim, sto) = (
        refs.join("wrap_pulley_opensim4.6.osim"),
        refs.join("wrap_pulley_opensim4.6.sto"),
    );
    if !osim.exists() || !sto.exists() {
        println!(
            "SKIPPED: needs OpenSim 4.6's {} (run `python3 tools/opensim_references.py`)",
            sto.display()
        );
        return;
    }
    let reference = Storage::read(&sto).unwrap();
    let (builder, report, _) = load_model(&osim, &ConversionOptions::default()).unwrap();
    assert!(
        !report
            .unconverted
            .iter()
            .any(|u| u.component.contains("Wrap")),
        "{:?}",
        report.unconverted
    );
    let model = builder.build().unwrap();
    let mut ws = Workspace::new(&model);
    let mut arms = vec![0.0; model.n_actuators()];
    let mut worst: Vec<(String, f64, f64)> = model
        .muscles
        .iter()
        .map(|m| (m.name.clone(), 0.0, 0.0))
        .collect();
    let mut failures = Vec::new();
    for row in 0..reference.times.len() {
        let q = reference.column("q").unwrap()[row];
        ws.q[0] = q;
        kinematics::analyse(&model, &mut ws).unwrap();
        muscles::columns(&model, &mut ws);
        muscles::moment_arms(&mut ws, 0, &mut arms);
        for (m, w) in worst.iter_mut().enumerate() {
            let name = &model.muscles[m].name;
            let l = reference.column(&format!("{name}_length")).unwrap()[row];
            let a = reference.column(&format!("{name}_solver_q")).unwrap()[row];
            let (el, ea) = ((ws.muscle_length[m] - l).abs(), (arms[m] - a).abs());
            w.1 = w.1.max(el);
            w.2 = w.2.max(ea);
            if el >= TOLERANCE || ea >= TOLERANCE {
                failures.push(format!(
                    "q = {q}: {name} length {} vs {l}, moment arm {} vs {a}",
                    ws.muscle_length[m], arms[m]
                ));
            }
        }
    }
    for (name, l, a) in &worst {
        println!("  {name}: worst length error {l:.2e} m, moment arm {a:.2e} m");
    }
    assert!(
        failures.is_empty(),
        "{} values differ by 0.1 mm or more:\n{}",
        failures.len(),
        failures[..failures.len().min(40)].join("\n")
    );
}
