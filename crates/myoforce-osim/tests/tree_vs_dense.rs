//! The tree-structured mechanics (kinematics, resultant reactions, reduction, reactions of
//! Eqn 2.27) against their dense LU/QR references on the built-in lower limb over its demo
//! gait cycle and on OpenSim's gait2392 Static Optimization trial (92 muscles, 23 DOF;
//! skipped with a message where ../shared/data is absent). See the shared helper for what is
//! compared. The recruitment of both reduced systems (p = 2 on activations, cold start) must
//! give the same forces to the solver's accuracy; the condition numbers of the two bases are
//! printed.

#[path = "../../myoforce/tests/common/agreement.rs"]
mod agreement;

use agreement::{compare_frame, Agreement};
use myoforce::drivers::{self, DriverOptions};
use myoforce::{loads, Workspace};
use myoforce_io::{builtin, model_toml, motion};
use std::path::Path;

/// Relative agreement of the mechanics (rounding of two different eliminations).
const TOL: f64 = 1e-10;
/// Relative agreement of the recruited forces: both problems are solved to the recruitment
/// solver's own tolerances, which are far looser than the mechanics' rounding.
const TOL_RECRUITED: f64 = 1e-6;

fn run(
    model: &myoforce::Model,
    d: &drivers::Drivers,
    l: &loads::LoadTable,
    what: &str,
) -> Agreement {
    let mut tree = Workspace::new(model);
    let mut dense = Workspace::new(model);
    let mut worst = Agreement::default();
    let mut conds = Vec::new();
    for f in 0..d.n_frames() {
        d.frame(f, &mut tree.q, &mut tree.qd, &mut tree.qdd);
        let a = compare_frame(model, l.frame(f), &mut tree, &mut dense, true);
        conds.push((a.condition_tree, a.condition_dense));
        worst.worst(&a);
    }
    conds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let med_tree = conds[conds.len() / 2].0;
    conds.sort_by(|a, b| a.1.total_cmp(&b.1));
    let med_dense = conds[conds.len() / 2].1;
    println!(
        "{what}, {} frames: {worst:?}\n  condition of C_red N: tree basis median {med_tree:.3e} max {:.3e}; \
         dense Q basis median {med_dense:.3e} max {:.3e}",
        d.n_frames(),
        worst.condition_tree,
        worst.condition_dense
    );
    worst.assert_below(TOL, what);
    assert!(
        worst.recruited_forces < TOL_RECRUITED,
        "{what}: recruited forces differ by {:.2e}",
        worst.recruited_forces
    );
    worst
}

#[test]
fn built_in_lower_limb_tree_agrees_with_dense() {
    let builder = builtin::lower_limb("HSR").expect("built-in model");
    let model = model_toml::build(&builder, Path::new("builtin:HSR")).expect("valid model");
    let table = builtin::demo_motion("HSR").expect("demo motion");
    let series = motion::coordinate_series(&model, &table, true);
    let d = drivers::prepare(&model, &series, &DriverOptions::default()).expect("drivers");
    let l = loads::sample(&model, &d.times).expect("loads");
    run(&model, &d, &l, "built-in lower limb");
}

#[test]
fn gait2392_tree_agrees_with_dense() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/osm-JointReactionTutorial-gait2392");
    if !dir.is_dir() {
        println!("SKIPPED: {} is absent", dir.display());
        return;
    }
    let (mut builder, _, _) = myoforce_osim::load_model(
        &dir.join("subject01_simbody_adjusted_StaticOp.osim"),
        &myoforce_osim::ConversionOptions::default(),
    )
    .unwrap();
    let (actuators, _) =
        myoforce_osim::read_actuators(&dir.join("gait2392_SO_weak_Residual_Actuators.xml"))
            .unwrap();
    actuators.add_to(&mut builder);
    let bodies: Vec<String> = builder.bodies.iter().map(|b| b.name.clone()).collect();
    let (specs, _) =
        myoforce_osim::load_external_loads(&dir.join("foot_floor_loads.xml"), None, &bodies)
            .unwrap();
    let skeleton = builder.build().unwrap();
    let path = dir.join("subject01_walk1_Kinematics.sto");
    let table = myoforce_io::storage::Storage::read(&path).unwrap();
    let series = motion::coordinate_series(&skeleton, &table, motion::in_degrees(&table, &path));
    let opts = DriverOptions {
        from: Some(0.5),
        to: Some(1.999),
        step: Some(10),
        ..Default::default()
    };
    let d = drivers::prepare(&skeleton, &series, &opts).unwrap();
    for l in specs {
        builder.external_load(myoforce_osim::loads::resample_like_opensim(&l, &d.times).unwrap());
    }
    let model = builder.build().unwrap();
    assert_eq!(model.muscles.len(), 92);
    let l = loads::sample(&model, &d.times).unwrap();
    run(&model, &d, &l, "gait2392");
}
