//! Muscle recruitment over a trial, frame after frame in one workspace: inverse dynamics'
//! frame (kinematics, d, the net reactions), the actuator columns, the reduction, the
//! recruitment, the joint reactions with the muscles (Eqn 2.27, 2.38) and the accuracy check
//! (Eqn 2.39-2.40). A frame that cannot be solved is reported with its
//! reason and, when infeasible, with the coordinates the actuators cannot balance; the other
//! frames still finish.

use super::inverse_dynamics;
use crate::columns;
use crate::dense;
use crate::loads::{LoadSample, LoadTable};
use crate::model::Model;
use crate::reactions::{self, JointLoad};
use crate::recruit::{
    self, diagnosis, Problem, RecruitError, RecruitSettings, RecruitWorkspace, Solution, SolvedBy,
};
use crate::reduction;
use crate::signal::drivers::Drivers;
use crate::strength;
use crate::workspace::Workspace;
use std::time::Instant;

/// The shift parameter x_s (Eqn 2.21-2.22).
#[derive(Debug, Clone, PartialEq)]
pub enum Shift {
    /// one value per muscle (all equal for a uniform shift)
    PerMuscle(Vec<f64>),
    /// one value for all muscles, as a time series (interpolated linearly)
    Series { times: Vec<f64>, values: Vec<f64> },
}

impl Shift {
    pub fn none(n_muscles: usize) -> Shift {
        Shift::PerMuscle(vec![0.0; n_muscles])
    }

    pub fn uniform(n_muscles: usize, xs: f64) -> Shift {
        Shift::PerMuscle(vec![xs; n_muscles])
    }

    fn at(&self, t: f64, out: &mut [f64]) {
        match self {
            Shift::PerMuscle(v) => {
                for (o, x) in out.iter_mut().zip(v.iter().chain(std::iter::repeat(&0.0))) {
                    *o = *x;
                }
            }
            Shift::Series { times, values } => {
                let v = interpolate(times, values, t);
                out.fill(v);
            }
        }
    }
}

fn interpolate(times: &[f64], values: &[f64], t: f64) -> f64 {
    if times.is_empty() {
        return 0.0;
    }
    if t <= times[0] {
        return values[0];
    }
    for k in 1..times.len() {
        if t <= times[k] {
            let w = (t - times[k - 1]) / (times[k] - times[k - 1]);
            return values[k - 1] * (1.0 - w) + values[k] * w;
        }
    }
    *values.last().unwrap()
}

/// Outcome of one frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Solved,
    /// the muscles and reserves cannot balance the loads
    Infeasible,
    /// kinematics or reaction matrix singular
    Singular,
    /// the solver stopped without a solution
    Failed,
}

impl Status {
    pub fn label(&self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Infeasible => "infeasible",
            Status::Singular => "singular",
            Status::Failed => "failed",
        }
    }
}

/// Per-frame diagnostics (the `summary.json` fields).
#[derive(Debug, Clone)]
pub struct FrameReport {
    pub time: f64,
    pub status: Status,
    pub reason: Option<String>,
    /// (coordinate index, generalized force the actuators lack, N or N m)
    pub unbalanced: Vec<(usize, f64)>,
    /// Eqn 2.40, N
    pub eps_f: f64,
    /// Eqn 2.40, N m
    pub eps_m: f64,
    pub active_muscles: usize,
    pub max_activation: f64,
    /// the normalized criterion value
    pub objective: f64,
    /// condition number of the scaled reduced matrix C_red N
    pub condition: f64,
    /// time of the whole frame (kinematics to the accuracy check), microseconds
    pub solve_us: f64,
    /// time of the recruitment alone (problem, solution, polish), microseconds
    pub recruit_us: f64,
    /// the path that solved the recruitment
    pub path: Option<SolvedBy>,
    pub solver_iterations: u32,
    /// the solver reached its tolerances only approximately
    pub almost_solved: bool,
}

/// Results of a trial (or of a chunk of its frames), frame-major.
#[derive(Debug, Clone, Default)]
pub struct RecruitmentResults {
    pub times: Vec<f64>,
    pub frames: Vec<FrameReport>,
    /// `forces[frame * n_actuators + a]`: N (muscles), N or N m (reserves); NaN if unsolved
    pub forces: Vec<f64>,
    /// force / f_max (muscles), control (reserves)
    pub activations: Vec<f64>,
    /// `joint_loads[frame * n_joints + joint]`: joint contact loads with the muscles
    pub joint_loads: Vec<JointLoad>,
    /// `generalized_forces[frame * n_coordinates + c]`: inverse dynamics (2.4.3), N or N m
    pub generalized_forces: Vec<f64>,
    /// `internal_loads[frame * n_cuts + k]`: force (N) and moment (N m) about the plane's
    /// point, in ground, of the part of the body the normal points to (2.4.4)
    pub internal_loads: Vec<[f64; 6]>,
}

