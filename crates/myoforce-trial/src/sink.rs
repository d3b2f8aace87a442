//! Where an analysis's frames go: a [`FrameSink`] is told what the trial is ([`TrialInfo`],
//! before the first frame: the model, the analysed times, the analysis), then receives one
//! [`FrameData`] per frame in order, borrowed for that call only, then `finish`. A sink keeps
//! what it needs: the result writer ([`crate::write::ResultWriter`]) streams every frame to
//! its files, the run report ([`crate::report::RunReport`]) keeps peaks and counts, and
//! [`Collected`] keeps everything in memory. Sinks combine with [`Tee`].

use crate::error::TrialError;
use myoforce::analysis::inverse_dynamics::FrameStatus;
use myoforce::analysis::recruitment::{FrameReport, Status};
use myoforce::reactions::JointLoad;
use myoforce::recruit::RecruitSettings;
use myoforce::Model;

/// Which analysis runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Analysis {
    /// net joint reactions and generalized forces (2.4.3)
    InverseDynamics,
    /// muscle recruitment with these settings
    Recruitment(RecruitSettings),
}

/// What a sink is told before the first frame.
#[derive(Debug, Clone, Copy)]
pub struct TrialInfo<'a> {
    pub model: &'a Model,
    /// the analysed times (s), one per frame to come
    pub times: &'a [f64],
    pub analysis: Analysis,
    /// the cutting planes' names (recruitment with `--cut`)
    pub cut_names: &'a [String],
}

/// How a frame ended.
#[derive(Debug, Clone, Copy)]
pub enum FrameOutcome<'a> {
    /// inverse dynamics: the status and the equilibrium residual (force rows N, moment rows
    /// N m)
    InverseDynamics {
        status: &'a FrameStatus,
        residual: (f64, f64),
    },
    /// recruitment: the frame's diagnostics (`summary.json`'s fields)
    Recruitment(&'a FrameReport),
}

/// One analysed frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameData<'a> {
    /// 0-based
    pub index: usize,
    /// s
    pub time: f64,
    pub outcome: FrameOutcome<'a>,
    /// per joint: its load on the child (and on the parent); with the muscles for a
    /// recruitment (contact loads), without for inverse dynamics (net loads). Unspecified
    /// (zero) where the frame is not solved
    pub joint_loads: &'a [JointLoad],
    /// per coordinate, N or N m (inverse dynamics, 2.4.3); NaN where not solved
    pub generalized_forces: &'a [f64],
    /// per actuator (muscles, then reserves), N or N m; empty for inverse dynamics, NaN
    /// where not solved
    pub forces: &'a [f64],
    /// force / f_max (muscles), control (reserves)
    pub activations: &'a [f64],
    /// per cutting plane: force (N) and moment (N m) in ground (2.4.4)
    pub internal_loads: &'a [[f64; 6]],
}

impl FrameData<'_> {
    pub fn solved(&self) -> bool {
        match self.outcome {
            FrameOutcome::InverseDynamics { status, .. } => *status == FrameStatus::Solved,
            FrameOutcome::Recruitment(r) => r.status == Status::Solved,
        }
    }

    /// Why the frame was not solved.
    pub fn reason(&self) -> Option<&str> {
        match self.outcome {
            FrameOutcome::InverseDynamics { status, .. } => status.reason(),
            FrameOutcome::Recruitment(r) => r.reason.as_deref(),
        }
    }
}

/// A consumer of an analysis's frames. Frames come in order, each once; a sink that stores
/// nothing per frame needs memory independent of the trial's length.
pub trait FrameSink {
    /// Before the first frame.
    fn begin(&mut self, _trial: &TrialInfo) -> Result<(), TrialError> {
        Ok(())
    }
    fn frame(&mut self, trial: &TrialInfo, frame: &FrameData) -> Result<(), TrialError>;
    /// After the last frame (not called when a frame failed).
    fn finish(&mut self, _trial: &TrialInfo) -> Result<(), TrialError> {
        Ok(())
    }
}

impl<S: FrameSink + ?Sized> FrameSink for &mut S {
    fn begin(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        (**self).begin(trial)
    }
    fn frame(&mut self, trial: &TrialInfo, frame: &FrameData) -> Result<(), TrialError> {
        (**self).frame(trial, frame)
    }
    fn finish(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        (**self).finish(trial)
    }
}

/// Two sinks fed the same frames, the first first.
pub struct Tee<A, B>(pub A, pub B);

impl<A: FrameSink, B: FrameSink> FrameSink for Tee<A, B> {
    fn begin(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        self.0.begin(trial)?;
        self.1.begin(trial)
    }
    fn frame(&mut self, trial: &TrialInfo, frame: &FrameData) -> Result<(), TrialError> {
        self.0.frame(trial, frame)?;
        self.1.frame(trial, frame)
    }
    fn finish(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        self.0.finish(trial)?;
        self.1.finish(trial)
    }
}

/// A sink that keeps nothing.
pub struct Discard;

impl FrameSink for Discard {
    fn frame(&mut self, _trial: &TrialInfo, _frame: &FrameData) -> Result<(), TrialError> {
        Ok(())
    }
}

/// Every frame kept in memory, frame-major (`joint_loads[frame * n_joints + joint]`, ...).
#[derive(Debug, Clone, Default)]
pub struct Collected {
    pub times: Vec<f64>,
    pub joint_loads: Vec<JointLoad>,
    pub generalized_forces: Vec<f64>,
    pub forces: Vec<f64>,
    pub activations: Vec<f64>,
    pub internal_loads: Vec<[f64; 6]>,
    /// per frame: solved or not
    pub solved: Vec<bool>,
    /// recruitment: every frame's diagnostics
    pub reports: Vec<FrameReport>,
    /// inverse dynamics: every frame's status and residual
    pub statuses: Vec<(FrameStatus, (f64, f64))>,
}

impl FrameSink for Collected {
    fn begin(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        *self = Collected::default();
        let nf = trial.times.len();
        self.times.reserve(nf);
        self.joint_loads.reserve(nf * trial.model.joints.len());
        self.generalized_forces
            .reserve(nf * trial.model.coordinates.len());
        if let Analysis::Recruitment(_) = trial.analysis {
            let na = trial.model.n_actuators();
            self.forces.reserve(nf * na);
            self.activations.reserve(nf * na);
            self.internal_loads.reserve(nf * trial.cut_names.len());
            self.reports.reserve(nf);
        }
        Ok(())
    }

    fn frame(&mut self, _trial: &TrialInfo, f: &FrameData) -> Result<(), TrialError> {
        self.times.push(f.time);
        self.joint_loads.extend_from_slice(f.joint_loads);
        self.generalized_forces
            .extend_from_slice(f.generalized_forces);
        self.forces.extend_from_slice(f.forces);
        self.activations.extend_from_slice(f.activations);
        self.internal_loads.extend_from_slice(f.internal_loads);
        self.solved.push(f.solved());
        match f.outcome {
            FrameOutcome::InverseDynamics { status, residual } => {
                self.statuses.push((status.clone(), residual))
            }
            FrameOutcome::Recruitment(r) => self.reports.push(r.clone()),
        }
        Ok(())
    }
}
