//! Drawing a [`Figure`] into a PNG file with plotters: the panels' frames
//! (ranges, mapped values, guides), axes, lines clipped to the frame, and
//! a legend in the emptiest corner.

use std::error::Error;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::font::FAMILY;
use super::layout::{Figure, Line, Panel, Pen, Scale};
use super::range::{clip_polylines, finite_bounds, padded, tick_label, y_range, ROBUST};

/// Width of every figure (px).
const WIDTH: u32 = 1000;
/// Height of a figure with one row of panels (px); figures with more rows
/// get [`ROW_HEIGHT`] per row.
const HEIGHT: u32 = 600;
/// Height of one row of panels in a figure with two or more rows (px).
const ROW_HEIGHT: u32 = 400;

/// Errors of this module; boxed plotters errors are wrapped with the file.
type Res<T> = Result<T, Box<dyn Error>>;

/// The legend corner covering the fewest drawn points (of the lines that
/// are not faint).
fn legend_corner(
    polylines: &[Vec<(f64, f64)>],
    x: (f64, f64),
    y: (f64, f64),
    entries: usize,
) -> SeriesLabelPosition {
    let w = 0.35 * (x.1 - x.0);
    let h = (0.06 + 0.07 * entries as f64).min(0.6) * (y.1 - y.0);
    let corners = [
        (SeriesLabelPosition::UpperRight, x.1 - w, y.1 - h),
        (SeriesLabelPosition::UpperLeft, x.0, y.1 - h),
        (SeriesLabelPosition::LowerRight, x.1 - w, y.0),
        (SeriesLabelPosition::LowerLeft, x.0, y.0),
    ];
    let count = |&(_, x0, y0): &(SeriesLabelPosition, f64, f64)| {
        polylines
            .iter()
            .flatten()
            .filter(|p| p.0 >= x0 && p.0 <= x0 + w && p.1 >= y0 && p.1 <= y0 + h)
            .count()
    };
    corners
        .iter()
        .min_by_key(|corner| count(corner))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0.clone())
}

/// Draws a figure into a PNG file.
pub(super) fn draw_figure(path: &Path, figure: &Figure) -> Res<()> {
    let rows = figure.rows();
    let height = if rows == 1 {
        HEIGHT
    } else {
        ROW_HEIGHT * rows as u32
    };
    let root = BitMapBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(&figure.title, (FAMILY, 26))?;
    let areas = body.split_evenly((rows, figure.columns.max(1)));
    for (panel, area) in figure.panels.iter().zip(&areas) {
        draw_panel(area, panel)?;
    }
    root.present()?;
    Ok(())
}

/// A panel ready to draw: ranges chosen, values mapped by the scale,
/// guides turned into lines, the caption completed.
struct Frame {
    /// Time range.
    x: (f64, f64),
    /// Y range, in the mapped values.
    y: (f64, f64),
    /// Lines then guides, in the mapped values.
    lines: Vec<Line>,
    /// Caption, with the clipping note if any.
    caption: String,
}

impl Panel {
    /// The frame of this panel.
    fn frame(&self) -> Frame {
        let times = self.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
        let x = match finite_bounds(times) {
            Some((lo, hi)) if hi > lo => (lo, hi),
            Some(range) => padded(range),
            None => (0.0, 1.0),
        };
        let map = |v: f64| match self.scale {
            Scale::Linear => v,
            Scale::LogAbs => v.abs().log10(),
        };
        let mut lines: Vec<Line> = self
            .lines
            .iter()
            .map(|l| Line {
                points: l.points.iter().map(|&(t, v)| (t, map(v))).collect(),
                ..l.clone()
            })
            .collect();
        let values: Vec<f64> = lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .collect();
        let guides: Vec<f64> = self.guides.iter().map(|g| map(g.0)).collect();
        let (y, clipped) = y_range(&values, &guides, self.fit);
        lines.extend(
            self.guides
                .iter()
                .zip(&guides)
                .map(|((_, label), &g)| Line {
                    label: label.clone(),
                    points: vec![(x.0, g), (x.1, g)],
                    pen: Pen::Guide,
                }),
        );
        let mut caption = self.caption.clone();
        if clipped {
            let (lo, hi) = (100.0 * ROBUST.0, 100.0 * ROBUST.1);
            let note = format!("y clipped, {lo}-{hi} %");
            caption = if caption.is_empty() {
                note
            } else {
                format!("{caption} ({note})")
            };
        }
        Frame {
            x,
            y,
            lines,
            caption,
        }
    }
}

