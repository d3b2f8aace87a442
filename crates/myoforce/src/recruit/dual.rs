//! A dedicated path for the polynomial criterion with p > 1 (strictly convex and separable):
//! Newton's method on the dual.
//!
//! For multipliers y of A z = b, with c = A^T y, every z_i minimizes
//! |alpha_i z_i - beta_i|^p + c_i z_i over [lower_i, upper_i] in closed form: the stationary
//! argument x_i = -sign(c_i) (|c_i| / (p alpha_i))^(1/(p-1)), z_i = (x_i + beta_i) / alpha_i,
//! clipped to the bounds. The dual function phi(y) = min_z L(z, y) is concave and
//! differentiable with gradient A z(y) - b, and its Hessian is -A_F W A_F^T over the
//! variables F strictly inside their bounds, W_i = 1 / (alpha_i^2 g''(x_i)). Newton steps on
//! the n_dof x n_dof system (Cholesky) with a backtracking line search on phi, from the
//! previous frame's y. A result is returned only as a verified KKT point (to 1e-8, like
//! [`super::conic::warm`]), which for this convex criterion is the global optimum.

use super::{Problem, Solution};

/// Newton iterations before giving up
const MAX_ITERATIONS: usize = 50;
/// |A z - b| (max norm) relative to max(1, |b|) at which the iteration stops
const TOLERANCE: f64 = 1e-12;
/// relative residual below which a stalled iteration goes to the KKT check
const STALL: f64 = 1e-9;
/// smallest criterion argument |x| whose curvature enters the Newton matrix (the curvature
/// vanishes at x = 0 for p > 2 and is infinite for p < 2)
const MIN_ARGUMENT: f64 = 1e-4;
/// range of the weight of the clipped variables in the Newton matrix
const DELTA_MIN: f64 = 1e-8;
const DELTA_MAX: f64 = 1.0;
/// halvings of the step before the weight of the clipped variables is raised
const LINE_SEARCH_STEPS: usize = 12;

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |s, x| s.max(x.abs()))
}

/// Buffers and constants of one call.
struct Dual<'a> {
    problem: &'a Problem,
    p: f64,
    /// 1 / (p - 1)
    inv_pm1: f64,
    c: Vec<f64>,
    z: Vec<f64>,
    /// the unclipped stationary argument x_i
    xu: Vec<f64>,
    /// A z - b
    r: Vec<f64>,
    /// sum of the magnitudes of the terms of the last phi (its rounding scale)
    magnitude: f64,
}

impl Dual<'_> {
    /// z(y), the residual A z - b in `r` and the dual function phi(y).
    fn evaluate(&mut self, y: &[f64]) -> f64 {
        let pr = self.problem;
        let m = pr.n_dof();
        let a = pr.a.as_slice();
        let mut phi = 0.0;
        let mut magnitude = 0.0;
        for (row, r) in self.r.iter_mut().enumerate() {
            *r = -pr.b[row];
            phi -= pr.b[row] * y[row];
            magnitude += (pr.b[row] * y[row]).abs();
        }
        for i in 0..pr.n_actuators() {
            let col = &a[i * m..(i + 1) * m];
            let ci: f64 = col.iter().zip(y).map(|(aij, yj)| aij * yj).sum();
            let (al, be) = (pr.alpha[i], pr.beta[i]);
            let x = if self.p == 2.0 {
                -ci / (2.0 * al)
            } else {
                -ci.signum() * (ci.abs() / (self.p * al)).powf(self.inv_pm1)
            };
            let zi = ((x + be) / al).clamp(pr.lower[i], pr.upper[i]);
            let xi = al * zi - be;
            let g = if self.p == 2.0 {
                xi * xi
            } else {
                xi.abs().powf(self.p)
            };
            phi += g + ci * zi;
            magnitude += g + (ci * zi).abs();
            self.c[i] = ci;
            self.z[i] = zi;
            self.xu[i] = x;
            for (r, aij) in self.r.iter_mut().zip(col) {
                *r += aij * zi;
            }
        }
        self.magnitude = magnitude;
        phi
    }

    fn free(&self, i: usize) -> bool {
        let pr = self.problem;
        self.z[i] > pr.lower[i] && self.z[i] < pr.upper[i]
    }
}

