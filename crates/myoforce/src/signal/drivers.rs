//! Drivers (dissertation 2.1.1, 2.6.7): every coordinate follows a time series. This stage
//! turns sampled coordinates into values, speeds and accelerations at the analysed frames,
//! once per trial, before the frame loop.

use super::differences::central_differences;
use super::filter::{lowpass_butterworth_zero_lag, lowpass_iir_opensim, pad_odd_reflection};
use super::series::SignalError;
use super::spline::QuinticFit;
use crate::model::Model;

/// Sampled coordinates in SI units (rad, m), one column per coordinate name.
#[derive(Debug, Clone, Default)]
pub struct CoordinateSeries {
    /// s, strictly increasing
    pub times: Vec<f64>,
    pub columns: Vec<(String, Vec<f64>)>,
}

/// How driver derivatives are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Derivatives {
    /// a natural quintic interpolating spline through the samples (OpenSim's way)
    #[default]
    Spline,
    /// central difference quotients (the dissertation's way, 2.6.7)
    Central,
    /// what OpenSim's AnalyzeTool and Static Optimization do: speeds are the first derivative
    /// of the natural quintic interpolating spline through q (`SimbodyEngine::formCompleteStorages`),
    /// accelerations the first derivative of a second such spline through those speed samples
    /// on the same grid (`StaticOptimization::begin` splines the states store), not q'' of
    /// the first. The two differ where the samples are rough (raw IK data); the trajectory
    /// (q, u, udot) is then not that of one twice-differentiable q(t).
    OpenSim,
}

/// Which low-pass filter [`DriverOptions::lowpass_hz`] applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LowpassFilter {
    /// 4th-order Butterworth forward and backward (zero lag, like scipy's `filtfilt`), see
    /// [`super::filter::lowpass_butterworth_zero_lag`]
    #[default]
    ButterworthZeroLag,
    /// What OpenSim's InverseDynamicsTool and AnalyzeTool do with
    /// `lowpass_cutoff_frequency_for_coordinates`, step by step: the motion (times included)
    /// is padded by half its length at each end ([`super::filter::pad_odd_reflection`]); where its
    /// time steps are not uniform (times printed to 8 decimals never are) it is resampled at
    /// its smallest step by the quintic spline, from the first padded time while `t <= last`
    /// (`t += dt`); each coordinate is filtered by OpenSim's 3rd-order Butterworth forward and
    /// backward ([`super::filter::lowpass_iir_opensim`]); the derivative spline then spans the padded
    /// samples. The analysed frames are samples of that padded grid, from the last one at or
    /// before `from` to the last one at or before `to` (OpenSim's `Storage::findIndex`), so
    /// they may lie in the padding, as OpenSim's do, and their times may differ from the
    /// motion's by the resampling (~1e-6 s).
    OpenSim,
}

#[derive(Debug, Clone, Default)]
pub struct DriverOptions {
    pub derivatives: Derivatives,
    /// Hz; a low-pass on the coordinates before differentiating (which one: `lowpass_filter`)
    pub lowpass_hz: Option<f64>,
    pub lowpass_filter: LowpassFilter,
    /// s; first analysed time (default: the first sample)
    pub from: Option<f64>,
    /// s; last analysed time (default: the last sample)
    pub to: Option<f64>,
    /// analyse every `step`-th sample in the range and its last one, as OpenSim's analyses
    /// do (default 1)
    pub step: Option<usize>,
}

