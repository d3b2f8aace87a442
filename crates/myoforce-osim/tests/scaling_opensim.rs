//! Scaling against OpenSim 4.6's ScaleTool on subject01_Setup_Scale.xml (the generic gait2392
//! model of osm-Models under the name the setup uses, its marker set file, the static trial),
//! OpenSim's results made on this machine by `tools/opensim_ik_references.py` (skipped, with
//! a message, where they or ../shared/data are absent): every measurement's scale factor,
//! every body's mass, the placed markers, and IK over the walk on our scaled model beside IK on
//! OpenSim's.

use myoforce::model::Model;
use myoforce_osim::ik::{self, MarkerFrames};
use myoforce_osim::ik_setup::{read_ik_setup, IkSetup};
use myoforce_osim::markers::read_marker_set;
use myoforce_osim::read_model;
use myoforce_osim::scale::{self, frame_range};
use myoforce_osim::scale_setup::{read_scale_setup, ScaleSetup};
use myoforce_osim::tree::OsimModel;
use myoforce_osim::ConversionOptions;
use nalgebra::Vector3;
use std::path::Path;

mod common;

/// A TRC file: its names, times and positions (m, NaN for gaps).
fn read_trc(path: &Path) -> (Vec<String>, Vec<f64>, Vec<nalgebra::Vector3<f64>>) {
    let t = myoforce_io::trc::read(path).unwrap();
    (t.names, t.times, t.positions_m)
}

fn engine(osim: &OsimModel) -> Model {
    let options = ConversionOptions {
        muscles: false,
        coordinate_actuators: false,
    };
    myoforce_osim::convert(osim, &options)
        .unwrap()
        .0
        .build()
        .unwrap()
}

#[test]
fn scale_tool_matches_opensim() {
    let Some((root, reference)) = common::data_and_reference("ik/scale/measurement_factors.json")
    else {
        return;
    };
    let dir = reference.parent().unwrap();
    let p = root.join("osm-Gait2392-pipeline");
    let setup = read_scale_setup(&p.join("subject01_Setup_Scale.xml")).unwrap();
    let mut osim =
        read_model(&root.join("osm-Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim"))
            .unwrap();
    let marker_set = p.join("gait2392_Scale_MarkerSet.xml");
    osim.update_marker_set(&read_marker_set(&marker_set).unwrap(), &marker_set)
        .unwrap();
    let model = engine(&osim);
    let static_trial = p.join("subject01_static.trc");
    let (names, times, positions) = read_trc(&static_trial);
    let data = MarkerFrames {
        names: &names,
        times: &times,
        positions: &positions,
    };
    let mut notes = Vec::new();
    let factors = measurement_factors_match(&setup, &model, &osim, &data, &reference, &mut notes);
    scaled_bodies_match(&setup, &factors, &mut osim, dir);
    let (placed, at_their_pose) =
        marker_placement_matches(&setup, &mut osim, &data, &static_trial, dir, &mut notes);
    ik_on_the_scaled_models_matches(&p, dir, &placed, &at_their_pose, &osim);
}

/// Every measurement's scale factor against OpenSim's; the factors.
fn measurement_factors_match(
    setup: &ScaleSetup,
    model: &Model,
    osim: &OsimModel,
    data: &MarkerFrames,
    reference: &Path,
    notes: &mut Vec<String>,
) -> scale::ScaleFactors {
    // the measurements' factors
    let factors = scale::scale_factors(setup, model, osim, Some(data), notes).unwrap();
    let theirs: std::collections::HashMap<String, f64> =
        serde_json_lite(&std::fs::read_to_string(reference).unwrap());
    let mut worst_factor = 0.0f64;
    for (name, f) in &factors.measurements {
        let f = f.expect("every measurement is used");
        let t = theirs[name];
        worst_factor = worst_factor.max((f - t).abs() / t);
    }
    assert_eq!(factors.measurements.len(), theirs.len());
    // measured: 0 (the same doubles)
    common::agreement(
        "ScaleTool measurement factors (gait2392 subject01)",
        "relative",
        worst_factor,
        1e-9,
        1,
        factors.measurements.len(),
    );
    factors
}

