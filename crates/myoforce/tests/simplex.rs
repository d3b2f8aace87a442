//! The dual simplex (recruit::simplex) of the linear criterion and of the min/max steps
//! against the interior-point path (recruit::solve, recruit::minmax::solve) on seeded random
//! reduced problems: n_dof 2-8, 10-60 actuators, b from an interior point, bounds [0, u] or
//! [-1, 1] (symmetric scaling), with and without a shift (which puts the kink of |x| inside
//! the bounds), some with reserve actuators of unbounded control. Checked: the objective to
//! 1e-9 relative, KKT to 1e-9, the vertex property (at most n_dof actuators strictly between
//! their bounds and off their kink), the solution where the multipliers prove it unique, the
//! warm start from the basis of a perturbed problem, degenerate and infeasible problems.

use myoforce::recruit::{self, minmax, simplex, Criterion, Problem, RecruitError, Solution};
use nalgebra::DVector;
use proptest::prelude::*;

#[path = "common/random_problems.rs"]
mod random_problems;
use random_problems::{case_problem, runner, Case};

const LINEAR: Criterion = Criterion::Polynomial { p: 1.0 };

fn case_strategy() -> impl Strategy<Value = Case> {
    random_problems::case_strategy(
        (2usize..=8, 10usize..=60, 0usize..=2).boxed(),
        (0.05..0.4f64).boxed(),
        // A and b perturbed entry by entry
        Some(|m, n| m * n + m),
    )
}

/// The same problem with A and b changed by up to 2 % (the next frame).
fn perturbed(c: &Case, p: &Problem) -> Problem {
    let (m, n) = (c.n_dof, c.n_act);
    let mut q = p.clone();
    for r in 0..m {
        for j in 0..n {
            q.a[(r, j)] += 0.02 * c.perturb[r * n + j] * p.a[(r, j)].abs().max(0.05);
        }
        q.b[r] += 0.02 * c.perturb[m * n + r] * p.b.amax().max(1e-3);
    }
    q
}

fn x(p: &Problem, z: &[f64], i: usize) -> f64 {
    p.alpha[i] * z[i] - p.beta[i]
}

/// |x_i| below which an actuator is at the kink of |x_i|.
const KINK: f64 = 1e-9;

/// Largest KKT residual of a p = 1 solution: stationarity relative to its terms (at the
/// kink: |A_i^T y + upper - lower| <= |alpha_i|), A z = b relative to max(1, |b|), bounds,
/// sign of the multipliers and complementarity.
fn kkt_linear(p: &Problem, s: &Solution) -> f64 {
    let na = p.n_actuators();
    let mut g = vec![0.0; na];
    recruit::gradient(&LINEAR, p, &s.z, &mut g);
    let q = p.a.tr_mul(&DVector::from_column_slice(&s.y));
    let size = (0..na).fold(1e-300f64, |m, i| m.max(g[i].abs()).max(q[i].abs()));
    let mut worst = 0.0f64;
    for i in 0..na {
        let rest = q[i] + s.upper_multiplier[i] - s.lower_multiplier[i];
        let stat = if x(p, &s.z, i).abs() <= KINK {
            (rest.abs() - p.alpha[i].abs()).max(0.0)
        } else {
            (g[i] + rest).abs()
        };
        worst = worst
            .max(stat / size)
            .max(p.lower[i] - s.z[i])
            .max(s.z[i] - p.upper[i])
            .max(-s.lower_multiplier[i])
            .max(-s.upper_multiplier[i]);
        if p.lower[i].is_finite() {
            worst = worst.max((s.lower_multiplier[i] * (s.z[i] - p.lower[i])).abs());
        }
        if p.upper[i].is_finite() {
            worst = worst.max((s.upper_multiplier[i] * (p.upper[i] - s.z[i])).abs());
        }
    }
    let r = &p.a * DVector::from_column_slice(&s.z) - &p.b;
    worst + r.amax() / p.b.amax().max(1.0)
}

/// Actuators strictly between their bounds and off their kink (the basic ones of a vertex).
fn strictly_inside(p: &Problem, z: &[f64]) -> usize {
    (0..p.n_actuators())
        .filter(|&i| {
            let span = (p.upper[i] - p.lower[i]).min(1.0);
            z[i] > p.lower[i] + 1e-9 * span
                && z[i] < p.upper[i] - 1e-9 * span
                && x(p, z, i).abs() > KINK
        })
        .count()
}

