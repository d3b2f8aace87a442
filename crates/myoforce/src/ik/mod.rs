//! Inverse kinematics (OpenSim's InverseKinematicsTool): per frame the coordinates q that
//! minimise
//!
//!   F(q) = sum_i w_i |x_i(q) - o_i|^2 + W sum_c w_c (q_c - t_c)^2,   W = sum_i w_i
//!
//! over the model's markers x_i (observed at o_i; a marker missing at a frame, a gap, is left
//! out of that frame, and out of W) and the coordinate tasks (targets t_c): 2 W times
//! Simbody's assembly objective, whose marker goal is the weighted mean
//! sum_i w_i |x_i - o_i|^2 / (2 W) and each coordinate goal w_c (q_c - t_c)^2 / 2 (W is 1
//! where no marker is observed). Locked coordinates are held at
//! their values, clamped coordinates kept in their ranges and coupled coordinates following
//! their couplers (q_d = f(q_i), enforced exactly). The solver is Levenberg-Marquardt on the
//! residuals r = [sqrt(w_i) (x_i - o_i); sqrt(w_c) (q_c - t_c)] with J^T J and J^T r of the
//! analytic Jacobian of [`pose::Poses`], accumulated over the bodies' subtrees without forming
//! J (each marker moves only with the coordinates of its chain); bounds are kept by projection, with the variables at an active bound
//! held out of the step. Each frame starts from the previous frame's solution (the first
//! from the caller's pose, e.g. the model's default pose).

pub mod pose;

use crate::model::Model;
use nalgebra::{Matrix3, Vector3};
use pose::Poses;

/// A marker to fit: the model's marker index and its weight.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTask {
    pub marker: usize,
    pub weight: f64,
}

/// A coordinate to hold near a value (OpenSim's IKCoordinateTask): rad or m (a default or
/// manual value; for a value from a file, set per frame by [`IkSolver::set_coordinate_target`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTask {
    pub coordinate: usize,
    pub weight: f64,
    pub value: f64,
}

/// What one frame's solve minimises, and where the coordinates may go.
#[derive(Debug, Clone, PartialEq)]
pub struct IkProblem {
    pub markers: Vec<MarkerTask>,
    pub coordinate_tasks: Vec<CoordinateTask>,
    /// per coordinate: the range a clamped coordinate must stay in (rad or m); `None`: free
    pub bounds: Vec<Option<[f64; 2]>>,
    pub options: IkOptions,
}

/// When a frame's solve stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    pub max_iterations: usize,
    /// converged when no variable moves by more than this (rad or m) in a step
    pub step_tolerance: f64,
    /// converged when F decreases by less than this fraction of itself in a step
    pub relative_decrease: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            max_iterations: 100,
            step_tolerance: 1e-10,
            relative_decrease: 1e-14,
        }
    }
}

/// A problem that does not fit the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    #[error("marker task {0}: no such marker in the model")]
    UnknownMarker(usize),
    #[error("coordinate task {0}: no such coordinate in the model")]
    UnknownCoordinate(usize),
    #[error("weight {weight} of {what} must be finite and not negative")]
    BadWeight { what: String, weight: f64 },
    #[error("{bounds} bounds given for {coordinates} coordinates")]
    BoundsLength { bounds: usize, coordinates: usize },
    #[error("coordinate '{coordinate}': range [{lo}, {hi}] is empty or not finite")]
    BadRange {
        coordinate: String,
        lo: f64,
        hi: f64,
    },
}

/// The outcome of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSolution {
    pub iterations: usize,
    /// evaluations of F (each with J^T J and J^T r), the rejected steps' among them
    pub evaluations: usize,
    /// F(q) at the solution (m^2 for markers, plus the coordinate tasks' terms)
    pub weighted_squared_error: f64,
    /// stopped by the tolerances (not by the iteration limit)
    pub converged: bool,
}

