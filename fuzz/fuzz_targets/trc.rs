//! TRC text -> a marker table, written again and read back.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::check_trc_error;
use myoforce_io::markers::LengthUnit;
use myoforce_io::trc;
use std::path::Path;

const FILE: &str = "fuzz/input.trc";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match trc::parse(&text, Path::new(FILE)) {
        Ok(t) => {
            assert_eq!(t.positions_m.len(), t.n_frames() * t.n_markers());
            assert_eq!(t.frame_numbers.len(), t.n_frames());
            // what the writer writes, the reader reads (names with tabs or line breaks
            // cannot be written and are not read)
            let again = trc::parse(
                &trc::to_text(&t, "x.trc", LengthUnit::Metre),
                Path::new("x.trc"),
            )
            .unwrap_or_else(|e| panic!("written table not read back: {e}"));
            assert_eq!(again.n_frames(), t.n_frames());
            assert_eq!(again.names, t.names);
        }
        Err(e) => check_trc_error(&e, FILE),
    }
});
