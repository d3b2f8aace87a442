//! OpenSim tool setup files: the same text read as an AnalyzeTool / InverseDynamicsTool setup
//! (`setup.rs`, what `myoforce opensim` reads first), an InverseKinematicsTool setup and an
//! IKTaskSet file (`ik_setup.rs`: `myoforce ik`, `--weights`, a study's `ik_weights`) and a
//! ScaleTool setup (`scale_setup.rs`: `myoforce scale`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::check_osim_error;
use myoforce_osim::{ik_setup, scale_setup, setup};
use std::path::Path;

const FILE: &str = "fuzz/input_setup.xml";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = Path::new(FILE);
    if let Err(e) = setup::parse_tool_setup(&text, path) {
        check_osim_error(&e, FILE, None);
    }
    if let Err(e) = ik_setup::parse_ik_setup(&text, path) {
        check_osim_error(&e, FILE, None);
    }
    if let Err(e) = ik_setup::parse_task_set_file(&text, path) {
        check_osim_error(&e, FILE, None);
    }
    if let Err(e) = scale_setup::parse_scale_setup(&text, path) {
        check_osim_error(&e, FILE, None);
    }
});
