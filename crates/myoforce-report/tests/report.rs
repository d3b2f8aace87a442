//! Drawing and writing of reports: SVG content, page links, CSV quoting, errors, statistics.

use std::fs;
use std::path::Path;

use myoforce_report::{
    box_figure_svg, box_stats, index_html, line_figure_svg, quantile_sorted, table_csv,
    write_report, BoxFigure, Figure, LineFigure, Report, ReportError, Section, Series, Table,
};

fn gait_figure(id: &str, n_series: usize) -> LineFigure {
    let x: Vec<f64> = (0..=100).map(f64::from).collect();
    LineFigure {
        id: id.into(),
        title: "Hip contact force <resultant> & components".into(),
        x_label: "gait cycle (%)".into(),
        y_label: "hip contact force (BW)".into(),
        series: (0..n_series)
            .map(|k| Series {
                label: format!("criterion {k} \"p = {}\"", k + 2),
                x: x.clone(),
                y: x.iter()
                    .map(|t| (t / 10.0 + k as f64).sin() + k as f64)
                    .collect(),
            })
            .collect(),
        stance_end: Some(60.0),
    }
}

fn box_figure(id: &str) -> BoxFigure {
    BoxFigure {
        id: id.into(),
        title: "Peak force difference".into(),
        x_label: "criterion".into(),
        y_label: "relative difference (%)".into(),
        groups: vec![
            ("squared stresses".into(), (1..=9).map(f64::from).collect()),
            ("min/max".into(), vec![1.0, 2.0, 3.0, 4.0, 100.0]),
            ("single".into(), vec![2.5]),
            ("empty".into(), vec![]),
            ("failed".into(), vec![f64::NAN, f64::NAN]),
        ],
    }
}

fn table(id: &str) -> Table {
    Table {
        id: id.into(),
        title: "Peaks, with \"quoted\" text".into(),
        header: vec!["criterion".into(), "peak (BW)".into(), "note".into()],
        rows: vec![
            vec!["sum, squared".into(), "3.28".into(), "says \"hi\"".into()],
            vec!["min/max".into(), "3.08".into(), "two\nlines".into()],
            vec!["  padded  ".into(), "".into(), "a;b\r\nc".into()],
        ],
    }
}

fn sample_report() -> Report {
    Report {
        title: "Study <one> & two".into(),
        sections: vec![
            Section {
                heading: "Forces".into(),
                text: vec!["Paragraph with <script>alert(1)</script> & more.".into()],
                figures: vec![
                    Figure::Line(gait_figure("hip-force", 3)),
                    Figure::Box(box_figure("peaks_box")),
                ],
                tables: vec![table("peaks")],
            },
            Section {
                heading: "More".into(),
                text: vec![],
                figures: vec![Figure::Line(gait_figure("knee", 10))],
                tables: vec![table("more-peaks")],
            },
        ],
    }
}

/// All text content of the SVG's `<text>` elements; fails if the SVG is not well-formed XML.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        // plotters writes the text on a line of its own; SVG collapses that white space
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn assert_has_text(texts: &[String], wanted: &str) {
    assert!(
        texts.iter().any(|t| t == wanted),
        "no <text> '{wanted}' among {texts:?}"
    );
}

#[test]
fn line_figure_svg_has_title_axis_labels_legend_and_phases() {
    let fig = gait_figure("hip", 4);
    let texts = svg_texts(&line_figure_svg(&fig).unwrap());
    assert_has_text(&texts, &fig.title);
    assert_has_text(&texts, &fig.x_label);
    assert_has_text(&texts, &fig.y_label);
    for s in &fig.series {
        assert_has_text(&texts, &s.label);
    }
    assert_has_text(&texts, "stance");
    assert_has_text(&texts, "swing");

    let no_phases = LineFigure {
        stance_end: None,
        ..fig
    };
    let texts = svg_texts(&line_figure_svg(&no_phases).unwrap());
    assert!(!texts.iter().any(|t| t == "stance" || t == "swing"));
}

#[test]
fn many_series_get_distinct_colours() {
    // without phases, grid and axes are the only other strokes, all black with some opacity
    let fig = LineFigure {
        stance_end: None,
        ..gait_figure("many", 10)
    };
    let svg = line_figure_svg(&fig).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let mut strokes: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| n.attribute("stroke"))
        .filter(|&stroke| stroke != "#000000")
        .collect();
    strokes.sort();
    strokes.dedup();
    assert_eq!(strokes.len(), 10, "strokes {strokes:?}");
    let texts = svg_texts(&svg);
    for s in &fig.series {
        assert_has_text(&texts, &s.label);
    }
}

