//! In-place dense linear algebra reused frame after frame: LU factorization with partial
//! pivoting, and the symmetric eigenvalues behind the condition number of C_red N.
//!
//! One factorization of the constraint Jacobian [Phi_r Phi_pi'] (dissertation Eqn 2.5) serves
//! the velocity and acceleration solves (Eqn 2.4, 2.6) and, transposed, the reaction solve of
//! the square equilibrium system (Eqn 2.12, 2.39). Nothing here allocates.

use nalgebra::{DMatrix, DVector};

/// The matrix is singular to working precision at this elimination step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    /// the column (0-based) whose pivot vanished
    pub column: usize,
    /// the largest candidate pivot, relative to the matrix's largest entry
    pub relative_pivot: f64,
}

/// Factors `a` in place into P A = L U (unit lower L below the diagonal, U on and above).
/// `piv[k]` is the row swapped with row k at step k.
pub fn lu_factor(a: &mut DMatrix<f64>, piv: &mut [usize]) -> Result<(), Singular> {
    let n = a.nrows();
    debug_assert_eq!(a.ncols(), n);
    debug_assert_eq!(piv.len(), n);
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = scale * f64::EPSILON * (n as f64) * 16.0;
    for k in 0..n {
        let mut p = k;
        let mut best = a[(k, k)].abs();
        for i in k + 1..n {
            let v = a[(i, k)].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if best.is_nan() || best <= tol {
            return Err(Singular {
                column: k,
                relative_pivot: if scale > 0.0 { best / scale } else { 0.0 },
            });
        }
        if p != k {
            a.swap_rows(k, p);
        }
        let d = 1.0 / a[(k, k)];
        for i in k + 1..n {
            a[(i, k)] *= d;
        }
        for j in k + 1..n {
            let akj = a[(k, j)];
            if akj != 0.0 {
                for i in k + 1..n {
                    let lik = a[(i, k)];
                    a[(i, j)] -= lik * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solves A x = b in place with the factors of [`lu_factor`].
pub fn lu_solve(lu: &DMatrix<f64>, piv: &[usize], b: &mut DVector<f64>) {
    let n = lu.nrows();
    for k in 0..n {
        b.swap_rows(k, piv[k]);
    }
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            for i in j + 1..n {
                b[i] -= lu[(i, j)] * bj;
            }
        }
    }
    for j in (0..n).rev() {
        b[j] /= lu[(j, j)];
        let bj = b[j];
        if bj != 0.0 {
            for i in 0..j {
                b[i] -= lu[(i, j)] * bj;
            }
        }
    }
}

/// Solves A^T x = b in place with the factors of [`lu_factor`]: A^T = U^T L^T P.
pub fn lu_solve_transpose(lu: &DMatrix<f64>, piv: &[usize], b: &mut DVector<f64>) {
    let n = lu.nrows();
    // U^T y = b (forward).
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= lu[(k, i)] * b[k];
        }
        b[i] = s / lu[(i, i)];
    }
    // L^T z = y (backward, unit diagonal).
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= lu[(k, i)] * b[k];
        }
        b[i] = s;
    }
    // x = P^T z.
    for k in (0..n).rev() {
        b.swap_rows(k, piv[k]);
    }
}

/// Estimates the 1-norm condition number of A from its factors (Hager's method, a few solves).
pub fn condition_estimate(
    a_norm1: f64,
    lu: &DMatrix<f64>,
    piv: &[usize],
    x: &mut DVector<f64>,
) -> f64 {
    let n = lu.nrows();
    if n == 0 {
        return 1.0;
    }
    x.fill(1.0 / n as f64);
    let mut est = 0.0;
    for _ in 0..5 {
        lu_solve(lu, piv, x);
        let norm: f64 = x.iter().map(|v| v.abs()).sum();
        if norm <= est {
            break;
        }
        est = norm;
        for v in x.iter_mut() {
            *v = if *v >= 0.0 { 1.0 } else { -1.0 };
        }
        lu_solve_transpose(lu, piv, x);
        let (jmax, _) = x.iter().enumerate().fold((0, -1.0), |(bj, bv), (j, v)| {
            if v.abs() > bv {
                (j, v.abs())
            } else {
                (bj, bv)
            }
        });
        x.fill(0.0);
        x[jmax] = 1.0;
    }
    est * a_norm1
}

/// The 1-norm (largest column sum) of a matrix.
pub fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// a . b with four partial sums (so that it vectorizes).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut acc = [0.0f64; 4];
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// The Gram matrix A A^T (m x m, both triangles, column-major) of the column-major `a`
/// (m rows): A's rows are first copied into `rows`, so that every entry is one contiguous
/// dot product.
pub fn gram_of_rows(a: &[f64], m: usize, rows: &mut Vec<f64>, g: &mut [f64]) {
    let n = a.len() / m.max(1);
    rows.resize(m * n, 0.0);
    for (i, col) in a.chunks_exact(m).enumerate() {
        for (j, v) in col.iter().enumerate() {
            rows[j * n + i] = *v;
        }
    }
    for j in 0..m {
        let rj = &rows[j * n..(j + 1) * n];
        for k in j..m {
            let v = dot(rj, &rows[k * n..(k + 1) * n]);
            g[j * m + k] = v;
            g[k * m + j] = v;
        }
    }
}

/// sqrt(a^2 + b^2) without libm's hypot where the squares neither overflow nor underflow
/// (the QL sweeps call it once per rotation).
#[inline]
fn pythag(a: f64, b: f64) -> f64 {
    let s = a * a + b * b;
    if s.is_finite() && s > 1e-290 {
        s.sqrt()
    } else {
        a.hypot(b)
    }
}