/// Whether the multipliers prove the p = 1 optimum unique: every actuator at a bound has a
/// positive multiplier and every one at its kink a subgradient strictly inside
/// [-|alpha|, |alpha|] (no nonbasic variable with a zero reduced cost).
fn provably_unique(p: &Problem, s: &Solution) -> bool {
    let q = p.a.tr_mul(&DVector::from_column_slice(&s.y));
    (0..p.n_actuators()).all(|i| {
        let span = (p.upper[i] - p.lower[i]).min(1.0);
        let at_lo = s.z[i] <= p.lower[i] + 1e-9 * span;
        let at_up = s.z[i] >= p.upper[i] - 1e-9 * span;
        let at_kink = x(p, &s.z, i).abs() <= KINK;
        let margin = 1e-6 * p.alpha[i].abs().max(1e-12);
        if at_lo {
            s.lower_multiplier[i] > margin
        } else if at_up {
            s.upper_multiplier[i] > margin
        } else if at_kink {
            q[i].abs() < p.alpha[i].abs() - margin
        } else {
            true
        }
    })
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[derive(Default)]
struct Tally {
    cases: usize,
    unique: usize,
    worst_objective: f64,
    worst_kkt: f64,
    worst_z: f64,
}

/// The simplex on the linear criterion of case `c`: verified, optimal, a vertex, the same
/// point as the interior-point path where unique, and the same from a perturbed basis.
fn check_linear(c: &Case, t: &mut Tally) -> Result<(), TestCaseError> {
    for xs in [0.0, c.shift] {
        let p = case_problem(c, xs, 1.0).0;
        let lp = simplex::linear(&p, None);
        prop_assert!(lp.is_some(), "simplex gave no verified optimum, xs = {xs}");
        let lp = lp
            .unwrap()
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let ip = recruit::solve(&LINEAR, &p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let ip_obj = recruit::objective(&LINEAR, &p, &ip.z);
        let d = rel(lp.objective, ip_obj);
        prop_assert!(
            d <= 1e-9 || lp.objective < ip_obj,
            "objective {} vs interior point {ip_obj}: {d:e}",
            lp.objective
        );
        // the interior point may be above the optimum by its tolerance, never below
        prop_assert!(d <= 1e-8, "objective {} vs {ip_obj}: {d:e}", lp.objective);
        t.worst_objective = t.worst_objective.max(d);
        let k = kkt_linear(&p, &lp);
        prop_assert!(k <= 1e-9, "KKT residual {k:e}, xs = {xs}");
        t.worst_kkt = t.worst_kkt.max(k);
        let inside = strictly_inside(&p, &lp.z);
        prop_assert!(
            inside <= c.n_dof,
            "{inside} actuators strictly inside, n_dof {}",
            c.n_dof
        );
        t.cases += 1;
        if provably_unique(&p, &lp) {
            t.unique += 1;
            for i in 0..p.n_actuators() {
                let range = (p.upper[i] - p.lower[i]).min(1e3);
                let dz = (lp.z[i] - ip.z[i]).abs() / range;
                prop_assert!(dz <= 1e-6, "actuator {i}: {} vs {}", lp.z[i], ip.z[i]);
                t.worst_z = t.worst_z.max(dz);
            }
        }
        // the next frame's problem from this basis, and this one from the next's
        let q = perturbed(c, &p);
        let cold_q = simplex::linear(&q, None);
        let warm_q = simplex::linear(&q, Some(&lp.basis));
        prop_assert!(cold_q.is_some() && warm_q.is_some());
        let (cold_q, warm_q) = (cold_q.unwrap(), warm_q.unwrap());
        match (cold_q, warm_q) {
            (Ok(cold_q), Ok(warm_q)) => {
                let d = rel(cold_q.objective, warm_q.objective);
                prop_assert!(d <= 1e-12, "warm start objective differs by {d:e}");
                prop_assert!(kkt_linear(&q, &warm_q) <= 1e-9);
                let back = simplex::linear(&p, Some(&warm_q.basis)).unwrap().unwrap();
                prop_assert!(rel(back.objective, lp.objective) <= 1e-12);
                if provably_unique(&p, &lp) {
                    for i in 0..p.n_actuators() {
                        prop_assert!((back.z[i] - lp.z[i]).abs() <= 1e-9 * (1.0 + lp.z[i].abs()));
                    }
                }
                // solve_from takes the warm simplex path and gives the same point
                let from = recruit::solve_from(&LINEAR, &p, Some(&warm_q))
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                prop_assert!(!from.basis.is_empty());
                prop_assert!(rel(from.objective, lp.objective) <= 1e-12);
            }
            (Err(RecruitError::Infeasible), Err(RecruitError::Infeasible)) => {}
            (a, b) => {
                return Err(TestCaseError::fail(format!(
                    "cold and warm disagree on the perturbed problem: {:?} vs {:?}",
                    a.map(|s| s.objective),
                    b.map(|s| s.objective)
                )))
            }
        }
    }
    Ok(())
}

#[test]
fn linear_agrees_with_interior_point() {
    let tally = std::cell::RefCell::new(Tally::default());
    runner(b"myoforce simplex, linear criter.", 96, 0)
        .run(&case_strategy(), |c| {
            check_linear(&c, &mut tally.borrow_mut())
        })
        .unwrap();
    let t = tally.into_inner();
    eprintln!(
        "simplex p = 1: {} problems, {} provably unique; worst objective {:e}, KKT {:e}, z {:e}",
        t.cases, t.unique, t.worst_objective, t.worst_kkt, t.worst_z
    );
    // the comparison of solutions must not be vacuous
    assert!(
        t.unique * 2 >= t.cases,
        "{} of {} unique",
        t.unique,
        t.cases
    );
}

/// Degenerate problems: no load (every muscle at its lower bound, all of the basis
/// degenerate), duplicated muscles (identical columns), and a load at a vertex where more
/// muscles sit at their bounds than the LP needs.
#[test]
fn linear_degenerate_problems() {
    let worst = std::cell::Cell::new(0.0f64);
    let checked = std::cell::Cell::new(0);
    runner(b"myoforce simplex, degenerate p=1", 48, 0)
        .run(&case_strategy(), |c| {
            for variant in 0..3 {
                let mut p = case_problem(&c, 0.0, 1.0).0;
                let (m, n) = (c.n_dof, c.n_act);
                let nm = p.n_muscles;
                match variant {
                    0 => {
                        // zero force: every muscle at its lower bound
                        let z0: Vec<f64> = (0..n)
                            .map(|i| if i < nm { p.lower[i] } else { 0.0 })
                            .collect();
                        p.b = &p.a * DVector::from_column_slice(&z0);
                    }
                    1 => {
                        // the second half of the muscles duplicates the first
                        for j in nm / 2..2 * (nm / 2) {
                            let src = j - nm / 2;
                            for r in 0..m {
                                p.a[(r, j)] = p.a[(r, src)];
                            }
                            p.alpha[j] = p.alpha[src];
                            p.beta[j] = p.beta[src];
                            p.lower[j] = p.lower[src];
                            p.upper[j] = p.upper[src];
                        }
                        let z0: Vec<f64> = (0..n)
                            .map(|i| if i < nm { 0.3 * p.upper[i] } else { 0.0 })
                            .collect();
                        p.b = &p.a * DVector::from_column_slice(&z0);
                    }
                    _ => {
                        // b from a point with m - 1 muscles inside, the rest at bounds
                        let z0: Vec<f64> = (0..n)
                            .map(|i| {
                                if i >= nm {
                                    0.0
                                } else if i + 1 < m {
                                    0.5 * (p.lower[i] + p.upper[i])
                                } else if i % 2 == 0 {
                                    p.upper[i]
                                } else {
                                    p.lower[i]
                                }
                            })
                            .collect();
                        p.b = &p.a * DVector::from_column_slice(&z0);
                    }
                }
                let lp = simplex::linear(&p, None);
                prop_assert!(lp.is_some(), "variant {variant}: no verified optimum");
                let lp = lp
                    .unwrap()
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                let ip =
                    recruit::solve(&LINEAR, &p).map_err(|e| TestCaseError::fail(e.to_string()))?;
                let ip_obj = recruit::objective(&LINEAR, &p, &ip.z);
                // relative, with the objective's scale (sum of alpha times range ~ 1) as floor
                let d = (lp.objective - ip_obj).abs() / ip_obj.abs().max(1e-2);
                prop_assert!(
                    d <= 1e-8,
                    "variant {variant}: objective {} vs {ip_obj}",
                    lp.objective
                );
                let k = kkt_linear(&p, &lp);
                prop_assert!(k <= 1e-9, "variant {variant}: KKT {k:e}");
                prop_assert!(strictly_inside(&p, &lp.z) <= c.n_dof);
                if variant == 0 {
                    // no load, no shift: every muscle at zero force
                    for i in 0..nm {
                        prop_assert!((lp.z[i] - p.lower[i]).abs() < 1e-12);
                    }
                }
                worst.set(worst.get().max(k));
                checked.set(checked.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "simplex p = 1, degenerate: {} problems, worst KKT {:e}",
        checked.get(),
        worst.get()
    );
}

/// A load beyond the muscles' capacity (no reserves) is infeasible, by proof.
#[test]
fn linear_infeasible_is_reported() {
    runner(b"myoforce simplex, infeasible p=1", 32, 0)
        .run(&case_strategy(), |mut c| {
            c.n_reserves = 0;
            // b = 1e3 times a feasible load: every |z_i| would have to be ~1e3 times larger
            let p = case_problem(&c, 0.0, 1e3).0;
            let r = simplex::linear(&p, None);
            prop_assert!(
                matches!(r, Some(Err(RecruitError::Infeasible))),
                "simplex: {:?}",
                r.map(|r| r.map(|s| s.objective))
            );
            let ip = recruit::solve(&LINEAR, &p);
            prop_assert!(matches!(ip, Err(RecruitError::Infeasible)));
            let from = recruit::solve_from(&LINEAR, &p, None);
            prop_assert!(matches!(from, Err(RecruitError::Infeasible)));
            Ok(())
        })
        .unwrap();
}

/// The first min/max step's beta at the final activities z.
fn step_beta(p: &Problem, z: &[f64]) -> f64 {
    (0..p.n_actuators())
        .map(|i| {
            if i < p.n_muscles {
                x(p, z, i)
            } else {
                x(p, z, i).abs()
            }
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Min/max through the simplex steps against the interior-point steps: the same optimum
/// (the largest activity) and the same final activities; also from the bases of a
/// perturbed problem.
#[test]
fn minmax_agrees_with_interior_point() {
    let worst_obj = std::cell::Cell::new(0.0f64);
    let worst_x = std::cell::Cell::new(0.0f64);
    let n = std::cell::Cell::new(0);
    runner(b"myoforce simplex, min/max steps.", 48, 0)
        .run(&case_strategy(), |c| {
            for (xs, eps) in [(0.0, 1e-3), (c.shift, 1e-3), (0.0, 0.0)] {
                let p = case_problem(&c, xs, 1.0).0;
                let ip = minmax::solve(&p, eps).map_err(|e| TestCaseError::fail(e.to_string()))?;
                let sx = minmax::solve_simplex(&p, eps, None)
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                // the optimum of the first LP step: beta, the largest x_i of the muscles and
                // |x_r| of the reserves (the reported objective is the largest |x_i|, which
                // with a shift can be that of a muscle at its lower bound, where the
                // interior point stays inside by its tolerance)
                let (b_sx, b_ip) = (step_beta(&p, &sx.z), step_beta(&p, &ip.z));
                // (relative, floored at 10 % activity: the interior point's own error is of
                // the order 1e-11 absolute)
                let d = (b_sx - b_ip).abs() / b_sx.abs().max(b_ip.abs()).max(0.1);
                prop_assert!(
                    d <= 1e-9,
                    "xs {xs}, eps {eps}: beta {b_sx} vs {b_ip}: {d:e}"
                );
                worst_obj.set(worst_obj.get().max(d));
                for i in 0..p.n_actuators() {
                    let dx = (x(&p, &sx.z, i) - x(&p, &ip.z, i)).abs();
                    prop_assert!(
                        dx <= 1e-6,
                        "xs {xs}, eps {eps}: actuator {i}: x {} vs {}",
                        x(&p, &sx.z, i),
                        x(&p, &ip.z, i)
                    );
                    worst_x.set(worst_x.get().max(dx));
                }
                let r = &p.a * DVector::from_column_slice(&sx.z) - &p.b;
                prop_assert!(r.amax() <= 1e-8 * p.b.amax().max(1.0));
                // from the bases of the perturbed problem, and back
                let q = perturbed(&c, &p);
                if let Ok(sq) = minmax::solve_simplex(&q, eps, None) {
                    let warm = minmax::solve_simplex(&p, eps, Some(&sq.basis))
                        .map_err(|e| TestCaseError::fail(e.to_string()))?;
                    prop_assert!(rel(warm.objective, sx.objective) <= 1e-10);
                    for i in 0..p.n_actuators() {
                        prop_assert!((x(&p, &warm.z, i) - x(&p, &sx.z, i)).abs() <= 1e-7);
                    }
                    let from = recruit::solve_from(&Criterion::MinMax { eps }, &p, Some(&sq))
                        .map_err(|e| TestCaseError::fail(e.to_string()))?;
                    prop_assert!(rel(from.objective, sx.objective) <= 1e-10);
                }
                n.set(n.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "simplex min/max: {} problems, worst objective {:e}, activity {:e}",
        n.get(),
        worst_obj.get(),
        worst_x.get()
    );
}

/// An infeasible load is reported as such by the simplex min/max.
#[test]
fn minmax_infeasible_is_reported() {
    runner(b"myoforce simplex, infeasible m/m", 24, 0)
        .run(&case_strategy(), |mut c| {
            c.n_reserves = 0;
            let p = case_problem(&c, 0.0, 1e3).0;
            let r = minmax::solve_simplex(&p, 1e-3, None);
            prop_assert!(
                matches!(r, Err(RecruitError::Infeasible)),
                "{:?}",
                r.map(|s| s.objective)
            );
            Ok(())
        })
        .unwrap();
}
