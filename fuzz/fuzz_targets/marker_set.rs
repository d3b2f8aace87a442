//! An OpenSim marker set file (`<MarkerSet>`, `markers.rs`: `myoforce scale`'s
//! marker_set_file, `ik`'s and `scale`'s marker placement). The MarkerSet inside an .osim is
//! read by the same function (`read_set`) from the `osim` target.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::check_osim_error;
use myoforce_osim::markers::parse_marker_set;
use std::path::Path;

const FILE: &str = "fuzz/input_markers.xml";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Err(e) = parse_marker_set(&text, Path::new(FILE)) {
        check_osim_error(&e, FILE, None);
    }
});
