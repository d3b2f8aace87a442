//! Classic inverse dynamics over a trial: kinematics, equilibrium and resultant reactions
//! (dissertation 2.4.3) frame after frame in one reused workspace. A frame that cannot be
//! solved is reported with its reason; the other frames still finish.

use crate::equilibrium;
use crate::kinematics;
use crate::loads::LoadTable;
use crate::model::Model;
use crate::reactions::{self, JointLoad};
use crate::signal::drivers::Drivers;
use crate::workspace::Workspace;

/// Outcome of one frame.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameStatus {
    Solved,
    /// the kinematics or the reaction matrix is singular at this frame
    Singular(String),
}

impl FrameStatus {
    pub fn label(&self) -> &'static str {
        match self {
            FrameStatus::Solved => "solved",
            FrameStatus::Singular(_) => "singular",
        }
    }

    pub fn reason(&self) -> Option<&str> {
        match self {
            FrameStatus::Solved => None,
            FrameStatus::Singular(r) => Some(r),
        }
    }
}

/// Results of every frame (or of a chunk of frames): frame-major tables.
#[derive(Debug, Clone, Default)]
pub struct InverseDynamicsResults {
    pub times: Vec<f64>,
    pub status: Vec<FrameStatus>,
    /// `joint_loads[frame * n_joints + joint]`; zero for unsolved frames
    pub joint_loads: Vec<JointLoad>,
    /// `generalized_forces[frame * n_coordinates + coordinate]`; NaN for unsolved frames
    pub generalized_forces: Vec<f64>,
    /// per frame: equilibrium residual (force rows N, moment rows N m)
    pub residual: Vec<(f64, f64)>,
}

/// Analyses one frame (drivers already in `ws.q`, `ws.qd`, `ws.qdd`): kinematics, d, lambda.
pub fn frame(
    model: &Model,
    loads: &[crate::loads::LoadSample],
    ws: &mut Workspace,
) -> Result<(), kinematics::KinematicsError> {
    kinematics::analyse(model, ws)?;
    equilibrium::right_hand_side(model, loads, ws);
    reactions::resultant(ws);
    Ok(())
}

/// Runs every frame of a trial (one chunk: [`run_chunk`]).
pub fn run(
    model: &Model,
    drivers: &Drivers,
    loads: &LoadTable,
    ws: &mut Workspace,
) -> InverseDynamicsResults {
    let mut out = InverseDynamicsResults::default();
    run_chunk(model, drivers, loads, ws, &mut out);
    out
}

/// Runs the frames of `drivers` with their `loads` into `out` (its buffers reused: it holds
/// these frames only). The frames are independent of each other: a trial is the same run
/// whole or chunk after chunk, in any order.
pub fn run_chunk(
    model: &Model,
    drivers: &Drivers,
    loads: &LoadTable,
    ws: &mut Workspace,
    out: &mut InverseDynamicsResults,
) {
    let nf = drivers.n_frames();
    let nj = model.joints.len();
    let nc = model.coordinates.len();
    out.times.clear();
    out.times.extend_from_slice(&drivers.times);
    out.status.clear();
    out.status.reserve(nf);
    out.joint_loads.clear();
    out.joint_loads.resize(nf * nj, JointLoad::default());
    out.generalized_forces.clear();
    out.generalized_forces.resize(nf * nc, f64::NAN);
    out.residual.clear();
    out.residual.resize(nf, (f64::NAN, f64::NAN));
    for f in 0..nf {
        drivers.frame(f, &mut ws.q, &mut ws.qd, &mut ws.qdd);
        match frame(model, loads.frame(f), ws) {
            Ok(()) => {
                for k in 0..nj {
                    out.joint_loads[f * nj + k] = reactions::joint_load(model, ws, k);
                }
                for c in 0..nc {
                    out.generalized_forces[f * nc + c] = reactions::generalized_force(ws, c);
                }
                out.residual[f] = reactions::equilibrium_residual(ws);
                out.status.push(FrameStatus::Solved);
            }
            Err(e) => out.status.push(FrameStatus::Singular(e.to_string())),
        }
    }
}
