//! Rank-revealing orthogonal reductions of the small recruitment systems (n_DOF rows).
//!
//! Householder QR with column pivoting (largest remaining column norm first) takes the place
//! of the SVD of dissertation 2.3.9: it finds the same rank and an orthonormal basis of the
//! same column space. nalgebra's SVD with singular vectors is not used: it can return a
//! decomposition that does not reproduce the matrix (dimforge/nalgebra#1172), which made the
//! iterative min/max drop equations it had to keep.

use nalgebra::{DMatrix, DVector};

/// Q^T (m x m, orthogonal) with Q^T A = [R; 0] up to column order, R of `rank` rows: the
/// pivots stop when the largest remaining column norm is at most `rel_tol` times the first.
pub(crate) fn row_compression(a: &DMatrix<f64>, rel_tol: f64) -> (DMatrix<f64>, usize) {
    let (m, n) = a.shape();
    let mut w = a.clone();
    let mut qt = DMatrix::identity(m, m);
    let mut v = vec![0.0; m];
    // the columns that are not zero (a reflection keeps a zero column zero), in pivot order
    let mut cols: Vec<usize> = Vec::with_capacity(n);
    if m > 0 {
        for (c, col) in a.as_slice().chunks_exact(m).enumerate() {
            if col.iter().any(|x| *x != 0.0) {
                cols.push(c);
            }
        }
    }
    let mut first = 0.0;
    let mut rank = 0;
    for j in 0..m.min(cols.len()) {
        let ws = w.as_mut_slice();
        let (mut best, mut best_norm) = (j, -1.0);
        for (q, &c) in cols.iter().enumerate().skip(j) {
            let norm = ws[c * m + j..(c + 1) * m]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt();
            if norm > best_norm {
                (best, best_norm) = (q, norm);
            }
        }
        if j == 0 {
            first = best_norm;
        }
        // (also stops on a NaN norm)
        if best_norm.partial_cmp(&(rel_tol * first)) != Some(std::cmp::Ordering::Greater)
            || best_norm == 0.0
        {
            break;
        }
        cols.swap(j, best);
        let pivot = cols[j];
        // Householder reflection H = I - 2 v v^T / v^T v mapping w[j.., pivot] to -+norm e1
        let v = &mut v[..m - j];
        v.copy_from_slice(&ws[pivot * m + j..(pivot + 1) * m]);
        let alpha = if v[0] >= 0.0 { -best_norm } else { best_norm };
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv > 0.0 {
            let reflect = |col: &mut [f64]| {
                let dot: f64 = v.iter().zip(&col[j..]).map(|(a, b)| a * b).sum();
                let f = 2.0 * dot / vv;
                if f != 0.0 {
                    for (x, vi) in col[j..].iter_mut().zip(v.iter()) {
                        *x -= f * vi;
                    }
                }
            };
            // (the pivot columns before j are not read again)
            for &c in &cols[j..] {
                reflect(&mut ws[c * m..(c + 1) * m]);
            }
            for col in qt.as_mut_slice().chunks_exact_mut(m) {
                reflect(col);
            }
        }
        rank = j + 1;
    }
    (qt, rank)
}

/// The least-norm solution of A x = r (least squares in the directions A cannot reach).
pub(crate) fn least_norm(a: &DMatrix<f64>, r: &DVector<f64>, rel_tol: f64) -> Option<DVector<f64>> {
    let (qt, k) = row_compression(a, rel_tol);
    if k == 0 {
        return None;
    }
    let basis = qt.rows(0, k);
    let r1 = basis * a;
    let rhs = basis * r;
    // R1 = R2^T Q2^T from the QR of R1^T; x = Q2 R2^-T rhs
    let qr = r1.transpose().qr();
    let w = qr.r().tr_solve_upper_triangular(&rhs)?;
    Some(qr.q() * w)
}

/// A least-squares solution of (B B^T) x = r.
pub(crate) fn gram_solve(b: &DMatrix<f64>, r: &DVector<f64>, rel_tol: f64) -> Option<DVector<f64>> {
    let (qt, k) = row_compression(b, rel_tol);
    if k == 0 {
        return None;
    }
    let basis = qt.rows(0, k);
    let r1 = basis * b;
    let rhs = basis * r;
    // R1 R1^T = R2^T R2 from the QR of R1^T
    let r2 = r1.transpose().qr().r();
    let v = r2.tr_solve_upper_triangular(&rhs)?;
    let u = r2.solve_upper_triangular(&v)?;
    Some(basis.transpose() * u)
}

/// Scratch of [`least_norm_transposed`].
#[derive(Debug, Clone, Default)]
pub(crate) struct LeastNormScratch {
    tau: Vec<f64>,
    pivots: Vec<usize>,
    rhs: Vec<f64>,
}

