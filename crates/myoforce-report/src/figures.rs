//! Drawing of figures as SVG with plotters' SVG backend. Text is written as SVG `<text>` in a
//! generic sans-serif family, so no font is needed to draw; the layout estimates text widths.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::stats::{box_stats, BoxStats};
use crate::{BoxFigure, Figure, LineFigure, ReportError};

/// Font sizes as plotters takes them; the SVG backend writes `size / 1.24` px.
const TITLE_SIZE: f64 = 27.0;
const AXIS_DESC_SIZE: f64 = 21.0;
const TICK_SIZE: f64 = 18.0;
const LEGEND_SIZE: f64 = 19.0;
const NOTE_SIZE: f64 = 17.0;

/// Mean width of a character of a sans-serif font (Liberation Sans, Arial, DejaVu Sans measure
/// 0.50-0.55 em for lowercase text), for estimating text widths.
const CHAR_WIDTH_EM: f64 = 0.53;

/// Most tick labels on the x and y axis.
const X_LABELS: usize = 11;
const Y_LABELS: usize = 9;

/// Height of the title strip at the top of every figure (px).
const TITLE_STRIP: u32 = 46;

/// Distinct colours (Tableau 10), paired with [`DASHES`] so that neighbouring series differ in
/// both colour and dash pattern.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Dash patterns as (dash, gap) in px; `None` is a solid line.
const DASHES: [Option<(i32, i32)>; 4] = [None, Some((10, 5)), Some((3, 4)), Some((18, 6))];

/// Colour and dash pattern of the `index`-th series of a figure.
fn series_style(index: usize) -> (RGBColor, Option<(i32, i32)>) {
    (
        PALETTE[index % PALETTE.len()],
        DASHES[(index + index / PALETTE.len()) % DASHES.len()],
    )
}

/// Pixel size of a font given in plotters' units.
fn px(size: f64) -> f64 {
    size / 1.24
}

/// Estimated width (px) of `text` in a sans-serif font of plotters size `size`.
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * CHAR_WIDTH_EM * px(size)
}