#[test]
fn box_figure_svg_has_labels_and_handles_small_groups() {
    let fig = box_figure("box");
    let texts = svg_texts(&box_figure_svg(&fig).unwrap());
    assert_has_text(&texts, &fig.title);
    assert_has_text(&texts, &fig.x_label);
    assert_has_text(&texts, &fig.y_label);
    for (label, _) in &fig.groups {
        assert_has_text(&texts, label);
    }
    assert_has_text(&texts, "n = 9");
    assert_has_text(&texts, "n = 1");
    assert_has_text(&texts, "n = 0");
    assert_has_text(&texts, "n = 0 (+2 NaN)");
    assert_has_text(&texts, "no data");
}

#[test]
fn awkward_line_data_is_drawn_without_error() {
    let mut fig = gait_figure("odd", 1);
    let cases: Vec<(&str, Vec<f64>, Vec<f64>)> = vec![
        ("empty", vec![], vec![]),
        ("all NaN", vec![0.0, 1.0], vec![f64::NAN, f64::NAN]),
        ("constant", vec![0.0, 50.0, 100.0], vec![2.0; 3]),
        ("zero", vec![0.0, 50.0, 100.0], vec![0.0; 3]),
        ("one point", vec![30.0], vec![1.5]),
        (
            "gap",
            vec![0.0, 1.0, 2.0, 3.0],
            vec![1.0, f64::NAN, 2.0, f64::INFINITY],
        ),
    ];
    for (label, x, y) in cases {
        fig.series = vec![Series {
            label: label.into(),
            x,
            y,
        }];
        let texts = svg_texts(&line_figure_svg(&fig).unwrap_or_else(|e| panic!("{label}: {e}")));
        assert_has_text(&texts, label);
    }
}

fn figure_error_of(result: Result<impl Sized, ReportError>) -> (String, String) {
    match result {
        Err(ReportError::Figure { id, reason }) => (id, reason),
        Err(e) => panic!("expected a figure error, got {e}"),
        Ok(_) => panic!("expected a figure error, got success"),
    }
}

#[test]
fn mismatched_series_lengths_are_an_error_naming_figure_and_series() {
    let mut fig = gait_figure("hip-force", 2);
    fig.series[1].y.pop();
    let (id, reason) = figure_error_of(line_figure_svg(&fig));
    assert_eq!(id, "hip-force");
    assert!(reason.contains(&fig.series[1].label), "{reason}");
    assert!(reason.contains("101") && reason.contains("100"), "{reason}");

    let mut report = sample_report();
    report.sections[1].figures = vec![Figure::Line(fig)];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let (id, _) = figure_error_of(write_report(&report, &out));
    assert_eq!(id, "hip-force");
    assert!(!out.exists(), "nothing is written for a failed report");
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no staging folder is left"
    );
}

#[test]
fn unusable_figures_are_errors() {
    let mut fig = gait_figure("nothing", 0);
    assert_eq!(figure_error_of(line_figure_svg(&fig)).0, "nothing");
    fig = gait_figure("nan-stance", 1);
    fig.stance_end = Some(f64::NAN);
    assert_eq!(figure_error_of(line_figure_svg(&fig)).0, "nan-stance");
    fig = gait_figure("huge", 1);
    fig.series[0].y = vec![-1e308; 101];
    fig.series[0].y[3] = 1e308;
    assert_eq!(figure_error_of(line_figure_svg(&fig)).0, "huge");
    fig.series[0].y = vec![f64::MAX; 101];
    assert_eq!(figure_error_of(line_figure_svg(&fig)).0, "huge");
    let mut boxes = box_figure("no-groups");
    boxes.groups.clear();
    assert_eq!(figure_error_of(box_figure_svg(&boxes)).0, "no-groups");
}