/// Coordinate values (rad, m), speeds and accelerations at the analysed frames.
#[derive(Debug, Clone, Default)]
pub struct Drivers {
    pub times: Vec<f64>,
    pub n_coordinates: usize,
    /// frame-major: `q[frame * n_coordinates + coordinate]`
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl Drivers {
    pub fn n_frames(&self) -> usize {
        self.times.len()
    }

    /// Copies one frame into coordinate-indexed slices.
    pub fn frame(&self, i: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let n = self.n_coordinates;
        q.copy_from_slice(&self.q[i * n..(i + 1) * n]);
        qd.copy_from_slice(&self.qd[i * n..(i + 1) * n]);
        qdd.copy_from_slice(&self.qdd[i * n..(i + 1) * n]);
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    #[error("the motion has no column, or more than one, for coordinate '{coordinate}' of joint '{joint}'; give it exactly one, or lock the coordinate (value = ...) in the model")]
    MissingCoordinate { coordinate: String, joint: String },
    #[error(
        "the motion has {frames} frame(s); at least 3 are needed to differentiate the coordinates"
    )]
    TooShort { frames: usize },
    #[error("row {row} (t = {time} s) comes {:.1e} s after the previous row (t = {previous} s) with a different value of '{column}'; samples this close cannot be differentiated: remove one of them", time - previous)]
    TimesTooClose {
        row: usize,
        time: f64,
        previous: f64,
        column: String,
    },
    #[error("the motion's times must increase strictly: row {row} has t = {time} s after t = {previous} s")]
    TimesNotIncreasing {
        row: usize,
        time: f64,
        previous: f64,
    },
    #[error("column '{column}' has a value that is not a number at row {row} (t = {time} s)")]
    NotFinite {
        column: String,
        row: usize,
        time: f64,
    },
    #[error("column '{column}' has {got} values for {expected} times")]
    Length {
        column: String,
        got: usize,
        expected: usize,
    },
    #[error("no frame of the motion (t = {first} .. {last} s) lies in the requested range {from} .. {to} s")]
    EmptyRange {
        first: f64,
        last: f64,
        from: f64,
        to: f64,
    },
    #[error("the low-pass filter needs uniformly sampled coordinates: row {row} is {spacing} s after the previous one, not {expected} s; resample the motion or omit the filter")]
    NonUniform {
        row: usize,
        spacing: f64,
        expected: f64,
    },
    #[error("--step must be at least 1")]
    BadStep,
    /// the signal error is part of the message, not a `source()`, so that an error chain
    /// (`{:#}`) does not print it twice
    #[error("coordinate '{coordinate}': {error}")]
    Signal {
        coordinate: String,
        error: SignalError,
    },
}

/// Values, speeds and accelerations of every model coordinate at the selected frames.
pub fn prepare(
    model: &Model,
    series: &CoordinateSeries,
    opts: &DriverOptions,
) -> Result<Drivers, DriverError> {
    let clean = without_repeated_samples(series)?;
    prepare_samples(model, clean.as_ref().unwrap_or(series), opts)
}

/// OpenSim writes a trial's last state twice, a rounding error apart in time (e.g.
/// t = 2.99999999999998 and 3). Differentiating across such a step amplifies rounding
/// noise without bound, so a sample within 1e-9 of the trial's duration after the previous
/// one is dropped when it repeats its values, and is an error otherwise.
pub(super) fn without_repeated_samples(
    series: &CoordinateSeries,
) -> Result<Option<CoordinateSeries>, DriverError> {
    let t = &series.times;
    let n = t.len();
    if n < 2 || !t.iter().all(|x| x.is_finite()) {
        return Ok(None);
    }
    let tol = 1e-9 * (t[n - 1] - t[0]).abs().max(1e-3);
    let repeated: Vec<usize> = (1..n)
        .filter(|&i| t[i] > t[i - 1] && t[i] - t[i - 1] < tol)
        .collect();
    if repeated.is_empty() {
        return Ok(None);
    }
    for &i in &repeated {
        for (name, v) in &series.columns {
            if v.len() == n && (v[i] - v[i - 1]).abs() > 1e-9 * v[i].abs().max(1.0) {
                return Err(DriverError::TimesTooClose {
                    row: i + 1,
                    time: t[i],
                    previous: t[i - 1],
                    column: name.clone(),
                });
            }
        }
    }
    let keep: Vec<usize> = (0..n).filter(|i| !repeated.contains(i)).collect();
    Ok(Some(CoordinateSeries {
        times: keep.iter().map(|&i| t[i]).collect(),
        columns: series
            .columns
            .iter()
            .map(|(name, v)| {
                let v = if v.len() == n {
                    keep.iter().map(|&i| v[i]).collect()
                } else {
                    v.clone()
                };
                (name.clone(), v)
            })
            .collect(),
    }))
}

/// The analysed times of [`prepare`] without fitting the coordinates: for what must be
/// sampled at the frames before the drivers are made (OpenSim's loads).
pub fn frame_times(
    series: &CoordinateSeries,
    opts: &DriverOptions,
) -> Result<Vec<f64>, DriverError> {
    let clean = without_repeated_samples(series)?;
    let series = clean.as_ref().unwrap_or(series);
    let (opensim, selected) = select_frames(series, opts)?;
    let grid = opensim.as_ref().map_or(&series.times[..], |g| &g.times[..]);
    Ok(selected.iter().map(|&i| grid[i]).collect())
}

