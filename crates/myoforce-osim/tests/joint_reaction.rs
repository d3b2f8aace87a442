//! Static Optimization and Joint Reaction of the JointReactionTutorial (gait2392: 92 muscles,
//! 23 DOF, weak pelvis residuals, RRA kinematics, 0.5-1.999 s, every 10th frame, no filter)
//! against OpenSim 4.6 run on the same inputs with activation exponent 2 and muscle physiology
//! off (made by `tools/opensim_references.py` into `target/opensim-references`; skipped with a
//! message where it or the data is absent, a failure under `MYOFORCE_STRICT=1`). Every frame of
//! OpenSim's results is a frame of ours; the bounds below, with the agreement measured, are
//! about 10x above it or, where that would be looser, the bound held before.

use myoforce::analysis::recruitment::{self, RecruitmentResults, Shift, Status};
use myoforce::model::Model;
use myoforce::recruit::RecruitSettings;
use myoforce::Workspace;
use myoforce_io::storage::Storage;

mod common;
#[path = "common/trials.rs"]
mod trials;

const SAME_TIME: f64 = 1e-5;

/// Muscle activations, largest |ours - OpenSim| over all frames and muscles: measured 7.58e-3
/// (ext_dig_r; held to 0.02, 2.6x, not looser than before).
const ACTIVATION_MAX: f64 = 0.02;
/// Muscle activations, median |ours - OpenSim|: measured 1.06e-4.
const ACTIVATION_MEDIAN: f64 = 1e-3;
/// The weak pelvis residuals (optimal force 1: control = N or N m), largest |ours - OpenSim|:
/// forces measured 1.93 N (FZ; the controls are at the level of OpenSim's optimizer tolerance,
/// their peaks 3-16 N), moments 0.102 N m (MX; peaks 19-57 N m).
const RESIDUAL_FORCE: f64 = 20.0;
const RESIDUAL_MOMENT: f64 = 1.0;
/// Reactions on the child in ground, largest |ours - OpenSim| over the frames relative to the
/// trial's peak |F|: measured hip_r 6.75e-3, knee_r 2.90e-3, ankle_r 2.17e-3 (held to 2 %,
/// 3x-9x, not looser than before).
const REACTION: f64 = 0.02;
/// Our frame at OpenSim's time `t`.
fn frame_of(times: &[f64], t: f64) -> usize {
    times
        .iter()
        .position(|&x| (x - t).abs() < SAME_TIME)
        .unwrap_or_else(|| panic!("no frame at OpenSim's t = {t}"))
}

#[test]
fn gait2392_static_optimization_and_joint_reactions_match_opensim() {
    let Some((root, refs)) =
        common::data_and_reference("gait2392_JR_JointReaction_ReactionLoads.sto")
    else {
        return;
    };
    let refs = refs.parent().unwrap().to_path_buf();
    let (model, d, lt) = trials::gait2392_in(&root);
    let mut ws = Workspace::new(&model);
    let res = recruitment::run(
        &model,
        &d,
        &lt,
        &RecruitSettings::default(),
        &Shift::none(model.muscles.len()),
        &mut ws,
    );
    for f in &res.frames {
        assert_eq!(f.status, Status::Solved, "t = {}: {:?}", f.time, f.reason);
    }
    let act = Storage::read(&refs.join("gait2392_SO_StaticOptimization_activation.sto")).unwrap();
    assert_eq!(act.times.len(), d.times.len(), "frames");
    activations_match(&model, &res, &d.times, &act);
    residuals_match(&model, &res, &d.times, &act);
    let jr = Storage::read(&refs.join("gait2392_JR_JointReaction_ReactionLoads.sto")).unwrap();
    assert_eq!(jr.times.len(), d.times.len(), "frames");
    reactions_match(&model, &res, &d.times, &jr);
}

/// The muscles' and then the reserves' names, in the order of the actuators.
fn actuator_names(model: &Model) -> Vec<&str> {
    model
        .muscles
        .iter()
        .map(|m| m.name.as_str())
        .chain(model.reserves.iter().map(|r| r.name.as_str()))
        .collect()
}

