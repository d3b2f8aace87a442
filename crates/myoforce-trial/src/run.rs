//! The analyses over an assembled [`Trial`]: inverse dynamics (2.4.3) and muscle recruitment
//! (2.3-2.4), their frames handed to a [`FrameSink`] in order.
//!
//! A trial is analysed in chunks of [`CHUNK_FRAMES`] frames: the chunk's drivers and loads
//! ([`Trial::chunk`]), its frames solved into buffers reused from chunk to chunk, then handed
//! to the sink, so that what the analysis holds does not grow with the trial (the sinks of
//! this crate keep what they need as the frames come). The results do not depend on the
//! chunk size: recruitment starts each frame from the previous solved frame's solution,
//! across chunks too, so a trial's frames are solved in order, one after the other;
//! inverse dynamics' frames are independent.

use crate::assemble::Trial;
use crate::error::TrialError;
use crate::sink::{Analysis, FrameData, FrameOutcome, FrameSink, TrialInfo};
use myoforce::analysis::inverse_dynamics::{self, FrameStatus, InverseDynamicsResults};
use myoforce::analysis::recruitment::{Recruitment, RecruitmentResults, Status};
use myoforce::loads::{self, LoadSampler, LoadTable};
use myoforce::reactions::CuttingPlane;
use myoforce::signal::drivers::Drivers;
use myoforce::Workspace;
use std::ops::Range;
use std::time::Instant;

/// Frames analysed per chunk.
pub const CHUNK_FRAMES: usize = 1024;

/// What an analysis gives besides its frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOutcome {
    pub n_frames: usize,
    pub n_solved: usize,
    /// wall-clock time of the analysis (drivers, loads and every frame; not the sink's), s
    pub seconds: f64,
    /// CPU time of the frame loop on the calling thread (recruitment), s
    pub cpu_seconds: f64,
}

/// The chunks of `n` frames, `size` frames each (the last shorter).
fn chunks(n: usize, size: usize) -> impl Iterator<Item = Range<usize>> {
    let size = size.max(1);
    (0..n.div_ceil(size)).map(move |k| k * size..((k + 1) * size).min(n))
}

/// A chunk's inputs, reused from chunk to chunk.
#[derive(Default)]
struct ChunkInputs {
    drivers: Drivers,
    loads: LoadTable,
}

/// Inverse dynamics over every analysed frame.
pub fn inverse_dynamics(trial: &Trial, sink: &mut dyn FrameSink) -> Result<RunOutcome, TrialError> {
    inverse_dynamics_in_chunks(trial, sink, CHUNK_FRAMES)
}

/// [`inverse_dynamics`] with `chunk_frames` frames a chunk.
pub fn inverse_dynamics_in_chunks(
    trial: &Trial,
    sink: &mut dyn FrameSink,
    chunk_frames: usize,
) -> Result<RunOutcome, TrialError> {
    let start = Instant::now();
    let m = &trial.model;
    let source = trial.driver_chunks(&trial.inverse_dynamics_options())?;
    loads::check_range(m, source.times())?;
    let mut ws = Workspace::new(m);
    let mut seconds = start.elapsed().as_secs_f64();
    let info = TrialInfo {
        model: m,
        times: source.times(),
        analysis: Analysis::InverseDynamics,
        cut_names: &[],
    };
    let (nj, nc) = (m.joints.len(), m.coordinates.len());
    let (mut input, mut sampler) = (ChunkInputs::default(), LoadSampler::new(m));
    let mut res = InverseDynamicsResults::default();
    let mut n_solved = 0;
    sink.begin(&info)?;
    for frames in chunks(source.n_frames(), chunk_frames) {
        let solve = Instant::now();
        let first = frames.start;
        trial.chunk(
            &source,
            frames,
            &mut sampler,
            &mut input.drivers,
            &mut input.loads,
        )?;
        inverse_dynamics::run_chunk(m, &input.drivers, &input.loads, &mut ws, &mut res);
        seconds += solve.elapsed().as_secs_f64();
        for (f, status) in res.status.iter().enumerate() {
            n_solved += usize::from(*status == FrameStatus::Solved);
            sink.frame(
                &info,
                &FrameData {
                    index: first + f,
                    time: res.times[f],
                    outcome: FrameOutcome::InverseDynamics {
                        status,
                        residual: res.residual[f],
                    },
                    joint_loads: &res.joint_loads[f * nj..(f + 1) * nj],
                    generalized_forces: &res.generalized_forces[f * nc..(f + 1) * nc],
                    forces: &[],
                    activations: &[],
                    internal_loads: &[],
                },
            )?;
        }
    }
    sink.finish(&info)?;
    Ok(RunOutcome {
        n_frames: source.n_frames(),
        n_solved,
        seconds,
        cpu_seconds: 0.0,
    })
}

