//! Seeded random reduced recruitment problems (proptest, deterministic): n_dof x n_act
//! matrices A with entries in [-1, 1], b = A z0 from an interior point z0, bounds [0, u] or
//! [-1, 1] (the symmetric scaling of Tab 2.1), a shift of the criterion argument, optionally
//! reserve actuators of unbounded control. Each test draws its cases with its own ranges; the
//! values drawn for a given seed are those of the test's own generator.
//!
//! Shared by the recruitment tests (`#[path]`).
#![allow(dead_code)]

use myoforce::recruit::Problem;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::strategy::BoxedStrategy;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[derive(Clone)]
pub struct Case {
    pub n_dof: usize,
    pub n_act: usize,
    /// the last `n_reserves` actuators are reserves (unbounded control, weight 1, weak)
    pub n_reserves: usize,
    /// A row-major
    pub a: Vec<f64>,
    /// the interior point z0 that defines b, as fractions of each range
    pub frac: Vec<f64>,
    /// upper bound of each variable (lower 0), or [-1, 1] when symmetric
    pub upper: Vec<f64>,
    /// largest criterion argument alpha_i (upper_i - lower_i), <= 1
    pub cap: Vec<f64>,
    pub symmetric: bool,
    pub shift: f64,
    /// values in [-1, 1] a test perturbs its problem or its start with
    pub perturb: Vec<f64>,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Case {{ n_dof: {}, n_act: {}, n_reserves: {}, symmetric: {}, shift: {} }}",
            self.n_dof, self.n_act, self.n_reserves, self.symmetric, self.shift
        )
    }
}

/// How many perturbation values a case draws, from (n_dof, n_act); `None`: none drawn.
pub type PerturbLength = Option<fn(usize, usize) -> usize>;

/// Cases of (n_dof, n_act, n_reserves) drawn by `dims`, with shifts drawn by `shift`.
pub fn case_strategy(
    dims: BoxedStrategy<(usize, usize, usize)>,
    shift: BoxedStrategy<f64>,
    perturb: PerturbLength,
) -> impl Strategy<Value = Case> {
    dims.prop_flat_map(move |(m, n, r)| {
        let perturb = match perturb {
            Some(len) => prop::collection::vec(-1.0..1.0f64, len(m, n)).boxed(),
            None => Just(Vec::new()).boxed(),
        };
        (
            (Just(m), Just(n), Just(r)),
            prop::collection::vec(-1.0..1.0f64, m * n),
            prop::collection::vec(0.05..0.95f64, n),
            prop::collection::vec(0.3..1.0f64, n),
            prop::collection::vec(0.5..=1.0f64, n),
            any::<bool>(),
            shift.clone(),
            perturb,
        )
            .prop_map(
                |((n_dof, n_act, n_reserves), a, frac, upper, cap, symmetric, shift, perturb)| {
                    Case {
                        n_dof,
                        n_act,
                        n_reserves,
                        a,
                        frac,
                        upper,
                        cap,
                        symmetric,
                        shift,
                        perturb,
                    }
                },
            )
    })
}

/// The problem of case `c` with the shift `xs` (the criterion argument
/// x_i = alpha_i z_i - beta_i of a muscle runs over [-xs cap_i, (1 - xs) cap_i]) and b scaled
/// by `load` (1: from the interior point), and its interior point z0 (reserves at 0).
pub fn case_problem(c: &Case, xs: f64, load: f64) -> (Problem, Vec<f64>) {
    let (m, n) = (c.n_dof, c.n_act);
    let nm = n - c.n_reserves;
    let mut p = Problem::new(m, nm, n);
    p.a = DMatrix::from_fn(m, n, |i, j| c.a[i * n + j]);
    for i in 0..n {
        if i >= nm {
            // a reserve: unbounded control, weight 1, no shift
            p.lower[i] = f64::NEG_INFINITY;
            p.upper[i] = f64::INFINITY;
            p.alpha[i] = 1.0;
            p.beta[i] = 0.0;
            // weak: it takes part only where the muscles are short
            for r in 0..m {
                p.a[(r, i)] *= 0.05;
            }
        } else if c.symmetric {
            // Tab 2.1, z in [-1, 1]: f = N (z + 1)
            p.lower[i] = -1.0;
            p.upper[i] = 1.0;
            p.alpha[i] = 0.5 * c.cap[i];
            p.beta[i] = -p.alpha[i] + xs * c.cap[i];
            p.u[i] = -1.0;
        } else {
            p.lower[i] = 0.0;
            p.upper[i] = c.upper[i];
            p.alpha[i] = c.cap[i] / c.upper[i];
            p.beta[i] = xs * c.cap[i];
        }
    }
    let z0: Vec<f64> = (0..n)
        .map(|i| {
            if i >= nm {
                0.0
            } else {
                p.lower[i] + c.frac[i] * (p.upper[i] - p.lower[i])
            }
        })
        .collect();
    p.b = &p.a * DVector::from_column_slice(&z0) * load;
    (p, z0)
}

/// A runner of `cases` cases from `seed`, nothing persisted.
pub fn runner(seed: &[u8; 32], cases: u32, max_shrink_iters: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, seed))
}
