//! An ExternalLoads XML file and its Storage data file (joined by `SEPARATOR`) -> the
//! engine's load specs for a gait model's bodies -> resampled at the data's times and between
//! them, as the command line does.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::{check_osim_error, check_storage_error, split};
use myoforce_io::storage::Storage;
use myoforce_osim::loads::{external_load_specs, parse_external_loads, resample_like_opensim};
use std::path::Path;

const FILE: &str = "fuzz/input_loads.xml";
const DATA: &str = "fuzz/input_grf.mot";

fuzz_target!(|data: &[u8]| {
    let (xml, table) = split(data);
    let file = match parse_external_loads(&xml, Path::new(FILE)) {
        Ok(f) => f,
        Err(e) => return check_osim_error(&e, FILE, Some(DATA)),
    };
    let table = match Storage::parse(&table, Path::new(DATA)) {
        Ok(t) => t,
        Err(e) => return check_storage_error(&e, DATA),
    };
    let bodies: Vec<String> = [
        "pelvis",
        "calcn_r",
        "calcn_l",
        "toes_r",
        "r_ulna_radius_hand",
        "rod1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let (specs, _report) = match external_load_specs(&file, &table, DATA, &bodies) {
        Ok(x) => x,
        Err(e) => return check_osim_error(&e, FILE, Some(DATA)),
    };
    let mut times = table.times.clone();
    times.extend(table.times.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    for s in &specs {
        if let Err(e) = resample_like_opensim(s, &times) {
            assert!(e.contains(&format!("external load '{}'", s.name)), "{e}");
        }
    }
});