/// In-place Cholesky factorization of the symmetric positive definite `m` x `m` matrix `h`
/// (column-major, lower triangle used) and solution of h d = rhs into `d`. False if `h` is
/// not numerically positive definite.
fn cholesky_solve(h: &mut [f64], m: usize, rhs: &[f64], d: &mut [f64]) -> bool {
    for j in 0..m {
        let mut s = h[j * m + j];
        for k in 0..j {
            s -= h[k * m + j] * h[k * m + j];
        }
        if s.is_nan() || s <= 0.0 {
            return false;
        }
        let l = s.sqrt();
        h[j * m + j] = l;
        for i in j + 1..m {
            let mut t = h[j * m + i];
            for k in 0..j {
                t -= h[k * m + i] * h[k * m + j];
            }
            h[j * m + i] = t / l;
        }
    }
    // L w = rhs, then L^T d = w (L[i][k] = h[k * m + i])
    for i in 0..m {
        let mut t = rhs[i];
        for k in 0..i {
            t -= h[k * m + i] * d[k];
        }
        d[i] = t / h[i * m + i];
    }
    for i in (0..m).rev() {
        let mut t = d[i];
        for k in i + 1..m {
            t -= h[i * m + k] * d[k];
        }
        d[i] = t / h[i * m + i];
    }
    true
}

