//! PNG figures of a run set: the paper's Fig. 2-9 (joint angles, tracking
//! errors, sliding surfaces, torques), the adaptive gains and the observer.
//!
//! Every figure is described as data (a `Figure` of `Panel`s of `Line`s) and
//! drawn by one generic routine, `draw_figure`. Text uses the
//! bundled DejaVu Sans through plotters' `ab_glyph` backend, so no system font
//! library is needed.
//!
//! Data are never trusted: non-finite samples break a line and are left out
//! of the axis ranges (a figure whose data are all non-finite is an empty
//! frame), and a range that would be dominated by a few extreme samples (the
//! chattering torque of the paper law) is clipped to the 0.5-99.5 percentile
//! range, which the panel's caption then says.

pub mod boxes;

use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plant_sim::{Log, JOINTS};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// Width of every figure (px).
const WIDTH: u32 = 1000;
/// Height of a figure with one row of panels (px); figures with more rows
/// get [`ROW_HEIGHT`] per row.
const HEIGHT: u32 = 600;
/// Height of one row of panels in a figure with two or more rows (px).
const ROW_HEIGHT: u32 = 400;
/// Boundary-layer width phi of both controllers (SPEC sections 4 and 5).
const PHI: f64 = 0.05;
/// Start of the zoomed panels (s), after the reaching transient.
const ZOOM_FROM: f64 = 1.0;
/// Percentiles kept by [`Fit::Robust`].
const ROBUST: (f64, f64) = (0.005, 0.995);
/// The bundled font, registered as plotters' `sans-serif` family.
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
/// Font family used for all text.
pub const FAMILY: &str = "sans-serif";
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

/// Errors of this module; boxed plotters errors are wrapped with the file.
type Res<T> = Result<T, Box<dyn Error>>;

/// Writes all figures of a run set into `dir` and returns the paths written.
///
/// `dir` is created if missing. The files are `fig2_q1.png`, `fig3_q2.png`
/// (joint angles and reference), `fig4_e1.png`, `fig5_e2.png` (tracking
/// errors, with a log-scale panel of `|e|` for `t >= 1 s`), `fig6_s1.png`,
/// `fig7_s2.png` (sliding surfaces and the boundary layer), `fig8_u1.png`,
/// `fig9_u2.png` (torques), `gains.png` (adaptive gains) and `observer.png`
/// (disturbance estimates against the true `tau_d + tau_f`). Each log is one
/// line per panel, labelled with [`Log::controller`].
///
/// # Errors
/// If the bundled font is invalid, or a file or `dir` cannot be written; the
/// message names the path.
pub fn write_figures(dir: &Path, logs: &[Log]) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let figures = figure_set(logs);
    std::thread::scope(|scope| {
        let jobs: Vec<_> = figures
            .iter()
            .map(|figure| {
                let path = dir.join(&figure.file);
                scope.spawn(move || {
                    draw_figure(&path, figure)
                        .map(|()| path.clone())
                        .map_err(|e| format!("cannot write {}: {e}", path.display()))
                })
            })
            .collect();
        jobs.into_iter()
            .map(|job| match job.join() {
                Ok(result) => result.map_err(Into::into),
                Err(_) => Err("a figure thread panicked".into()),
            })
            .collect()
    })
}

/// Registers the bundled font once per process (also for the sweep's box
/// plots).
///
/// # Errors
/// If the bundled font is not usable.
pub fn ensure_font() -> Res<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    if *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok()) {
        Ok(())
    } else {
        Err("repro/assets/DejaVuSans.ttf is not a usable font".into())
    }
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pen {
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
    fn style(self) -> ShapeStyle {
        match self {
            Pen::Controller(n) => PALETTE[n % PALETTE.len()].stroke_width(1),
            Pen::Faint(n) => PALETTE[n % PALETTE.len()].mix(0.15).stroke_width(1),
            Pen::Reference => BLACK.stroke_width(1),
            Pen::Guide => RGBColor(90, 90, 90).stroke_width(1),
        }
    }

    /// The stroke of the pen's legend entry.
    fn legend_style(self) -> ShapeStyle {
        match self {
            Pen::Faint(n) => PALETTE[n % PALETTE.len()].mix(0.4).stroke_width(3),
            pen => pen.style().stroke_width(pen.passes() as u32),
        }
    }

    /// How many times the line is drawn, each 1 px lower than the last (a
    /// 1 px line drawn twice looks 2 px wide, without miters).
    fn passes(self) -> usize {
        match self {
            Pen::Controller(_) | Pen::Reference => 2,
            Pen::Faint(_) | Pen::Guide => 1,
        }
    }

    /// Dash and gap length (px), `None` for solid.
    fn dashes(self) -> Option<(i32, i32)> {
        match self {
            Pen::Controller(_) | Pen::Faint(_) => None,
            Pen::Reference => Some((10, 6)),
            Pen::Guide => Some((6, 4)),
        }
    }
}

