//! `.osim` text -> the typed tree (xml.rs, read.rs) -> the engine's builder (convert.rs) ->
//! the built model, analysed at its zero pose.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::{build_and_evaluate, check_model_error, check_osim_error};
use myoforce_osim::{convert, parse_model, ConversionOptions};
use std::path::Path;

const FILE: &str = "fuzz/input.osim";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let tree = match parse_model(&text, Path::new(FILE)) {
        Ok(t) => t,
        Err(e) => return check_osim_error(&e, FILE, None),
    };
    let (builder, _report) = match convert(&tree, &ConversionOptions::default()) {
        Ok(x) => x,
        Err(e) => return check_osim_error(&e, FILE, None),
    };
    if let Err(e) = build_and_evaluate(&builder) {
        check_model_error(&e);
    }
});
