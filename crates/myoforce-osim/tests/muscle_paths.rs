//! Muscle path lengths and moment arms of the converted Gait2392 model against OpenSim 4.6:
//! its ConditionalPathPoints and MovingPathPoints (rectus femoris, vastus intermedius,
//! gracilis, gastrocnemius, psoas, iliacus) at poses of the walk and along a knee and hip
//! sweep that switches the conditional points. OpenSim's values are made on the test machine
//! by `tools/opensim_references.py` (its PathWrapSets, empty in this model, cleared; wrapping
//! is tested in muscle_wrapping.rs and path_sweeps.rs); skipped, with a message, where they or
//! `../shared/data` are absent.

use myoforce::muscles;

mod common;

/// m: lengths and moment arms
const TOLERANCE: f64 = 1e-6;

#[test]
fn gait2392_path_lengths_and_moment_arms_match_opensim() {
    let Some(case) = common::paths::path_case(
        "gait2392_muscle_paths_opensim4.6.sto",
        "osm-Gait2392-pipeline/OutputReference/subject01_simbody.osim",
    ) else {
        return;
    };
    let (model, reference, muscle_names) = (&case.model, &case.reference, &case.muscle_names);
    let (mut ws, mut arms) = case.workspace();
    assert!(muscle_names.len() >= 6);
    let (mut worst_length, mut worst_arm) = (0.0f64, 0.0f64);
    let mut compared = 0;
    for row in 0..reference.times.len() {
        case.pose(&mut ws, row);
        for name in muscle_names {
            let m = model
                .muscles
                .iter()
                .position(|x| &x.name == name)
                .unwrap_or_else(|| panic!("muscle '{name}' converted"));
            let want = reference.column(&format!("{name}_length")).unwrap()[row];
            let err = (ws.muscle_length[m] - want).abs();
            worst_length = worst_length.max(err);
            assert!(
                err < TOLERANCE,
                "row {row}: {name} length {} vs OpenSim {want}",
                ws.muscle_length[m]
            );
        }
        for label in &reference.labels {
            let Some((name, coord)) = label.split_once("_arm_") else {
                continue;
            };
            let c = model.coordinate_index(coord).unwrap();
            muscles::moment_arms(&mut ws, c, &mut arms);
            let m = model.muscles.iter().position(|x| x.name == name).unwrap();
            let want = reference.column(label).unwrap()[row];
            let err = (arms[m] - want).abs();
            worst_arm = worst_arm.max(err);
            assert!(
                err < TOLERANCE,
                "row {row}: {name} moment arm about {coord} {} vs OpenSim {want}",
                arms[m]
            );
            compared += 1;
        }
    }
    println!(
        "{} poses, {compared} moment arms: worst length error {worst_length:.2e} m, worst moment arm error {worst_arm:.2e} m",
        reference.times.len()
    );
}
