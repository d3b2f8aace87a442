//! Writes a sample study report: hip contact force over a gait cycle under several load-sharing
//! criteria, their differences to a reference as box plots, and a table of peaks.
//!
//! `cargo run -p myoforce-report --example sample_report -- OUT_DIR`
//!
//! The curves are made up (smooth double-hump shapes of the size measured in hip joints, in
//! body weights); they exercise the drawing, they are no result of the engine.

use std::f64::consts::PI;
use std::path::PathBuf;

use myoforce_report::{
    write_report, BoxFigure, Figure, LineFigure, Report, Section, Series, Table,
};

/// Small deterministic generator (xorshift) for the sample's scatter.
struct Scatter(u64);

impl Scatter {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Approximately normal (sum of 12 uniforms).
    fn normal(&mut self, mean: f64, sd: f64) -> f64 {
        mean + sd * ((0..12).map(|_| self.uniform()).sum::<f64>() - 6.0)
    }
}

fn bump(t: f64, centre: f64, width: f64) -> f64 {
    (-((t - centre) / width).powi(2)).exp()
}

/// Hip contact force components (BW) in the pelvis frame at gait cycle `t` (%), for a
/// criterion scaling the first and second stance peak by `a` and `b`.
fn hip_force(t: f64, a: f64, b: f64) -> [f64; 3] {
    let in_swing = if t > 60.0 { 1.0 } else { 0.0 };
    let swing = 0.28 + 0.11 * (a + b) * (PI * (t - 60.0) / 40.0).sin().max(0.0) * in_swing;
    let vertical = swing
        + 2.75 * a * bump(t, 16.0, 7.5)
        + 2.95 * b * bump(t, 48.0, 7.0)
        + 1.05 * bump(t, 32.0, 10.0);
    let anterior = 0.55 * a * bump(t, 14.0, 6.0) - 0.62 * b * bump(t, 50.0, 6.5)
        + 0.08 * (2.0 * PI * t / 100.0).sin();
    let medial = 0.18 + 0.72 * a * bump(t, 17.0, 8.0) + 0.58 * b * bump(t, 47.0, 8.0);
    [anterior, vertical, medial]
}

/// The sample's criteria: name and the scales of the first and second stance peak.
const CRITERIA: [(&str, f64, f64); 7] = [
    ("sum of squared stresses", 1.0, 1.0),
    ("sum of cubed stresses", 0.97, 0.99),
    ("min/max stress", 0.93, 0.95),
    ("sum of forces", 1.16, 1.08),
    ("sum of squared forces", 1.05, 1.04),
    ("polynomial p = 6", 0.95, 0.97),
    ("muscle energy", 1.09, 1.12),
];

fn main() {
    let Some(out) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: sample_report OUT_DIR");
        std::process::exit(2);
    };
    let cycle: Vec<f64> = (0..=100).map(f64::from).collect();
    let report = Report {
        title: "Hip contact force in level walking: load-sharing criteria compared".into(),
        sections: vec![force_section(&cycle), criteria_section(&cycle)],
    };
    match write_report(&report, &out) {
        Ok(index) => println!("{}", index.display()),
        Err(e) => {
            eprintln!("sample_report: {e}");
            std::process::exit(1);
        }
    }
}

/// The hip contact force's components and its resultant (reference criterion).
fn component_series(cycle: &[f64]) -> Vec<Series> {
    let components = hip_force_series(cycle, 1.0, 1.0);
    let component_names = ["anterior Fx", "proximal Fy", "medial Fz"];
    let mut component_series: Vec<Series> = component_names
        .iter()
        .enumerate()
        .map(|(k, name)| Series {
            label: (*name).to_string(),
            x: cycle.to_vec(),
            y: components.iter().map(|f| f[k]).collect(),
        })
        .collect();
    component_series.push(Series {
        label: "resultant |F|".into(),
        x: cycle.to_vec(),
        y: components.iter().map(magnitude).collect(),
    });
    component_series
}

/// The resultant under every criterion, one frame of min/max left out.
fn resultant_series(cycle: &[f64]) -> Vec<Series> {
    let mut resultant_series: Vec<Series> = CRITERIA
        .iter()
        .map(|&(name, a, b)| Series {
            label: name.to_string(),
            x: cycle.to_vec(),
            y: hip_force_series(cycle, a, b)
                .iter()
                .map(magnitude)
                .collect(),
        })
        .collect();
    // a frame whose optimization failed leaves a gap
    resultant_series[2].y[71] = f64::NAN;
    resultant_series
}

