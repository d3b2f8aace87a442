//! The min/max criterion (dissertation 2.3.9, Fig 2.10; Damsgaard et al. 2001): an LP in
//! (z, beta), then iteratively the maximal and the zero muscles whose multipliers are
//! positive are fixed and removed, their action is subtracted from the right-hand side, the
//! equalities are reduced to their rank (an orthogonal reduction, [`super::rank`]), and the LP
//! is solved again for the rest, until the solution is unique, no muscle is left, the remaining activity is negligible or
//! the rank vanishes.

use super::conic::minmax_lp;
use super::simplex::{self, Basis, SimplexWorkspace, StepBasis};
use super::{Problem, RecruitError, Solution};

/// Relative tolerance for "at the bound" and "positive multiplier".
const TOL: f64 = 1e-7;

/// The result of one LP step: the solution, beta, the multipliers of the rows x_i <= beta,
/// and whether the solver knows the primal solution and the multipliers to be unique (an
/// interior-point solution is the centre of the optimal faces, a simplex vertex need not
/// be: where either is not unique, the vertex is replaced by the interior-point solution so
/// that the iteration takes the same path).
pub(super) struct Step {
    pub sol: Solution,
    pub beta: f64,
    pub at_max: Vec<f64>,
    pub unique_primal: bool,
    pub unique_dual: bool,
}

fn conic_step(work: &Problem, active: &[bool], eps: f64) -> Result<Step, RecruitError> {
    let (sol, beta, at_max) = minmax_lp(work, active, eps)?;
    Ok(Step {
        sol,
        beta,
        at_max,
        unique_primal: true,
        unique_dual: true,
    })
}

/// The iteration with the interior-point LP ([`minmax_lp`]) at every step.
pub fn solve(problem: &Problem, eps: f64) -> Result<Solution, RecruitError> {
    iterate(problem, eps, |work, active, _| {
        conic_step(work, active, eps)
    })
}

/// The iteration with the dual simplex at every step ([`simplex::minmax_step`]), each step
/// started from the basis of the same step of `warm` (the previous frame). A step falls
/// back to the interior-point LP where the simplex cannot verify its optimum, or where the
/// vertex's multipliers may differ from the interior-point ones (a degenerate vertex) and,
/// at the last step, where the vertex itself may (alternative optima). The bases of every
/// step are returned in the solution.
pub fn solve_simplex(
    problem: &Problem,
    eps: f64,
    warm: Option<&Basis>,
) -> Result<Solution, RecruitError> {
    solve_simplex_in(problem, eps, warm, &mut SimplexWorkspace::default())
}

/// [`solve_simplex`] with the LP storage of `ws`.
pub fn solve_simplex_in(
    problem: &Problem,
    eps: f64,
    warm: Option<&Basis>,
    ws: &mut SimplexWorkspace,
) -> Result<Solution, RecruitError> {
    let mut bases: Vec<StepBasis> = Vec::new();
    let mut sol = iterate(problem, eps, |work, active, k| {
        let mut basis = StepBasis::default();
        let from = warm.and_then(|w| w.step(k));
        let step = simplex::minmax_step(work, active, eps, from, &mut basis, ws);
        bases.push(basis);
        match step {
            Some(Ok(s)) if s.unique_dual => Ok(s),
            Some(Err(e)) => Err(e),
            _ => conic_step(work, active, eps),
        }
    })?;
    sol.basis = Basis::from_steps(bases);
    Ok(sol)
}

/// The iteration of Fig 2.10 with `lp(work, active, step index)` solving each step.
fn iterate(
    problem: &Problem,
    eps: f64,
    mut lp: impl FnMut(&Problem, &[bool], usize) -> Result<Step, RecruitError>,
) -> Result<Solution, RecruitError> {
    let na = problem.n_actuators();
    let nm = problem.n_muscles;
    let mut work = problem.clone();
    let mut active = vec![true; na];
    let mut z = vec![0.0; na];
    let mut result: Option<Solution> = None;
    let mut iterations = 0;
    for step in 0..na + 1 {
        let Step {
            mut sol,
            beta,
            at_max,
            unique_primal,
            ..
        } = lp(&work, &active, step)?;
        iterations += sol.iterations;
        let almost = sol.almost || result.as_ref().is_some_and(|r| r.almost);
        if result.is_none() {
            result = Some(sol.clone());
        }
        let x = |i: usize| work.alpha[i] * sol.z[i] - work.beta[i];
        let scale = beta.abs().max(1e-3);
        let mult_scale = at_max.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        let mut determined = Vec::new();
        for i in 0..na {
            if !active[i] {
                continue;
            }
            let at_beta = (x(i).abs() - beta).abs() <= TOL * scale && at_max[i] > TOL * mult_scale;
            let at_lower = (sol.z[i] - work.lower[i]).abs() <= TOL * scale.max(1.0)
                && sol.lower_multiplier[i] > TOL * mult_scale;
            if at_beta || at_lower {
                determined.push(i);
            }
        }
        let remaining = (0..na).filter(|&i| active[i]).count();
        if determined.len() == remaining || determined.is_empty() || beta.abs() < 1e-9 {
            if determined.len() < remaining && !unique_primal {
                // the undetermined actuators keep this step's values: those of the centre
                // of the optimal face
                sol.z = minmax_lp(&work, &active, eps)?.0.z;
            }
            for i in 0..na {
                if active[i] {
                    z[i] = sol.z[i];
                }
            }
            let mut out = result.take().unwrap();
            out.z = z;
            out.iterations = iterations;
            out.almost = almost;
            out.objective = (0..nm)
                .map(|i| (problem.alpha[i] * out.z[i] - problem.beta[i]).abs())
                .fold(0.0, f64::max);
            return Ok(out);
        }
        for &i in &determined {
            z[i] = sol.z[i];
            active[i] = false;
            for r in 0..work.a.nrows() {
                work.b[r] -= work.a[(r, i)] * sol.z[i];
                work.a[(r, i)] = 0.0;
            }
            work.lower[i] = sol.z[i];
            work.upper[i] = sol.z[i];
        }
        // Rank reduction (Fig 2.10): an orthogonal Q^T with Q^T A = [R; 0], R of full row
        // rank; the rows of R and of Q^T b are the next step's equations. The dissertation
        // uses the SVD; Householder QR with column pivoting finds the same rank and rows
        // spanning the same space (see `rank`).
        let (qt, rank) = super::rank::row_compression(&work.a, 1e-10);
        if rank == 0 {
            // no equation left: the remaining actuators take no part in the equilibrium and
            // go where their criterion argument vanishes (zero force without a shift;
            // z = 0 would be half the force with the symmetric scaling)
            for i in 0..na {
                if active[i] {
                    let rest = if work.alpha[i] != 0.0 {
                        work.beta[i] / work.alpha[i]
                    } else {
                        work.u[i]
                    };
                    z[i] = rest.clamp(work.lower[i], work.upper[i]);
                }
            }
            let mut out = result.take().unwrap();
            out.z = z;
            out.iterations = iterations;
            out.objective = (0..nm)
                .map(|i| (problem.alpha[i] * out.z[i] - problem.beta[i]).abs())
                .fold(0.0, f64::max);
            return Ok(out);
        }
        let basis = qt.rows(0, rank);
        let a = basis * &work.a;
        let b = basis * &work.b;
        work.a = a;
        work.b = b;
    }
    Err(RecruitError::Solver(
        "min/max iteration did not terminate".into(),
    ))
}