/// Splits `text` at spaces into lines of at most `max_chars` characters (a longer word stays
/// whole on its own line). An expression like `p = 6` is kept on one line.
fn wrap(text: &str, max_chars: usize) -> Vec<String> {
    let mut units: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match units.last_mut() {
            Some(last) if word == "=" || last.ends_with('=') => {
                last.push(' ');
                last.push_str(word);
            }
            _ => units.push(word.to_string()),
        }
    }
    let mut lines = Vec::new();
    let mut line = String::new();
    for unit in units {
        if !line.is_empty() && line.chars().count() + 1 + unit.chars().count() > max_chars {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&unit);
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

fn figure_error(id: &str, reason: impl Into<String>) -> ReportError {
    ReportError::Figure {
        id: id.to_string(),
        reason: reason.into(),
    }
}

/// Draws `figure` as a complete SVG document.
pub fn figure_svg(figure: &Figure) -> Result<String, ReportError> {
    match figure {
        Figure::Line(line) => line_figure_svg(line),
        Figure::Box(boxes) => box_figure_svg(boxes),
    }
}

/// Axis range around the data range `lo..=hi` with `pad` of the span added on both sides; a
/// constant (or a span too fine to place ticks on) gets a range around it, no data (lo > hi)
/// gets [0, 1].
fn padded_range(id: &str, lo: f64, hi: f64, pad: f64) -> Result<(f64, f64), ReportError> {
    if lo > hi {
        return Ok((0.0, 1.0));
    }
    let span = hi - lo;
    let half = if span <= f64::EPSILON * lo.abs().max(hi.abs()) || span < 1e-290 {
        if lo.abs() < 1e-280 {
            1.0
        } else {
            0.1 * lo.abs()
        }
    } else {
        pad * span
    };
    let (a, b) = (lo - half, hi + half);
    if !(a.is_finite() && b.is_finite()) {
        return Err(figure_error(
            id,
            format!("values from {lo:e} to {hi:e} are too large to plot"),
        ));
    }
    Ok((a, b))
}

/// Formats the ticks of an axis from `lo` to `hi` with `n_labels` labels at most: plotters puts
/// them at steps of 1, 2 or 5 times a power of ten, and every label gets the decimals of that
/// step; far from 1 in magnitude, labels are in scientific notation.
fn tick_formatter(lo: f64, hi: f64, n_labels: usize) -> impl Fn(&f64) -> String {
    let ticks = RangedCoordf64::from(lo..hi).key_points(n_labels);
    let step = match ticks.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    };
    let magnitude = lo.abs().max(hi.abs());
    let scientific = magnitude >= 1e6 || (magnitude < 1e-3 && magnitude > 0.0);
    let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) as usize;
    move |v: &f64| {
        // a tick at zero may carry rounding noise far below the step
        let v = if v.abs() < step * 1e-6 { 0.0 } else { *v };
        if scientific {
            format!("{v:.2e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

fn drawing_error<E: std::error::Error + Send + Sync>(
    id: &str,
) -> impl Fn(DrawingAreaErrorKind<E>) -> ReportError + '_ {
    move |e| figure_error(id, format!("drawing failed: {e}"))
}

type Root<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The title's lines, wrapped to the figure's width.
fn title_lines(title: &str, width: u32) -> Vec<String> {
    let max_chars = ((width as f64 - 40.0) / (CHAR_WIDTH_EM * 1.08 * px(TITLE_SIZE))) as usize;
    wrap(title, max_chars.max(10))
}

/// Height (px) of the strip the title's lines take at the top of a figure.
fn title_strip(lines: &[String]) -> u32 {
    TITLE_STRIP + (lines.len().max(1) as u32 - 1) * (px(TITLE_SIZE) * 1.2).round() as u32
}

fn draw_title(root: &Root, id: &str, lines: &[String], width: u32) -> Result<(), ReportError> {
    let style = TextStyle::from(
        ("sans-serif", TITLE_SIZE)
            .into_font()
            .style(FontStyle::Bold),
    )
    .color(&BLACK)
    .pos(Pos::new(HPos::Center, VPos::Center));
    let line_h = (px(TITLE_SIZE) * 1.2).round() as i32;
    for (k, line) in lines.iter().enumerate() {
        root.draw(&Text::new(
            line.clone(),
            (
                width as i32 / 2,
                TITLE_STRIP as i32 / 2 + 2 + k as i32 * line_h,
            ),
            style.clone(),
        ))
        .map_err(drawing_error(id))?;
    }
    Ok(())
}

/// Font size of the axis descriptions: the standard one, smaller where the longer one would
/// not fit along `room` px.
fn axis_desc_size(x_label: &str, y_label: &str, x_room: f64, y_room: f64) -> f64 {
    let fit = |label: &str, room: f64| {
        let chars = label.chars().count().max(1) as f64;
        room / (chars * CHAR_WIDTH_EM) * 1.24
    };
    AXIS_DESC_SIZE
        .min(fit(x_label, x_room))
        .min(fit(y_label, y_room))
        .max(15.0)
}

/// A centred grey note in the plotting area, e.g. where there is nothing to draw.
fn draw_note(root: &Root, id: &str, text: &str, at: (i32, i32)) -> Result<(), ReportError> {
    let style = TextStyle::from(
        ("sans-serif", NOTE_SIZE)
            .into_font()
            .style(FontStyle::Italic),
    )
    .color(&RGBColor(90, 90, 90))
    .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw(&Text::new(text.to_string(), at, style))
        .map_err(drawing_error(id))
}

/// Draws a polyline in pixel coordinates, solid or dashed.
fn draw_pixel_path(
    root: &Root,
    id: &str,
    points: Vec<(i32, i32)>,
    style: ShapeStyle,
    dash: Option<(i32, i32)>,
) -> Result<(), ReportError> {
    match dash {
        None => root.draw(&PathElement::new(points, style)),
        Some((on, off)) => root.draw(&DashedPathElement::new(points, on, off, style)),
    }
    .map_err(drawing_error(id))
}

/// Runs of consecutive points whose x and y are both finite; NaN leaves a gap in a curve.
fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        if xi.is_finite() && yi.is_finite() {
            run.push((xi, yi));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// A chart on `f64` axes in an SVG drawing.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Refuses a line figure that cannot be drawn: no series, a series whose x and y differ in
/// length, a stance end that is not finite.
fn check_line_figure(fig: &LineFigure) -> Result<(), ReportError> {
    let id = fig.id.as_str();
    if fig.series.is_empty() {
        return Err(figure_error(id, "has no series to draw"));
    }
    for s in &fig.series {
        if s.x.len() != s.y.len() {
            return Err(figure_error(
                id,
                format!(
                    "series '{}' has {} x values but {} y values",
                    s.label,
                    s.x.len(),
                    s.y.len()
                ),
            ));
        }
    }
    if let Some(se) = fig.stance_end {
        if !se.is_finite() {
            return Err(figure_error(id, format!("stance_end is {se}")));
        }
    }
    Ok(())
}

/// The smallest and largest x and y of the points of `runs` as (x_lo, x_hi, y_lo, y_hi);
/// without points, lo > hi.
fn data_bounds(runs: &[Vec<Vec<(f64, f64)>>]) -> (f64, f64, f64, f64) {
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in runs.iter().flatten().flatten() {
        x_lo = x_lo.min(x);
        x_hi = x_hi.max(x);
        y_lo = y_lo.min(y);
        y_hi = y_hi.max(y);
    }
    (x_lo, x_hi, y_lo, y_hi)
}

/// Width (px) of a legend row's line sample.
const SAMPLE_W: i32 = 38;
/// Widest a line figure's legend gets (px).
const LEGEND_MAX_W: f64 = 300.0;

/// A line figure's legend: one row per series, its label wrapped to the legend's width.
struct Legend {
    /// Each series' label, line by line.
    lines: Vec<Vec<String>>,
    /// Width (px) of the legend's column at the figure's right.
    width: u32,
    /// Height (px) of a label line, and the gap between rows.
    line_h: i32,
    row_gap: i32,
    /// Height (px) of all rows.
    height: i32,
}

fn legend_layout(fig: &LineFigure) -> Legend {
    let label_room = LEGEND_MAX_W - SAMPLE_W as f64 - 24.0;
    let max_chars = (label_room / (CHAR_WIDTH_EM * px(LEGEND_SIZE)))
        .floor()
        .max(8.0) as usize;
    let lines: Vec<Vec<String>> = fig
        .series
        .iter()
        .map(|s| wrap(&s.label, max_chars))
        .collect();
    let widest = lines
        .iter()
        .flatten()
        .map(|l| text_width(l, LEGEND_SIZE))
        .fold(0.0, f64::max);
    let width = (widest + SAMPLE_W as f64 + 34.0).clamp(130.0, LEGEND_MAX_W) as u32;
    let line_h = (px(LEGEND_SIZE) * 1.25).round() as i32;
    let row_gap = 8;
    let height: i32 = lines
        .iter()
        .map(|l| l.len() as i32 * line_h + row_gap)
        .sum();
    Legend {
        lines,
        width,
        line_h,
        row_gap,
        height,
    }
}

/// Estimated width (px) of the widest y tick label of an axis from `y0` to `y1`.
fn y_tick_width(fmt_y: &impl Fn(&f64) -> String, y0: f64, y1: f64) -> f64 {
    [y0, y1, (y0 + y1) / 2.0]
        .iter()
        .map(|v| text_width(&fmt_y(v), TICK_SIZE))
        .fold(0.0, f64::max)
}

/// A line figure: every series as a curve, a legend to the right of the plot (never over the
/// data) and, where `stance_end` is given, the stance phase shaded with both phases labelled
/// above the plot.
pub fn line_figure_svg(fig: &LineFigure) -> Result<String, ReportError> {
    let id = fig.id.as_str();
    check_line_figure(fig)?;
    let runs: Vec<Vec<Vec<(f64, f64)>>> =
        fig.series.iter().map(|s| finite_runs(&s.x, &s.y)).collect();
    let (x_lo, x_hi, y_lo, y_hi) = data_bounds(&runs);
    let has_data = x_lo <= x_hi;
    let (x0, x1) = padded_range(id, x_lo, x_hi, 0.0)?;
    let (y0, y1) = padded_range(id, y_lo, y_hi, 0.06)?;
    let legend = legend_layout(fig);

    let width = 960u32;
    let title = title_lines(&fig.title, width);
    let strip = title_strip(&title);
    let height = (540 + strip - TITLE_STRIP).max(strip + 40 + legend.height as u32 + 20);
    let desc_size = axis_desc_size(
        &fig.x_label,
        &fig.y_label,
        (width - legend.width) as f64 - 120.0,
        (height - strip) as f64 - 120.0,
    );

    let fmt_x = tick_formatter(x0, x1, X_LABELS);
    let fmt_y = tick_formatter(y0, y1, Y_LABELS);
    let y_tick_w = y_tick_width(&fmt_y, y0, y1);

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing_error(id))?;
        draw_title(&root, id, &title, width)?;
        let body = root.margin(strip, 0, 0, 0);
        let (plot_area, _legend_area) = body.split_horizontally(width - legend.width);

        let top_margin = if fig.stance_end.is_some() { 34 } else { 14 };
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_top(top_margin)
            .margin_right(18)
            .margin_left(10)
            .margin_bottom(8)
            .x_label_area_size(58)
            .y_label_area_size((y_tick_w + 52.0).round() as u32)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing_error(id))?;

        if let Some(se) = fig.stance_end {
            draw_stance_band(&mut chart, id, se, (x0, x1), (y0, y1))?;
        }

        chart
            .configure_mesh()
            .x_desc(fig.x_label.as_str())
            .y_desc(fig.y_label.as_str())
            .x_labels(X_LABELS)
            .y_labels(Y_LABELS)
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&fmt_y)
            .label_style(("sans-serif", TICK_SIZE))
            .axis_desc_style(("sans-serif", desc_size))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK.mix(0.8))
            .draw()
            .map_err(drawing_error(id))?;

        let (px_x, px_y) = chart.plotting_area().get_pixel_range();
        let plot_top = px_y.start;
        if let Some(se) = fig.stance_end {
            draw_phase_labels(&root, &chart, id, se, (x0, x1), y0)?;
        }
        draw_curves(&root, &chart, id, &runs)?;
        if !has_data {
            draw_note(
                &root,
                id,
                "no finite data to draw",
                ((px_x.start + px_x.end) / 2, (px_y.start + px_y.end) / 2),
            )?;
        }
        // legend, top-aligned with the plot
        let legend_x = (width - legend.width) as i32 + 6;
        draw_legend(&root, id, &legend, (legend_x, plot_top + 4))?;
        root.present().map_err(drawing_error(id))?;
    }
    Ok(svg)
}

