//! A trial analysed chunk by chunk: the results do not depend on the chunk size (the
//! recruitment's warm start and the loads' interpolation carry over from chunk to chunk),
//! and a long motion's drivers differentiated per window equal those of the whole motion
//! (central differences to the bit, the quintic spline to rounding).

use myoforce::recruit::Criterion;
use myoforce::signal::chunks::DriverChunks;
use myoforce::signal::drivers::{self, CoordinateSeries, Derivatives, DriverOptions, Drivers};
use myoforce_io::{builtin, model_toml, motion};
use myoforce_trial::{run, Collected, ModelSource, Trial, TrialSpec};
use std::path::Path;

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Everything but the timings of a collected trial.
fn same(a: &Collected, b: &Collected) {
    assert_eq!(bits(&a.times), bits(&b.times));
    assert_eq!(bits(&a.forces), bits(&b.forces));
    assert_eq!(bits(&a.activations), bits(&b.activations));
    assert_eq!(bits(&a.generalized_forces), bits(&b.generalized_forces));
    assert_eq!(a.joint_loads, b.joint_loads);
    assert_eq!(a.solved, b.solved);
    assert_eq!(a.reports.len(), b.reports.len());
    for (x, y) in a.reports.iter().zip(&b.reports) {
        assert_eq!(x.status, y.status);
        assert_eq!(x.solver_iterations, y.solver_iterations);
        assert_eq!(x.path, y.path);
        assert_eq!(
            bits(&[x.objective, x.eps_f, x.eps_m, x.condition]),
            bits(&[y.objective, y.eps_f, y.eps_m, y.condition])
        );
    }
    assert_eq!(a.statuses, b.statuses);
}

/// The demo walk (136 frames) in chunks of 1, 5 and 1024 frames (the whole trial): the same
/// bits, for recruitment with a criterion solved by the warm-started dual Newton method and
/// one by the simplex (its bases carried over), and for inverse dynamics.
#[test]
fn results_do_not_depend_on_the_chunk_size() {
    for criterion in [
        Criterion::Polynomial { p: 3.0 },
        Criterion::MinMax { eps: 0.0 },
    ] {
        let mut spec = TrialSpec::new(ModelSource::parse("builtin:PFL"));
        spec.settings.criterion = criterion;
        let trial = Trial::assemble(&spec, None, &mut |w| panic!("{w}")).unwrap();
        let collect = |chunk: usize| {
            let mut c = Collected::default();
            let o = run::recruitment_in_chunks(&trial, &mut c, chunk).unwrap();
            assert_eq!(o.n_frames, 136);
            c
        };
        let whole = collect(1024);
        assert!(whole.solved.iter().filter(|s| **s).count() > 100);
        for chunk in [1, 5] {
            same(&collect(chunk), &whole);
        }
        let id = |chunk: usize| {
            let mut c = Collected::default();
            run::inverse_dynamics_in_chunks(&trial, &mut c, chunk).unwrap();
            c
        };
        same(&id(7), &id(1024));
    }
}

/// The demo motion repeated to 3000 samples (each repetition shifted in time by the cycle's
/// length).
fn long_series() -> (myoforce::Model, CoordinateSeries) {
    let m = model_toml::build(
        &builtin::lower_limb("HSR").unwrap(),
        Path::new("builtin:HSR"),
    )
    .unwrap();
    let table = builtin::demo_motion("HSR").unwrap();
    let cycle = motion::coordinate_series(&m, &table, true).unwrap();
    let n = cycle.times.len() - 1; // the last sample is the next cycle's first
    let period = cycle.times[n] - cycle.times[0];
    let total = 3000;
    let times = (0..total)
        .map(|i| cycle.times[i % n] + (i / n) as f64 * period)
        .collect();
    let columns = cycle
        .columns
        .iter()
        .map(|(name, v)| (name.clone(), (0..total).map(|i| v[i % n]).collect()))
        .collect();
    (m, CoordinateSeries { times, columns })
}

/// Drivers chunk by chunk, `size` frames each.
fn chunked(chunks: &DriverChunks, size: usize) -> Drivers {
    let mut all = Drivers::default();
    let mut part = Drivers::default();
    let n = chunks.n_frames();
    for start in (0..n).step_by(size) {
        chunks
            .chunk(start..(start + size).min(n), &mut part)
            .unwrap();
        all.times.extend_from_slice(&part.times);
        all.q.extend_from_slice(&part.q);
        all.qd.extend_from_slice(&part.qd);
        all.qdd.extend_from_slice(&part.qdd);
        all.n_coordinates = part.n_coordinates;
    }
    all
}

/// The largest difference of `a` from `b` relative to the largest magnitude of `b`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Windowed drivers (every chunk of 97 frames fitted over its samples and 100 more at each
/// end) against the whole motion's: central differences to the bit; the quintic spline's
/// q, q', q'' and OpenSim's spline of the speeds to rounding (measured: the same bits, the
/// window's end effect having decayed below half a unit in the last place; bound 3e-14 of
/// the largest value, what rounding allows). With 8 samples of padding the end effect shows
/// (measured: q'' off by 6e-4 to 1e-2 of its largest value, about 0.43^8), so the padding is
/// what makes them equal.
#[test]
fn windowed_drivers_equal_the_whole_motions() {
    let (m, series) = long_series();
    for derivatives in [
        Derivatives::Central,
        Derivatives::Spline,
        Derivatives::OpenSim,
    ] {
        for step in [1, 3] {
            let opts = DriverOptions {
                derivatives,
                step: Some(step),
                from: Some(0.3),
                ..Default::default()
            };
            let whole = drivers::prepare(&m, &series, &opts).unwrap();
            let chunks = DriverChunks::with_window(&m, &series, &opts, 0, 100).unwrap();
            assert!(chunks.is_windowed());
            assert_eq!(bits(chunks.times()), bits(&whole.times));
            let got = chunked(&chunks, 97);
            assert_eq!(bits(&got.times), bits(&whole.times));
            for (what, a, b) in [
                ("q", &got.q, &whole.q),
                ("q'", &got.qd, &whole.qd),
                ("q''", &got.qdd, &whole.qdd),
            ] {
                let r = relative(a, b);
                eprintln!("{derivatives:?}, step {step}: {what} differs by {r:.1e}");
                if derivatives == Derivatives::Central {
                    assert_eq!(bits(a), bits(b), "{what}");
                } else {
                    assert!(r <= 3e-14, "{derivatives:?} {what}: {r:e}");
                }
            }
            if derivatives != Derivatives::Central {
                let short_pad = DriverChunks::with_window(&m, &series, &opts, 0, 8).unwrap();
                let r = relative(&chunked(&short_pad, 97).qdd, &whole.qdd);
                eprintln!(
                    "{derivatives:?}, step {step}, 8 samples of padding: q'' differs by {r:.1e}"
                );
                assert!(r > 1e-9, "{derivatives:?}: {r:e}");
            }
            // below the threshold: the whole motion's bits, handed out in slices
            let short = DriverChunks::with_window(&m, &series, &opts, 3000, 100).unwrap();
            assert!(!short.is_windowed());
            let got = chunked(&short, 97);
            assert_eq!(bits(&got.q), bits(&whole.q));
            assert_eq!(bits(&got.qdd), bits(&whole.qdd));
        }
    }
}
