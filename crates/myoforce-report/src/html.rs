//! The report's page (`index.html`, self-contained: inline CSS, no network resources) and its
//! tables as CSV.

use std::fmt::Write as _;

use crate::{Report, Table};

/// Marks a page as written by this crate, so that [`crate::write_report`] replaces only its own
/// reports.
pub(crate) const GENERATOR_META: &str = r#"<meta name="generator" content="myoforce-report">"#;

const CSS: &str = r#"
body { margin: 0; background: #eef0f3; color: #1d232b;
  font: 16px/1.55 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1000px; margin: 0 auto; padding: 28px 44px 64px; background: #fff;
  min-height: 100vh; box-shadow: 0 0 12px rgba(0, 0, 0, 0.08); }
h1 { font-size: 2rem; line-height: 1.25; margin: 0.2em 0 0.7em; padding-bottom: 0.3em;
  border-bottom: 3px solid #1f77b4; }
h2 { font-size: 1.45rem; line-height: 1.3; margin: 2.2em 0 0.6em; padding-bottom: 0.2em;
  border-bottom: 1px solid #d8dde3; }
nav.toc { background: #f6f8fa; border: 1px solid #e1e6eb; border-radius: 6px;
  padding: 0.5em 1.4em 0.7em; }
nav.toc h2 { font-size: 1.1rem; margin: 0.4em 0; border: 0; }
nav.toc ol { margin: 0; padding-left: 1.4em; }
nav.toc ul { margin: 0.1em 0 0.4em; padding-left: 1.2em; list-style: none; font-size: 0.93rem; }
a { color: #1a5f9e; text-decoration: none; }
a:hover { text-decoration: underline; }
p { margin: 0.6em 0; }
figure { margin: 1.6em 0; }
figure img { display: block; width: 100%; height: auto; border: 1px solid #e1e6eb;
  border-radius: 4px; }
figcaption, caption { font-size: 0.93rem; color: #47525e; }
figcaption { margin-top: 0.45em; }
.table-wrap { overflow-x: auto; margin: 1.6em 0; }
table { border-collapse: collapse; font-size: 0.95rem; }
caption { caption-side: top; text-align: left; padding-bottom: 0.45em; }
th, td { padding: 0.35em 0.9em; border-bottom: 1px solid #e1e6eb; text-align: left;
  vertical-align: top; }
thead th { background: #eef2f6; border-bottom: 2px solid #c5ced8; white-space: nowrap; }
tbody tr:nth-child(even) { background: #f9fafb; }
tbody td:first-child { white-space: nowrap; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.file { font-size: 0.85rem; margin-left: 0.5em; }
@media (max-width: 760px) { main { padding: 16px 14px 40px; } h1 { font-size: 1.6rem; } }
@media print { body { background: #fff; } main { box-shadow: none; max-width: none; }
  figure, .table-wrap { break-inside: avoid; } }
"#;

/// Escapes text for HTML element content and attribute values.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The table as CSV (RFC 4180 quoting: fields with a comma, quote or line break are quoted,
/// quotes doubled), header first.
pub fn table_csv(table: &Table) -> Result<String, std::io::Error> {
    let mut writer = csv::WriterBuilder::new()
        .flexible(true)
        .from_writer(Vec::new());
    if !table.header.is_empty() {
        writer.write_record(&table.header)?;
    }
    for row in &table.rows {
        writer.write_record(row)?;
    }
    let bytes = writer.into_inner().map_err(|e| e.into_error())?;
    String::from_utf8(bytes).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
}

fn section_anchor(index: usize) -> String {
    format!("section-{}", index + 1)
}

fn section_heading(heading: &str, index: usize) -> String {
    if heading.trim().is_empty() {
        format!("Section {}", index + 1)
    } else {
        heading.to_string()
    }
}

fn looks_numeric(cell: &str) -> bool {
    let cell = cell.trim();
    !cell.is_empty() && cell.parse::<f64>().is_ok()
}

/// The report's `index.html`: title, contents, and per section its heading, paragraphs,
/// figures (`figures/<id>.svg`) and tables (with a link to `tables/<id>.csv`). Figures and
/// tables are numbered through the report.
pub fn index_html(report: &Report) -> String {
    let title = if report.title.trim().is_empty() {
        "Report".to_string()
    } else {
        report.title.clone()
    };
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         {GENERATOR_META}\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n\
         <h1>{}</h1>\n",
        html_escape(&title),
        html_escape(&title)
    );

    // contents
    out.push_str("<nav class=\"toc\">\n<h2>Contents</h2>\n<ol>\n");
    let (mut n_fig, mut n_tab) = (0usize, 0usize);
    for (i, section) in report.sections.iter().enumerate() {
        let _ = write!(
            out,
            "<li><a href=\"#{}\">{}</a>",
            section_anchor(i),
            html_escape(&section_heading(&section.heading, i))
        );
        if !section.figures.is_empty() || !section.tables.is_empty() {
            out.push_str("\n<ul>\n");
            for figure in &section.figures {
                n_fig += 1;
                let _ = writeln!(
                    out,
                    "<li><a href=\"#figure-{}\">Figure {n_fig}. {}</a></li>",
                    html_escape(figure.id()),
                    html_escape(figure.title())
                );
            }
            for table in &section.tables {
                n_tab += 1;
                let _ = writeln!(
                    out,
                    "<li><a href=\"#table-{}\">Table {n_tab}. {}</a></li>",
                    html_escape(&table.id),
                    html_escape(&table.title)
                );
            }
            out.push_str("</ul>\n");
        }
        out.push_str("</li>\n");
    }
    out.push_str("</ol>\n</nav>\n");

    let (mut n_fig, mut n_tab) = (0usize, 0usize);
    for (i, section) in report.sections.iter().enumerate() {
        let _ = writeln!(
            out,
            "<section id=\"{}\">\n<h2>{}. {}</h2>",
            section_anchor(i),
            i + 1,
            html_escape(&section_heading(&section.heading, i))
        );
        for paragraph in &section.text {
            let _ = writeln!(out, "<p>{}</p>", html_escape(paragraph));
        }
        for figure in &section.figures {
            n_fig += 1;
            let id = html_escape(figure.id());
            let title = html_escape(figure.title());
            let _ = writeln!(
                out,
                "<figure id=\"figure-{id}\">\n<img src=\"figures/{id}.svg\" alt=\"{title}\">\n\
                 <figcaption><b>Figure {n_fig}.</b> {title}\
                 <a class=\"file\" href=\"figures/{id}.svg\">SVG</a></figcaption>\n</figure>"
            );
        }
        for table in &section.tables {
            n_tab += 1;
            let id = html_escape(&table.id);
            let _ = writeln!(
                out,
                "<div class=\"table-wrap\" id=\"table-{id}\">\n<table>\n<caption><b>Table {n_tab}.</b> {}\
                 <a class=\"file\" href=\"tables/{id}.csv\">CSV</a></caption>",
                html_escape(&table.title)
            );
            if !table.header.is_empty() {
                out.push_str("<thead><tr>");
                for cell in &table.header {
                    let _ = write!(out, "<th>{}</th>", html_escape(cell));
                }
                out.push_str("</tr></thead>\n");
            }
            out.push_str("<tbody>\n");
            for row in &table.rows {
                out.push_str("<tr>");
                for cell in row {
                    let class = if looks_numeric(cell) {
                        " class=\"num\""
                    } else {
                        ""
                    };
                    let _ = write!(out, "<td{class}>{}</td>", html_escape(cell));
                }
                out.push_str("</tr>\n");
            }
            out.push_str("</tbody>\n</table>\n</div>\n");
        }
        out.push_str("</section>\n");
    }
    out.push_str("</main>\n</body>\n</html>\n");
    out
}