/// Shades the stance phase, from the x axis' start to `se`, over the plot's height.
fn draw_stance_band(
    chart: &mut Chart,
    id: &str,
    se: f64,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), ReportError> {
    let band_end = se.clamp(x0, x1);
    if band_end > x0 {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (band_end, y1)],
                RGBColor(70, 110, 160).mix(0.10).filled(),
            )))
            .map_err(drawing_error(id))?;
    }
    Ok(())
}

/// A dashed line where stance ends and the labels "stance" and "swing" above the plot, each
/// centred over its phase.
fn draw_phase_labels(
    root: &Root,
    chart: &Chart,
    id: &str,
    se: f64,
    (x0, x1): (f64, f64),
    y0: f64,
) -> Result<(), ReportError> {
    let (_, px_y) = chart.plotting_area().get_pixel_range();
    let phase_style = TextStyle::from(("sans-serif", LEGEND_SIZE).into_font())
        .color(&RGBColor(50, 70, 100))
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    if se > x0 && se < x1 {
        let (sx, _) = chart.backend_coord(&(se, y0));
        draw_pixel_path(
            root,
            id,
            vec![(sx, px_y.start), (sx, px_y.end)],
            RGBColor(50, 70, 100).mix(0.7).stroke_width(1),
            Some((6, 4)),
        )?;
    }
    let label_y = px_y.start - 8;
    if se > x0 {
        let (a, _) = chart.backend_coord(&(x0, y0));
        let (b, _) = chart.backend_coord(&(se.min(x1), y0));
        root.draw(&Text::new(
            "stance",
            ((a + b) / 2, label_y),
            phase_style.clone(),
        ))
        .map_err(drawing_error(id))?;
    }
    if se < x1 {
        let (a, _) = chart.backend_coord(&(se.max(x0), y0));
        let (b, _) = chart.backend_coord(&(x1, y0));
        root.draw(&Text::new("swing", ((a + b) / 2, label_y), phase_style))
            .map_err(drawing_error(id))?;
    }
    Ok(())
}