/// The masses, mass centres and joint frames of the model scaled by `factors` against those
/// of OpenSim's scaled model (before marker placement); `osim` scaled.
fn scaled_bodies_match(
    setup: &ScaleSetup,
    factors: &scale::ScaleFactors,
    osim: &mut OsimModel,
    dir: &Path,
) {
    // the masses of OpenSim's scaled model (before marker placement)
    let scaler = setup.scaler.as_ref().unwrap();
    scale::scale_model(
        osim,
        &factors.bodies,
        scaler.preserve_mass_distribution,
        setup.mass,
    );
    let scaled_only = read_model(&dir.join("scaled_only.osim")).unwrap();
    let mut worst_mass = 0.0f64;
    let mut worst_location = 0.0f64;
    for b in &scaled_only.bodies {
        let ours = osim.bodies.iter().find(|o| o.name == b.name).unwrap();
        worst_mass = worst_mass.max((ours.mass - b.mass).abs() / b.mass);
        for a in 0..3 {
            worst_location = worst_location.max((ours.mass_center[a] - b.mass_center[a]).abs());
        }
    }
    for j in &scaled_only.joints {
        let ours = osim.joints.iter().find(|o| o.name == j.name).unwrap();
        for a in 0..3 {
            worst_location = worst_location
                .max(
                    (ours.parent.transform.translation[a] - j.parent.transform.translation[a])
                        .abs(),
                )
                .max(
                    (ours.child.transform.translation[a] - j.child.transform.translation[a]).abs(),
                );
        }
    }
    // measured: 3.7e-16 relative, 0 m
    common::agreement(
        "ScaleTool body masses (gait2392 subject01)",
        "relative",
        worst_mass,
        1e-9,
        1,
        scaled_only.bodies.len(),
    );
    common::agreement(
        "ScaleTool mass centres and joint frames (gait2392 subject01)",
        "m",
        worst_location,
        1e-12,
        1,
        scaled_only.bodies.len() + scaled_only.joints.len(),
    );
}

/// Marker placement against OpenSim's; OpenSim's placed model and ours with the markers placed
/// at OpenSim's static pose (`osim`'s markers placed at ours).
fn marker_placement_matches(
    setup: &ScaleSetup,
    osim: &mut OsimModel,
    data: &MarkerFrames,
    static_trial: &Path,
    dir: &Path,
    notes: &mut Vec<String>,
) -> (OsimModel, OsimModel) {
    let (names, times) = (data.names, data.times);
    // marker placement: our static pose's error is at most OpenSim's (OpenSim's assembly stops
    // at its accuracy, 3e-3 short of the minimum here: the poses differ by up to 4 degrees
    // and the markers placed from them by up to 1 cm); at OpenSim's pose the markers are
    // placed where OpenSim places them
    let placer = setup.placer.as_ref().unwrap();
    let scaled_model = engine(osim);
    let [t0, t1] = placer.time_range.unwrap();
    let frames = frame_range(times, t0.max(times[0]), t1.min(*times.last().unwrap()));
    let mean = scale::mean_positions(data, frames);
    let (pose, ours_error) = scale::static_pose(
        osim,
        &scaled_model,
        &placer.tasks,
        names,
        &mean,
        static_trial,
        None,
        notes,
    )
    .unwrap();
    let q_os = their_static_pose(&dir.join("static_pose.mot"), &scaled_model);
    let times0 = [0.0];
    let averaged = MarkerFrames {
        names,
        times: &times0,
        positions: &mean,
    };
    let trial = ik::ik_trial(
        &scaled_model,
        Some(osim),
        Some(&placer.tasks),
        &averaged,
        None,
        static_trial,
    )
    .unwrap();
    let mut solver = myoforce::ik::IkSolver::new(&scaled_model, trial.problem.clone()).unwrap();
    let mut observed = vec![None; trial.columns.len()];
    ik::observe(&averaged, names.len(), 0, &trial.columns, &mut observed);
    let theirs_error = solver.objective(&scaled_model, &observed, &q_os);
    eprintln!(
        "static pose: weighted squared error {ours_error:e} (OpenSim's pose: {theirs_error:e})"
    );
    assert!(
        ours_error <= theirs_error + 1e-6,
        "{ours_error} > {theirs_error}"
    );
    let mut at_their_pose = osim.clone();
    scale::move_markers(&mut at_their_pose, &scaled_model, &q_os, names, &mean);
    scale::move_markers(osim, &scaled_model, &pose, names, &mean);
    let placed = read_model(&dir.join("scaled.osim")).unwrap();
    let mut worst_marker = 0.0f64;
    assert_eq!(placed.markers.len(), at_their_pose.markers.len());
    for m in &placed.markers {
        let ours = at_their_pose
            .markers
            .iter()
            .find(|o| o.name == m.name)
            .unwrap();
        assert_eq!(ours.body, m.body);
        let d = (Vector3::from(ours.location) - Vector3::from(m.location)).norm();
        worst_marker = worst_marker.max(d);
    }
    // measured: 1.0e-8 m (OpenSim's static pose is printed to 8 decimals)
    common::agreement(
        "ScaleTool placed markers (gait2392 subject01, at OpenSim's static pose)",
        "m",
        worst_marker,
        1e-5,
        1,
        placed.markers.len(),
    );
    (placed, at_their_pose)
}

