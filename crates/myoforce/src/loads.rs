//! External loads at the analysed frames: force, point of application and free torque of each
//! load, interpolated linearly in time from its samples, in the frames the model names.

use crate::model::Model;
use nalgebra::Vector3;

/// One load at one frame, in the frames of its [`crate::model::ExternalLoad`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadSample {
    pub force: Vector3<f64>,
    pub point: Vector3<f64>,
    pub torque: Vector3<f64>,
}

/// Every load at every frame: `samples[frame * n_loads + load]`.
#[derive(Debug, Clone, Default)]
pub struct LoadTable {
    pub n_loads: usize,
    pub samples: Vec<LoadSample>,
}

impl LoadTable {
    pub fn frame(&self, i: usize) -> &[LoadSample] {
        &self.samples[i * self.n_loads..(i + 1) * self.n_loads]
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("external load '{load}' has data for t = {first} .. {last} s but the motion needs t = {time} s; give load data over the whole analysed range")]
pub struct LoadRangeError {
    pub load: String,
    pub first: f64,
    pub last: f64,
    pub time: f64,
}

/// Interpolates every external load of the model to `times`.
pub fn sample(model: &Model, times: &[f64]) -> Result<LoadTable, LoadRangeError> {
    let mut table = LoadTable::default();
    LoadSampler::new(model).sample(model, times, &mut table)?;
    Ok(table)
}

/// Checks, sampling nothing, that every load's data cover `times`: the error [`sample`]
/// gives over these times (the first load, then the first time, out of range).
pub fn check_range(model: &Model, times: &[f64]) -> Result<(), LoadRangeError> {
    for load in &model.external_loads {
        let (first, last) = (load.times[0], *load.times.last().unwrap());
        let tol = 1e-6 * (last - first).abs().max(1e-3);
        if let Some(&t) = times.iter().find(|&&t| t < first - tol || t > last + tol) {
            return Err(LoadRangeError {
                load: load.name.clone(),
                first,
                last,
                time: t,
            });
        }
    }
    Ok(())
}

/// Interpolates the external loads at the frames of a trial one chunk after the other (the
/// frames' times increasing across chunks): each load's segment is walked on from the
/// previous chunk's, so the samples are those of [`sample`] over the whole trial.
#[derive(Debug, Clone)]
pub struct LoadSampler {
    /// per load: the segment of its samples the last time fell in
    segments: Vec<usize>,
}

impl LoadSampler {
    pub fn new(model: &Model) -> Self {
        LoadSampler {
            segments: vec![0; model.external_loads.len()],
        }
    }

    /// The loads at `times` (the next frames) into `table` (its buffer reused).
    pub fn sample(
        &mut self,
        model: &Model,
        times: &[f64],
        table: &mut LoadTable,
    ) -> Result<(), LoadRangeError> {
        let nl = model.external_loads.len();
        table.n_loads = nl;
        table.samples.clear();
        table
            .samples
            .resize(nl * times.len(), LoadSample::default());
        for (l, load) in model.external_loads.iter().enumerate() {
            let lt = &load.times;
            let first = lt[0];
            let last = *lt.last().unwrap();
            let tol = 1e-6 * (last - first).abs().max(1e-3);
            let seg = &mut self.segments[l];
            for (f, &t) in times.iter().enumerate() {
                if t < first - tol || t > last + tol {
                    return Err(LoadRangeError {
                        load: load.name.clone(),
                        first,
                        last,
                        time: t,
                    });
                }
                let s = &mut table.samples[f * nl + l];
                if lt.len() == 1 {
                    s.force = load.force[0];
                    s.point = load.point[0];
                    s.torque = load.torque.first().copied().unwrap_or_default();
                    continue;
                }
                // times are increasing: walk the segment forward, back up when needed
                while *seg + 2 < lt.len() && t > lt[*seg + 1] {
                    *seg += 1;
                }
                while *seg > 0 && t < lt[*seg] {
                    *seg -= 1;
                }
                let k = *seg;
                let (t0, t1) = (lt[k], lt[k + 1]);
                let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                let lerp = |v: &[Vector3<f64>]| v[k] * (1.0 - w) + v[k + 1] * w;
                s.force = lerp(&load.force);
                s.point = lerp(&load.point);
                s.torque = if load.torque.is_empty() {
                    Vector3::zeros()
                } else {
                    lerp(&load.torque)
                };
            }
        }
        Ok(())
    }
}