/// The solver: the problem, its variables and every buffer a frame needs.
#[derive(Debug, Clone)]
pub struct IkSolver {
    problem: IkProblem,
    /// the coordinates that are variables (neither locked nor coupled), in model order
    variables: Vec<usize>,
    /// per coordinate: its variable
    variable_of: Vec<Option<usize>>,
    poses: Poses,
    /// the coordinates that move with a variable (free, or coupled to a free one)
    moving: Vec<usize>,
    /// per moving coordinate (in `moving`'s order): the coordinates on its chain whose
    /// columns pair with its own in J^T J, `chain_pairs[chain_start[i]..chain_start[i + 1]]`
    chain_pairs: Vec<usize>,
    chain_start: Vec<usize>,
    /// per coordinate: its variable and d q_c / d q_v at the evaluated q
    slope: Vec<Option<(usize, f64)>>,
    /// per coordinate: its column (angular, linear) as the velocity of a point at the
    /// reference point, in ground
    column: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// per body: its markers' moments, then its subtree's
    moments: Vec<MarkerMoments>,
    /// J^T J and J^T r at the current q (row-major over the variables), and at the last
    /// evaluated q
    hessian: Vec<f64>,
    gradient: Vec<f64>,
    hessian_next: Vec<f64>,
    gradient_next: Vec<f64>,
    /// the damped matrix and its Cholesky factor
    factor: Vec<f64>,
    step: Vec<f64>,
    active: Vec<bool>,
    q_trial: Vec<f64>,
    observed: Vec<Vector3<f64>>,
}

