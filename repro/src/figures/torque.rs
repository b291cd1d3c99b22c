//! The torque figures (the paper's Fig. 8 and 9): overlaid up to
//! [`OVERLAID_MAX`] controllers, small multiples on a shared axis beyond
//! (overlaid, several torques that switch fast are a solid block of
//! colour).

use super::layout::{quiet_range, Figure, Line, Panel};
use super::range::{finite_bounds, percentiles, Fit};

/// Controllers up to which the torques share one panel; with more, they are
/// drawn as small multiples (overlaid, several torques that switch fast are a
/// solid block of colour).
pub(super) const OVERLAID_MAX: usize = 3;

/// A torque figure: with at most [`OVERLAID_MAX`] controllers one overlaid
/// panel (robust range) and, when one controller's torque would flatten the
/// others, a zoom on them; with more, small multiples: one panel per
/// controller, two per row, on a shared y axis (the range of the quiet
/// controllers when one swings more than three times as wide as all the
/// others, its own panel then saying it is clipped; otherwise the union of
/// the robust ranges).
pub(super) fn torque_figure(
    lines: Vec<Line>,
    y_desc: String,
    file: String,
    title: String,
) -> Figure {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::layout::Pen;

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
