//! An InverseKinematicsTool run as OpenSim does it: the setup's tasks matched to the model's
//! markers and coordinates and to the marker file's columns, the frames of the time range,
//! the first frame from the model's default pose, then every frame warm-started from the one
//! before ([`myoforce::ik`]; from the third frame on, from the line through the two before);
//! the results as OpenSim's files.

use crate::ik_setup::{CoordinateValue, IkTask};
use crate::tree::OsimModel;
use crate::OsimError;
use myoforce::ik::{CoordinateTask, FrameSolution, IkOptions, IkProblem, IkSolver, MarkerTask};
use myoforce::model::{CoordinateKind, Model};
use myoforce::signal::spline::QuinticSpline;
use myoforce_io::storage::{Storage, StorageWriter};
use nalgebra::Vector3;
use std::path::Path;

/// Measured marker trajectories: `positions[frame * names.len() + column]` in ground (m),
/// NaN where a marker is missing at a frame.
#[derive(Debug, Clone, Copy)]
pub struct MarkerFrames<'a> {
    pub names: &'a [String],
    /// s
    pub times: &'a [f64],
    pub positions: &'a [Vector3<f64>],
}

/// What an IK run needs besides the model: the problem, the columns of the marker data, the
/// start pose and the frames to solve.
#[derive(Debug, Clone)]
pub struct IkTrial {
    pub problem: IkProblem,
    /// per marker task: its column in the marker data
    pub columns: Vec<usize>,
    /// the default pose (rad, m), the first frame's start
    pub initial: Vec<f64>,
    /// the frames of the time range
    pub first_frame: usize,
    pub last_frame: usize,
    /// what was left out, and why
    pub notes: Vec<String>,
    /// the coordinate tasks whose targets come from the setup's coordinate file
    /// (`value_type` `from_file`), their splines set by [`coordinate_targets`]
    pub from_file: Vec<FileTarget>,
}

/// A coordinate task whose target follows a column of the coordinate file: OpenSim fits each
/// column with its GCVSpline of degree 5 (no smoothing; [`QuinticSpline`]) and takes the
/// spline's value at each frame's time.
#[derive(Debug, Clone)]
pub struct FileTarget {
    /// the task's index in the problem's coordinate tasks
    pub task: usize,
    pub coordinate: String,
    /// the task's line in the setup
    pub line: u32,
    /// rad or m over time (s)
    pub spline: Option<QuinticSpline>,
}

/// Reads the targets of the trial's `from_file` coordinate tasks from `table` (OpenSim's
/// coordinate file: a column per coordinate, named as the coordinate; rotations in degrees
/// where the header says `inDegrees=yes`, as OpenSim converts them). `source` names the file.
pub fn coordinate_targets(
    trial: &mut IkTrial,
    model: &Model,
    table: &Storage,
    source: &Path,
) -> Result<(), OsimError> {
    let err = |problem: String| OsimError::Trial {
        path: source.to_path_buf(),
        problem,
    };
    for t in &mut trial.from_file {
        let values = table.column(&t.coordinate).ok_or_else(|| {
            err(format!(
                "has no column '{}', which the IK setup's coordinate task (line {}) takes its values from (value_type from_file); its columns: {}",
                t.coordinate,
                t.line,
                table.labels.join(", ")
            ))
        })?;
        let rotational = model
            .coordinate_index(&t.coordinate)
            .is_some_and(|c| model.coordinates[c].kind == CoordinateKind::Rotational);
        let values: Vec<f64> = if rotational && table.in_degrees == Some(true) {
            values.iter().map(|v| v.to_radians()).collect()
        } else {
            values.to_vec()
        };
        let spline = QuinticSpline::new(&table.times, &values)
            .map_err(|e| err(format!("column '{}': {e}", t.coordinate)))?;
        t.spline = Some(spline);
    }
    Ok(())
}

