//! The drivers of a trial one chunk of frames at a time, so that a long trial's drivers need
//! memory for a chunk, not for the trial.
//!
//! A trial of at most [`WINDOWED_ABOVE`] samples (or one with a low-pass filter, which runs
//! over the whole motion) is prepared whole by [`super::drivers::prepare`] and handed out in
//! slices: its drivers are those bits. A longer one is differentiated per chunk over the
//! chunk's samples and [`WINDOW_PAD`] more at each end: central differences use 3 neighbours
//! on each side, so theirs are the whole trial's bits; the natural quintic spline through
//! the window is not the one through the whole motion, but the difference decays
//! geometrically with the distance from the window's ends (by a factor of about 0.43 per
//! knot for uniform knots, the largest root of the quintic spline's recurrence), so at
//! [`WINDOW_PAD`] knots it is far below rounding, and what differs is the rounding of a
//! different elimination (measured: at most a few units in the 15th digit of q', q'').

use super::drivers::{
    coordinate_column, drive_dependents, prepare, select_frames, without_repeated_samples,
    CoordinateSeries, Derivatives, DriverError, DriverOptions, Drivers, KnotDerivatives,
};
use super::spline::QuinticFit;
use crate::model::Model;
use std::ops::Range;

/// Motions of more samples than this are differentiated per chunk (the fit of the whole
/// motion needs about 200 bytes a sample, the drivers 24 bytes a coordinate and frame).
pub const WINDOWED_ABOVE: usize = 20_000;

/// Samples fitted beyond each end of a chunk.
pub const WINDOW_PAD: usize = 100;

/// A trial's drivers, handed out chunk by chunk ([`DriverChunks::chunk`]).
pub struct DriverChunks<'a> {
    model: &'a Model,
    /// the analysed times (s)
    times: Vec<f64>,
    source: Source<'a>,
}

enum Source<'a> {
    /// prepared whole
    Whole(Drivers),
    /// differentiated per chunk
    Windowed(Windowed<'a>),
}

struct Windowed<'a> {
    /// the motion (without repeated samples)
    series: std::borrow::Cow<'a, CoordinateSeries>,
    derivatives: Derivatives,
    /// the analysed samples
    selected: Vec<usize>,
    /// per coordinate: its column of `series` (None: locked, or driven by a coupler)
    columns: Vec<Option<usize>>,
    pad: usize,
}

impl<'a> DriverChunks<'a> {
    /// The drivers of `series` with `opts`: windowed beyond [`WINDOWED_ABOVE`] samples.
    /// Checks what [`prepare`] checks of the motion before any chunk.
    pub fn new(
        model: &'a Model,
        series: &'a CoordinateSeries,
        opts: &DriverOptions,
    ) -> Result<Self, DriverError> {
        Self::with_window(model, series, opts, WINDOWED_ABOVE, WINDOW_PAD)
    }

    /// [`DriverChunks::new`] windowed beyond `above` samples with `pad` samples of padding
    /// (a test sets them small).
    pub fn with_window(
        model: &'a Model,
        series: &'a CoordinateSeries,
        opts: &DriverOptions,
        above: usize,
        pad: usize,
    ) -> Result<Self, DriverError> {
        let clean = without_repeated_samples(series)?;
        let n = clean.as_ref().unwrap_or(series).times.len();
        if n <= above || opts.lowpass_hz.is_some() {
            let whole = prepare(model, series, opts)?;
            return Ok(DriverChunks {
                model,
                times: whole.times.clone(),
                source: Source::Whole(whole),
            });
        }
        let series = match clean {
            Some(c) => std::borrow::Cow::Owned(c),
            None => std::borrow::Cow::Borrowed(series),
        };
        let (_, selected) = select_frames(&series, opts)?;
        let columns = coordinate_columns(model, &series)?;
        Ok(DriverChunks {
            model,
            times: selected.iter().map(|&i| series.times[i]).collect(),
            source: Source::Windowed(Windowed {
                series,
                derivatives: opts.derivatives,
                selected,
                columns,
                pad,
            }),
        })
    }

    /// The analysed times (s), one per frame.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    pub fn n_frames(&self) -> usize {
        self.times.len()
    }

    /// Whether the chunks are differentiated per window (the motion is longer than the
    /// threshold).
    pub fn is_windowed(&self) -> bool {
        matches!(self.source, Source::Windowed(_))
    }

    /// The drivers of `frames` into `out` (its buffers reused).
    pub fn chunk(&self, frames: Range<usize>, out: &mut Drivers) -> Result<(), DriverError> {
        let nc = self.model.coordinates.len();
        out.n_coordinates = nc;
        let nf = frames.len();
        for v in [&mut out.q, &mut out.qd, &mut out.qdd] {
            v.clear();
            v.resize(nf * nc, 0.0);
        }
        out.times.clear();
        out.times.extend_from_slice(&self.times[frames.clone()]);
        match &self.source {
            Source::Whole(d) => {
                let rows = frames.start * nc..frames.end * nc;
                out.q.copy_from_slice(&d.q[rows.clone()]);
                out.qd.copy_from_slice(&d.qd[rows.clone()]);
                out.qdd.copy_from_slice(&d.qdd[rows]);
                Ok(())
            }
            Source::Windowed(w) => w.chunk(self.model, frames, out),
        }
    }
}

/// Per coordinate, its column of the motion, with the checks of [`prepare`].
fn coordinate_columns(
    model: &Model,
    series: &CoordinateSeries,
) -> Result<Vec<Option<usize>>, DriverError> {
    (0..model.coordinates.len())
        .map(|c| {
            if model.coordinates[c].locked_value.is_some() || model.coupler_of(c).is_some() {
                Ok(None)
            } else {
                coordinate_column(model, series, c).map(Some)
            }
        })
        .collect()
}

impl Windowed<'_> {
    /// The drivers of `frames` from the samples of the chunk and `pad` more at each end,
    /// coordinate by coordinate as [`prepare`] does over the whole motion.
    fn chunk(
        &self,
        model: &Model,
        frames: Range<usize>,
        out: &mut Drivers,
    ) -> Result<(), DriverError> {
        let nc = model.coordinates.len();
        let selected = &self.selected[frames];
        let (Some(&first), Some(&last)) = (selected.first(), selected.last()) else {
            return Ok(());
        };
        let n = self.series.times.len();
        let window = first.saturating_sub(self.pad)..(last + self.pad + 1).min(n);
        let t = &self.series.times[window.clone()];
        let m = t.len();
        let mut knots = KnotDerivatives::new(m, self.derivatives);
        let mut fit: Option<QuinticFit> = None;
        for (c, coord) in model.coordinates.iter().enumerate() {
            if let Some(v) = coord.locked_value {
                for f in 0..selected.len() {
                    out.q[f * nc + c] = v;
                }
                continue;
            }
            let Some(k) = self.columns[c] else {
                continue; // follows its coupler, below
            };
            let y = &self.series.columns[k].1[window.clone()];
            let sig = |error| DriverError::Signal {
                coordinate: coord.name.clone(),
                error,
            };
            knots
                .differentiate(self.derivatives, t, y, &mut fit)
                .map_err(sig)?;
            for (f, &i) in selected.iter().enumerate() {
                let i = i - window.start;
                out.q[f * nc + c] = knots.q[i];
                out.qd[f * nc + c] = knots.qd[i];
                out.qdd[f * nc + c] = knots.qdd[i];
            }
        }
        drive_dependents(model, nc, &mut out.q, &mut out.qd, &mut out.qdd);
        Ok(())
    }
}