impl IkSolver {
    pub fn new(model: &Model, problem: IkProblem) -> Result<Self, IkError> {
        let n = model.coordinates.len();
        for (i, t) in problem.markers.iter().enumerate() {
            if t.marker >= model.markers.len() {
                return Err(IkError::UnknownMarker(i));
            }
            if !(t.weight.is_finite() && t.weight >= 0.0) {
                return Err(IkError::BadWeight {
                    what: format!("marker '{}'", model.markers[t.marker].name),
                    weight: t.weight,
                });
            }
        }
        for (i, t) in problem.coordinate_tasks.iter().enumerate() {
            if t.coordinate >= n {
                return Err(IkError::UnknownCoordinate(i));
            }
            if !(t.weight.is_finite() && t.weight >= 0.0) {
                return Err(IkError::BadWeight {
                    what: format!("coordinate '{}'", model.coordinates[t.coordinate].name),
                    weight: t.weight,
                });
            }
        }
        if problem.bounds.len() != n {
            return Err(IkError::BoundsLength {
                bounds: problem.bounds.len(),
                coordinates: n,
            });
        }
        for (c, b) in problem.bounds.iter().enumerate() {
            if let Some([lo, hi]) = *b {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return Err(IkError::BadRange {
                        coordinate: model.coordinates[c].name.clone(),
                        lo,
                        hi,
                    });
                }
            }
        }
        let mut variable_of = vec![None; n];
        let mut variables = Vec::new();
        for (c, coord) in model.coordinates.iter().enumerate() {
            if coord.locked_value.is_none() && model.coupler_of(c).is_none() {
                variable_of[c] = Some(variables.len());
                variables.push(c);
            }
        }
        let poses = Poses::new(model);
        let (moving, chain_pairs, chain_start) = chain_pairs(model, &poses, &variable_of);
        let nv = variables.len();
        Ok(IkSolver {
            observed: vec![Vector3::zeros(); problem.markers.len()],
            problem,
            variables,
            variable_of,
            poses,
            moving,
            chain_pairs,
            chain_start,
            slope: vec![None; n],
            column: vec![(Vector3::zeros(), Vector3::zeros()); n],
            moments: vec![MarkerMoments::zero(); model.bodies.len()],
            hessian: vec![0.0; nv * nv],
            gradient: vec![0.0; nv],
            hessian_next: vec![0.0; nv * nv],
            gradient_next: vec![0.0; nv],
            factor: vec![0.0; nv * nv],
            step: vec![0.0; nv],
            active: vec![false; nv],
            q_trial: vec![0.0; n],
        })
    }

    /// Sets coordinate task `k`'s target (rad or m): a target that changes from frame to frame
    /// (OpenSim's `from_file` tasks).
    pub fn set_coordinate_target(&mut self, k: usize, value: f64) {
        self.problem.coordinate_tasks[k].value = value;
    }

    pub fn problem(&self) -> &IkProblem {
        &self.problem
    }

    /// The coordinates the solver moves.
    pub fn variables(&self) -> &[usize] {
        &self.variables
    }

    /// Sets the held coordinates of `q`: locked ones to their values, coupled ones from their
    /// independent coordinates; clamps the variables into their ranges.
    pub fn constrain(&self, model: &Model, q: &mut [f64]) {
        for (c, coord) in model.coordinates.iter().enumerate() {
            if let Some(v) = coord.locked_value {
                q[c] = v;
            }
        }
        for &c in &self.variables {
            if let Some([lo, hi]) = self.problem.bounds[c] {
                q[c] = q[c].clamp(lo, hi);
            }
        }
        for k in &model.couplers {
            q[k.dependent] = k.function.value(q[k.independent]);
        }
    }

    /// Solves one frame: `observed[i]` is marker task i's measured position in ground (m),
    /// `None` where the marker is missing. `q` (every coordinate, rad or m) is the start on
    /// entry and the solution on return.
    pub fn solve(
        &mut self,
        model: &Model,
        observed: &[Option<Vector3<f64>>],
        q: &mut [f64],
    ) -> FrameSolution {
        assert_eq!(observed.len(), self.problem.markers.len());
        let present = |o: &Option<Vector3<f64>>| o.filter(|v| v.iter().all(|x| x.is_finite()));
        for (slot, o) in self.observed.iter_mut().zip(observed) {
            *slot = present(o).unwrap_or(Vector3::repeat(f64::NAN));
        }
        self.constrain(model, q);
        let nv = self.variables.len();
        let mut f = self.evaluate(model, q, true);
        self.take_next();
        let mut evaluations = 1;
        let mut mu = 1e-6;
        let mut iterations = 0;
        let mut converged = false;
        while iterations < self.problem.options.max_iterations {
            iterations += 1;
            // variables at a bound that the descent direction would push out are held
            for v in 0..nv {
                let c = self.variables[v];
                self.active[v] = match self.problem.bounds[c] {
                    Some([lo, hi]) => {
                        (q[c] <= lo && self.gradient[v] > 0.0)
                            || (q[c] >= hi && self.gradient[v] < 0.0)
                    }
                    None => false,
                };
            }
            let mut accepted = false;
            while !accepted {
                if !self.damped_step(mu) {
                    mu *= 10.0;
                    if mu > 1e12 {
                        break;
                    }
                    continue;
                }
                self.q_trial.copy_from_slice(q);
                let mut largest = 0.0f64;
                for v in 0..nv {
                    let c = self.variables[v];
                    let mut x = q[c] + self.step[v];
                    if let Some([lo, hi]) = self.problem.bounds[c] {
                        x = x.clamp(lo, hi);
                    }
                    largest = largest.max((x - q[c]).abs());
                    self.q_trial[c] = x;
                }
                for k in &model.couplers {
                    self.q_trial[k.dependent] = k.function.value(self.q_trial[k.independent]);
                }
                // the trial's J^T J and J^T r go to the next buffers: H and g of this
                // iteration stay for a retry with more damping, and an accepted step needs no
                // second evaluation
                let trial = std::mem::take(&mut self.q_trial);
                let f_new = self.evaluate(model, &trial, true);
                evaluations += 1;
                self.q_trial = trial;
                if f_new <= f {
                    let decrease = f - f_new;
                    q.copy_from_slice(&self.q_trial);
                    self.take_next();
                    f = f_new;
                    mu = (mu / 3.0).max(1e-12);
                    accepted = true;
                    if largest <= self.problem.options.step_tolerance
                        || decrease <= self.problem.options.relative_decrease * f
                    {
                        converged = true;
                    }
                } else if largest <= self.problem.options.step_tolerance
                    || f_new - f <= self.problem.options.relative_decrease * f
                {
                    // a step that changes F by less than the tolerances (its increase is
                    // rounding): more damping only shortens it, so q is converged as it is
                    break;
                } else {
                    mu *= 4.0;
                    if mu > 1e12 {
                        break;
                    }
                }
            }
            if !accepted {
                // no step decreases F: a minimum to working precision
                converged = true;
                break;
            }
            if converged {
                break;
            }
        }
        FrameSolution {
            iterations,
            evaluations,
            weighted_squared_error: f,
            converged,
        }
    }

    /// The last evaluation's J^T J and J^T r become the current ones.
    fn take_next(&mut self) {
        std::mem::swap(&mut self.hessian, &mut self.hessian_next);
        std::mem::swap(&mut self.gradient, &mut self.gradient_next);
    }

    /// F = |r|^2 at `q`; with `derivatives`, J^T J and J^T r into the next buffers.
    ///
    /// J is never formed. A marker at x (relative to a reference point) moves with
    /// coordinate j as d x / d q_j = u_j + w_j x x, where (w_j, u_j) is j's column as the
    /// velocity of the point at the reference point. Summed over the markers a coordinate
    /// moves (its body's subtree), with weights w_i, J^T J and J^T r need only the subtree's
    /// moments: (J^T J)_jk = u_j . l_k + w_j . a_k with l_k = m0 u_k + w_k x m1 and
    /// a_k = m1 x u_k + (tr(M2) - M2) w_k (m0 = sum w_i, m1 = sum w_i x_i,
    /// M2 = sum w_i x_i x_i^T), and (J^T r)_k = u_k . f + w_k . n (f = sum w_i r_i,
    /// n = sum w_i x_i x r_i): the composite-rigid-body algorithm's mass matrix, each marker a
    /// point of mass w_i, and its generalised force, in O(bodies + coordinate pairs).
    fn evaluate(&mut self, model: &Model, q: &[f64], derivatives: bool) -> f64 {
        self.poses.update(model, q);
        let reference = model
            .joints
            .first()
            .map_or(Vector3::zeros(), |j| self.poses.origin_in_ground[j.child]);
        if derivatives {
            self.moments.fill(MarkerMoments::zero());
        }
        let mut f = 0.0;
        // the observed markers' total weight W (1 where none is observed)
        let mut observed_weight = 0.0;
        for (i, t) in self.problem.markers.iter().enumerate() {
            let m = &model.markers[t.marker];
            let o = self.observed[i];
            if !o.x.is_finite() {
                continue;
            }
            observed_weight += t.weight;
            let x = self.poses.point_in_ground(m.body, &m.location_in_body);
            let r = x - o;
            f += t.weight * r.norm_squared();
            if let (true, Some(b)) = (derivatives, m.body) {
                self.moments[b].add_marker(t.weight, &(x - reference), &r);
            }
        }
        let task_scale = if observed_weight > 0.0 {
            observed_weight
        } else {
            1.0
        };
        for t in &self.problem.coordinate_tasks {
            let r = q[t.coordinate] - t.value;
            f += t.weight * task_scale * r * r;
        }
        if derivatives {
            self.normal_equations(model, q, &reference, task_scale);
        }
        f
    }

    /// J^T J and J^T r from the bodies' marker moments (see [`Self::evaluate`]) and the
    /// coordinate tasks, into the next buffers.
    fn normal_equations(
        &mut self,
        model: &Model,
        q: &[f64],
        reference: &Vector3<f64>,
        task_scale: f64,
    ) {
        // the subtrees' moments, leaves first (a joint's parent comes before it)
        for j in model.joints.iter().rev() {
            if let Some(p) = j.parent {
                let child = self.moments[j.child];
                self.moments[p].add(&child);
            }
        }
        for &c in &self.moving {
            self.slope[c] = variable_slope(model, &self.variable_of, q, c);
            let k = self.poses.joint_of(c);
            let (w, v) = self.poses.column_in_ground[c];
            let o = self.poses.joint_origin_in_ground[k] - reference;
            self.column[c] = (w, v - w.cross(&o));
        }
        let nv = self.variables.len();
        let (h, g) = (&mut self.hessian_next, &mut self.gradient_next);
        h.fill(0.0);
        g.fill(0.0);
        for (i, &c) in self.moving.iter().enumerate() {
            let Some((vc, sc)) = self.slope[c] else {
                continue;
            };
            let mo = &self.moments[model.joints[self.poses.joint_of(c)].child];
            let (w, u) = &self.column[c];
            let lin = u * mo.weight + w.cross(&mo.first);
            let ang = mo.first.cross(u) + w * mo.second.trace() - mo.second * w;
            g[vc] += sc * (u.dot(&mo.force) + w.dot(&mo.moment));
            for &d in &self.chain_pairs[self.chain_start[i]..self.chain_start[i + 1]] {
                let Some((vd, sd)) = self.slope[d] else {
                    continue;
                };
                let (wd, ud) = &self.column[d];
                let value = sc * sd * (ud.dot(&lin) + wd.dot(&ang));
                h[vd * nv + vc] += value;
                if d != c {
                    h[vc * nv + vd] += value;
                }
            }
        }
        for t in &self.problem.coordinate_tasks {
            if let Some((v, s)) = variable_slope(model, &self.variable_of, q, t.coordinate) {
                let weight = t.weight * task_scale;
                h[v * nv + v] += weight * s * s;
                g[v] += weight * s * (q[t.coordinate] - t.value);
            }
        }
    }

    /// Solves (H + mu (diag H + eps)) step = -g over the variables not held at a bound (by a
    /// Cholesky factorisation in `step`'s scratch); false if the matrix is not positive
    /// definite.
    fn damped_step(&mut self, mu: f64) -> bool {
        let nv = self.variables.len();
        let scale = (0..nv)
            .map(|v| self.hessian[v * nv + v])
            .fold(0.0f64, f64::max)
            .max(1e-300);
        let l = &mut self.factor;
        l.copy_from_slice(&self.hessian);
        for a in 0..nv {
            if self.active[a] {
                // held: its row and column out of the system, x_a = 0
                for b in 0..nv {
                    l[a * nv + b] = 0.0;
                    l[b * nv + a] = 0.0;
                }
                l[a * nv + a] = 1.0;
            } else {
                l[a * nv + a] += mu * (self.hessian[a * nv + a] + 1e-9 * scale);
            }
        }
        cholesky_solve(l, nv, &self.gradient, &self.active, &mut self.step)
    }

    /// Each marker task's squared distance (m^2) from its observation at `q` (0 where the
    /// marker is missing), into `out`; and the model markers' positions in ground.
    pub fn marker_errors(
        &mut self,
        model: &Model,
        observed: &[Option<Vector3<f64>>],
        q: &[f64],
        squared: &mut [f64],
        positions: &mut [Vector3<f64>],
    ) {
        self.poses.update(model, q);
        for (i, t) in self.problem.markers.iter().enumerate() {
            let m = &model.markers[t.marker];
            let x = self.poses.point_in_ground(m.body, &m.location_in_body);
            positions[i] = x;
            squared[i] = match observed[i] {
                Some(o) if o.iter().all(|v| v.is_finite()) => (x - o).norm_squared(),
                _ => 0.0,
            };
        }
    }

    /// F(q) for observations `observed` (no solve): the objective at any coordinates, e.g.
    /// another program's solution.
    pub fn objective(
        &mut self,
        model: &Model,
        observed: &[Option<Vector3<f64>>],
        q: &[f64],
    ) -> f64 {
        for (slot, o) in self.observed.iter_mut().zip(observed) {
            *slot = o
                .filter(|v| v.iter().all(|x| x.is_finite()))
                .unwrap_or(Vector3::repeat(f64::NAN));
        }
        self.evaluate(model, q, false)
    }

    /// The Gauss-Newton Hessian J^T J at `q` over the variables (row-major), for a
    /// conditioning check.
    pub fn gauss_newton_hessian(
        &mut self,
        model: &Model,
        observed: &[Option<Vector3<f64>>],
        q: &[f64],
    ) -> Vec<f64> {
        self.objective(model, observed, q);
        self.evaluate(model, q, true);
        self.hessian_next.clone()
    }
}