/// One time series of a panel.
#[derive(Debug, Clone)]
struct Line {
    /// Legend entry; empty for none.
    label: String,
    /// `(t, value)` points in time order; non-finite values allowed.
    points: Vec<(f64, f64)>,
    /// How it is drawn.
    pen: Pen,
}

/// The y axis of a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scale {
    /// The values as they are.
    Linear,
    /// `log10 |value|`, ticks labelled with the value.
    LogAbs,
}

/// How the y range of a panel is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fit {
    /// All finite values.
    All,
    /// The [`ROBUST`] percentile range when the extremes lie far outside it.
    Robust,
    /// A given range, chosen by [`Panel::zoom`].
    Fixed(f64, f64),
}

/// One chart of a figure.
#[derive(Debug, Clone)]
struct Panel {
    /// Text above the chart; empty for none.
    caption: String,
    /// Y axis label, with its unit.
    y_desc: String,
    /// Lines, drawn in order (the last on top).
    lines: Vec<Line>,
    /// Horizontal guides `(y, legend label)` across the whole time range.
    guides: Vec<(f64, String)>,
    /// Y axis scale.
    scale: Scale,
    /// Y range choice.
    fit: Fit,
}

impl Panel {
    /// A linear panel fitting all data.
    fn new(y_desc: impl Into<String>, lines: Vec<Line>) -> Panel {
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
    fn caption(mut self, caption: impl Into<String>) -> Panel {
        self.caption = caption.into();
        self
    }

    /// Uses the robust y range.
    fn robust(mut self) -> Panel {
        self.fit = Fit::Robust;
        self
    }

    /// Zooms on the lines other than the widest when that one would squeeze
    /// them (see [`quiet_range`]), naming it in the caption and drawing it
    /// faint; otherwise uses the robust range.
    fn zoom(mut self) -> Panel {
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
    fn is_zoomed(&self) -> bool {
        matches!(self.fit, Fit::Fixed(..))
    }

    /// Uses a log scale of the absolute value.
    fn log_abs(mut self) -> Panel {
        self.scale = Scale::LogAbs;
        self
    }

    /// Adds the boundary layer `s = +/- phi` as guides.
    fn boundary_layer(mut self) -> Panel {
        self.guides = vec![
            (PHI, format!("boundary layer ±φ = {PHI}")),
            (-PHI, String::new()),
        ];
        self
    }
}

/// A PNG file of one or more panels.
#[derive(Debug, Clone)]
struct Figure {
    /// File name inside the output directory.
    file: String,
    /// Title above all panels.
    title: String,
    /// Panels, row by row.
    panels: Vec<Panel>,
    /// Panels per row.
    columns: usize,
}

impl Figure {
    /// A figure of panels stacked in one column.
    fn new(file: impl Into<String>, title: impl Into<String>, panels: Vec<Panel>) -> Figure {
        Figure {
            file: file.into(),
            title: title.into(),
            panels,
            columns: 1,
        }
    }

    /// Number of rows of panels.
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1)).max(1)
    }
}

/// `(t, column[joint])` of a log for `t >= from`.
fn points(log: &Log, column: &str, joint: usize, from: f64) -> Vec<(f64, f64)> {
    let t = log.series("t", 0);
    let v = log.series(column, joint);
    // NaN times are kept: they break the line where they are.
    t.into_iter()
        .zip(v)
        .filter(|&(t, _)| t.is_nan() || t >= from)
        .collect()
}