/// Sets the solver's `from_file` targets to their values at time `t` (s).
pub fn set_file_targets(solver: &mut IkSolver, trial: &IkTrial, t: f64) -> Result<(), OsimError> {
    for f in &trial.from_file {
        let spline = f.spline.as_ref().ok_or_else(|| OsimError::Trial {
            path: Path::new("the IK setup").to_path_buf(),
            problem: format!(
                "the coordinate task '{}' (line {}) takes its values from a coordinate file (value_type from_file), but the setup names none: set <coordinate_file>",
                f.coordinate, f.line
            ),
        })?;
        solver.set_coordinate_target(f.task, spline.eval(t)[0]);
    }
    Ok(())
}

/// The tasks of a setup (`None`: every model marker present in the data, weight 1) matched to
/// the model and the marker data. `osim` gives the default values, ranges and clamping of the
/// coordinates (`None`: zero, or the locked value; no ranges). `data_source` names the marker
/// file in messages.
pub fn ik_trial(
    model: &Model,
    osim: Option<&OsimModel>,
    tasks: Option<&[IkTask]>,
    data: &MarkerFrames,
    time_range: Option<[f64; 2]>,
    data_source: &Path,
) -> Result<IkTrial, OsimError> {
    let problem_err = |problem: String| OsimError::Trial {
        path: data_source.to_path_buf(),
        problem,
    };
    let mut notes = Vec::new();
    let column = |name: &str| data.names.iter().position(|n| n == name);
    for n in data.names {
        if model.marker_index(n).is_none() {
            notes.push(format!(
                "marker '{n}' of {} is not a marker of model '{}': ignored",
                data_source.display(),
                model.name
            ));
        }
    }
    let mut markers = Vec::new();
    let mut columns = Vec::new();
    let mut coordinate_tasks = Vec::new();
    let mut from_file = Vec::new();
    let default_of = |c: usize| -> f64 {
        let coord = &model.coordinates[c];
        coord.locked_value.unwrap_or_else(|| {
            osim.and_then(|o| o.coordinate(&coord.name))
                .map_or(0.0, |oc| oc.default_value)
        })
    };
    match tasks {
        None => {
            for (i, m) in model.markers.iter().enumerate() {
                if let Some(col) = column(&m.name) {
                    markers.push(MarkerTask {
                        marker: i,
                        weight: 1.0,
                    });
                    columns.push(col);
                } else {
                    notes.push(format!(
                        "model marker '{}' is not in {}: not tracked",
                        m.name,
                        data_source.display()
                    ));
                }
            }
        }
        Some(tasks) => {
            for t in tasks {
                match t {
                    IkTask::Marker { name, weight, line } => {
                        let Some(marker) = model.marker_index(name) else {
                            notes.push(format!(
                                "IK task (line {line}) names marker '{name}', which model '{}' does not have: ignored",
                                model.name
                            ));
                            continue;
                        };
                        let Some(col) = column(name) else {
                            return Err(problem_err(format!(
                                "the IK setup's marker task '{name}' (line {line}) has no column in this file (its markers: {}); correct the name, or set <apply>false</apply> in its IKMarkerTask",
                                data.names.join(", ")
                            )));
                        };
                        markers.push(MarkerTask {
                            marker,
                            weight: *weight,
                        });
                        columns.push(col);
                    }
                    IkTask::Coordinate {
                        name,
                        weight,
                        value,
                        line,
                    } => {
                        let c = model.coordinate_index(name).ok_or_else(|| {
                            problem_err(format!(
                                "the IK setup's coordinate task '{name}' (line {line}) names no coordinate of model '{}'",
                                model.name
                            ))
                        })?;
                        let value = match value {
                            CoordinateValue::Default => default_of(c),
                            CoordinateValue::Manual(v) => *v,
                            CoordinateValue::FromFile => {
                                from_file.push(FileTarget {
                                    task: coordinate_tasks.len(),
                                    coordinate: name.clone(),
                                    line: *line,
                                    spline: None,
                                });
                                // set at each frame (set_file_targets)
                                f64::NAN
                            }
                        };
                        coordinate_tasks.push(CoordinateTask {
                            coordinate: c,
                            weight: *weight,
                            value,
                        });
                    }
                }
            }
        }
    }
    let bounds = model
        .coordinates
        .iter()
        .map(|c| {
            osim.and_then(|o| o.coordinate(&c.name))
                .filter(|oc| oc.clamped)
                .and_then(|oc| oc.range)
        })
        .collect();
    let initial = (0..model.coordinates.len()).map(default_of).collect();
    let (first_frame, last_frame) = frame_range(data.times, time_range).map_err(problem_err)?;
    Ok(IkTrial {
        problem: IkProblem {
            markers,
            coordinate_tasks,
            bounds,
            options: IkOptions::default(),
        },
        columns,
        initial,
        first_frame,
        last_frame,
        notes,
        from_file,
    })
}