/// The variable v that moves coordinate `c` and d q_c / d q_v: 1 for a free coordinate, its
/// coupler's slope for a dependent one; `None` if it is locked.
fn variable_slope(
    model: &Model,
    variable_of: &[Option<usize>],
    q: &[f64],
    c: usize,
) -> Option<(usize, f64)> {
    match variable_of[c] {
        Some(v) => Some((v, 1.0)),
        None => {
            let k = model.coupler_of(c)?;
            let v = variable_of[k.independent]?;
            Some((v, k.function.eval2(q[k.independent])[1]))
        }
    }
}

/// The coordinates that move with a variable, and per such coordinate c the coordinates d
/// whose columns pair with c's in J^T J: those of the joints from c's joint up to the root
/// (of c's own joint, those up to c in the joint's order), every marker moved by c being
/// moved by d. Returns (moving, pairs, the start of each coordinate's pairs and the end).
fn chain_pairs(
    model: &Model,
    poses: &Poses,
    variable_of: &[Option<usize>],
) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let moves = |c: usize| match variable_of[c] {
        Some(_) => true,
        None => model
            .coupler_of(c)
            .is_some_and(|k| variable_of[k.independent].is_some()),
    };
    let moving: Vec<usize> = (0..model.coordinates.len()).filter(|&c| moves(c)).collect();
    let mut pairs = Vec::new();
    let mut start = vec![0];
    for &c in &moving {
        let k = poses.joint_of(c);
        for &joint in &poses.chain[model.joints[k].child] {
            for &d in &model.joints[joint].coordinates {
                if joint == k && d == c {
                    pairs.push(d);
                    break;
                }
                if moves(d) {
                    pairs.push(d);
                }
            }
        }
        start.push(pairs.len());
    }
    (moving, pairs, start)
}