/// The checks of the time column, OpenSim's filter grid where it applies, and the samples
/// of that grid (or of the motion's) analysed: every `step`-th in the range and its last.
pub(super) fn select_frames(
    series: &CoordinateSeries,
    opts: &DriverOptions,
) -> Result<(Option<OpenSimGrid>, Vec<usize>), DriverError> {
    let t = &series.times;
    let n = t.len();
    if n < 3 {
        return Err(DriverError::TooShort { frames: n });
    }
    if let Some(row) = t.iter().position(|x| !x.is_finite()) {
        return Err(DriverError::NotFinite {
            column: "time".into(),
            row: row + 1,
            time: t[row],
        });
    }
    // all finite now, so `<=` also catches what `!(>)` would
    for (row, w) in t.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(DriverError::TimesNotIncreasing {
                row: row + 2,
                time: w[1],
                previous: w[0],
            });
        }
    }
    let step = opts.step.unwrap_or(1);
    if step == 0 {
        return Err(DriverError::BadStep);
    }
    let from = opts.from.unwrap_or(t[0]);
    let to = opts.to.unwrap_or(t[n - 1]);
    // OpenSim's filter works on a padded (and maybe resampled) grid of its own.
    let opensim = match opts.lowpass_hz {
        Some(_) if opts.lowpass_filter == LowpassFilter::OpenSim => Some(opensim_grid(t)?),
        _ => None,
    };
    let grid: &[f64] = match &opensim {
        Some(g) => &g.times,
        None => t,
    };
    let ng = grid.len();
    let selected: Vec<usize> = match &opensim {
        None => {
            let tol = 1e-9 * (t[n - 1] - t[0]).abs().max(1.0);
            let in_range: Vec<usize> = (0..n)
                .filter(|&i| t[i] >= from - tol && t[i] <= to + tol)
                .collect();
            let mut s: Vec<usize> = in_range.iter().copied().step_by(step).collect();
            // like OpenSim's analyses, the range's last sample too
            if let (Some(&last), Some(&taken)) = (in_range.last(), s.last()) {
                if last != taken {
                    s.push(last);
                }
            }
            s
        }
        Some(_) => {
            // Storage::findIndex: the last sample at or before the time (or the first).
            let find = |x: f64| grid.iter().rposition(|&g| g <= x).unwrap_or(0);
            let (first, last) = (find(from.max(grid[0])), find(to.min(grid[ng - 1])));
            if from > to {
                Vec::new()
            } else {
                let mut s: Vec<usize> = (first..=last).step_by(step).collect();
                if s.last() != Some(&last) {
                    s.push(last);
                }
                s
            }
        }
    };
    if selected.is_empty() {
        return Err(DriverError::EmptyRange {
            first: t[0],
            last: t[n - 1],
            from,
            to,
        });
    }
    Ok((opensim, selected))
}

/// The motion's column of coordinate `c`: present, as long as the time column, and finite.
pub(crate) fn coordinate_column(
    model: &Model,
    series: &CoordinateSeries,
    c: usize,
) -> Result<usize, DriverError> {
    let coord = &model.coordinates[c];
    let k = series
        .columns
        .iter()
        .position(|(name, _)| name == &coord.name)
        .ok_or_else(|| DriverError::MissingCoordinate {
            coordinate: coord.name.clone(),
            joint: model.joints[coord.joint].name.clone(),
        })?;
    let column = &series.columns[k].1;
    let n = series.times.len();
    if column.len() != n {
        return Err(DriverError::Length {
            column: coord.name.clone(),
            got: column.len(),
            expected: n,
        });
    }
    if let Some(row) = column.iter().position(|x| !x.is_finite()) {
        return Err(DriverError::NotFinite {
            column: coord.name.clone(),
            row: row + 1,
            time: series.times[row],
        });
    }
    Ok(k)
}