/// Per criterion 12 trials' relative difference of the peak from the reference (%), one
/// outlier for the sum of forces.
fn peak_difference_groups() -> Vec<(String, Vec<f64>)> {
    let mut scatter = Scatter(0x9e37_79b9_7f4a_7c15);
    CRITERIA
        .iter()
        .map(|&(name, a, b)| {
            let bias = 100.0 * ((a + b) / 2.0 - 1.0);
            let mut samples: Vec<f64> = (0..12).map(|_| scatter.normal(bias, 4.0)).collect();
            if name == "sum of forces" {
                samples.push(bias + 31.0);
            }
            (name.to_string(), samples)
        })
        .collect()
}

/// The table of peaks: per criterion both stance peaks and their time, the swing mean, a note.
fn peak_rows(cycle: &[f64]) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for &(name, a, b) in &CRITERIA {
        let forces: Vec<f64> = hip_force_series(cycle, a, b)
            .iter()
            .map(magnitude)
            .collect();
        let (p1, t1) = peak(&forces[..33]);
        let (p2, t2) = peak(&forces[33..61]);
        let swing_mean = forces[61..].iter().sum::<f64>() / forces[61..].len() as f64;
        rows.push(vec![
            name.to_string(),
            format!("{p1:.2}"),
            format!("{t1}"),
            format!("{p2:.2}"),
            format!("{}", t2 + 33),
            format!("{swing_mean:.2}"),
        ]);
    }
    rows[3].push("upper bound of \"load sharing\", see text".into());
    for row in rows.iter_mut().filter(|r| r.len() == 6) {
        row.push(String::new());
    }
    rows
}

/// The section of the force over the gait cycle: its components, the resultant per criterion.
fn force_section(cycle: &[f64]) -> Section {
    Section {
        heading: "Hip contact force over the gait cycle".into(),
        text: vec![
            "Components of the hip contact force acting on the femoral head, expressed in \
             the pelvis frame and scaled by body weight (BW), over one gait cycle from \
             heel strike (0 %) to the next heel strike (100 %). Stance ends at toe-off, \
             60 % of the cycle."
                .into(),
            "Under every criterion the resultant shows the two stance peaks; the criteria \
             differ mostly in the height of the peaks, little in their timing. One frame \
             of the min/max solution (71 %) did not converge & is left out (the gap)."
                .into(),
        ],
        figures: vec![
            Figure::Line(LineFigure {
                id: "hip-components".into(),
                title: "Hip contact force components (sum of squared stresses)".into(),
                x_label: "gait cycle (%)".into(),
                y_label: "hip contact force (BW)".into(),
                series: component_series(cycle),
                stance_end: Some(60.0),
            }),
            Figure::Line(LineFigure {
                id: "hip-resultant-criteria".into(),
                title: "Resultant hip contact force by criterion".into(),
                x_label: "gait cycle (%)".into(),
                y_label: "resultant hip contact force (BW)".into(),
                series: resultant_series(cycle),
                stance_end: Some(60.0),
            }),
        ],
        tables: vec![],
    }
}

/// The section comparing the criteria: the box plot of the peaks' differences, the peaks.
fn criteria_section(cycle: &[f64]) -> Section {
    Section {
        heading: "Criteria compared".into(),
        text: vec![
            "Relative difference of the peak resultant force from the reference, over 12 \
             trials per criterion. Boxes span the quartiles with the median inside, \
             whiskers reach the last trial within 1.5 interquartile ranges, circles are \
             trials beyond."
                .into(),
        ],
        figures: vec![Figure::Box(BoxFigure {
            id: "peak-difference".into(),
            title: "Peak hip contact force: difference from reference".into(),
            x_label: "criterion".into(),
            y_label: "relative difference (%)".into(),
            groups: peak_difference_groups(),
        })],
        tables: vec![Table {
            id: "peaks".into(),
            title: "Peaks of the resultant hip contact force".into(),
            header: vec![
                "criterion".into(),
                "first peak (BW)".into(),
                "at (%)".into(),
                "second peak (BW)".into(),
                "at (%)".into(),
                "swing mean (BW)".into(),
                "note".into(),
            ],
            rows: peak_rows(cycle),
        }],
    }
}

fn hip_force_series(cycle: &[f64], a: f64, b: f64) -> Vec<[f64; 3]> {
    cycle.iter().map(|&t| hip_force(t, a, b)).collect()
}

fn magnitude(f: &[f64; 3]) -> f64 {
    (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
}

/// Largest value and its index.
fn peak(values: &[f64]) -> (f64, usize) {
    values
        .iter()
        .copied()
        .enumerate()
        .fold((f64::NEG_INFINITY, 0), |(best, at), (i, v)| {
            if v > best {
                (v, i)
            } else {
                (best, at)
            }
        })
}
