//! The sweep's box plots: one PNG per metric of [`crate::sweep::METRICS`].

use std::path::{Path, PathBuf};

use plant_sim::RunId;
use plotters::prelude::*;

use crate::sweep::{rank, sorted, METRICS};

/// One box plot per metric: quartiles (box), median (bar), min and max
/// (whiskers) of the non-diverged runs, on a log10 axis (so values of
/// exactly 0, which it cannot show, are left out of the plot; the report's
/// tables keep them).
pub fn box_plots(dir: &Path, values: &[(RunId, Vec<Vec<f64>>)]) -> Result<Vec<PathBuf>, String> {
    super::font::ensure_font().map_err(|e| e.to_string())?;
    let mut files = Vec::new();
    for (m, (name, unit, _)) in METRICS.iter().enumerate() {
        let path = dir.join(format!("box_{name}.png"));
        let stats: Vec<Option<[f64; 5]>> = values
            .iter()
            .map(|(_, v)| {
                let s: Vec<f64> = sorted(&v[m])
                    .into_iter()
                    .filter(|x| *x > 0.0)
                    .map(f64::log10)
                    .collect();
                (!s.is_empty()).then(|| {
                    [
                        s[0],
                        rank(&s, 0.25),
                        rank(&s, 0.5),
                        rank(&s, 0.75),
                        s[s.len() - 1],
                    ]
                })
            })
            .collect();
        let lo = stats
            .iter()
            .flatten()
            .map(|s| s[0])
            .fold(f64::INFINITY, f64::min);
        let hi = stats
            .iter()
            .flatten()
            .map(|s| s[4])
            .fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let draw = || -> Result<(), Box<dyn std::error::Error>> {
            let root = BitMapBackend::new(&path, (900, 500)).into_drawing_area();
            root.fill(&WHITE)?;
            let n = values.len();
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    format!("{name}: min, quartiles, max over the runs that did not diverge"),
                    (super::font::FAMILY, 20),
                )
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), lo..hi)?;
            let labels: Vec<String> = values.iter().map(|(id, _)| id.to_string()).collect();
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(n)
                .x_label_formatter(&|x| {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 {
                        labels.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_desc(format!("log10({name} / {unit})"))
                .label_style((super::font::FAMILY, 14))
                .draw()?;
            for (i, s) in stats.iter().enumerate() {
                let Some([mn, q1, med, q3, mx]) = *s else {
                    continue;
                };
                let x = i as f64;
                let black = BLACK.stroke_width(1);
                chart.draw_series([
                    Rectangle::new([(x - 0.25, q1), (x + 0.25, q3)], black),
                    Rectangle::new([(x - 0.25, med), (x + 0.25, med)], BLACK.stroke_width(3)),
                ])?;
                chart.draw_series([
                    PathElement::new(vec![(x, q3), (x, mx)], black),
                    PathElement::new(vec![(x, q1), (x, mn)], black),
                    PathElement::new(vec![(x - 0.1, mx), (x + 0.1, mx)], black),
                    PathElement::new(vec![(x - 0.1, mn), (x + 0.1, mn)], black),
                ])?;
            }
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| format!("{}: {e}", path.display()))?;
        files.push(path);
    }
    Ok(files)
}