/// IK over the walk on a scaled model: its results, the engine model, the trial and the worst
/// marker RMS over the frames (m).
fn ik_walk(
    o: &OsimModel,
    ik_setup: &IkSetup,
    walk_data: &MarkerFrames,
    walk: &Path,
) -> (ik::IkResults, Model, ik::IkTrial, f64) {
    let m = engine(o);
    let trial = ik::ik_trial(
        &m,
        Some(o),
        Some(&ik_setup.tasks),
        walk_data,
        ik_setup.time_range,
        walk,
    )
    .unwrap();
    let r = ik::solve_trial(&m, &trial, walk_data, &mut |_, _| {}).unwrap();
    let rms: f64 = r
        .squared_errors
        .chunks(trial.columns.len())
        .map(|row| (row.iter().sum::<f64>() / row.len() as f64).sqrt())
        .fold(0.0, f64::max);
    (r, m, trial, rms)
}

/// IK over the walk on both scaled models: on ours with the markers placed at OpenSim's pose
/// the coordinates of IK on OpenSim's scaled model; on OpenSim's, our error at most OpenSim's
/// IK's at every frame.
fn ik_on_the_scaled_models_matches(
    p: &Path,
    dir: &Path,
    placed: &OsimModel,
    at_their_pose: &OsimModel,
    osim: &OsimModel,
) {
    let ik_ref = dir.parent().unwrap().join("scaled_gait2392_walk1/ik.mot");
    let ik_setup = read_ik_setup(&p.join("subject01_Setup_IK.xml")).unwrap();
    let walk = p.join("subject01_walk1.trc");
    let (wn, wt, wp) = read_trc(&walk);
    let walk_data = MarkerFrames {
        names: &wn,
        times: &wt,
        positions: &wp,
    };
    let (theirs_ik, theirs_model, theirs_trial, theirs_rms) =
        ik_walk(placed, &ik_setup, &walk_data, &walk);
    let (same_ik, _, _, _) = ik_walk(at_their_pose, &ik_setup, &walk_data, &walk);
    let (ours_ik, _, _, ours_rms) = ik_walk(osim, &ik_setup, &walk_data, &walk);
    // IK on our scaled model with the markers placed at OpenSim's static pose against IK on
    // OpenSim's scaled model: the same coordinates (measured: 1.8e-8 rad or m)
    let worst = same_ik
        .q
        .iter()
        .zip(&theirs_ik.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    common::agreement(
        "IK on the scaled model (markers placed at OpenSim's pose) vs on OpenSim's scaled model",
        "rad or m",
        worst,
        1e-5,
        same_ik.times.len(),
        theirs_model.coordinates.len(),
    );
    // OpenSim's IK on its scaled model: our weighted squared error at most its own at every
    // frame, as on the published model
    let opensim_ik = myoforce_io::storage::Storage::read(&ik_ref).unwrap();
    assert_eq!(opensim_ik.times.len(), theirs_ik.times.len());
    let excess = error_excess_over_opensim(
        &theirs_model,
        &theirs_trial,
        &theirs_ik,
        &opensim_ik,
        &walk_data,
    );
    eprintln!(
        "IK on OpenSim's scaled model: our error exceeds OpenSim's by at most {excess:e} m^2"
    );
    assert!(excess <= 1e-6, "{excess:e}");
    // IK on our own scaled model (our static pose): the walk's worst marker RMS beside the one
    // on OpenSim's scaled model
    eprintln!(
        "worst marker RMS over the walk: {:.3} mm on our scaled model, {:.3} mm on OpenSim's",
        ours_rms * 1e3,
        theirs_rms * 1e3
    );
    assert_eq!(ours_ik.times.len(), opensim_ik.times.len());
}

/// The largest excess over the frames of our IK's weighted squared error over that of
/// OpenSim's IK (`opensim_ik`, degrees and m) on the same model (m^2).
fn error_excess_over_opensim(
    model: &Model,
    trial: &ik::IkTrial,
    ours: &ik::IkResults,
    opensim_ik: &myoforce_io::storage::Storage,
    walk_data: &MarkerFrames,
) -> f64 {
    let mut solver = myoforce::ik::IkSolver::new(model, trial.problem.clone()).unwrap();
    let mut observed = vec![None; trial.columns.len()];
    let nc = model.coordinates.len();
    let mut excess = f64::NEG_INFINITY;
    for r in 0..ours.times.len() {
        let q_os: Vec<f64> = model
            .coordinates
            .iter()
            .map(|c| {
                let v = opensim_ik.column(&c.name).unwrap()[r];
                if c.kind == myoforce::model::CoordinateKind::Rotational {
                    v.to_radians()
                } else {
                    v
                }
            })
            .collect();
        ik::observe(
            walk_data,
            walk_data.names.len(),
            trial.first_frame + r,
            &trial.columns,
            &mut observed,
        );
        let o = solver.objective(model, &observed, &ours.q[r * nc..(r + 1) * nc]);
        let opensim = solver.objective(model, &observed, &q_os);
        excess = excess.max(o - opensim);
    }
    excess
}

/// OpenSim's static pose (its MarkerPlacer's motion, rad and m) in the model's coordinates.
fn their_static_pose(path: &Path, model: &Model) -> Vec<f64> {
    let st = myoforce_io::storage::Storage::read(path).unwrap();
    model
        .coordinates
        .iter()
        .map(|c| {
            st.column(&format!(
                "/jointset/{}/{}/value",
                model.joints[c.joint].name, c.name
            ))
            .unwrap()[0]
        })
        .collect()
}

/// Marker placement with a task from the MarkerPlacer's coordinate file (the reference
/// script's subject01 setup with lumbar_extension, weight 1000, from a file at -5 degrees):
/// our static pose's weighted squared error at most OpenSim's (the same targets, at the time
/// range's start, as OpenSim takes them), lumbar_extension at the file's value in both, and
/// at OpenSim's pose the markers placed where OpenSim places them.
#[test]
fn marker_placement_with_a_coordinate_file_matches_opensim() {
    let Some((_, reference)) = common::data_and_reference("ik/scale_from_file/static_pose.mot")
    else {
        return;
    };
    let dir = reference.parent().unwrap();
    let setup = read_scale_setup(&dir.join("setup.xml")).unwrap();
    let mut osim = read_model(setup.model_file.as_ref().unwrap()).unwrap();
    let marker_set = setup.marker_set_file.clone().unwrap();
    osim.update_marker_set(&read_marker_set(&marker_set).unwrap(), &marker_set)
        .unwrap();
    let placer = setup.placer.as_ref().unwrap();
    let static_trial = placer.marker_file.clone().unwrap();
    let (names, times, positions) = read_trc(&static_trial);
    let data = MarkerFrames {
        names: &names,
        times: &times,
        positions: &positions,
    };
    let mut notes = Vec::new();
    let factors =
        scale::scale_factors(&setup, &engine(&osim), &osim, Some(&data), &mut notes).unwrap();
    let scaler = setup.scaler.as_ref().unwrap();
    scale::scale_model(
        &mut osim,
        &factors.bodies,
        scaler.preserve_mass_distribution,
        setup.mass,
    );
    let model = engine(&osim);
    let [t0, t1] = placer.time_range.unwrap();
    let start = t0.max(times[0]);
    let mean = scale::mean_positions(
        &data,
        frame_range(&times, start, t1.min(times[times.len() - 1])),
    );
    let file = placer.coordinate_file.clone().unwrap();
    let table = myoforce_io::storage::Storage::read(&file).unwrap();
    let coordinates = scale::PlacerCoordinates {
        table: &table,
        path: &file,
        time: start,
    };
    let (pose, ours) = scale::static_pose(
        &osim,
        &model,
        &placer.tasks,
        &names,
        &mean,
        &static_trial,
        Some(&coordinates),
        &mut notes,
    )
    .unwrap();
    let q_os = their_static_pose(&reference, &model);
    // our objective at OpenSim's pose, with the same targets
    let averaged = MarkerFrames {
        names: &names,
        times: &[0.0],
        positions: &mean,
    };
    let mut trial = ik::ik_trial(
        &model,
        Some(&osim),
        Some(&placer.tasks),
        &averaged,
        None,
        &static_trial,
    )
    .unwrap();
    ik::coordinate_targets(&mut trial, &model, &table, &file).unwrap();
    let mut solver = myoforce::ik::IkSolver::new(&model, trial.problem.clone()).unwrap();
    ik::set_file_targets(&mut solver, &trial, start).unwrap();
    let mut observed = vec![None; trial.columns.len()];
    ik::observe(&averaged, names.len(), 0, &trial.columns, &mut observed);
    let theirs = solver.objective(&model, &observed, &q_os);
    eprintln!("static pose with a coordinate file: weighted squared error {ours:e} (OpenSim's pose: {theirs:e})");
    assert!(ours <= theirs + 1e-6, "{ours} > {theirs}");
    let lumbar = model.coordinate_index("lumbar_extension").unwrap();
    for q in [&pose, &q_os] {
        assert!(
            (q[lumbar].to_degrees() + 5.0).abs() < 0.05,
            "{}",
            q[lumbar].to_degrees()
        );
    }
    scale::move_markers(&mut osim, &model, &q_os, &names, &mean);
    let placed = read_model(&dir.join("scaled.osim")).unwrap();
    let mut worst = 0.0f64;
    for m in &placed.markers {
        let o = osim.markers.iter().find(|o| o.name == m.name).unwrap();
        worst = worst.max((Vector3::from(o.location) - Vector3::from(m.location)).norm());
    }
    // measured: 1.0e-8 m (OpenSim's static pose printed to 8 decimals)
    common::agreement(
        "ScaleTool placed markers with a coordinate file (at OpenSim's static pose)",
        "m",
        worst,
        1e-7,
        1,
        placed.markers.len(),
    );
}

/// The flat JSON object of numbers the reference script writes.
fn serde_json_lite(text: &str) -> std::collections::HashMap<String, f64> {
    let mut out = std::collections::HashMap::new();
    for part in text
        .trim()
        .trim_start_matches('{')
        .trim_end_matches('}')
        .split(',')
    {
        let mut kv = part.splitn(2, ':');
        let k = kv.next().unwrap().trim().trim_matches('"').to_string();
        let v: f64 = kv.next().unwrap().trim().parse().unwrap();
        out.insert(k, v);
    }
    out
}
