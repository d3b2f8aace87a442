//! `.sto`/`.mot` text -> a Storage table.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::check_storage_error;
use myoforce_io::storage::Storage;
use std::path::Path;

const FILE: &str = "fuzz/input.mot";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match Storage::parse(&text, Path::new(FILE)) {
        Ok(s) => {
            assert_eq!(
                s.times.len(),
                s.columns.first().map_or(s.times.len(), |c| c.len())
            );
            assert!(s.columns.iter().all(|c| c.len() == s.times.len()));
        }
        Err(e) => check_storage_error(&e, FILE),
    }
});