fn prepare_samples(
    model: &Model,
    series: &CoordinateSeries,
    opts: &DriverOptions,
) -> Result<Drivers, DriverError> {
    let (opensim, selected) = select_frames(series, opts)?;
    let t = &series.times;
    let n = t.len();
    let grid: &[f64] = match &opensim {
        Some(g) => &g.times,
        None => t,
    };
    let ng = grid.len();
    let nc = model.coordinates.len();
    let nf = selected.len();
    let mut q = vec![0.0; nf * nc];
    let mut qd = vec![0.0; nf * nc];
    let mut qdd = vec![0.0; nf * nc];
    let mut y = vec![0.0; n];
    let mut knots = KnotDerivatives::new(ng, opts.derivatives);
    let mut fit: Option<QuinticFit> = None;
    for (c, coord) in model.coordinates.iter().enumerate() {
        if let Some(v) = coord.locked_value {
            for f in 0..nf {
                q[f * nc + c] = v;
            }
            continue;
        }
        if model.coupler_of(c).is_some() {
            continue; // follows its coupler, below
        }
        let column = &series.columns[coordinate_column(model, series, c)?].1;
        y.copy_from_slice(column);
        let sig = |error| DriverError::Signal {
            coordinate: coord.name.clone(),
            error,
        };
        let filtered: Vec<f64>;
        let y: &[f64] = match (opts.lowpass_hz, &opensim) {
            (Some(fc), Some(g)) => {
                filtered = g.filter(t, &y, fc).map_err(sig)?;
                &filtered
            }
            (Some(fc), None) => {
                let rate = uniform_rate(t)?;
                lowpass_butterworth_zero_lag(&mut y, rate, fc).map_err(sig)?;
                &y
            }
            (None, _) => &y,
        };
        knots
            .differentiate(opts.derivatives, grid, y, &mut fit)
            .map_err(sig)?;
        for (f, &i) in selected.iter().enumerate() {
            q[f * nc + c] = knots.q[i];
            qd[f * nc + c] = knots.qd[i];
            qdd[f * nc + c] = knots.qdd[i];
        }
    }
    drive_dependents(model, nc, &mut q, &mut qd, &mut qdd);
    Ok(Drivers {
        times: selected.iter().map(|&i| grid[i]).collect(),
        n_coordinates: nc,
        q,
        qd,
        qdd,
    })
}

/// The grid of OpenSim's filter ([`LowpassFilter::OpenSim`]): the padded times and, where
/// they are not uniform, the resampled ones.
pub(super) struct OpenSimGrid {
    /// half the motion's length: samples padded at each end
    pad: usize,
    /// the grid the filter and the spline use (the padded times, or their resampling)
    times: Vec<f64>,
    /// s, the sample interval the filter assumes (OpenSim: the smallest time step)
    dt: f64,
    /// where resampled: the spline system on the padded times, factored once for every
    /// coordinate
    fit: Option<QuinticFit>,
}

fn opensim_grid(t: &[f64]) -> Result<OpenSimGrid, DriverError> {
    let pad = t.len() / 2;
    let sig = |error| DriverError::Signal {
        coordinate: "time".into(),
        error,
    };
    let padded = pad_odd_reflection(t, pad).map_err(sig)?;
    let m = padded.len();
    let dtmin = padded
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let avg = (padded[m - 1] - padded[0]) / (m - 1) as f64;
    // Storage::lowpassIIR: resample when (avgDt - dtmin) > machine epsilon
    let resampled = avg - dtmin > f64::EPSILON;
    let times = if resampled {
        let mut g = Vec::with_capacity(m + 2);
        let mut x = padded[0];
        while x <= padded[m - 1] {
            g.push(x);
            x += dtmin;
        }
        g
    } else {
        padded.clone()
    };
    let fit = if resampled {
        Some(QuinticFit::new(&padded).map_err(sig)?)
    } else {
        None
    };
    Ok(OpenSimGrid {
        pad,
        times,
        dt: dtmin,
        fit,
    })
}

impl OpenSimGrid {
    /// One coordinate's samples (at the motion's times `t`) padded, resampled and filtered
    /// like OpenSim's, on [`OpenSimGrid::times`].
    fn filter(&self, t: &[f64], y: &[f64], cutoff_hz: f64) -> Result<Vec<f64>, SignalError> {
        debug_assert_eq!(t.len(), y.len());
        let padded = pad_odd_reflection(y, self.pad)?;
        let mut out = if let Some(fit) = &self.fit {
            let s = fit.spline(&padded)?;
            self.times.iter().map(|&x| s.eval(x)[0]).collect()
        } else {
            padded
        };
        lowpass_iir_opensim(&mut out, self.dt, cutoff_hz)?;
        Ok(out)
    }
}

/// The sample rate of uniformly sampled times (the filter needs one).
fn uniform_rate(t: &[f64]) -> Result<f64, DriverError> {
    let n = t.len();
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    for (i, w) in t.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-3 * dt {
            return Err(DriverError::NonUniform {
                row: i + 2,
                spacing: w[1] - w[0],
                expected: dt,
            });
        }
    }
    Ok(1.0 / dt)
}

/// Drives the dependent coordinates of frame-major `q`, `qd`, `qdd` (`n` coordinates per
/// frame) by their couplers from the independent coordinates.
pub fn drive_dependents(model: &Model, n: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
    for k in &model.couplers {
        for f in 0..q.len() / n {
            let (d, i) = (f * n + k.dependent, f * n + k.independent);
            let [v, d1, d2] = k.function.eval2(q[i]);
            q[d] = v;
            qd[d] = d1 * qd[i];
            qdd[d] = d2 * qd[i] * qd[i] + d1 * qdd[i];
        }
    }
}

