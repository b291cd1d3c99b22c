//! A figure described as data: a [`Figure`] of [`Panel`]s of [`Line`]s
//! drawn with a [`Pen`], and the choices of a panel (scale, range, zoom,
//! guides) made before anything is drawn.

use plotters::style::{Color, RGBColor, ShapeStyle, BLACK};

use super::range::{finite_bounds, percentiles, Fit};

/// Boundary-layer width phi of both controllers (SPEC sections 4 and 5).
const PHI: f64 = 0.05;
/// Controller colours (from Tableau 10), by position of the log in the run set.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Pen {
    /// Solid, in the colour of the `n`-th controller.
    Controller(usize),
    /// Thin and pale, in the colour of the `n`-th controller: a line
    /// clipped by a zoom, kept as a backdrop.
    Faint(usize),
    /// Black dashed: the reference or the true value.
    Reference,
    /// Thin grey dashed: a guide such as the boundary layer.
    Guide,
}

impl Pen {
    /// The colour of the pen, drawn 1 px wide: plotters joins wider
    /// polylines with unbounded miters, which turn chattering data into
    /// spikes far outside the frame.
    pub(super) fn style(self) -> ShapeStyle {
        match self {
            Pen::Controller(n) => PALETTE[n % PALETTE.len()].stroke_width(1),
            Pen::Faint(n) => PALETTE[n % PALETTE.len()].mix(0.15).stroke_width(1),
            Pen::Reference => BLACK.stroke_width(1),
            Pen::Guide => RGBColor(90, 90, 90).stroke_width(1),
        }
    }

    /// The stroke of the pen's legend entry.
    pub(super) fn legend_style(self) -> ShapeStyle {
        match self {
            Pen::Faint(n) => PALETTE[n % PALETTE.len()].mix(0.4).stroke_width(3),
            pen => pen.style().stroke_width(pen.passes() as u32),
        }
    }

    /// How many times the line is drawn, each 1 px lower than the last (a
    /// 1 px line drawn twice looks 2 px wide, without miters).
    pub(super) fn passes(self) -> usize {
        match self {
            Pen::Controller(_) | Pen::Reference => 2,
            Pen::Faint(_) | Pen::Guide => 1,
        }
    }

    /// Dash and gap length (px), `None` for solid.
    pub(super) fn dashes(self) -> Option<(i32, i32)> {
        match self {
            Pen::Controller(_) | Pen::Faint(_) => None,
            Pen::Reference => Some((10, 6)),
            Pen::Guide => Some((6, 4)),
        }
    }
}

/// One time series of a panel.
#[derive(Debug, Clone)]
pub(super) struct Line {
    /// Legend entry; empty for none.
    pub(super) label: String,
    /// `(t, value)` points in time order; non-finite values allowed.
    pub(super) points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub(super) pen: Pen,
}

/// The y axis of a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Scale {
    /// The values as they are.
    Linear,
    /// `log10 |value|`, ticks labelled with the value.
    LogAbs,
}

/// One chart of a figure.
#[derive(Debug, Clone)]
pub(super) struct Panel {
    /// Text above the chart; empty for none.
    pub(super) caption: String,
    /// Y axis label, with its unit.
    pub(super) y_desc: String,
    /// Lines, drawn in order (the last on top).
    pub(super) lines: Vec<Line>,
    /// Horizontal guides `(y, legend label)` across the whole time range.
    pub(super) guides: Vec<(f64, String)>,
    /// Y axis scale.
    pub(super) scale: Scale,
    /// Y range choice.
    pub(super) fit: Fit,
}

impl Panel {
    /// A linear panel fitting all data.
    pub(super) fn new(y_desc: impl Into<String>, lines: Vec<Line>) -> Panel {
        Panel {
            caption: String::new(),
            y_desc: y_desc.into(),
            lines,
            guides: Vec::new(),
            scale: Scale::Linear,
            fit: Fit::All,
        }
    }

    /// Sets the caption.
    pub(super) fn caption(mut self, caption: impl Into<String>) -> Panel {
        self.caption = caption.into();
        self
    }

    /// Uses the robust y range.
    pub(super) fn robust(mut self) -> Panel {
        self.fit = Fit::Robust;
        self
    }

    /// Zooms on the lines other than the widest when that one would squeeze
    /// them (see [`quiet_range`]), naming it in the caption and drawing it
    /// faint; otherwise uses the robust range.
    pub(super) fn zoom(mut self) -> Panel {
        match quiet_range(&self.lines) {
            Some((widest, (lo, hi))) => {
                let line = &mut self.lines[widest];
                if let Pen::Controller(n) = line.pen {
                    line.pen = Pen::Faint(n);
                }
                let note = format!("zoom on the other controllers, {} clipped", line.label);
                self.caption = if self.caption.is_empty() {
                    note
                } else {
                    format!("{}; {note}", self.caption)
                };
                self.fit = Fit::Fixed(lo, hi);
            }
            None => self.fit = Fit::Robust,
        }
        self
    }

    /// Whether [`Panel::zoom`] found a narrower range.
    pub(super) fn is_zoomed(&self) -> bool {
        matches!(self.fit, Fit::Fixed(..))
    }

    /// Uses a log scale of the absolute value.
    pub(super) fn log_abs(mut self) -> Panel {
        self.scale = Scale::LogAbs;
        self
    }

    /// Adds the boundary layer `s = +/- phi` as guides.
    pub(super) fn boundary_layer(mut self) -> Panel {
        self.guides = vec![
            (PHI, format!("boundary layer ±φ = {PHI}")),
            (-PHI, String::new()),
        ];
        self
    }
}

/// A PNG file of one or more panels.
#[derive(Debug, Clone)]
pub(super) struct Figure {
    /// File name inside the output directory.
    pub(super) file: String,
    /// Title above all panels.
    pub(super) title: String,
    /// Panels, row by row.
    pub(super) panels: Vec<Panel>,
    /// Panels per row.
    pub(super) columns: usize,
}

impl Figure {
    /// A figure of panels stacked in one column.
    pub(super) fn new(
        file: impl Into<String>,
        title: impl Into<String>,
        panels: Vec<Panel>,
    ) -> Figure {
        Figure {
            file: file.into(),
            title: title.into(),
            panels,
            columns: 1,
        }
    }

    /// Number of rows of panels.
    pub(super) fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1)).max(1)
    }
}

/// The y range for the lines other than the one of widest [`percentiles`]
/// range, with that line's index, when the widest is more than three times
/// as wide as all others together (a chattering controller that would
/// flatten the others); `None` otherwise.
pub(super) fn quiet_range(lines: &[Line]) -> Option<(usize, (f64, f64))> {
    let ranges: Vec<(usize, (f64, f64))> = lines
        .iter()
        .enumerate()
        .filter_map(|(n, l)| percentiles(l.points.iter().map(|p| p.1)).map(|r| (n, r)))
        .collect();
    let &(widest, wide) = ranges
        .iter()
        .max_by(|a, b| (a.1 .1 - a.1 .0).total_cmp(&(b.1 .1 - b.1 .0)))?;
    let others = finite_bounds(
        ranges
            .iter()
            .filter(|(n, _)| *n != widest)
            .flat_map(|(_, (lo, hi))| [*lo, *hi]),
    )?;
    let span = others.1 - others.0;
    (span > 0.0 && wide.1 - wide.0 > 3.0 * span).then_some((widest, others))
}
