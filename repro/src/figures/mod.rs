//! PNG figures of a run set: the paper's Fig. 2-9 (joint angles, tracking
//! errors, sliding surfaces, torques), the adaptive gains and the observer.
//!
//! Every figure is described as data (a `Figure` of `Panel`s of `Line`s) and
//! drawn by one generic routine (`draw`). Text uses the
//! bundled DejaVu Sans through plotters' `ab_glyph` backend, so no system font
//! library is needed.
//!
//! Data are never trusted: non-finite samples break a line and are left out
//! of the axis ranges (a figure whose data are all non-finite is an empty
//! frame), and a range that would be dominated by a few extreme samples (the
//! chattering torque of the paper law) is clipped to the 0.5-99.5 percentile
//! range, which the panel's caption then says.

pub mod boxes;
mod draw;
mod font;
mod layout;
mod range;
mod series;
mod torque;

use std::error::Error;
use std::path::{Path, PathBuf};

use plant_sim::Log;

pub use font::{ensure_font, FAMILY};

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
    let figures = series::figure_set(logs);
    std::thread::scope(|scope| {
        let jobs: Vec<_> = figures
            .iter()
            .map(|figure| {
                let path = dir.join(&figure.file);
                scope.spawn(move || {
                    draw::draw_figure(&path, figure)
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