/// One coordinate's q, q' and q'' at the samples (knots) of a grid, and the scratch the
/// OpenSim derivatives need.
pub(crate) struct KnotDerivatives {
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    scratch: Vec<f64>,
}

impl KnotDerivatives {
    /// Buffers for a grid of `n` samples.
    pub(crate) fn new(n: usize, derivatives: Derivatives) -> KnotDerivatives {
        let scratch = if derivatives == Derivatives::OpenSim {
            vec![0.0; 2 * n]
        } else {
            Vec::new()
        };
        KnotDerivatives {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            scratch,
        }
    }

    /// The samples `y` at times `t` (the buffers' length) and their derivatives by
    /// `derivatives`; `fit` is the quintic spline system of `t`, factorized on first use and
    /// kept for the next coordinate (the system depends on the times only).
    pub(crate) fn differentiate(
        &mut self,
        derivatives: Derivatives,
        t: &[f64],
        y: &[f64],
        fit: &mut Option<QuinticFit>,
    ) -> Result<(), SignalError> {
        match derivatives {
            Derivatives::Central => {
                self.q.copy_from_slice(y);
                central_differences(t, y, &mut self.qd, &mut self.qdd)
            }
            Derivatives::Spline | Derivatives::OpenSim => {
                if fit.is_none() {
                    *fit = Some(QuinticFit::new(t)?);
                }
                let fit = fit.as_ref().expect("fitted above");
                fit.spline(y)?
                    .eval_at_knots(&mut self.q, &mut self.qd, &mut self.qdd);
                if derivatives == Derivatives::OpenSim {
                    // udot: the slope of the spline through the speed samples
                    let speeds = fit.spline(&self.qd)?;
                    let (values, curvature) = self.scratch.split_at_mut(t.len());
                    speeds.eval_at_knots(values, &mut self.qdd, curvature);
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BodySpec, CoordinateSpec, Frame, JointKindSpec, JointSpec, GROUND};
    use crate::ModelBuilder;
    use nalgebra::Vector3;

    fn pendulum() -> Model {
        let mut b = ModelBuilder::new("pendulum");
        b.body(BodySpec {
            name: "link".into(),
            mass: 1.0,
            mass_center: [0.2, 0.0, 0.0],
            inertia: [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
        });
        b.joint(JointSpec {
            name: "pin".into(),
            parent: GROUND.into(),
            child: "link".into(),
            frame_in_parent: Frame::identity(),
            frame_in_child: Frame::from_xyz_body_fixed(Vector3::zeros(), Vector3::zeros()),
            kind: JointKindSpec::Revolute {
                axis: [0.0, 0.0, 1.0],
            },
            coordinates: vec![CoordinateSpec::new("q")],
        });
        b.build().unwrap()
    }

    /// The frames' times without the fit: every 10th sample from 0.05 s, and the range's
    /// last (0.93 s); and the same times as the fitted drivers' for the plain and for
    /// OpenSim's padded and resampled grid.
    #[test]
    fn frame_times_are_those_of_the_drivers() {
        // times printed to 8 decimals, as OpenSim writes them (not quite uniform)
        let times: Vec<f64> = (0..=100)
            .map(|k| (k as f64 * 0.01 * 1e8).round() / 1e8 + 1e-9 * ((k * 7) % 3) as f64)
            .collect();
        let series = CoordinateSeries {
            columns: vec![("q".into(), times.iter().map(|t| (3.0 * t).sin()).collect())],
            times,
        };
        let mut opts = DriverOptions {
            from: Some(0.05),
            to: Some(0.93),
            step: Some(10),
            ..Default::default()
        };
        let t = frame_times(&series, &opts).unwrap();
        let want: Vec<f64> = [5, 15, 25, 35, 45, 55, 65, 75, 85, 93]
            .iter()
            .map(|&k| series.times[k])
            .collect();
        assert_eq!(t, want);
        let model = pendulum();
        for filter in [LowpassFilter::ButterworthZeroLag, LowpassFilter::OpenSim] {
            opts.lowpass_hz = Some(6.0);
            opts.lowpass_filter = filter;
            let d = prepare(&model, &series, &opts).unwrap();
            assert_eq!(frame_times(&series, &opts).unwrap(), d.times, "{filter:?}");
        }
    }
}