/// Solves the polynomial criterion `sum |x_i|^p`, p > 1, by Newton's method on the dual from
/// `y0` (zeros if `None` or of the wrong length). Returns a solution only if it is a KKT point
/// to 1e-8 (relative stationarity plus residual of A z = b); otherwise `None`.
pub fn solve(problem: &Problem, p: f64, y0: Option<&[f64]>) -> Option<Solution> {
    let (m, na) = (problem.n_dof(), problem.n_actuators());
    if !(p > 1.0 && p.is_finite()) || m == 0 {
        return None;
    }
    if problem.alpha.iter().any(|a| !(*a > 0.0 && a.is_finite())) {
        return None;
    }
    let mut y: Vec<f64> = match y0 {
        Some(y0) if y0.len() == m && y0.iter().all(|v| v.is_finite()) => y0.to_vec(),
        _ => vec![0.0; m],
    };
    let mut dual = Dual {
        problem,
        p,
        inv_pm1: 1.0 / (p - 1.0),
        c: vec![0.0; na],
        z: vec![0.0; na],
        xu: vec![0.0; na],
        r: vec![0.0; m],
        magnitude: 0.0,
    };
    let scale = problem.b.amax().max(1.0);
    let tol = TOLERANCE * scale;
    // the Newton matrix over the free variables, that over the clipped ones (their weights
    // at the unclipped argument), and the factored combination (lower triangles)
    let mut h_free = vec![0.0; m * m];
    let mut h_clip = vec![0.0; m * m];
    let mut h = vec![0.0; m * m];
    let mut d = vec![0.0; m];
    let mut trial = vec![0.0; m];
    let mut r = vec![0.0; m];
    // weight of the clipped variables in the Newton matrix (Levenberg-Marquardt-like: small
    // once the active set is right, larger while the free set does not span the equations)
    let mut delta = DELTA_MIN;
    let mut phi = dual.evaluate(&y);
    let a = problem.a.as_slice();
    // the iterate of the smallest residual: near the optimum of large p the curvature of phi
    // is extreme where an argument crosses 0, and the iteration may stall at rounding
    let mut best_y = y.clone();
    let mut best_rn = f64::INFINITY;
    let mut since_best = 0;
    'newton: for _ in 0..MAX_ITERATIONS {
        let rn = amax(&dual.r);
        if !rn.is_finite() || !phi.is_finite() {
            return None;
        }
        if rn < best_rn {
            best_rn = rn;
            best_y.copy_from_slice(&y);
            since_best = 0;
        } else {
            since_best += 1;
        }
        if rn <= tol || (best_rn <= STALL * scale && since_best >= 3) {
            break;
        }
        h_free.fill(0.0);
        h_clip.fill(0.0);
        for i in 0..na {
            let al = problem.alpha[i];
            let free = dual.free(i);
            let x = if free {
                al * dual.z[i] - problem.beta[i]
            } else {
                dual.xu[i]
            };
            let curv = if p == 2.0 {
                2.0
            } else {
                p * (p - 1.0) * x.abs().max(MIN_ARGUMENT).powf(p - 2.0)
            };
            let w = 1.0 / (al * al * curv);
            if !(w.is_finite() && w > 0.0) {
                continue;
            }
            let target = if free { &mut h_free } else { &mut h_clip };
            let col = &a[i * m..(i + 1) * m];
            for j in 0..m {
                let wj = w * col[j];
                for k in j..m {
                    target[j * m + k] += wj * col[k];
                }
            }
        }
        let diag = (0..m)
            .map(|j| h_free[j * m + j] + h_clip[j * m + j])
            .fold(0.0f64, f64::max)
            .max(1e-300);
        r.copy_from_slice(&dual.r);
        loop {
            // a small multiple of the identity keeps the matrix definite if A is rank deficient
            for k in 0..m * m {
                h[k] = h_free[k] + delta * h_clip[k];
            }
            for j in 0..m {
                h[j * m + j] += 1e-13 * diag;
            }
            if !cholesky_solve(&mut h, m, &r, &mut d) {
                return None;
            }
            // ascent on phi: its gradient is r, the step d = H^-1 r
            let slope: f64 = r.iter().zip(&d).map(|(a, b)| a * b).sum();
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let mut t = 1.0;
            for _ in 0..LINE_SEARCH_STEPS {
                for j in 0..m {
                    trial[j] = y[j] + t * d[j];
                }
                let phi_t = dual.evaluate(&trial);
                let rn_t = amax(&dual.r);
                let slack = 1e-15 * dual.magnitude;
                if phi_t.is_finite() && (phi_t >= phi + 1e-4 * t * slope - slack || rn_t <= tol) {
                    y.copy_from_slice(&trial);
                    phi = phi_t;
                    if t == 1.0 {
                        delta = (delta * 0.01).max(DELTA_MIN);
                    } else if t < 0.1 {
                        delta = (delta * 10.0).min(DELTA_MAX);
                    }
                    continue 'newton;
                }
                t *= 0.5;
            }
            if delta >= DELTA_MAX {
                // restore z(y); the KKT check below decides
                dual.evaluate(&y);
                best_rn = best_rn.min(amax(&dual.r));
                break 'newton;
            }
            delta = (delta * 100.0).min(DELTA_MAX);
        }
    }
    if best_rn > STALL * scale {
        return None;
    }
    if amax(&dual.r) > best_rn {
        y.copy_from_slice(&best_y);
        dual.evaluate(&y);
    }
    // bound multipliers from stationarity: grad G + c + upper - lower = 0
    let mut grad = vec![0.0; na];
    let crit = super::Criterion::Polynomial { p };
    super::gradient(&crit, problem, &dual.z, &mut grad);
    let mut lower_multiplier = vec![0.0; na];
    let mut upper_multiplier = vec![0.0; na];
    for i in 0..na {
        let s = grad[i] + dual.c[i];
        let zi = dual.z[i];
        if zi <= problem.lower[i] && s > 0.0 {
            lower_multiplier[i] = s;
        } else if zi >= problem.upper[i] && s < 0.0 {
            upper_multiplier[i] = -s;
        }
    }
    let mut sol = Solution {
        z: std::mem::take(&mut dual.z),
        y,
        lower_multiplier,
        upper_multiplier,
        objective: 0.0,
        almost: false,
        iterations: 0,
        basis: Default::default(),
    };
    if super::conic::relative_kkt(&crit, problem, &sol) <= 1e-8 {
        sol.objective = super::objective(&crit, problem, &sol.z);
        Some(sol)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn cholesky_solves() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let rhs = [1.0, 2.0, 3.0];
        let mut h = a.as_slice().to_vec();
        let mut d = [0.0; 3];
        assert!(cholesky_solve(&mut h, 3, &rhs, &mut d));
        let back = &a * DVector::from_column_slice(&d);
        for i in 0..3 {
            assert!((back[i] - rhs[i]).abs() < 1e-14);
        }
    }
}