/// The first and last rows of `times` the IK solves: all of them, or OpenSim's: the range
/// clipped to the data, then the nearest rows.
fn frame_range(times: &[f64], time_range: Option<[f64; 2]>) -> Result<(usize, usize), String> {
    let n = times.len();
    if n == 0 {
        return Err("has no frames".into());
    }
    Ok(match time_range {
        None => (0, n - 1),
        Some([t0, t1]) => {
            // OpenSim: the range clipped to the data, then the nearest rows
            let t0 = t0.max(times[0]);
            let t1 = t1.min(times[n - 1]);
            if t1 < t0 {
                return Err(format!(
                    "the time range ends ({t1} s) before it starts ({t0} s) within the data's {} to {} s",
                    times[0],
                    times[n - 1]
                ));
            }
            (nearest_row(times, t0), nearest_row(times, t1))
        }
    })
}

fn nearest_row(times: &[f64], t: f64) -> usize {
    let i = times.partition_point(|&x| x < t);
    if i == 0 {
        0
    } else if i >= times.len() {
        times.len() - 1
    } else if (times[i] - t).abs() < (t - times[i - 1]).abs() {
        i
    } else {
        i - 1
    }
}

/// The results of an IK run, frame by frame.
#[derive(Debug, Clone)]
pub struct IkResults {
    /// s
    pub times: Vec<f64>,
    /// frame-major, every coordinate (rad, m)
    pub q: Vec<f64>,
    /// frame-major, per marker task: squared distance from its observation (m^2; 0 when
    /// missing)
    pub squared_errors: Vec<f64>,
    /// frame-major, per marker task: the model marker in ground (m)
    pub marker_positions: Vec<Vector3<f64>>,
    /// per frame: marker tasks observed at that frame
    pub observed_markers: Vec<usize>,
    pub solutions: Vec<FrameSolution>,
}