/// Every series' runs of finite points as curves in the series' style; a run of one point as
/// a dot.
fn draw_curves(
    root: &Root,
    chart: &Chart,
    id: &str,
    runs: &[Vec<Vec<(f64, f64)>>],
) -> Result<(), ReportError> {
    for (i, series_runs) in runs.iter().enumerate() {
        let (colour, dash) = series_style(i);
        let style = colour.stroke_width(2);
        for run in series_runs {
            let pixels: Vec<(i32, i32)> = run.iter().map(|p| chart.backend_coord(p)).collect();
            if pixels.len() == 1 {
                root.draw(&Circle::new(pixels[0], 3, colour.filled()))
                    .map_err(drawing_error(id))?;
            } else {
                draw_pixel_path(root, id, pixels, style, dash)?;
            }
        }
    }
    Ok(())
}

/// The legend's rows from `(x, y)` (px) down: each series' line sample and its label.
fn draw_legend(
    root: &Root,
    id: &str,
    legend: &Legend,
    (legend_x, top): (i32, i32),
) -> Result<(), ReportError> {
    let line_h = legend.line_h;
    let mut y = top;
    let label_style = TextStyle::from(("sans-serif", LEGEND_SIZE).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, lines) in legend.lines.iter().enumerate() {
        let (colour, dash) = series_style(i);
        let mid = y + line_h / 2;
        draw_pixel_path(
            root,
            id,
            vec![(legend_x, mid), (legend_x + SAMPLE_W, mid)],
            colour.stroke_width(2),
            dash,
        )?;
        for (k, line) in lines.iter().enumerate() {
            root.draw(&Text::new(
                line.clone(),
                (legend_x + SAMPLE_W + 8, mid + k as i32 * line_h),
                label_style.clone(),
            ))
            .map_err(drawing_error(id))?;
        }
        y += lines.len() as i32 * line_h + legend.row_gap;
    }
    Ok(())
}