/// One line per log of `column[joint]` for `t >= from`.
fn per_controller(logs: &[Log], column: &str, joint: usize, from: f64) -> Vec<Line> {
    logs.iter()
        .enumerate()
        .map(|(n, log)| Line {
            label: log.controller.clone(),
            points: points(log, column, joint, from),
            pen: Pen::Controller(n),
        })
        .collect()
}

/// The reference `column[joint]` of the first non-empty log, black dashed.
fn reference(logs: &[Log], column: &str, joint: usize, label: String) -> Option<Line> {
    logs.iter()
        .find(|log| !log.rows.is_empty())
        .map(|log| Line {
            label,
            points: points(log, column, joint, f64::NEG_INFINITY),
            pen: Pen::Reference,
        })
}

/// Subscript digit of a 1-based joint number.
fn sub(n: usize) -> char {
    char::from_u32(0x2080 + n as u32).unwrap_or('?')
}

/// All figures of a run set.
fn figure_set(logs: &[Log]) -> Vec<Figure> {
    let mut figures = Vec::new();
    let lines = |column, joint| per_controller(logs, column, joint, f64::NEG_INFINITY);
    let zoomed = |column, joint| per_controller(logs, column, joint, ZOOM_FROM);
    for j in 0..JOINTS {
        let (i, n) = (sub(j + 1), j + 1);
        let mut angles = lines("q", j);
        angles.extend(reference(logs, "qd", j, format!("reference qd{i}")));
        figures.push(Figure::new(
            format!("fig{}_q{n}.png", 2 + j),
            format!("Fig. {} - Angle of joint {n}", 2 + j),
            vec![Panel::new(format!("q{i} (rad)"), angles)],
        ));
        figures.push(Figure::new(
            format!("fig{}_e{n}.png", 4 + j),
            format!("Fig. {} - Tracking error of joint {n}", 4 + j),
            vec![
                Panel::new(format!("e{i} (rad)"), lines("e", j)),
                Panel::new(format!("|e{i}| (rad)"), zoomed("e", j))
                    .caption(format!("|e{i}| for t ≥ {ZOOM_FROM} s, log scale"))
                    .log_abs()
                    .robust(),
            ],
        ));
        figures.push(Figure::new(
            format!("fig{}_s{n}.png", 6 + j),
            format!("Fig. {} - Sliding surface of joint {n}", 6 + j),
            vec![
                Panel::new(format!("s{i} (rad/s)"), lines("s", j)).boundary_layer(),
                Panel::new(format!("s{i} (rad/s)"), zoomed("s", j))
                    .caption(format!("t ≥ {ZOOM_FROM} s"))
                    .boundary_layer()
                    .zoom(),
            ],
        ));
        figures.push(torque_figure(
            lines("u", j),
            format!("u{i} (N m)"),
            format!("fig{}_u{n}.png", 8 + j),
            format!("Fig. {} - Control torque of joint {n}", 8 + j),
        ));
    }
    figures.push(gains_figure(logs));
    figures.push(observer_figure(logs));
    // Figure-number order: fig2 ... fig9, then gains and observer.
    figures.sort_by(|a, b| a.file.cmp(&b.file));
    figures
}

/// Controllers up to which the torques share one panel; with more, they are
/// drawn as small multiples (overlaid, several torques that switch fast are a
/// solid block of colour).
const OVERLAID_MAX: usize = 3;

/// A torque figure: with at most [`OVERLAID_MAX`] controllers one overlaid
/// panel (robust range) and, when one controller's torque would flatten the
/// others, a zoom on them; with more, small multiples: one panel per
/// controller, two per row, on a shared y axis (the range of the quiet
/// controllers when one swings more than three times as wide as all the
/// others, its own panel then saying it is clipped; otherwise the union of
/// the robust ranges).
fn torque_figure(lines: Vec<Line>, y_desc: String, file: String, title: String) -> Figure {
    if lines.len() <= OVERLAID_MAX {
        let torque = Panel::new(y_desc, lines);
        let mut panels = vec![torque.clone().robust()];
        panels.extend(Some(torque.zoom()).filter(Panel::is_zoomed));
        return Figure::new(file, title, panels);
    }
    let quiet = quiet_range(&lines);
    let shared = quiet.map(|(_, range)| range).or_else(|| {
        finite_bounds(
            lines
                .iter()
                .filter_map(|l| percentiles(l.points.iter().map(|p| p.1)))
                .flat_map(|(lo, hi)| [lo, hi]),
        )
    });
    let panels = lines
        .into_iter()
        .enumerate()
        .map(|(n, line)| {
            let caption = if quiet.is_some_and(|(widest, _)| widest == n) {
                format!("{}, clipped to the shared axis", line.label)
            } else {
                line.label.clone()
            };
            let panel = Panel::new(
                y_desc.clone(),
                vec![Line {
                    label: String::new(),
                    ..line
                }],
            )
            .caption(caption);
            match shared {
                Some((lo, hi)) if hi > lo => Panel {
                    fit: Fit::Fixed(lo, hi),
                    ..panel
                },
                _ => panel.robust(),
            }
        })
        .collect();
    Figure {
        columns: 2,
        ..Figure::new(file, title, panels)
    }
}