/// Draws one panel: frame, axes, lines, guides and legend.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Res<()>
where
    DB::ErrorType: 'static,
{
    let Frame {
        x,
        y,
        lines,
        caption,
    } = panel.frame();
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(8)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(78);
    if !caption.is_empty() {
        // The largest size up to 17 px at which the caption fits the panel.
        let room = i64::from(area.dim_in_pixel().0) - 16;
        let fits = |size: &u32| {
            area.estimate_text_size(&caption, &TextStyle::from((FAMILY, f64::from(*size))))
                .is_ok_and(|(w, _)| i64::from(w) <= room)
        };
        let size = (10..=17).rev().find(fits).unwrap_or(10);
        builder.caption(&caption, (FAMILY, size));
    }
    let mut chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    let log_ticks = |v: &f64| format!("{:.0e}", 10f64.powf(*v));
    let linear_ticks = |v: &f64| tick_label(*v, (y.1 - y.0) / 10.0);
    let time_ticks = |v: &f64| tick_label(*v, (x.1 - x.0) / 10.0);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc("time t (s)")
        .y_desc(&panel.y_desc)
        .axis_desc_style((FAMILY, 16))
        .label_style((FAMILY, 13))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .x_label_formatter(&time_ticks);
    match panel.scale {
        Scale::Linear => mesh.y_label_formatter(&linear_ticks),
        Scale::LogAbs => mesh.y_label_formatter(&log_ticks),
    };
    mesh.draw()?;

    let drawn = draw_lines(&mut chart, &lines, y)?;
    let entries = lines.iter().filter(|l| !l.label.is_empty()).count();
    if entries > 0 {
        chart
            .configure_series_labels()
            .position(legend_corner(&drawn, x, y, entries))
            .margin(8)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

/// Draws lines clipped to the y range `y`, registers their legend entries,
/// and returns the polylines drawn of the lines that are not faint.
fn draw_lines<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    lines: &[Line],
    y: (f64, f64),
) -> Res<Vec<Vec<(f64, f64)>>>
where
    DB::ErrorType: 'static,
{
    let pixel = (y.1 - y.0) / f64::from(chart.plotting_area().dim_in_pixel().1.max(1));
    let mut drawn = Vec::new();
    for line in lines {
        let polylines = clip_polylines(&line.points, y);
        let style = line.pen.style();
        let strokes = (0..line.pen.passes()).flat_map(|k| {
            let shift = k as f64 * pixel;
            polylines
                .iter()
                .map(move |p| p.iter().map(move |&(t, v)| (t, v - shift)))
        });
        let anno = match line.pen.dashes() {
            None => chart
                .draw_series(strokes.map(|p| PathElement::new(p.collect::<Vec<_>>(), style)))?,
            Some((dash, gap)) => {
                chart.draw_series(strokes.map(|p| DashedPathElement::new(p, dash, gap, style)))?
            }
        };
        if !line.label.is_empty() {
            let glyph = line.pen.legend_style();
            anno.label(line.label.as_str());
            match line.pen.dashes() {
                None => anno.legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], glyph)),
                Some((dash, gap)) => anno.legend(move |(x, y)| {
                    DashedPathElement::new([(x, y), (x + 24, y)], dash / 2, gap / 2, glyph)
                }),
            };
        }
        if !matches!(line.pen, Pen::Faint(_)) {
            drawn.extend(polylines);
        }
    }
    Ok(drawn)
}