/// An activation above which a muscle counts as active.
pub const ACTIVE_THRESHOLD: f64 = 1e-5;

/// Runs recruitment on every frame of a trial.
pub fn run(
    model: &Model,
    drivers: &Drivers,
    loads: &LoadTable,
    settings: &RecruitSettings,
    shift: &Shift,
    ws: &mut Workspace,
) -> RecruitmentResults {
    run_with_cuts(model, drivers, loads, settings, shift, &[], ws)
}

/// [`run`], also computing the internal loads across `cuts` (2.4.4) on every solved frame:
/// the whole trial as one chunk of a [`Recruitment`].
pub fn run_with_cuts(
    model: &Model,
    drivers: &Drivers,
    loads: &LoadTable,
    settings: &RecruitSettings,
    shift: &Shift,
    cuts: &[reactions::CuttingPlane],
    ws: &mut Workspace,
) -> RecruitmentResults {
    let mut out = RecruitmentResults::default();
    Recruitment::new(model, settings, shift, cuts, ws).chunk(drivers, loads, ws, &mut out);
    out
}

/// The frame loop of a recruitment, run over a trial's frames one chunk after the other
/// (the drivers and loads of a chunk's frames in, the chunk's results out), so that what a
/// long trial keeps in memory is one chunk. Each frame starts its solution from the
/// previous solved frame's (across chunks too): the frames depend on each other, so the
/// chunks of one trial are solved in order, and the results do not depend on the chunk
/// size.
pub struct Recruitment<'a> {
    trial: Trial<'a>,
    shift: &'a Shift,
    /// the last solved frame's solution, the next frame's warm start
    previous: Solution,
    previous_solved: bool,
}

impl<'a> Recruitment<'a> {
    pub fn new(
        model: &'a Model,
        settings: &'a RecruitSettings,
        shift: &'a Shift,
        cuts: &'a [reactions::CuttingPlane],
        ws: &Workspace,
    ) -> Self {
        let trial = Trial::new(model, settings, cuts, ws);
        let previous = trial.sized_solution();
        Recruitment {
            trial,
            shift,
            previous,
            previous_solved: false,
        }
    }

    /// Solves the frames of `drivers` (the next frames of the trial, in order) with their
    /// `loads` into `out` (its buffers reused: it holds these frames only).
    pub fn chunk(
        &mut self,
        drivers: &Drivers,
        loads: &LoadTable,
        ws: &mut Workspace,
        out: &mut RecruitmentResults,
    ) {
        let model = self.trial.model;
        let nf = drivers.n_frames();
        let (na, nj, nc, nk) = (
            model.n_actuators(),
            model.joints.len(),
            model.coordinates.len(),
            self.trial.cuts.len(),
        );
        out.reset(model, &drivers.times, nk);
        for f in 0..nf {
            let t = drivers.times[f];
            drivers.frame(f, &mut ws.q, &mut ws.qd, &mut ws.qdd);
            self.shift.at(t, &mut self.trial.shift);
            let start = Instant::now();
            let mut report = FrameReport::unsolved(t);
            let previous = self.previous_solved.then_some(&self.previous);
            let mut row = FrameRow {
                generalized_forces: &mut out.generalized_forces[f * nc..(f + 1) * nc],
                joint_loads: &mut out.joint_loads[f * nj..(f + 1) * nj],
                internal_loads: &mut out.internal_loads[f * nk..(f + 1) * nk],
                forces: &mut out.forces[f * na..(f + 1) * na],
                activations: &mut out.activations[f * na..(f + 1) * na],
            };
            match self
                .trial
                .frame(ws, loads.frame(f), previous, &mut report, &mut row)
            {
                Ok(()) => {
                    // the solution becomes the warm start; the next frame solves into the
                    // old one's buffers, emptied as a fresh solution is
                    std::mem::swap(&mut self.previous, &mut self.trial.solution);
                    self.trial.solution.clear();
                    self.previous_solved = true;
                }
                Err((status, reason)) => {
                    self.previous_solved = false;
                    report.status = status;
                    report.reason = Some(reason);
                }
            }
            report.solve_us = start.elapsed().as_secs_f64() * 1e6;
            out.frames.push(report);
        }
    }
}

