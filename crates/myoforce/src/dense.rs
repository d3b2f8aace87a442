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
/// (m rows, `a.len() / m` columns) as the sum of the columns' outer products over their
/// nonzero entries only ([`add_outer_lower`]): a column of C_red N is zero on the
/// coordinates of the joints its actuator does not span, so most products are skipped.
/// `nonzeros` is scratch; allocates only when `g` or `nonzeros` must grow.
pub fn gram(a: &[f64], m: usize, nonzeros: &mut Vec<(usize, f64)>, g: &mut Vec<f64>) {
    g.clear();
    g.resize(m * m, 0.0);
    for col in a.chunks_exact(m) {
        nonzeros_of(col, nonzeros);
        add_outer_lower(g, m, 1.0, nonzeros);
    }
    // the lower triangle holds the sums; mirror it
    for j in 0..m {
        for k in j + 1..m {
            g[k * m + j] = g[j * m + k];
        }
    }
}

/// The nonzero entries (row, value) of `col`, in row order, into `out`.
#[inline]
pub fn nonzeros_of(col: &[f64], out: &mut Vec<(usize, f64)>) {
    out.clear();
    out.extend(col.iter().copied().enumerate().filter(|(_, v)| *v != 0.0));
}

/// G += w c c^T on the lower triangle of the column-major m x m `g` (G_kj at g[j m + k],
/// k >= j), for a column c given by its nonzero entries in row order ([`nonzeros_of`]).
#[inline]
pub fn add_outer_lower(g: &mut [f64], m: usize, w: f64, nonzeros: &[(usize, f64)]) {
    for (p, &(j, vj)) in nonzeros.iter().enumerate() {
        let wj = w * vj;
        let gj = &mut g[j * m..(j + 1) * m];
        for &(k, vk) in &nonzeros[p..] {
            gj[k] += wj * vk;
        }
    }
}