/// Each group's sample count as written under its label: "n = N", with "(+K NaN)" where
/// samples are not finite.
fn group_counts(fig: &BoxFigure, stats: &[Option<BoxStats>]) -> Vec<String> {
    fig.groups
        .iter()
        .zip(stats)
        .map(|((_, samples), s)| match s {
            Some(s) if s.non_finite > 0 => format!("n = {} (+{} NaN)", s.n, s.non_finite),
            Some(s) => format!("n = {}", s.n),
            None if samples.is_empty() => "n = 0".to_string(),
            None => format!("n = 0 (+{} NaN)", samples.len()),
        })
        .collect()
}

/// A box figure: per group a box from q1 to q3 with the median, whiskers to the last samples
/// within 1.5 IQR and the outliers as circles; each group's label and sample count below the
/// x axis. A group without finite samples is marked "no data".
pub fn box_figure_svg(fig: &BoxFigure) -> Result<String, ReportError> {
    let id = fig.id.as_str();
    if fig.groups.is_empty() {
        return Err(figure_error(id, "has no groups to draw"));
    }
    let stats: Vec<Option<BoxStats>> = fig.groups.iter().map(|(_, s)| box_stats(s)).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in stats.iter().flatten() {
        lo = lo.min(s.min);
        hi = hi.max(s.max);
    }
    let (y0, y1) = padded_range(id, lo, hi, 0.06)?;
    let n_groups = fig.groups.len();
    let width = 960u32.max(160 + 80 * n_groups as u32);
    let title = title_lines(&fig.title, width);
    let strip = title_strip(&title);
    let height = 560 + strip - TITLE_STRIP;

    let fmt_y = tick_formatter(y0, y1, Y_LABELS);
    let y_area = (y_tick_width(&fmt_y, y0, y1) + 52.0).round() as u32;
    let (margin_left, margin_right) = (10u32, 24u32);
    let slot_px = (width - y_area - margin_left - margin_right) as f64 / n_groups as f64;
    let max_chars = ((slot_px - 10.0) / (CHAR_WIDTH_EM * px(TICK_SIZE)))
        .floor()
        .max(4.0) as usize;
    let labels: Vec<Vec<String>> = fig
        .groups
        .iter()
        .map(|(label, _)| wrap(label, max_chars))
        .collect();
    let counts = group_counts(fig, &stats);
    let label_line_h = (px(TICK_SIZE) * 1.25).round() as i32;
    let max_label_lines = labels.iter().map(Vec::len).max().unwrap_or(1) as i32;
    let x_area = (12 + (max_label_lines + 1) * label_line_h + 34) as u32;
    let desc_size = axis_desc_size(
        &fig.x_label,
        &fig.y_label,
        (width - y_area) as f64 - 60.0,
        (height - strip - x_area) as f64 - 40.0,
    );

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing_error(id))?;
        draw_title(&root, id, &title, width)?;
        let body = root.margin(strip, 0, 0, 0);
        let mut chart = ChartBuilder::on(&body)
            .margin_top(14)
            .margin_right(margin_right)
            .margin_left(margin_left)
            .margin_bottom(8)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(0.0..n_groups as f64, y0..y1)
            .map_err(drawing_error(id))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .x_desc(fig.x_label.as_str())
            .y_desc(fig.y_label.as_str())
            .y_labels(Y_LABELS)
            .y_label_formatter(&fmt_y)
            .label_style(("sans-serif", TICK_SIZE))
            .axis_desc_style(("sans-serif", desc_size))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK.mix(0.8))
            .draw()
            .map_err(drawing_error(id))?;
        let (_, px_y) = chart.plotting_area().get_pixel_range();
        for (i, s) in stats.iter().enumerate() {
            let c = i as f64 + 0.5;
            let (cx, _) = chart.backend_coord(&(c, y0));
            draw_group_label(&root, id, &labels[i], &counts[i], (cx, px_y.end + 10))?;
            match s {
                Some(s) => draw_box(&root, &chart, id, c, s)?,
                None => draw_note(&root, id, "no data", (cx, (px_y.start + px_y.end) / 2))?,
            }
        }
        root.present().map_err(drawing_error(id))?;
    }
    Ok(svg)
}