/// Muscle recruitment over every analysed frame, with the trial's criterion, shift and
/// cutting planes. A frame that cannot be solved is a frame of the outcome, not an error.
pub fn recruitment(trial: &Trial, sink: &mut dyn FrameSink) -> Result<RunOutcome, TrialError> {
    recruitment_in_chunks(trial, sink, CHUNK_FRAMES)
}

/// [`recruitment`] with `chunk_frames` frames a chunk.
pub fn recruitment_in_chunks(
    trial: &Trial,
    sink: &mut dyn FrameSink,
    chunk_frames: usize,
) -> Result<RunOutcome, TrialError> {
    let m = &trial.model;
    let settings = trial.settings.recruit_settings_for(m);
    let shift = trial.shift()?;
    let cuts = trial.cuts()?;
    if m.n_actuators() == 0 {
        return Err(TrialError::NoActuators);
    }
    let start = Instant::now();
    let source = trial.driver_chunks(&trial.driver_options)?;
    loads::check_range(m, source.times())?;
    let mut ws = Workspace::new(m);
    let planes: Vec<CuttingPlane> = cuts.iter().map(|c| c.1).collect();
    let cut_names: Vec<String> = cuts.into_iter().map(|c| c.0).collect();
    let mut engine = Recruitment::new(m, &settings, &shift, &planes, &ws);
    let mut seconds = start.elapsed().as_secs_f64();
    let mut cpu_seconds = 0.0;
    let info = TrialInfo {
        model: m,
        times: source.times(),
        analysis: Analysis::Recruitment(settings),
        cut_names: &cut_names,
    };
    let (nj, nc, na, nk) = (
        m.joints.len(),
        m.coordinates.len(),
        m.n_actuators(),
        cut_names.len(),
    );
    let (mut input, mut sampler) = (ChunkInputs::default(), LoadSampler::new(m));
    let mut res = RecruitmentResults::default();
    let mut n_solved = 0;
    sink.begin(&info)?;
    for frames in chunks(source.n_frames(), chunk_frames) {
        let (solve, cpu_start) = (Instant::now(), thread_cpu_seconds());
        let first = frames.start;
        trial.chunk(
            &source,
            frames,
            &mut sampler,
            &mut input.drivers,
            &mut input.loads,
        )?;
        engine.chunk(&input.drivers, &input.loads, &mut ws, &mut res);
        cpu_seconds += thread_cpu_seconds() - cpu_start;
        seconds += solve.elapsed().as_secs_f64();
        for (f, report) in res.frames.iter().enumerate() {
            n_solved += usize::from(report.status == Status::Solved);
            sink.frame(
                &info,
                &FrameData {
                    index: first + f,
                    time: res.times[f],
                    outcome: FrameOutcome::Recruitment(report),
                    joint_loads: &res.joint_loads[f * nj..(f + 1) * nj],
                    generalized_forces: &res.generalized_forces[f * nc..(f + 1) * nc],
                    forces: &res.forces[f * na..(f + 1) * na],
                    activations: &res.activations[f * na..(f + 1) * na],
                    internal_loads: &res.internal_loads[f * nk..(f + 1) * nk],
                },
            )?;
        }
    }
    sink.finish(&info)?;
    Ok(RunOutcome {
        n_frames: source.n_frames(),
        n_solved,
        seconds,
        cpu_seconds,
    })
}

/// CPU time of the calling thread (s); the process's wall clock where there is no such clock.
pub fn thread_cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime only writes the timespec it is given.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    use std::sync::OnceLock;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}