/// The least-norm solution x (length k) of A x = r for A (m x k) given as its transpose
/// `at` (k x m, column-major, overwritten by its pivoted QR), without allocating once the
/// buffers have grown: Householder QR with column pivoting of A^T Pi = Q R stops at the
/// rank (largest remaining column norm at most `rel_tol` times the first), then
/// R11^T u = (Pi^T r)[..rank] and x = Q [u; 0]; the equations beyond the rank are dropped
/// (least squares in the directions A cannot reach). False if A is zero.
pub(crate) fn least_norm_transposed(
    at: &mut [f64],
    k: usize,
    m: usize,
    r: &[f64],
    rel_tol: f64,
    scratch: &mut LeastNormScratch,
    x: &mut [f64],
) -> bool {
    let LeastNormScratch { tau, pivots, rhs } = scratch;
    tau.resize(m.min(k), 0.0);
    pivots.resize(m.min(k), 0);
    rhs.clear();
    rhs.extend_from_slice(&r[..m]);
    let col_norm = |at: &[f64], c: usize, from: usize| -> f64 {
        at[c * k + from..(c + 1) * k]
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
    };
    let mut first = 0.0;
    let mut rank = 0;
    for j in 0..m.min(k) {
        let (mut best, mut best_norm) = (j, -1.0);
        for c in j..m {
            let norm = col_norm(at, c, j);
            if norm > best_norm {
                (best, best_norm) = (c, norm);
            }
        }
        if j == 0 {
            first = best_norm;
        }
        // (also stops on a NaN norm)
        if best_norm.partial_cmp(&(rel_tol * first)) != Some(std::cmp::Ordering::Greater)
            || best_norm == 0.0
        {
            break;
        }
        pivots[j] = best;
        if best != j {
            for i in 0..k {
                at.swap(j * k + i, best * k + i);
            }
        }
        // v = x - alpha e1 scaled to v[0] = 1 (stored below the diagonal), tau = -v0 / alpha
        let x0 = at[j * k + j];
        let alpha = if x0 >= 0.0 { -best_norm } else { best_norm };
        let v0 = x0 - alpha;
        tau[j] = -v0 / alpha;
        for i in j + 1..k {
            at[j * k + i] /= v0;
        }
        at[j * k + j] = alpha;
        for c in j + 1..m {
            let mut w = at[c * k + j];
            for i in j + 1..k {
                w += at[j * k + i] * at[c * k + i];
            }
            w *= tau[j];
            at[c * k + j] -= w;
            for i in j + 1..k {
                at[c * k + i] -= at[j * k + i] * w;
            }
        }
        rank = j + 1;
    }
    if rank == 0 {
        return false;
    }
    for j in 0..rank {
        rhs.swap(j, pivots[j]);
    }
    // R11^T u = rhs[..rank] (R[i][j] = at[j * k + i]); u into x[..rank]
    x[..k].fill(0.0);
    for j in 0..rank {
        let mut t = rhs[j];
        for i in 0..j {
            t -= at[j * k + i] * x[i];
        }
        x[j] = t / at[j * k + j];
    }
    // x = H_0 ... H_{rank-1} [u; 0]
    for j in (0..rank).rev() {
        let mut w = x[j];
        for i in j + 1..k {
            w += at[j * k + i] * x[i];
        }
        w *= tau[j];
        x[j] -= w;
        for i in j + 1..k {
            x[i] -= at[j * k + i] * w;
        }
    }
    x[..k].iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shaped like the min/max step on which nalgebra's SVD returned a decomposition off by
    /// 4e-2: 2 x 20, rank one, one column of size 0.9 and rounding-size entries in the
    /// columns of the muscles fixed before.
    #[test]
    fn compresses_a_rank_one_matrix_with_rounding_entries() {
        let mut a = DMatrix::zeros(2, 20);
        let col = [-0.0512805386354165 * 1e-14, 0.0206 * 1e-14, -0.04 * 1e-14];
        for (c, v) in col.iter().enumerate() {
            a[(0, c)] = *v;
            a[(1, c)] = -0.7 * v;
        }
        a[(0, 8)] = 0.6;
        a[(1, 8)] = -0.675;
        let (qt, k) = row_compression(&a, 1e-10);
        assert_eq!(k, 1);
        let qa = &qt * &a;
        assert!((&qt * qt.transpose() - DMatrix::<f64>::identity(2, 2)).amax() < 1e-15);
        assert!(qa.row(1).amax() < 1e-15, "{qa}");
        assert!((qa[(0, 8)].abs() - (0.6f64.hypot(0.675))).abs() < 1e-15);
    }

    #[test]
    fn solves_least_norm_and_gram_systems() {
        let a = DMatrix::from_fn(3, 7, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * (i + j) as f64
        });
        let x0 = DVector::from_fn(7, |i, _| (i as f64 * 0.9).sin());
        let r = &a * &x0;
        let x = least_norm(&a, &r, 1e-12).unwrap();
        assert!((&a * &x - &r).amax() < 1e-13);
        // least norm: x is in the row space, so no longer than x0
        assert!(x.norm() <= x0.norm() + 1e-12);
        let g = &a * a.transpose();
        let y = gram_solve(&a, &r, 1e-12).unwrap();
        assert!((&g * &y - &r).amax() < 1e-12);
        // rank-deficient rows: a repeated row
        let mut b = a.clone();
        let row = b.row(0).into_owned();
        b.set_row(2, &row);
        let rb = &b * &x0;
        let xb = least_norm(&b, &rb, 1e-12).unwrap();
        assert!((&b * &xb - &rb).amax() < 1e-13);
    }

    /// The in-place least-norm solution agrees with the allocating one, on a full-rank and a
    /// rank-deficient matrix.
    #[test]
    fn least_norm_in_place_matches() {
        let a = DMatrix::from_fn(3, 7, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * (i + j) as f64
        });
        let mut b = a.clone();
        let row = b.row(0).into_owned();
        b.set_row(2, &row);
        let x0 = DVector::from_fn(7, |i, _| (i as f64 * 0.9).sin());
        let mut scratch = LeastNormScratch::default();
        for mat in [a, b] {
            let r = &mat * &x0;
            let want = least_norm(&mat, &r, 1e-12).unwrap();
            let mut at = mat.transpose().as_slice().to_vec();
            let mut x = vec![0.0; 7];
            assert!(least_norm_transposed(
                &mut at,
                7,
                3,
                r.as_slice(),
                1e-12,
                &mut scratch,
                &mut x
            ));
            for i in 0..7 {
                assert!(
                    (x[i] - want[i]).abs() < 1e-13,
                    "{i}: {} vs {}",
                    x[i],
                    want[i]
                );
            }
        }
    }
}