/// Householder reduction of the symmetric `m` x `m` matrix `g` (column-major, both
/// triangles, overwritten) to tridiagonal form: its diagonal into `d`, its subdiagonal into
/// `e[..m - 1]` (`e[m - 1]` = 0). The trailing block stays symmetric and whole, so its rows
/// are its columns and every product is a contiguous dot product.
pub fn tridiagonalize(g: &mut [f64], m: usize, d: &mut [f64], e: &mut [f64]) {
    for k in 0..m.saturating_sub(2) {
        let x = &g[k * m + k + 1..(k + 1) * m];
        let norm = dot(x, x).sqrt();
        let x0 = x[0];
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
        // p = beta S v into d's tail (scratch)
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
    if m >= 1 {
        d[m - 1] = g[(m - 1) * m + m - 1];
        e[m - 1] = 0.0;
    }
}

/// f'/f and f''/f at `x` of f(x) = det(x I - T), T the tridiagonal matrix of diagonal `d`
/// and subdiagonal `e`, by the three-term recurrence f_k = (x - d_k) f_(k-1) - e_(k-1)^2
/// f_(k-2) and its derivatives, rescaled where they grow or shrink out of range.
fn characteristic_ratios(d: &[f64], e: &[f64], x: f64) -> (f64, f64) {
    let (mut f0, mut f1) = (1.0, x - d[0]);
    let (mut g0, mut g1) = (0.0, 1.0);
    let (mut h0, mut h1) = (0.0, 0.0);
    for k in 1..d.len() {
        let (a, b) = (x - d[k], e[k - 1] * e[k - 1]);
        let f2 = a * f1 - b * f0;
        let g2 = f1 + a * g1 - b * g0;
        let h2 = 2.0 * g1 + a * h1 - b * h0;
        (f0, f1, g0, g1, h0, h1) = (f1, f2, g1, g2, h1, h2);
        let big = f1.abs().max(g1.abs()).max(h1.abs());
        if !(1e-100..=1e100).contains(&big) && big > 0.0 {
            let s = 1.0 / big;
            (f0, f1, g0, g1, h0, h1) = (f0 * s, f1 * s, g0 * s, g1 * s, h0 * s, h1 * s);
        }
    }
    (g1 / f1, h1 / f1)
}

/// The largest (`from_above`) or smallest eigenvalue of the symmetric tridiagonal matrix
/// (`d`, `e`) by Laguerre's method on its characteristic polynomial, started outside the
/// Gershgorin interval: for a polynomial with real roots the iterates move monotonically to
/// the extreme root and converge cubically. Stops at the rounding floor (`scale` the
/// matrix's magnitude).
fn extreme_root(d: &[f64], e: &[f64], from_above: bool, start: f64, scale: f64) -> f64 {
    let n = d.len() as f64;
    let mut x = start;
    for _ in 0..100 {
        let (g, f2) = characteristic_ratios(d, e, x);
        let h = g * g - f2;
        let root = ((n - 1.0) * (n * h - g * g)).max(0.0).sqrt();
        let denom = if g >= 0.0 { g + root } else { g - root };
        if denom == 0.0 || !denom.is_finite() {
            break;
        }
        let step = n / denom;
        let next = x - step;
        // monotone: a step back out is rounding
        if (from_above && next >= x) || (!from_above && next <= x) || !next.is_finite() {
            break;
        }
        x = next;
        if step.abs() <= 4.0 * f64::EPSILON * scale {
            break;
        }
    }
    x
}

/// The smallest and the largest eigenvalue of the symmetric `m` x `m` matrix `g`
/// (column-major, both triangles, overwritten; `d`, `e` scratch of length m):
/// [`tridiagonalize`], then [`extreme_root`] from each end of the Gershgorin interval.
/// Accurate to a few units of rounding of the largest eigenvalue's magnitude.
pub fn extreme_eigenvalues(g: &mut [f64], m: usize, d: &mut [f64], e: &mut [f64]) -> (f64, f64) {
    if m == 0 {
        return (f64::NAN, f64::NAN);
    }
    tridiagonalize(g, m, d, e);
    let (d, e) = (&d[..m], &e[..m]);
    if m == 1 {
        return (d[0], d[0]);
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..m {
        let r = e[k].abs() + if k > 0 { e[k - 1].abs() } else { 0.0 };
        lo = lo.min(d[k] - r);
        hi = hi.max(d[k] + r);
    }
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let margin = 1e-3 * scale;
    let max = extreme_root(d, e, true, hi + margin, scale);
    let min = extreme_root(d, e, false, lo - margin, scale);
    (min, max)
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

    /// The second-difference matrix tridiag(-1, 2, -1) of order m has the eigenvalues
    /// 2 - 2 cos(k pi / (m + 1)); scaled rows and columns of a random matrix, a matrix with
    /// one eigenvalue of multiplicity m, and the extremes of nalgebra's eigensolver.
    #[test]
    fn extreme_eigenvalues_match_closed_forms() {
        for m in [2usize, 3, 7, 23, 40] {
            let t = DMatrix::from_fn(m, m, |i, j| match i.abs_diff(j) {
                0 => 2.0,
                1 => -1.0,
                _ => 0.0,
            });
            let mut g = t.as_slice().to_vec();
            let (mut d, mut e) = (vec![0.0; m], vec![0.0; m]);
            let (min, max) = extreme_eigenvalues(&mut g, m, &mut d, &mut e);
            let pi = std::f64::consts::PI;
            let lo = 2.0 - 2.0 * (pi / (m + 1) as f64).cos();
            let hi = 2.0 - 2.0 * (m as f64 * pi / (m + 1) as f64).cos();
            assert!((min - lo).abs() <= 1e-14 * 4.0, "{m}: {min} vs {lo}");
            assert!((max - hi).abs() <= 1e-14 * 4.0, "{m}: {max} vs {hi}");
        }
        // 3 I: one eigenvalue, m times
        let mut g = DMatrix::<f64>::identity(6, 6)
            .scale(3.0)
            .as_slice()
            .to_vec();
        let (mut d, mut e) = (vec![0.0; 6], vec![0.0; 6]);
        let (min, max) = extreme_eigenvalues(&mut g, 6, &mut d, &mut e);
        assert!(
            (min - 3.0).abs() < 1e-14 && (max - 3.0).abs() < 1e-14,
            "{min} {max}"
        );
        // an ill-conditioned Gram matrix: rows scaled from 1 to 1e-4
        let (m, n) = (12, 30);
        let a = DMatrix::from_fn(m, n, |i, j| {
            (((i * 37 + j * 11) % 23) as f64 / 23.0 - 0.4) * 10f64.powf(-(i as f64) / 3.0)
        });
        let g = &a * a.transpose();
        let want = g.clone().symmetric_eigenvalues();
        let (wmin, wmax) = (want.min(), want.max());
        let mut work = g.as_slice().to_vec();
        let (mut d, mut e) = (vec![0.0; m], vec![0.0; m]);
        let (min, max) = extreme_eigenvalues(&mut work, m, &mut d, &mut e);
        assert!((max - wmax).abs() <= 1e-13 * wmax, "{max} vs {wmax}");
        assert!((min - wmin).abs() <= 1e-13 * wmax, "{min} vs {wmin}");
        assert!(
            wmax / wmin > 1e6,
            "the case is ill conditioned: {}",
            wmax / wmin
        );
    }

    /// A A^T over the nonzero entries, against nalgebra's product, with zeros scattered
    /// through the columns (a fifth of the entries) and whole zero columns.
    #[test]
    fn gram_matches_the_matrix_product() {
        for (m, n) in [(1, 1), (1, 5), (2, 3), (3, 4), (5, 7), (6, 9), (23, 98)] {
            let a = DMatrix::from_fn(m, n, |i, j| {
                let v = ((i * 17 + j * 29) % 13) as f64 - 6.0;
                if (i * 7 + j * 3) % 5 == 0 || j % 11 == 4 {
                    0.0
                } else {
                    v
                }
            });
            let (mut nonzeros, mut g) = (Vec::new(), Vec::new());
            gram(a.as_slice(), m, &mut nonzeros, &mut g);
            let want = &a * a.transpose();
            assert_eq!(g.as_slice(), want.as_slice(), "{m} x {n}");
        }
    }
}
