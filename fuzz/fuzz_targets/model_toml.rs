//! A TOML model (or muscle-set) file and an external-load data file it names (joined by
//! `SEPARATOR`) -> the engine's builder (model_toml.rs, wrap_toml.rs) -> the built model,
//! analysed at its zero pose.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::{build_and_evaluate, check_model_error, check_toml_error, skeleton, split};
use myoforce_io::model_toml::{add_muscles, parse_model, ModelFileError};
use myoforce_io::storage::Storage;
use std::path::Path;

const FILE: &str = "fuzz/input.toml";
const DATA: &str = "fuzz/input_grf.mot";

fuzz_target!(|data: &[u8]| {
    let (toml, table) = split(data);
    let read = |_rel: &str| Storage::parse(&table, Path::new(DATA)).map_err(ModelFileError::from);
    match parse_model(&toml, Path::new(FILE), &read) {
        Ok(b) => {
            if let Err(e) = build_and_evaluate(&b) {
                check_model_error(&e);
            }
        }
        Err(e) => check_toml_error(&e, FILE, DATA),
    }
    // the same text as a muscle set over a built-in skeleton
    let mut b = skeleton().clone();
    match add_muscles(&mut b, &toml, Path::new(FILE)) {
        Ok(()) => {
            if let Err(e) = build_and_evaluate(&b) {
                check_model_error(&e);
            }
        }
        Err(e) => check_toml_error(&e, FILE, DATA),
    }
});
