//! The trials the mechanics tests run: the built-in lower limb over its demo gait cycle, and
//! the JointReactionTutorial's gait2392 Static Optimization trial (92 muscles, 23 DOF, weak
//! pelvis residuals, 0.5-1.999 s, every 10th frame: the case `tools/side_by_side.py` times
//! against OpenSim), `None` with a message where ../shared/data is absent.
#![allow(dead_code)]

use myoforce::drivers::{self, DriverOptions, Drivers};
use myoforce::loads::{self, LoadTable};
use myoforce::Model;
use myoforce_io::{builtin, model_toml, motion};
use std::path::Path;

pub fn lower_limb() -> (Model, Drivers, LoadTable) {
    let builder = builtin::lower_limb("HSR").expect("built-in model");
    let model = model_toml::build(&builder, Path::new("builtin:HSR")).expect("valid model");
    let table = builtin::demo_motion("HSR").expect("demo motion");
    let series = motion::coordinate_series(&model, &table, true);
    let d = drivers::prepare(&model, &series, &DriverOptions::default()).expect("drivers");
    let l = loads::sample(&model, &d.times).expect("loads");
    (model, d, l)
}

pub fn gait2392() -> Option<(Model, Drivers, LoadTable)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/osm-JointReactionTutorial-gait2392");
    if !dir.is_dir() {
        println!("SKIPPED: {} is absent", dir.display());
        return None;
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
    Some((model, d, l))
}