/// The adaptive gains, one panel per gain and joint.
fn gains_figure(logs: &[Log]) -> Figure {
    let mut panels = Vec::new();
    for (column, name, unit) in [
        ("k1", "K1 (AGITSMC: K_hat)", "N m s/rad; N m"),
        ("k2", "K2", "N m (s/rad)^½"),
    ] {
        for j in 0..JOINTS {
            let lines = per_controller(logs, column, j, f64::NEG_INFINITY);
            panels.push(
                Panel::new(format!("{column} ({unit})"), lines)
                    .caption(format!("{name}, joint {}", j + 1)),
            );
        }
    }
    Figure {
        columns: JOINTS,
        ..Figure::new("gains.png", "Adaptive gains", panels)
    }
}

/// The disturbance estimate of every controller with an observer against
/// its own true `tau_d + tau_f` (the fault depends on the controller's
/// torque), one panel per such controller and joint.
fn observer_figure(logs: &[Log]) -> Figure {
    let mut panels = Vec::new();
    for (n, log) in logs.iter().enumerate() {
        let has_observer = log.rows.iter().any(|r| r.tau_hat.iter().any(|&v| v != 0.0));
        if !has_observer {
            continue;
        }
        for j in 0..JOINTS {
            let i = sub(j + 1);
            let truth = log
                .rows
                .iter()
                .map(|r| (r.t, r.tau_d[j] + r.tau_f[j]))
                .collect();
            let lines = vec![
                Line {
                    label: format!("observer estimate of τ{i}"),
                    points: points(log, "tau_hat", j, f64::NEG_INFINITY),
                    pen: Pen::Controller(n),
                },
                Line {
                    label: format!("true τd{i} + τf{i}"),
                    points: truth,
                    pen: Pen::Reference,
                },
            ];
            panels.push(
                Panel::new(format!("τ{i} (N m)"), lines)
                    .caption(format!("{}, joint {}", log.controller, j + 1))
                    .robust(),
            );
        }
    }
    if panels.is_empty() {
        panels.push(Panel::new("τ (N m)", Vec::new()).caption("no controller has an observer"));
    }
    Figure {
        columns: panels.len().min(JOINTS),
        ..Figure::new(
            "observer.png",
            "Disturbance observer: estimate vs true τd + τf",
            panels,
        )
    }
}

/// Smallest and largest finite value, `None` if there is none.
fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens a range by 5 % (or to a unit span if it is empty).
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let span = hi - lo;
    if span > f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let half = (0.1 * lo.abs()).max(1e-3);
        (lo - half, hi + half)
    }
}

/// The [`ROBUST`] percentiles of the finite values, `None` if there is none.
fn percentiles(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut finite: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return None;
    }
    finite.sort_unstable_by(f64::total_cmp);
    let at = |p: f64| finite[((finite.len() - 1) as f64 * p).round() as usize];
    Some((at(ROBUST.0), at(ROBUST.1)))
}

