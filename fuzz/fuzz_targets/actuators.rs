//! An OpenSim actuator file (ForceSet XML) -> reserves and body actuators, added to a
//! built-in model that is then built.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::{check_model_error, check_osim_error, skeleton};
use myoforce_osim::actuators::parse_actuators;
use std::path::Path;

const FILE: &str = "fuzz/input_actuators.xml";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (file, _report) = match parse_actuators(&text, Path::new(FILE)) {
        Ok(x) => x,
        Err(e) => return check_osim_error(&e, FILE, None),
    };
    let mut b = skeleton().clone();
    file.add_to(&mut b);
    if let Err(e) = b.build() {
        check_model_error(&e);
    }
});