#[test]
fn duplicate_and_unsafe_ids_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");

    let mut report = sample_report();
    report.sections[1]
        .figures
        .push(Figure::Line(gait_figure("Hip-Force", 1)));
    let (id, reason) = figure_error_of(write_report(&report, &out));
    assert_eq!(id, "Hip-Force");
    assert!(
        reason.contains("twice") && reason.contains("hip-force"),
        "{reason}"
    );

    for bad in ["", "../escape", "a b", "fig.svg", "CON", &"x".repeat(101)] {
        let mut report = sample_report();
        report.sections[0]
            .figures
            .push(Figure::Line(gait_figure(bad, 1)));
        let (id, _) = figure_error_of(write_report(&report, &out));
        assert_eq!(id, bad);
    }

    let mut report = sample_report();
    report.sections[1].tables.push(table("peaks"));
    match write_report(&report, &out) {
        Err(ReportError::Io { path, source }) => {
            assert_eq!(source.kind(), std::io::ErrorKind::InvalidInput);
            assert!(path.ends_with("tables/peaks.csv"), "{}", path.display());
            assert!(source.to_string().contains("twice"), "{source}");
        }
        other => panic!("expected an input error, got {other:?}"),
    }

    let mut report = sample_report();
    report.sections[0].tables[0].id = "a/b".into();
    assert!(matches!(
        write_report(&report, &out),
        Err(ReportError::Io { .. })
    ));

    let mut report = sample_report();
    report.sections[0].tables[0].rows[1].pop();
    match write_report(&report, &out) {
        Err(ReportError::Io { source, .. }) => {
            assert!(source.to_string().contains("row 2 has 2 cells"), "{source}")
        }
        other => panic!("expected an input error, got {other:?}"),
    }
    assert!(!out.exists());
}

#[test]
fn csv_round_trips_quoting() {
    let t = table("peaks");
    let text = table_csv(&t).unwrap();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    let records: Vec<Vec<String>> = reader
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect();
    let mut expected = vec![t.header.clone()];
    expected.extend(t.rows.iter().cloned());
    assert_eq!(records, expected);
    // RFC 4180: quotes doubled inside a quoted field
    assert!(text.contains(r#""says ""hi""""#), "{text}");
    assert!(text.contains("\"sum, squared\""), "{text}");
}

#[test]
fn written_report_references_every_figure_and_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let report = sample_report();
    let index = write_report(&report, &out).unwrap();
    assert_eq!(index, out.join("index.html"));
    let html = fs::read_to_string(&index).unwrap();

    for section in &report.sections {
        for figure in &section.figures {
            let file = format!("figures/{}.svg", figure.id());
            assert!(html.contains(&format!("<img src=\"{file}\"")), "{file}");
            assert!(html.contains(&format!("href=\"#figure-{}\"", figure.id())));
            let svg = fs::read_to_string(out.join(&file)).unwrap();
            assert_has_text(&svg_texts(&svg), figure.title());
        }
        for table in &section.tables {
            let file = format!("tables/{}.csv", table.id);
            assert!(html.contains(&format!("href=\"{file}\"")), "{file}");
            assert!(html.contains(&format!("href=\"#table-{}\"", table.id)));
            assert_eq!(
                fs::read_to_string(out.join(&file)).unwrap(),
                table_csv(table).unwrap()
            );
            assert!(html.contains("<td class=\"num\">3.28</td>"));
        }
        assert!(html.contains(&section.heading));
    }
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt; &amp; more."));
    assert!(!html.contains("<script>"));
    assert!(html.contains("<title>Study &lt;one&gt; &amp; two</title>"));
    // self-contained: nothing fetched from a network
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert_eq!(html, index_html(&report));

    // every local reference of the page exists
    for reference in html
        .split("src=\"")
        .skip(1)
        .chain(html.split("href=\"").skip(1))
    {
        let target = &reference[..reference.find('"').unwrap()];
        if !target.starts_with('#') {
            assert!(out.join(target).is_file(), "missing {target}");
        }
    }
}

fn files_under(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(files_under(&path));
        } else {
            files.push(path.strip_prefix(dir).unwrap().display().to_string());
        }
    }
    files.sort();
    files
}

