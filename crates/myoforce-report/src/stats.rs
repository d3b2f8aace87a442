//! Order statistics of one box of a box figure.

/// The statistics a box plot shows of one group's samples (Tukey's box plot).
///
/// Quartiles are the linear interpolation between order statistics (Hyndman & Fan type 7, the
/// default of R and NumPy): with the `n` finite samples sorted as `x[0] <= … <= x[n-1]`, the
/// quantile `p` is `x[k] + (h - k) (x[k+1] - x[k])` where `h = (n - 1) p` and `k = floor(h)`.
/// Whiskers end at the most extreme samples within 1.5 IQR of the box; samples beyond are outliers.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxStats {
    /// number of finite samples the statistics are made of
    pub n: usize,
    /// samples left out because they are NaN or infinite
    pub non_finite: usize,
    pub min: f64,
    pub max: f64,
    /// first quartile (p = 0.25)
    pub q1: f64,
    pub median: f64,
    /// third quartile (p = 0.75)
    pub q3: f64,
    /// lower whisker end: the smallest sample >= q1 - 1.5 (q3 - q1), but not above q1
    pub whisker_low: f64,
    /// upper whisker end: the largest sample <= q3 + 1.5 (q3 - q1), but not below q3
    pub whisker_high: f64,
    /// samples outside the whiskers, ascending
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// Interquartile range q3 - q1.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
}

/// Quantile `p` (0 ≤ p ≤ 1) of ascending `sorted` samples by linear interpolation between order
/// statistics (type 7); `None` for no samples or `p` outside [0, 1].
pub fn quantile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=1.0).contains(&p) {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let k = h.floor() as usize;
    let lower = sorted[k];
    match sorted.get(k + 1) {
        Some(&upper) => Some(lower + (h - k as f64) * (upper - lower)),
        None => Some(lower),
    }
}

/// Box-plot statistics of `samples`, ignoring NaN and infinite values (counted in
/// [`BoxStats::non_finite`]); `None` where no finite sample is left.
pub fn box_stats(samples: &[f64]) -> Option<BoxStats> {
    let mut sorted: Vec<f64> = samples.iter().copied().filter(|v| v.is_finite()).collect();
    let non_finite = samples.len() - sorted.len();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let q1 = quantile_sorted(&sorted, 0.25)?;
    let median = quantile_sorted(&sorted, 0.5)?;
    let q3 = quantile_sorted(&sorted, 0.75)?;
    let iqr = q3 - q1;
    let (fence_low, fence_high) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
    let inside = || {
        sorted
            .iter()
            .copied()
            .filter(|&v| v >= fence_low && v <= fence_high)
    };
    // an interpolated quartile can lie beyond the last sample inside its fence: the whisker then
    // has zero length rather than reaching into the box
    let whisker_low = inside().fold(f64::INFINITY, f64::min).min(q1);
    let whisker_high = inside().fold(f64::NEG_INFINITY, f64::max).max(q3);
    let outliers = sorted
        .iter()
        .copied()
        .filter(|&v| v < fence_low || v > fence_high)
        .collect();
    Some(BoxStats {
        n: sorted.len(),
        non_finite,
        min: sorted[0],
        max: sorted[sorted.len() - 1],
        q1,
        median,
        q3,
        whisker_low,
        whisker_high,
        outliers,
    })
}
