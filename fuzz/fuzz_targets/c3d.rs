//! C3D bytes -> markers, analog channels, events and plates, then the plates' loads (with and
//! without the low-pass).
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce_fuzz::check_c3d_error;
use myoforce_io::c3d::{self, C3dOptions};
use myoforce_io::force_plates::{plate_loads, PlateOptions};
use std::path::Path;

const FILE: &str = "fuzz/input.c3d";

fuzz_target!(|data: &[u8]| {
    match c3d::parse(data, Path::new(FILE), &C3dOptions::default()) {
        Ok(c) => {
            let m = &c.markers;
            assert_eq!(m.positions_m.len(), m.n_frames() * m.n_markers());
            assert_eq!(c.residuals_m.len(), m.positions_m.len());
            let n = c.analog.n_samples();
            assert!(c.analog.channels.iter().all(|ch| ch.len() == n));
            assert_eq!(n, m.n_frames() * c.analog.samples_per_frame);
            for options in [
                PlateOptions::default(),
                PlateOptions {
                    threshold_n: 20.0,
                    lowpass_hz: Some(6.0),
                },
            ] {
                match plate_loads(&c, &options) {
                    Ok(loads) => assert!(loads.iter().all(|l| l.force_n.len() == n)),
                    Err(e) => check_c3d_error(&e, FILE, data.len()),
                }
            }
        }
        Err(e) => check_c3d_error(&e, FILE, data.len()),
    }
});