/// Per body: the observed markers' weights w_i, their positions x_i (relative to the
/// reference point) and residuals r_i, as the sums J^T J and J^T r need.
#[derive(Debug, Clone, Copy)]
struct MarkerMoments {
    /// sum w_i
    weight: f64,
    /// sum w_i x_i
    first: Vector3<f64>,
    /// sum w_i x_i x_i^T
    second: Matrix3<f64>,
    /// sum w_i r_i
    force: Vector3<f64>,
    /// sum w_i x_i x r_i
    moment: Vector3<f64>,
}

impl MarkerMoments {
    fn zero() -> Self {
        MarkerMoments {
            weight: 0.0,
            first: Vector3::zeros(),
            second: Matrix3::zeros(),
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
        }
    }

    fn add_marker(&mut self, w: f64, x: &Vector3<f64>, r: &Vector3<f64>) {
        self.weight += w;
        self.first += x * w;
        self.second += x * (x.transpose() * w);
        self.force += r * w;
        self.moment += x.cross(r) * w;
    }

    fn add(&mut self, o: &Self) {
        self.weight += o.weight;
        self.first += o.first;
        self.second += o.second;
        self.force += o.force;
        self.moment += o.moment;
    }
}

/// Solves L L^T x = -g for the n x n symmetric positive definite `a` (row-major, factored in
/// place, row by row from the dot products of the rows before); entries of `held` get x = 0.
/// False if a pivot is not positive.
fn cholesky_solve(a: &mut [f64], n: usize, g: &[f64], held: &[bool], x: &mut [f64]) -> bool {
    use crate::dense::dot;
    for j in 0..n {
        let (done, rest) = a.split_at_mut((j + 1) * n);
        let row_j = &mut done[j * n..];
        let d = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let row_j = &row_j[..j];
        for row_i in rest.chunks_exact_mut(n) {
            row_i[j] = (row_i[j] - dot(&row_i[..j], row_j)) / d;
        }
    }
    for i in 0..n {
        let row = &a[i * n..(i + 1) * n];
        let s = if held[i] { 0.0 } else { -g[i] };
        x[i] = (s - dot(&row[..i], &x[..i])) / row[i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= a[k * n + i] * x[k];
        }
        x[i] = s / a[i * n + i];
    }
    for i in 0..n {
        if held[i] {
            x[i] = 0.0;
        }
    }
    true
}