/// Eigenvalues of the symmetric `m` x `m` matrix `g` (column-major, both triangles,
/// overwritten) into `d`, with `e` as scratch: Householder reduction to tridiagonal form,
/// then the implicit QL method with Wilkinson shifts. False if QL does not converge.
pub fn symmetric_eigenvalues(g: &mut [f64], m: usize, d: &mut [f64], e: &mut [f64]) -> bool {
    // reduction: for column k, a reflection of rows/columns k+1.. zeroes g[k+2.., k]; the
    // trailing block S stays symmetric and whole, so its rows are its columns
    for k in 0..m.saturating_sub(2) {
        let norm = dot(
            &g[k * m + k + 1..(k + 1) * m],
            &g[k * m + k + 1..(k + 1) * m],
        )
        .sqrt();
        let x0 = g[k * m + k + 1];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        d[k] = g[k * m + k];
        e[k] = alpha;
        if norm == 0.0 {
            e[k] = 0.0;
            continue;
        }
        // v = x - alpha e1 (stored in column k, rows k+1..), H = I - 2 v v^T / v^T v
        g[k * m + k + 1] = x0 - alpha;
        let (head, tail) = g.split_at_mut((k + 1) * m);
        let v = &head[k * m + k + 1..(k + 1) * m];
        let beta = 2.0 / dot(v, v);
        // p = beta S v into d's tail (scratch), one contiguous dot per row of S
        for i in k + 1..m {
            let row = &tail[(i - k - 1) * m + k + 1..(i - k) * m];
            d[i] = beta * dot(row, v);
        }
        let kk = 0.5 * beta * dot(&d[k + 1..m], v);
        // q = p - kk v;  S <- S - v q^T - q v^T
        for i in k + 1..m {
            d[i] -= kk * v[i - k - 1];
        }
        for j in k + 1..m {
            let (vj, qj) = (v[j - k - 1], d[j]);
            let col = &mut tail[(j - k - 1) * m + k + 1..(j - k) * m];
            for ((s, vi), qi) in col.iter_mut().zip(v).zip(&d[k + 1..m]) {
                *s -= vi * qj + qi * vj;
            }
        }
    }
    if m >= 2 {
        d[m - 2] = g[(m - 2) * m + m - 2];
        e[m - 2] = g[(m - 2) * m + m - 1];
    }
    d[m - 1] = g[(m - 1) * m + m - 1];
    e[m - 1] = 0.0;
    // implicit QL: e[i] couples d[i] and d[i + 1]
    for l in 0..m {
        let mut iterations = 0;
        loop {
            let mut mm = l;
            while mm + 1 < m {
                let dd = d[mm].abs() + d[mm + 1].abs();
                if e[mm].abs() <= f64::EPSILON * dd {
                    break;
                }
                mm += 1;
            }
            if mm == l {
                break;
            }
            iterations += 1;
            if iterations > 60 {
                return false;
            }
            let mut g0 = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = pythag(g0, 1.0);
            g0 = d[mm] - d[l] + e[l] / (g0 + r.copysign(g0));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut deflated = false;
            for i in (l..mm).rev() {
                let f = s * e[i];
                let b = c * e[i];
                r = pythag(f, g0);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[mm] = 0.0;
                    deflated = true;
                    break;
                }
                s = f / r;
                c = g0 / r;
                let gg = d[i + 1] - p;
                r = (d[i] - gg) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = gg + p;
                g0 = c * r - b;
            }
            if deflated {
                continue;
            }
            d[l] -= p;
            e[l] = g0;
            e[mm] = 0.0;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize) -> DMatrix<f64> {
        // Deterministic, well conditioned, needs pivoting (zero on the first diagonal).
        DMatrix::from_fn(n, n, |i, j| {
            if i == j && i == 0 {
                0.0
            } else {
                ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 20.0 } else { 0.0 }
            }
        })
    }

    #[test]
    fn solves_and_transposed_solves_match_the_matrix() {
        let n = 9;
        let a = test_matrix(n);
        let mut lu = a.clone();
        let mut piv = vec![0; n];
        lu_factor(&mut lu, &mut piv).unwrap();
        let b = DVector::from_fn(n, |i, _| (i as f64).sin());
        let mut x = b.clone();
        lu_solve(&lu, &piv, &mut x);
        assert!((&a * &x - &b).norm() < 1e-12);
        let mut y = b.clone();
        lu_solve_transpose(&lu, &piv, &mut y);
        assert!((a.transpose() * &y - &b).norm() < 1e-12);
    }

    #[test]
    fn singular_matrix_is_reported_with_its_column() {
        let mut a = test_matrix(5);
        let c0 = a.column(0).clone_owned();
        a.set_column(3, &(c0 * 2.0));
        let mut piv = vec![0; 5];
        let err = lu_factor(&mut a, &mut piv).unwrap_err();
        assert!(err.relative_pivot < 1e-12);
    }

    #[test]
    fn condition_estimate_is_within_the_true_value() {
        let n = 6;
        let a = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 2.0, 3.0, 1e-3, 5.0, 1e3]));
        let mut lu = a.clone();
        let mut piv = vec![0; n];
        lu_factor(&mut lu, &mut piv).unwrap();
        let mut w = DVector::zeros(n);
        let c = condition_estimate(norm1(&a), &lu, &piv, &mut w);
        assert!((c - 1e6).abs() / 1e6 < 1e-9, "{c}");
    }
}