/// The y range for the lines other than the one of widest [`percentiles`]
/// range, with that line's index, when the widest is more than three times
/// as wide as all others together (a chattering controller that would
/// flatten the others); `None` otherwise.
fn quiet_range(lines: &[Line]) -> Option<(usize, (f64, f64))> {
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

/// The y range of values under a fit, and whether a robust fit clips some.
fn y_range(values: &[f64], guides: &[f64], fit: Fit) -> ((f64, f64), bool) {
    let Some(all) = finite_bounds(values.iter().copied()) else {
        let range = finite_bounds(guides.iter().copied()).unwrap_or((-1.0, 1.0));
        return (padded(range), false);
    };
    let (range, clipped) = match fit {
        Fit::All => (all, false),
        Fit::Fixed(lo, hi) => ((lo, hi), false),
        Fit::Robust => match percentiles(values.iter().copied()) {
            Some((lo, hi))
                if hi > lo && (all.0 < lo - 0.1 * (hi - lo) || all.1 > hi + 0.1 * (hi - lo)) =>
            {
                ((lo, hi), true)
            }
            _ => (all, false),
        },
    };
    let range = guides
        .iter()
        .fold(range, |(lo, hi), &g| (lo.min(g), hi.max(g)));
    (padded(range), clipped)
}

/// The polylines of `points` inside `lo <= y <= hi`: broken at non-finite
/// points and cut where a segment leaves the band (a lone point is not drawn).
fn clip_polylines(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        // Parameter interval [t0, t1] of the segment a-b inside the band.
        let dy = b.1 - a.1;
        let (t0, t1) = if !finite(a) || !finite(b) {
            (1.0, 0.0)
        } else if dy == 0.0 {
            if (lo..=hi).contains(&a.1) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let (ta, tb) = ((lo - a.1) / dy, (hi - a.1) / dy);
            (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
        };
        if t0 > t1 {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * dy);
        let start = if t0 == 0.0 { a } else { at(t0) };
        if current.last() != Some(&start) {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            current.push(start);
        }
        current.push(if t1 == 1.0 { b } else { at(t1) });
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

/// A linear tick label for ticks about `step` apart: as many decimals as
/// the step needs, exponent form for very large or small magnitudes, and
/// never `-0`.
fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < 1e-9 * step.abs() { 0.0 } else { v };
    let magnitude = v.abs().max(step.abs());
    if !(1e-3..1e5).contains(&magnitude) {
        return if v == 0.0 {
            "0".into()
        } else {
            format!("{v:.1e}")
        };
    }
    let decimals = (-step.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{:.decimals$}", v + 0.0)
}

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
fn draw_figure(path: &Path, figure: &Figure) -> Res<()> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller's line: a sine of amplitude `amp` over 1 s.
    fn line(n: usize, amp: f64) -> Line {
        Line {
            label: format!("c{n}"),
            points: (0..1000)
                .map(|k| {
                    let t = f64::from(k) * 1e-3;
                    (t, amp * (40.0 * t).sin())
                })
                .collect(),
            pen: Pen::Controller(n),
        }
    }

    fn torques(amps: &[f64]) -> Figure {
        let lines = amps.iter().enumerate().map(|(n, &a)| line(n, a)).collect();
        torque_figure(lines, "u".into(), "f.png".into(), "t".into())
    }

    #[test]
    fn up_to_three_torques_share_one_panel() {
        let figure = torques(&[1.0, 2.0, 3.0]);
        assert_eq!(figure.columns, 1);
        assert_eq!(figure.panels[0].lines.len(), 3);
    }

    #[test]
    fn more_than_three_torques_are_small_multiples_on_one_axis() {
        let figure = torques(&[1.0, 2.0, 3.0, 1.5]);
        assert_eq!((figure.panels.len(), figure.columns), (4, 2));
        assert!(figure.panels.iter().all(|p| p.lines.len() == 1));
        let fits: Vec<Fit> = figure.panels.iter().map(|p| p.fit).collect();
        assert!(matches!(fits[0], Fit::Fixed(lo, hi) if lo < -2.9 && hi > 2.9));
        assert!(fits.iter().all(|&f| f == fits[0]), "{fits:?}");
        assert_eq!(figure.panels[2].caption, "c2");
    }

    #[test]
    fn a_chattering_torque_is_clipped_to_the_others_axis_and_says_so() {
        // 100 N m against at most 3: more than three times wider than the rest.
        let figure = torques(&[1.0, 100.0, 3.0, 2.0, 0.5]);
        assert!(figure.panels[1].caption.contains("clipped"));
        assert!(!figure.panels[0].caption.contains("clipped"));
        assert!(figure
            .panels
            .iter()
            .all(|p| matches!(p.fit, Fit::Fixed(lo, hi) if hi < 3.1 && lo > -3.1)));
    }
}
