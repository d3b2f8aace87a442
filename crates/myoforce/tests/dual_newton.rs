//! The dual Newton path of the polynomial criterion (recruit::dual) against the
//! interior-point path (recruit::solve) on random reduced problems like those of
//! planar_recruitment.rs: n_dof 2-6, 10-40 actuators, b from an interior point, bounds
//! [0, u] or [-1, 1], with and without shifts, p = 2 and 3 (and 1.5, 4, 6 for convergence;
//! for p = 10 the dual iteration may stall and solve_from falls back to the primal paths).
//! Activations must agree to 1e-6 and the KKT residuals be small; the path must also
//! converge from a perturbed previous y.

use myoforce::recruit::{self, Criterion, Problem, Solution};
use nalgebra::DVector;
use proptest::prelude::*;

#[path = "common/random_problems.rs"]
mod random_problems;
use random_problems::{case_problem, runner, Case};

fn case_strategy() -> impl Strategy<Value = Case> {
    random_problems::case_strategy(
        (2usize..=6, 10usize..=40)
            .prop_map(|(m, n)| (m, n, 0))
            .boxed(),
        (0.05..0.4f64).boxed(),
        // a start y perturbed per degree of freedom
        Some(|m, _| m),
    )
}

/// Largest KKT residual: stationarity relative to its terms, A z = b relative to
/// max(1, |b|), bounds, sign of the multipliers, complementarity.
fn kkt(crit: &Criterion, p: &Problem, s: &Solution) -> f64 {
    let na = p.n_actuators();
    let mut g = vec![0.0; na];
    recruit::gradient(crit, p, &s.z, &mut g);
    let q = p.a.tr_mul(&DVector::from_column_slice(&s.y));
    let (mut size, mut stat) = (0.0f64, 0.0f64);
    let mut other = 0.0f64;
    for i in 0..na {
        size = size.max(g[i].abs()).max(q[i].abs());
        stat = stat.max((g[i] + q[i] + s.upper_multiplier[i] - s.lower_multiplier[i]).abs());
        other = other
            .max(p.lower[i] - s.z[i])
            .max(s.z[i] - p.upper[i])
            .max(-s.lower_multiplier[i])
            .max(-s.upper_multiplier[i])
            .max((s.lower_multiplier[i] * (s.z[i] - p.lower[i])).abs())
            .max((s.upper_multiplier[i] * (p.upper[i] - s.z[i])).abs());
    }
    let r = &p.a * DVector::from_column_slice(&s.z) - &p.b;
    (stat / size.max(1e-300)) + r.amax() / p.b.amax().max(1.0) + other
}

/// Checks the dual path on case `c` for exponents `exps`; `compare` compares it with the
/// interior-point path. Returns the worst KKT residual.
fn check(c: &Case, exps: &[f64], compare: bool) -> Result<f64, TestCaseError> {
    let mut worst = 0.0f64;
    for xs in [0.0, c.shift] {
        let (p, _) = case_problem(c, xs, 1.0);
        for &e in exps {
            let crit = Criterion::Polynomial { p: e };
            let cold = recruit::dual::solve(&p, e, None);
            prop_assert!(cold.is_some(), "dual failed cold, p = {e}, xs = {xs}");
            let cold = cold.unwrap();
            let k = kkt(&crit, &p, &cold);
            prop_assert!(k <= 1e-8, "KKT {k:e}, p = {e}, xs = {xs}");
            worst = worst.max(k);
            if compare {
                let ip =
                    recruit::solve(&crit, &p).map_err(|e| TestCaseError::fail(e.to_string()))?;
                for i in 0..p.n_actuators() {
                    // activation difference: the criterion argument's range is alpha (u - l)
                    let d = (cold.z[i] - ip.z[i]).abs() / (p.upper[i] - p.lower[i]);
                    prop_assert!(d <= 1e-6, "activation {i} differs by {d:e}, p = {e}");
                }
            }
            // from a perturbed previous y (up to 50 % of each component, plus an offset)
            let scale = cold.y.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-3);
            let y0: Vec<f64> = cold
                .y
                .iter()
                .zip(&c.perturb)
                .map(|(y, d)| y * (1.0 + 0.5 * d) + 0.2 * scale * d)
                .collect();
            let warm = recruit::dual::solve(&p, e, Some(&y0));
            prop_assert!(warm.is_some(), "dual failed from perturbed y, p = {e}");
            let warm = warm.unwrap();
            prop_assert!(kkt(&crit, &p, &warm) <= 1e-8);
            for i in 0..p.n_actuators() {
                let d = (cold.z[i] - warm.z[i]).abs() / (p.upper[i] - p.lower[i]);
                // beyond 1e-9 only as far as z_i's rounding in the dual allows: z_i follows
                // from c_i = a_i^T y, whose rounding (eps sum |a_ji y_j|) moves the
                // argument by x / ((p - 1) c) per unit of c; for large p and a small
                // argument c_i is tiny beside its terms
                let size: f64 = (0..p.n_dof())
                    .map(|j| (p.a[(j, i)] * cold.y[j]).abs())
                    .sum();
                let ci: f64 = (0..p.n_dof()).map(|j| p.a[(j, i)] * cold.y[j]).sum();
                let x = p.alpha[i] * cold.z[i] - p.beta[i];
                let rounding = if ci != 0.0 {
                    (x / ci).abs() * size * f64::EPSILON / (e - 1.0) / p.alpha[i]
                } else {
                    0.0
                };
                let allowed = 1e-9 + 4.0 * rounding / (p.upper[i] - p.lower[i]);
                prop_assert!(
                    d <= allowed,
                    "warm and cold differ by {d:e} (allowed {allowed:e}), p = {e}, actuator {i}"
                );
            }
            // solve_from takes the dual path and returns the same point
            let from = recruit::solve_from(&crit, &p, Some(&warm))
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(kkt(&crit, &p, &from) <= 1e-8);
        }
    }
    Ok(worst)
}

#[test]
fn dual_agrees_with_interior_point() {
    let worst = std::cell::Cell::new(0.0f64);
    runner(b"myoforce dual newton p = 2 and 3", 64, 0)
        .run(&case_strategy(), |c| {
            worst.set(worst.get().max(check(&c, &[2.0, 3.0], true)?));
            Ok(())
        })
        .unwrap();
    eprintln!(
        "dual Newton, p = 2, 3: worst KKT residual {:e}",
        worst.get()
    );
}

#[test]
fn dual_converges_for_other_exponents() {
    let worst = std::cell::Cell::new(0.0f64);
    runner(b"myoforce dual newton other power", 32, 0)
        .run(&case_strategy(), |c| {
            worst.set(worst.get().max(check(&c, &[1.5, 4.0, 6.0], false)?));
            Ok(())
        })
        .unwrap();
    eprintln!(
        "dual Newton, p = 1.5, 6, 10: worst KKT residual {:e}",
        worst.get()
    );
}