impl RecruitmentResults {
    /// The results of frames at `times` before any is solved (forces NaN), in the buffers
    /// already held.
    fn reset(&mut self, model: &Model, times: &[f64], n_cuts: usize) {
        let (nf, na) = (times.len(), model.n_actuators());
        self.times.clear();
        self.times.extend_from_slice(times);
        self.frames.clear();
        self.frames.reserve(nf);
        let fill = |v: &mut Vec<f64>, n: usize| {
            v.clear();
            v.resize(n, f64::NAN);
        };
        fill(&mut self.forces, nf * na);
        fill(&mut self.activations, nf * na);
        fill(&mut self.generalized_forces, nf * model.coordinates.len());
        self.joint_loads.clear();
        self.joint_loads
            .resize(nf * model.joints.len(), JointLoad::default());
        self.internal_loads.clear();
        self.internal_loads.resize(nf * n_cuts, [f64::NAN; 6]);
    }
}

impl FrameReport {
    /// The report of a frame at time `t` before it is solved.
    fn unsolved(t: f64) -> Self {
        FrameReport {
            time: t,
            status: Status::Solved,
            reason: None,
            unbalanced: Vec::new(),
            eps_f: f64::NAN,
            eps_m: f64::NAN,
            active_muscles: 0,
            max_activation: f64::NAN,
            objective: f64::NAN,
            condition: f64::NAN,
            solve_us: 0.0,
            recruit_us: 0.0,
            path: None,
            solver_iterations: 0,
            almost_solved: false,
        }
    }
}

/// One frame's rows of the trial's results.
struct FrameRow<'a> {
    generalized_forces: &'a mut [f64],
    joint_loads: &'a mut [JointLoad],
    internal_loads: &'a mut [[f64; 6]],
    forces: &'a mut [f64],
    activations: &'a mut [f64],
}

/// What the frame loop keeps from frame to frame besides the workspace: the trial's settings,
/// the recruitment problem, the frame's solution and the buffers.
struct Trial<'a> {
    model: &'a Model,
    settings: &'a RecruitSettings,
    cuts: &'a [reactions::CuttingPlane],
    problem: Problem,
    /// x_s of each muscle at the frame's time
    shift: Vec<f64>,
    buffers: FrameBuffers,
    /// the frame's solution (the previous frame's is in the results)
    solution: Solution,
}

impl<'a> Trial<'a> {
    fn new(
        model: &'a Model,
        settings: &'a RecruitSettings,
        cuts: &'a [reactions::CuttingPlane],
        ws: &Workspace,
    ) -> Self {
        let (na, n_dof) = (model.n_actuators(), ws.dropped_rows.len());
        let mut trial = Trial {
            model,
            settings,
            cuts,
            problem: Problem::new(n_dof, model.muscles.len(), na),
            shift: vec![0.0; model.muscles.len()],
            buffers: FrameBuffers::new(ws, na, n_dof),
            solution: Solution::default(),
        };
        trial.solution = trial.sized_solution();
        trial
    }

    /// A solution with room for the trial's actuators and degrees of freedom.
    fn sized_solution(&self) -> Solution {
        let (na, n_dof) = (self.problem.n_actuators(), self.problem.n_dof());
        Solution {
            z: Vec::with_capacity(na),
            y: Vec::with_capacity(n_dof),
            lower_multiplier: Vec::with_capacity(na),
            upper_multiplier: Vec::with_capacity(na),
            ..Default::default()
        }
    }

    /// One frame (drivers in `ws.q`, `ws.qd`, `ws.qdd`), the stages in pipeline order:
    /// inverse dynamics (kinematics, d, the net reactions), the actuator columns, the
    /// reduction, the recruitment, the reactions with the muscles, the accuracy check.
    fn frame(
        &mut self,
        ws: &mut Workspace,
        loads: &[LoadSample],
        previous: Option<&Solution>,
        report: &mut FrameReport,
        row: &mut FrameRow,
    ) -> Result<(), (Status, String)> {
        let model = self.model;
        inverse_dynamics::frame(model, loads, ws).map_err(singular)?;
        reactions::generalized_forces(ws, row.generalized_forces);
        columns::columns(model, ws);
        strength::strengths(model, ws, self.settings.physiology);
        reduction::reduce(model, ws).map_err(singular)?;
        let path = self.recruit(ws, previous, report)?;
        self.reactions(ws, loads, row);
        (report.eps_f, report.eps_m) = reactions::accuracy(
            model,
            ws,
            self.buffers.forces.as_slice(),
            row.joint_loads,
            &mut self.buffers.reduced,
        );
        self.record(ws, path, report, row);
        Ok(())
    }

