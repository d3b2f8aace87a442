//! A recruitment's solution with its multipliers and its simplex bases (the next frame's
//! start), and which solver gave it.

/// A solution with its multipliers: stationarity reads
/// grad G(z) + A^T y + upper_multiplier - lower_multiplier = 0 (in the normalized objective).
#[derive(Debug, Clone, Default)]
pub struct Solution {
    pub z: Vec<f64>,
    /// multipliers of A z = b
    pub y: Vec<f64>,
    /// multipliers of z >= lower and z <= upper (>= 0)
    pub lower_multiplier: Vec<f64>,
    pub upper_multiplier: Vec<f64>,
    /// normalized objective value
    pub objective: f64,
    /// the solver reached its tolerances only approximately
    pub almost: bool,
    /// interior-point iterations, simplex pivots (summed over min/max steps) or dual Newton
    /// iterations (those of a warm start that failed included)
    pub iterations: u32,
    /// the simplex bases (p = 1, min/max), the next frame's starting point
    pub basis: Basis,
}

impl Solution {
    /// Empties the solution, keeping its buffers: what a fresh one holds (the solvers write
    /// every entry they return).
    pub fn clear(&mut self) {
        self.z.clear();
        self.y.clear();
        self.lower_multiplier.clear();
        self.upper_multiplier.clear();
        self.objective = 0.0;
        self.almost = false;
        self.iterations = 0;
        self.basis = Basis::default();
    }
}

/// Which path solved a frame's recruitment ([`solve_into`](super::solve_into)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolvedBy {
    /// Newton's method on the dual ([`dual`](super::dual))
    DualNewton,
    /// the active-set Newton method from the previous frame ([`conic::warm`](super::conic::warm))
    ActiveSet,
    /// the interior-point method ([`conic::solve`](super::conic::solve))
    InteriorPoint,
    /// the criterion's own path through [`solve_from`](super::solve_from) (linear, min/max, p > 6)
    General,
}

impl SolvedBy {
    pub fn label(&self) -> &'static str {
        match self {
            SolvedBy::DualNewton => "dual Newton",
            SolvedBy::ActiveSet => "active set",
            SolvedBy::InteriorPoint => "interior point",
            SolvedBy::General => "general",
        }
    }
}

/// Position of a variable in the simplex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Status {
    Basic,
    Lower,
    Upper,
}

/// One LP's final basis: the status of every column (structural, then logical) and, for a
/// min/max step, the constraints x_i <= beta (actuator, sign) that were rows of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct StepBasis {
    pub(super) status: Vec<Status>,
    pub(super) rows: Vec<(usize, i8)>,
}

/// The simplex bases of a frame (one per LP solved: one for p = 1, one per min/max step),
/// carried to the next frame as its starting point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Basis {
    pub(super) steps: Vec<StepBasis>,
}

impl Basis {
    /// Whether there is anything to start from.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    pub(crate) fn from_steps(steps: Vec<StepBasis>) -> Basis {
        Basis { steps }
    }

    /// The basis of LP `k` (min/max step k).
    pub(crate) fn step(&self, k: usize) -> Option<&StepBasis> {
        self.steps.get(k)
    }
}
