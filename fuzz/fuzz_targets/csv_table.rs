//! A comma-separated table (`myoforce_io::csv_table`: a study's measured knee forces and raw
//! EMG), then what the study does with the EMG: the rate from the time column, each channel
//! band-passed (20-400 Hz), rectified and low-passed (6 Hz) by the zero-lag Butterworth filter
//! (study/emg.rs), where the rate allows.
#![no_main]
use libfuzzer_sys::fuzz_target;
use myoforce::signal::filter::lowpass_butterworth_zero_lag;
use myoforce_io::csv_table::parse;
use std::path::Path;

const FILE: &str = "fuzz/input.csv";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let t = match parse(&text, Path::new(FILE)) {
        Ok(t) => t,
        Err(e) => {
            assert_eq!(e.path, Path::new(FILE), "{e}");
            assert!(e.line >= 1, "{e}");
            assert!(!e.message.is_empty(), "{e}");
            return;
        }
    };
    assert_eq!(t.header.len(), t.columns.len());
    let n = t.columns[0].len();
    assert!(t.columns.iter().all(|c| c.len() == n));
    if n < 16 {
        return;
    }
    let times = &t.columns[0];
    let rate = (n - 1) as f64 / (times[n - 1] - times[0]);
    if !(rate.is_finite() && rate > 0.0) {
        return;
    }
    for raw in t.columns.iter().skip(1).take(4) {
        let mut low = raw.clone();
        if lowpass_butterworth_zero_lag(&mut low, rate, 20.0).is_err() {
            continue;
        }
        let mut x: Vec<f64> = raw.iter().zip(&low).map(|(r, l)| r - l).collect();
        if lowpass_butterworth_zero_lag(&mut x, rate, 400.0).is_err() {
            continue;
        }
        for v in &mut x {
            *v = v.abs();
        }
        let _ = lowpass_butterworth_zero_lag(&mut x, rate, 6.0);
    }
});