    /// The recruitment of the reduced system (2.3): the problem, its solution from the
    /// previous frame's, the polish; for an infeasible frame what the actuators lack.
    fn recruit(
        &mut self,
        ws: &Workspace,
        previous: Option<&Solution>,
        report: &mut FrameReport,
    ) -> Result<SolvedBy, (Status, String)> {
        let (model, settings) = (self.model, self.settings);
        let start = Instant::now();
        recruit::build_problem(model, ws, settings, &self.shift, &mut self.problem)
            .map_err(|e| (Status::Failed, e.to_string()))?;
        report.condition = condition(&self.problem, &mut self.buffers);
        let solved = recruit::solve_into(
            &settings.criterion,
            &self.problem,
            previous,
            &mut self.buffers.recruit,
            &mut self.solution,
        );
        match solved {
            Ok(path) => {
                // the dual Newton path ends at the rounding of A z = b already
                if path != SolvedBy::DualNewton {
                    recruit::polish_in(
                        &self.problem,
                        &mut self.solution,
                        &mut self.buffers.recruit,
                    );
                }
                report.recruit_us = start.elapsed().as_secs_f64() * 1e6;
                Ok(path)
            }
            Err(RecruitError::Infeasible) => {
                report.unbalanced = diagnosis::unbalanced(model, ws, &self.problem);
                Err((
                    Status::Infeasible,
                    diagnosis::reason(model, &report.unbalanced),
                ))
            }
            Err(e) => Err((Status::Failed, e.to_string())),
        }
    }

    /// The actuator forces of the solution, the reactions they leave (Eqn 2.27) with the
    /// couplers', the joint loads (Eqn 2.38) and the internal loads across the cuts (2.4.4).
    fn reactions(&mut self, ws: &mut Workspace, loads: &[LoadSample], row: &mut FrameRow) {
        let model = self.model;
        let forces = &mut self.buffers.forces;
        self.problem.forces(&self.solution.z, forces.as_mut_slice());
        reduction::reactions(ws, forces.as_slice());
        reactions::couple_multipliers(model, ws);
        for (k, load) in row.joint_loads.iter_mut().enumerate() {
            *load = reactions::joint_load(model, ws, k);
        }
        for (k, cut) in self.cuts.iter().enumerate() {
            let (fc, mc) = reactions::internal_load(model, ws, loads, forces.as_slice(), cut);
            row.internal_loads[k] = [fc.x, fc.y, fc.z, mc.x, mc.y, mc.z];
        }
    }

    /// The frame's forces and activations into its row, and the solution's figures into its
    /// report.
    fn record(&self, ws: &Workspace, path: SolvedBy, report: &mut FrameReport, row: &mut FrameRow) {
        let model = self.model;
        let mut active = 0;
        let mut amax = 0.0f64;
        for a in 0..model.n_actuators() {
            let force = self.buffers.forces[a];
            let act = activation(model, &ws.muscle_strength, a, force);
            row.forces[a] = force;
            row.activations[a] = act;
            if a < model.muscles.len() {
                if act > ACTIVE_THRESHOLD {
                    active += 1;
                }
                amax = amax.max(act);
            }
        }
        report.active_muscles = active;
        report.max_activation = amax;
        report.objective = self.solution.objective;
        report.solver_iterations = self.solution.iterations;
        report.almost_solved = self.solution.almost;
        report.path = Some(path);
    }
}

/// A frame whose kinematics or reduction is singular.
fn singular(e: impl std::fmt::Display) -> (Status, String) {
    (Status::Singular, e.to_string())
}

/// Buffers of the frame loop besides the workspace and the recruitment's.
struct FrameBuffers {
    recruit: RecruitWorkspace,
    /// actuator forces (N or N m)
    forces: nalgebra::DVector<f64>,
    /// the reactions of the reduced solution while the accuracy check solves again
    reduced: nalgebra::DVector<f64>,
    /// the Gram matrix C_red N (C_red N)^T and the eigenvalue scratch of [`condition`]
    gram: Vec<f64>,
    /// a column's nonzero entries (row, value), for the Gram matrix
    nonzeros: Vec<(usize, f64)>,
    diag: Vec<f64>,
    off: Vec<f64>,
}