#[test]
fn a_report_replaces_its_predecessor_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    write_report(&sample_report(), &out).unwrap();
    assert!(out.join("figures/knee.svg").is_file());

    let mut smaller = sample_report();
    smaller.sections.pop();
    write_report(&smaller, &out).unwrap();
    assert!(
        !out.join("figures/knee.svg").exists(),
        "the old report is gone"
    );
    assert!(out.join("figures/hip-force.svg").is_file());
    let before = files_under(&out);
    let html_before = fs::read_to_string(out.join("index.html")).unwrap();

    let mut broken = sample_report();
    if let Figure::Line(f) = &mut broken.sections[1].figures[0] {
        f.series[0].x.push(101.0);
    }
    assert!(write_report(&broken, &out).is_err());
    assert_eq!(
        files_under(&out),
        before,
        "a failed write leaves the report as it was"
    );
    assert_eq!(
        fs::read_to_string(out.join("index.html")).unwrap(),
        html_before
    );
    let siblings: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(siblings.len(), 1, "no staging or old folder is left");

    // a folder that is not a report is never replaced
    let other = dir.path().join("notes");
    fs::create_dir(&other).unwrap();
    fs::write(other.join("todo.txt"), "keep me").unwrap();
    assert!(matches!(
        write_report(&smaller, &other),
        Err(ReportError::Io { .. })
    ));
    assert_eq!(
        fs::read_to_string(other.join("todo.txt")).unwrap(),
        "keep me"
    );
    // an empty folder is
    let empty = dir.path().join("empty");
    fs::create_dir(&empty).unwrap();
    write_report(&smaller, &empty).unwrap();
    assert!(empty.join("index.html").is_file());
}

#[test]
fn quartiles_of_closed_form_samples() {
    let s = box_stats(&[9.0, 1.0, 8.0, 2.0, 7.0, 3.0, 6.0, 4.0, 5.0]).unwrap();
    assert_eq!((s.q1, s.median, s.q3), (3.0, 5.0, 7.0));
    assert_eq!((s.whisker_low, s.whisker_high), (1.0, 9.0));
    assert!(s.outliers.is_empty());

    // n = 4: h = 3 p, so q1 = x0 + 0.75 (x1 - x0)
    let s = box_stats(&[4.0, 1.0, 3.0, 2.0]).unwrap();
    assert_eq!((s.q1, s.median, s.q3), (1.75, 2.5, 3.25));

    // x_i = a + b i, i = 0..n: the quantile p is a + b (n - 1) p exactly where that is a
    // multiple of 1/4 of b
    for n in 2..60usize {
        let (a, b) = (-3.0, 0.5);
        let sample: Vec<f64> = (0..n).rev().map(|i| a + b * i as f64).collect();
        let s = box_stats(&sample).unwrap();
        for (got, p) in [(s.q1, 0.25), (s.median, 0.5), (s.q3, 0.75)] {
            let want = a + b * (n - 1) as f64 * p;
            assert!((got - want).abs() < 1e-12, "n {n} p {p}: {got} vs {want}");
        }
        assert_eq!((s.min, s.max), (a, a + b * (n - 1) as f64));
        assert!(s.outliers.is_empty(), "a uniform grid has no outliers");
    }

    // Tukey fences: q1 = 2, q3 = 4, IQR = 2, fences -1 and 7
    let s = box_stats(&[1.0, 2.0, 3.0, 4.0, 100.0, f64::NAN]).unwrap();
    assert_eq!((s.q1, s.median, s.q3, s.iqr()), (2.0, 3.0, 4.0, 2.0));
    assert_eq!((s.whisker_low, s.whisker_high), (1.0, 4.0));
    assert_eq!(s.outliers, vec![100.0]);
    assert_eq!((s.n, s.non_finite), (5, 1));

    // a quartile beyond the last sample inside its fence: the whisker has zero length
    // x = 0, 10, 10, 10: q1 = 7.5, q3 = 10, lower fence 3.75, so 0 is an outlier
    let s = box_stats(&[0.0, 10.0, 10.0, 10.0]).unwrap();
    assert_eq!(
        (s.q1, s.whisker_low, s.outliers.clone()),
        (7.5, 7.5, vec![0.0])
    );

    let s = box_stats(&[2.5]).unwrap();
    assert_eq!(
        (s.q1, s.median, s.q3, s.whisker_low, s.whisker_high),
        (2.5, 2.5, 2.5, 2.5, 2.5)
    );
    assert!(box_stats(&[]).is_none());
    assert!(box_stats(&[f64::NAN, f64::INFINITY]).is_none());
    assert_eq!(quantile_sorted(&[1.0, 2.0], 1.5), None);
    assert_eq!(quantile_sorted(&[1.0, 2.0], 1.0), Some(2.0));
}
