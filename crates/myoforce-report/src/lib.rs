//! Reports of a study: an HTML page with its figures (SVG) and tables (CSV), written into one
//! folder. The caller describes the content as plain data ([`Report`]); this crate draws it.

use std::path::{Path, PathBuf};

mod figures;
mod html;
mod stats;
mod write;

pub use figures::{box_figure_svg, figure_svg, line_figure_svg};
pub use html::{html_escape, index_html, table_csv};
pub use stats::{box_stats, quantile_sorted, BoxStats};
pub use write::validate;

/// One curve of a line figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// legend entry
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// Curves over a common x axis, e.g. a joint force over the gait cycle (Fig 3.4).
#[derive(Debug, Clone, PartialEq)]
pub struct LineFigure {
    /// file stem of the figure, unique in the report (letters, digits, '_' and '-')
    pub id: String,
    pub title: String,
    /// axis labels with their units, e.g. "gait cycle (%)", "hip contact force (BW)"
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// x at which stance ends and swing begins; where given, the two phases are marked
    pub stance_end: Option<f64>,
}

/// Box plots of samples, one box per group, e.g. discrepancies per criterion (Fig 3.5).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxFigure {
    pub id: String,
    pub title: String,
    /// what the groups are, e.g. "criterion"
    pub x_label: String,
    /// what the samples are, with unit, e.g. "relative difference (%)"
    pub y_label: String,
    /// (group label, samples)
    pub groups: Vec<(String, Vec<f64>)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Figure {
    Line(LineFigure),
    Box(BoxFigure),
}

/// A table, shown in the page and written as `<id>.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub id: String,
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// A heading with its text, figures and tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    pub heading: String,
    /// plain text paragraphs (escaped when written)
    pub text: Vec<String>,
    pub figures: Vec<Figure>,
    pub tables: Vec<Table>,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    pub title: String,
    pub sections: Vec<Section>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("figure '{id}': {reason}")]
    Figure { id: String, reason: String },
}

/// Writes `dir/index.html`, `dir/figures/<id>.svg` for every figure and `dir/tables/<id>.csv`
/// for every table; returns the path of `index.html`.
///
/// The report is checked ([`validate`]) and drawn in memory first, then written into a new
/// sibling folder of `dir` that replaces `dir` by renaming, so `dir` is always either the old
/// report or the new one whole. An existing `dir` is replaced only if it is empty or a report
/// written by this crate.
pub fn write_report(report: &Report, dir: &Path) -> Result<PathBuf, ReportError> {
    write::write_report(report, dir)
}

impl Figure {
    /// File stem of the figure.
    pub fn id(&self) -> &str {
        match self {
            Figure::Line(f) => &f.id,
            Figure::Box(f) => &f.id,
        }
    }

    pub fn title(&self) -> &str {
        match self {
            Figure::Line(f) => &f.title,
            Figure::Box(f) => &f.title,
        }
    }
}