/// Muscle activations against OpenSim's (`act`): the largest and the median difference.
fn activations_match(model: &Model, res: &RecruitmentResults, times: &[f64], act: &Storage) {
    let frames = act.times.len();
    let na = model.n_actuators();
    let names = actuator_names(model);
    let mut all = Vec::new();
    let mut worst = (0.0, "", 0.0);
    for (r, &t) in act.times.iter().enumerate() {
        let k = frame_of(times, t);
        // muscles: activations in [0.01, 1]; the residuals' controls (optimal force 1 N, N m)
        // are forces of a few newtons, at the level of OpenSim's optimizer tolerance: held
        // below to their own bounds
        for (a, name) in names.iter().enumerate().take(model.muscles.len()) {
            let theirs = act
                .column(name)
                .unwrap_or_else(|| panic!("no column {name}"))[r];
            let e = (res.activations[k * na + a] - theirs).abs();
            assert!(e.is_finite());
            if e > worst.0 {
                worst = (e, name, t);
            }
            all.push(e);
        }
    }
    all.sort_by(f64::total_cmp);
    let (max, median) = (*all.last().unwrap(), all[all.len() / 2]);
    println!(
        "activations: max |diff| {max:.3e} ({} at t = {}), median {median:.3e}",
        worst.1, worst.2
    );
    assert_eq!(all.len(), frames * model.muscles.len(), "values compared");
    let nm = model.muscles.len();
    let what = "gait2392 SO muscle activations vs OpenSim 4.6";
    common::agreement(
        &format!("{what}, max"),
        "activation",
        max,
        ACTIVATION_MAX,
        frames,
        nm,
    );
    common::agreement(
        &format!("{what}, median"),
        "activation",
        median,
        ACTIVATION_MEDIAN,
        frames,
        nm,
    );
}

/// The weak pelvis residuals against OpenSim's: forces (FX, FY, FZ) in N, moments (MX, MY,
/// MZ) in N m.
fn residuals_match(model: &Model, res: &RecruitmentResults, times: &[f64], act: &Storage) {
    let frames = act.times.len();
    let na = model.n_actuators();
    let nm = model.muscles.len();
    let names = actuator_names(model);
    let (mut forces, mut moments) = ((0.0f64, 0), (0.0f64, 0));
    for (a, name) in names.iter().enumerate().skip(nm) {
        let theirs = act
            .column(name)
            .unwrap_or_else(|| panic!("no column {name}"));
        let peak = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst =
            common::worst_of((0..frames).map(|r| {
                (res.activations[frame_of(times, act.times[r]) * na + a] - theirs[r]).abs()
            }));
        println!(
            "residual {name}: peak {peak:.2}, worst |diff| {worst:.3} ({:.2} % of peak)",
            100.0 * worst / peak
        );
        let group = if name.starts_with('F') {
            &mut forces
        } else {
            &mut moments
        };
        group.0 = common::worst_of([group.0, worst]);
        group.1 += 1;
    }
    assert_eq!((forces.1, moments.1), (3, 3), "residuals compared");
    let what = "gait2392 SO pelvis residuals vs OpenSim 4.6";
    common::agreement(
        &format!("{what}, forces"),
        "N",
        forces.0,
        RESIDUAL_FORCE,
        frames,
        forces.1,
    );
    common::agreement(
        &format!("{what}, moments"),
        "N m",
        moments.0,
        RESIDUAL_MOMENT,
        frames,
        moments.1,
    );
}

/// Joint reactions on the child in ground against OpenSim's (`jr`), relative to the trial's
/// peak.
fn reactions_match(model: &Model, res: &RecruitmentResults, times: &[f64], jr: &Storage) {
    let nj = model.joints.len();
    for (joint, child) in [
        ("hip_r", "femur_r"),
        ("knee_r", "tibia_r"),
        ("ankle_r", "talus_r"),
    ] {
        let k = model.joint_index(joint).unwrap();
        let cols: Vec<&[f64]> = ["fx", "fy", "fz"]
            .iter()
            .map(|c| {
                jr.column(&format!("{joint}_on_{child}_in_ground_{c}"))
                    .unwrap()
            })
            .collect();
        let peak = (0..jr.times.len())
            .map(|r| (cols[0][r].powi(2) + cols[1][r].powi(2) + cols[2][r].powi(2)).sqrt())
            .fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for (r, &t) in jr.times.iter().enumerate() {
            let f = res.joint_loads[frame_of(times, t) * nj + k].force_in_ground;
            let e = ((f.x - cols[0][r]).powi(2)
                + (f.y - cols[1][r]).powi(2)
                + (f.z - cols[2][r]).powi(2))
            .sqrt();
            worst = common::worst_of([worst, e / peak]);
        }
        println!(
            "{joint}: peak {peak:.1} N, worst |ours - OpenSim| {:.3} % of it",
            100.0 * worst
        );
        common::agreement(
            &format!("JR gait2392 {joint} on {child} in ground vs OpenSim 4.6"),
            "of peak |F|",
            worst,
            REACTION,
            jr.times.len(),
            3,
        );
    }
}