impl FrameBuffers {
    fn new(ws: &Workspace, na: usize, n_dof: usize) -> Self {
        FrameBuffers {
            recruit: RecruitWorkspace::default(),
            forces: nalgebra::DVector::zeros(na),
            reduced: ws.lambda.clone(),
            gram: vec![0.0; n_dof * n_dof],
            nonzeros: Vec::with_capacity(n_dof),
            diag: vec![0.0; n_dof],
            off: vec![0.0; n_dof],
        }
    }
}

/// Activation of actuator `a`: f / f_max for a muscle (its strength at the frame,
/// `strengths[a]`), tau / optimal force for a reserve.
pub fn activation(model: &Model, strengths: &[f64], a: usize, force: f64) -> f64 {
    let nm = model.muscles.len();
    if a < nm {
        force / strengths[a]
    } else {
        force / model.reserves[a - nm].optimal_force
    }
}

/// Condition number of C_red N, the ratio of its extreme singular values, as the square
/// root of that of the extreme eigenvalues of its n_DOF x n_DOF Gram matrix (C_red N)
/// (C_red N)^T ([`dense::extreme_eigenvalues`]). The Gram matrix's rounding (n_DOF times
/// the machine epsilon of its largest eigenvalue) hides singular values below about 1e-7 of
/// the largest: a matrix that ill-conditioned (or singular) reads as infinite.
fn condition(problem: &Problem, buffers: &mut FrameBuffers) -> f64 {
    let m = problem.n_dof();
    if m == 0 {
        return 1.0;
    }
    dense::gram(
        problem.a.as_slice(),
        m,
        &mut buffers.nonzeros,
        &mut buffers.gram,
    );
    let (d, e) = (&mut buffers.diag, &mut buffers.off);
    d.resize(m, 0.0);
    e.resize(m, 0.0);
    let (min, max) = dense::extreme_eigenvalues(&mut buffers.gram, m, d, e);
    if !(min.is_finite() && max.is_finite()) {
        return f64::NAN;
    }
    if max > 0.0 && min > (m as f64) * f64::EPSILON * max {
        (max / min).sqrt()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The extreme eigenvalues agree with nalgebra's symmetric eigensolver, and the
    /// condition number with the ratio of the extreme singular values of the SVD.
    #[test]
    fn condition_matches_the_singular_values() {
        for (m, n) in [(1, 4), (2, 7), (5, 47), (23, 98)] {
            let mut p = Problem::new(m, 0, n);
            p.a = DMatrix::from_fn(m, n, |i, j| {
                (((i * 131 + j * 71) % 97) as f64 / 97.0 - 0.5) * (1.0 + (i % 3) as f64)
            });
            let g = &p.a * p.a.transpose();
            let mut want: Vec<f64> = g.clone().symmetric_eigenvalues().iter().copied().collect();
            want.sort_by(f64::total_cmp);
            let mut work = g.as_slice().to_vec();
            let (mut d, mut e) = (vec![0.0; m], vec![0.0; m]);
            let (min, max) = dense::extreme_eigenvalues(&mut work, m, &mut d, &mut e);
            let top = want[m - 1];
            assert!((max - top).abs() <= 1e-12 * top, "{m}: {max} vs {top}");
            assert!(
                (min - want[0]).abs() <= 1e-12 * top,
                "{m}: {min} vs {}",
                want[0]
            );
            let s = p.a.singular_values();
            let svd = s.max() / s.min();
            let mut buffers = FrameBuffers {
                recruit: RecruitWorkspace::default(),
                forces: nalgebra::DVector::zeros(n),
                reduced: nalgebra::DVector::zeros(1),
                gram: Vec::new(),
                nonzeros: Vec::new(),
                diag: Vec::new(),
                off: Vec::new(),
            };
            let c = condition(&p, &mut buffers);
            assert!((c - svd).abs() <= 1e-9 * svd, "{m} x {n}: {c} vs {svd}");
        }
        // a rank-deficient matrix reads as infinite
        let mut p = Problem::new(3, 0, 5);
        p.a = DMatrix::from_fn(3, 5, |i, j| {
            if i == 2 {
                (j + 1) as f64
            } else {
                ((i + 1) * (j + 1)) as f64
            }
        });
        let mut buffers = FrameBuffers {
            recruit: RecruitWorkspace::default(),
            forces: nalgebra::DVector::zeros(5),
            reduced: nalgebra::DVector::zeros(1),
            gram: Vec::new(),
            nonzeros: Vec::new(),
            diag: Vec::new(),
            off: Vec::new(),
        };
        assert_eq!(condition(&p, &mut buffers), f64::INFINITY);
    }
}
