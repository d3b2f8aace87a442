//! Reduction (dissertation 2.3.6, Fig 2.9): Householder QR of C_R without forming Q, so that
//! the last n_DOF rows of Q^T [C_R C_act] [lambda; f] = Q^T d involve the actuators alone:
//! C_red f = d_red. After recruitment the reactions follow by back substitution,
//! R lambda = d_lead - C_lead f (Eqn 2.27).
//!
//! C_R is the transpose of the constraint Jacobian without the rows of the drivers that the
//! muscles balance (Eqn 2.13); a coordinate coupler's column replaces its dependent driver's
//! (crate::coupler).

use crate::model::Model;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector};

/// Householder QR of `a` (m x k, m >= k) in place: R on and above the diagonal, the
/// Householder vectors (unit first entry implied) below it, their scalars in `tau`.
pub fn householder_qr(a: &mut DMatrix<f64>, tau: &mut [f64]) -> Result<(), usize> {
    let (m, k) = a.shape();
    let scale = a
        .iter()
        .fold(0.0f64, |s, x| s.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    for j in 0..k {
        let mut norm2 = 0.0;
        for i in j..m {
            norm2 += a[(i, j)] * a[(i, j)];
        }
        let norm = norm2.sqrt();
        if norm <= 1e-13 * scale * (m as f64) {
            return Err(j);
        }
        let x0 = a[(j, j)];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        // v = x - alpha e1, scaled so v[0] = 1; tau = -v0 / alpha
        tau[j] = -v0 / alpha;
        for i in j + 1..m {
            a[(i, j)] /= v0;
        }
        a[(j, j)] = alpha;
        for c in j + 1..k {
            let mut w = a[(j, c)];
            for i in j + 1..m {
                w += a[(i, j)] * a[(i, c)];
            }
            w *= tau[j];
            a[(j, c)] -= w;
            for i in j + 1..m {
                let vij = a[(i, j)];
                a[(i, c)] -= vij * w;
            }
        }
    }
    Ok(())
}

/// B <- Q^T B for the factors of [`householder_qr`], for every column of B.
pub fn apply_qt(qr: &DMatrix<f64>, tau: &[f64], b: &mut DMatrix<f64>) {
    let (m, k) = qr.shape();
    for c in 0..b.ncols() {
        for j in 0..k {
            let mut w = b[(j, c)];
            for i in j + 1..m {
                w += qr[(i, j)] * b[(i, c)];
            }
            w *= tau[j];
            b[(j, c)] -= w;
            for i in j + 1..m {
                b[(i, c)] -= qr[(i, j)] * w;
            }
        }
    }
}

/// b <- Q^T b.
pub fn apply_qt_vector(qr: &DMatrix<f64>, tau: &[f64], b: &mut DVector<f64>) {
    let (m, k) = qr.shape();
    for j in 0..k {
        let mut w = b[j];
        for i in j + 1..m {
            w += qr[(i, j)] * b[i];
        }
        w *= tau[j];
        b[j] -= w;
        for i in j + 1..m {
            b[i] -= qr[(i, j)] * w;
        }
    }
}

/// Why the reduction failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the reaction matrix C_R loses rank at its column {column} (joint '{joint}'): the joints cannot carry the loads they are meant to; check the joint's axes and the coordinates balanced by muscles")]
pub struct ReduceError {
    pub column: usize,
    pub joint: String,
}

/// Builds C_R from the kept rows of the Jacobian, factors it, and writes Q^T C_act and Q^T d
/// into `ws.qt_actuators` and `ws.qt_d`. Needs `ws.jacobian`, `ws.actuator_columns`, `ws.d`.
pub fn reduce(model: &Model, ws: &mut Workspace) -> Result<(), ReduceError> {
    for (c, &row) in ws.kept_rows.iter().enumerate() {
        for k in 0..ws.jacobian.ncols() {
            ws.reaction_qr[(k, c)] = ws.jacobian[(row, k)];
        }
    }
    crate::coupler::couple_reaction_columns(model, ws);
    householder_qr(&mut ws.reaction_qr, &mut ws.reaction_tau).map_err(|c| ReduceError {
        column: c,
        joint: model.joints[ws.kept_rows[c] / 6].name.clone(),
    })?;
    ws.qt_actuators.copy_from(&ws.actuator_columns);
    apply_qt(&ws.reaction_qr, &ws.reaction_tau, &mut ws.qt_actuators);
    ws.qt_d.copy_from(&ws.d);
    apply_qt_vector(&ws.reaction_qr, &ws.reaction_tau, &mut ws.qt_d);
    Ok(())
}

/// Number of leading (reaction) rows; C_red and d_red are the rows after them.
pub fn n_lead(ws: &Workspace) -> usize {
    ws.kept_rows.len()
}

/// Reactions from actuator forces (Eqn 2.27): R lambda_kept = d_lead - C_lead f, scattered
/// into `ws.lambda` (zero at the dropped rows).
pub fn reactions(ws: &mut Workspace, forces: &[f64]) {
    let k = ws.kept_rows.len();
    let mut rhs = std::mem::take(&mut ws.reaction_rhs);
    for i in 0..k {
        let mut s = ws.qt_d[i];
        for (a, f) in forces.iter().enumerate() {
            s -= ws.qt_actuators[(i, a)] * f;
        }
        rhs[i] = s;
    }
    for i in (0..k).rev() {
        let mut s = rhs[i];
        for j in i + 1..k {
            s -= ws.reaction_qr[(i, j)] * rhs[j];
        }
        rhs[i] = s / ws.reaction_qr[(i, i)];
    }
    ws.lambda.fill(0.0);
    for (i, &row) in ws.kept_rows.iter().enumerate() {
        ws.lambda[row] = rhs[i];
    }
    ws.reaction_rhs = rhs;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qr_reduces_and_back_substitutes() {
        let m = 7;
        let k = 4;
        let a = DMatrix::from_fn(m, k, |i, j| {
            ((i * 5 + j * 3) % 7) as f64 - 3.0 + if i == j { 4.0 } else { 0.0 }
        });
        let mut qr = a.clone();
        let mut tau = vec![0.0; k];
        householder_qr(&mut qr, &mut tau).unwrap();
        // Q^T A = [R; 0]
        let mut b = a.clone();
        apply_qt(&qr, &tau, &mut b);
        for j in 0..k {
            for i in 0..m {
                let expect = if i <= j { qr[(i, j)] } else { 0.0 };
                assert!((b[(i, j)] - expect).abs() < 1e-12, "{i} {j}");
            }
        }
        // orthogonality: |Q^T x| = |x|
        let mut x = DVector::from_fn(m, |i, _| (i as f64 * 0.7).cos());
        let n0 = x.norm();
        apply_qt_vector(&qr, &tau, &mut x);
        assert!((x.norm() - n0).abs() < 1e-12);
    }
}