/// A group's label, line by line, and its sample count under it, centred at `(cx, top)` (px).
fn draw_group_label(
    root: &Root,
    id: &str,
    label: &[String],
    count: &str,
    (cx, top): (i32, i32),
) -> Result<(), ReportError> {
    let label_style = TextStyle::from(("sans-serif", TICK_SIZE).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    let count_style = TextStyle::from(("sans-serif", TICK_SIZE * 0.85).into_font())
        .color(&RGBColor(90, 90, 90))
        .pos(Pos::new(HPos::Center, VPos::Top));
    let label_line_h = (px(TICK_SIZE) * 1.25).round() as i32;
    let mut ty = top;
    for line in label {
        root.draw(&Text::new(line.clone(), (cx, ty), label_style.clone()))
            .map_err(drawing_error(id))?;
        ty += label_line_h;
    }
    root.draw(&Text::new(count.to_string(), (cx, ty), count_style))
        .map_err(drawing_error(id))
}

/// One group's box at x = `c`: whiskers with caps, the box from q1 to q3 filled and outlined,
/// the median, a dot where there is one sample, the outliers as circles.
fn draw_box(root: &Root, chart: &Chart, id: &str, c: f64, s: &BoxStats) -> Result<(), ReportError> {
    let box_colour = RGBColor(31, 119, 180);
    let fill = RGBColor(31, 119, 180).mix(0.22).filled();
    let outline = box_colour.stroke_width(2);
    let px_at = |x: f64, y: f64| chart.backend_coord(&(x, y));
    let (half, cap) = (0.28, 0.12);
    // whiskers with caps
    for (from, to) in [(s.q1, s.whisker_low), (s.q3, s.whisker_high)] {
        if to != from {
            root.draw(&PathElement::new(
                vec![px_at(c, from), px_at(c, to)],
                box_colour.stroke_width(1),
            ))
            .map_err(drawing_error(id))?;
        }
        root.draw(&PathElement::new(
            vec![px_at(c - cap, to), px_at(c + cap, to)],
            box_colour.stroke_width(2),
        ))
        .map_err(drawing_error(id))?;
    }
    root.draw(&Rectangle::new(
        [px_at(c - half, s.q3), px_at(c + half, s.q1)],
        fill,
    ))
    .map_err(drawing_error(id))?;
    root.draw(&Rectangle::new(
        [px_at(c - half, s.q3), px_at(c + half, s.q1)],
        outline,
    ))
    .map_err(drawing_error(id))?;
    root.draw(&PathElement::new(
        vec![px_at(c - half, s.median), px_at(c + half, s.median)],
        RGBColor(200, 40, 30).stroke_width(3),
    ))
    .map_err(drawing_error(id))?;
    if s.n == 1 {
        root.draw(&Circle::new(px_at(c, s.median), 4, box_colour.filled()))
            .map_err(drawing_error(id))?;
    }
    for &o in &s.outliers {
        root.draw(&Circle::new(px_at(c, o), 4, BLACK.stroke_width(1)))
            .map_err(drawing_error(id))?;
    }
    Ok(())
}
