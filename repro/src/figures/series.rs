//! The figure set of a run set: which series of the logs go into which
//! figure (the paper's Fig. 2-9, the adaptive gains, the observer).

use plant_sim::Log;

use super::layout::{Figure, Line, Panel, Pen};
use super::torque::torque_figure;

/// Start of the zoomed panels (s), after the reaching transient.
const ZOOM_FROM: f64 = 1.0;

/// `(t, column[joint])` of a log for `t >= from`.
fn points<const N: usize>(log: &Log<N>, column: &str, joint: usize, from: f64) -> Vec<(f64, f64)> {
    let t = log.series("t", 0);
    let v = log.series(column, joint);
    // NaN times are kept: they break the line where they are.
    t.into_iter()
        .zip(v)
        .filter(|&(t, _)| t.is_nan() || t >= from)
        .collect()
}

/// One line per log of `column[joint]` for `t >= from`.
fn per_controller<const N: usize>(
    logs: &[Log<N>],
    column: &str,
    joint: usize,
    from: f64,
) -> Vec<Line> {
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
fn reference<const N: usize>(
    logs: &[Log<N>],
    column: &str,
    joint: usize,
    label: String,
) -> Option<Line> {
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

/// The file name and title number of a joint's figure: on the 2-link arm
/// the paper's (`fig<paper + joint - 1>_<kind><joint>.png`, "Fig. k - "),
/// on another arm `<kind><joint>.png` and no number.
fn numbered<const N: usize>(paper: usize, kind: &str, joint: usize) -> (String, String) {
    if N == 2 {
        let k = paper + joint - 1;
        (format!("fig{k}_{kind}{joint}.png"), format!("Fig. {k} - "))
    } else {
        (format!("{kind}{joint}.png"), String::new())
    }
}

/// All figures of a run set: per joint its angle, error, sliding surface
/// and torque, then the gains and the observer.
pub(super) fn figure_set<const N: usize>(logs: &[Log<N>]) -> Vec<Figure> {
    let mut figures = Vec::new();
    let lines = |column, joint| per_controller(logs, column, joint, f64::NEG_INFINITY);
    let zoomed = |column, joint| per_controller(logs, column, joint, ZOOM_FROM);
    for j in 0..N {
        let (i, n) = (sub(j + 1), j + 1);
        let (q_file, q_fig) = numbered::<N>(2, "q", n);
        let (e_file, e_fig) = numbered::<N>(4, "e", n);
        let (s_file, s_fig) = numbered::<N>(6, "s", n);
        let (u_file, u_fig) = numbered::<N>(8, "u", n);
        let mut angles = lines("q", j);
        angles.extend(reference(logs, "qd", j, format!("reference qd{i}")));
        figures.push(Figure::new(
            q_file,
            format!("{q_fig}Angle of joint {n}"),
            vec![Panel::new(format!("q{i} (rad)"), angles)],
        ));
        figures.push(Figure::new(
            e_file,
            format!("{e_fig}Tracking error of joint {n}"),
            vec![
                Panel::new(format!("e{i} (rad)"), lines("e", j)),
                Panel::new(format!("|e{i}| (rad)"), zoomed("e", j))
                    .caption(format!("|e{i}| for t ≥ {ZOOM_FROM} s, log scale"))
                    .log_abs()
                    .robust(),
            ],
        ));
        figures.push(Figure::new(
            s_file,
            format!("{s_fig}Sliding surface of joint {n}"),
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
            u_file,
            format!("{u_fig}Control torque of joint {n}"),
        ));
    }
    figures.push(gains_figure(logs));
    figures.push(observer_figure(logs));
    // Figure-number order: fig2 ... fig9, then gains and observer (on
    // another arm: by name).
    figures.sort_by(|a, b| a.file.cmp(&b.file));
    figures
}

/// The adaptive gains, one panel per gain and joint.
fn gains_figure<const N: usize>(logs: &[Log<N>]) -> Figure {
    let mut panels = Vec::new();
    for (column, name, unit) in [
        ("k1", "K1 (AGITSMC: K_hat)", "N m s/rad; N m"),
        ("k2", "K2", "N m (s/rad)^½"),
    ] {
        for j in 0..N {
            let lines = per_controller(logs, column, j, f64::NEG_INFINITY);
            panels.push(
                Panel::new(format!("{column} ({unit})"), lines)
                    .caption(format!("{name}, joint {}", j + 1)),
            );
        }
    }
    Figure {
        columns: N,
        ..Figure::new("gains.png", "Adaptive gains", panels)
    }
}

/// The disturbance estimate of every controller with an observer against
/// its own true `tau_d + tau_f` (the fault depends on the controller's
/// torque), one panel per such controller and joint.
fn observer_figure<const N: usize>(logs: &[Log<N>]) -> Figure {
    let mut panels = Vec::new();
    for (n, log) in logs.iter().enumerate() {
        let has_observer = log.rows.iter().any(|r| r.tau_hat.iter().any(|&v| v != 0.0));
        if !has_observer {
            continue;
        }
        for j in 0..N {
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
        columns: panels.len().min(N),
        ..Figure::new(
            "observer.png",
            "Disturbance observer: estimate vs true τd + τf",
            panels,
        )
    }
}