/// Solves every frame of the trial; `progress(done, total)` after each.
pub fn solve_trial(
    model: &Model,
    trial: &IkTrial,
    data: &MarkerFrames,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<IkResults, OsimError> {
    let mut solver = IkSolver::new(model, trial.problem.clone()).map_err(|e| OsimError::Trial {
        path: model.name.clone().into(),
        problem: e.to_string(),
    })?;
    let nm = trial.columns.len();
    let nc = model.coordinates.len();
    let frames = trial.first_frame..=trial.last_frame;
    let total = frames.clone().count();
    let mut out = IkResults {
        times: Vec::with_capacity(total),
        q: Vec::with_capacity(total * nc),
        squared_errors: Vec::with_capacity(total * nm),
        marker_positions: Vec::with_capacity(total * nm),
        observed_markers: Vec::with_capacity(total),
        solutions: Vec::with_capacity(total),
    };
    let mut q = trial.initial.clone();
    let mut observed = vec![None; nm];
    let mut squared = vec![0.0; nm];
    let mut positions = vec![Vector3::zeros(); nm];
    let width = data.names.len();
    for (done, f) in frames.enumerate() {
        set_file_targets(&mut solver, trial, data.times[f])?;
        observe(data, width, f, &trial.columns, &mut observed);
        if done >= 2 {
            extrapolate(&out.q, &out.times, data.times[f], &mut q);
        }
        let solution = solver.solve(model, &observed, &mut q);
        solver.marker_errors(model, &observed, &q, &mut squared, &mut positions);
        out.times.push(data.times[f]);
        out.q.extend_from_slice(&q);
        out.squared_errors.extend_from_slice(&squared);
        out.marker_positions.extend_from_slice(&positions);
        out.observed_markers
            .push(observed.iter().filter(|o| o.is_some()).count());
        out.solutions.push(solution);
        progress(done + 1, total);
    }
    Ok(out)
}

/// The start of a frame from the two frames solved before it (`q` holds the last one's
/// solution; `solved` and `times` every solved frame's coordinates and time): the line
/// through them at time `t`, a warm start nearer the solution than the last frame's.
fn extrapolate(solved: &[f64], times: &[f64], t: f64, q: &mut [f64]) {
    let nc = q.len();
    let n = times.len();
    let (t1, t2) = (times[n - 2], times[n - 1]);
    if t2 <= t1 || nc == 0 {
        return;
    }
    let ratio = (t - t2) / (t2 - t1);
    let before = &solved[(n - 2) * nc..(n - 1) * nc];
    for (v, b) in q.iter_mut().zip(before) {
        *v += ratio * (*v - b);
    }
}

/// The observations of frame `f` for the marker tasks' columns (`None`: a gap).
pub fn observe(
    data: &MarkerFrames,
    width: usize,
    f: usize,
    columns: &[usize],
    observed: &mut [Option<Vector3<f64>>],
) {
    for (o, &col) in observed.iter_mut().zip(columns) {
        let p = data.positions[f * width + col];
        *o = if p.iter().all(|v| v.is_finite()) {
            Some(p)
        } else {
            None
        };
    }
}

/// The motion as OpenSim writes it: every coordinate, rotations in degrees, `inDegrees=yes`.
pub fn motion_table(model: &Model, results: &IkResults) -> StorageWriter {
    let nc = model.coordinates.len();
    let mut values = results.q.clone();
    for row in values.chunks_mut(nc.max(1)) {
        for (v, c) in row.iter_mut().zip(&model.coordinates) {
            if c.kind == CoordinateKind::Rotational {
                *v = v.to_degrees();
            }
        }
    }
    StorageWriter {
        name: "Coordinates".into(),
        in_degrees: true,
        labels: model.coordinates.iter().map(|c| c.name.clone()).collect(),
        values,
        times: results.times.clone(),
    }
}

/// OpenSim's `NAME_ik_marker_errors.sto`: per frame the total squared marker error (m^2),
/// its RMS over the tracked markers and the largest marker error (m).
pub fn marker_errors_table(results: &IkResults, n_markers: usize) -> StorageWriter {
    let mut values = Vec::with_capacity(results.times.len() * 3);
    for row in results.squared_errors.chunks(n_markers.max(1)) {
        let total: f64 = row.iter().sum();
        let max = row.iter().copied().fold(0.0f64, f64::max);
        let rms = if n_markers > 0 {
            (total / n_markers as f64).sqrt()
        } else {
            0.0
        };
        values.extend_from_slice(&[total, rms, max.sqrt()]);
    }
    if n_markers == 0 {
        values = vec![0.0; results.times.len() * 3];
    }
    StorageWriter {
        name: "Model Marker Errors from IK".into(),
        in_degrees: false,
        labels: vec![
            "total_squared_error".into(),
            "marker_error_RMS".into(),
            "marker_error_max".into(),
        ],
        values,
        times: results.times.clone(),
    }
}

/// OpenSim's `NAME_ik_model_marker_locations.sto`: each tracked model marker in ground (m).
pub fn marker_locations_table(
    model: &Model,
    trial: &IkTrial,
    results: &IkResults,
) -> StorageWriter {
    let mut labels = Vec::with_capacity(3 * trial.problem.markers.len());
    for t in &trial.problem.markers {
        let name = &model.markers[t.marker].name;
        for axis in ["tx", "ty", "tz"] {
            labels.push(format!("{name}_{axis}"));
        }
    }
    StorageWriter {
        name: "Model Marker Locations from IK".into(),
        in_degrees: false,
        labels,
        values: results
            .marker_positions
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect(),
        times: results.times.clone(),
    }
}
