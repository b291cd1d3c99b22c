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
/// line per panel, labelled with [`Log::controller`]. On an arm of `N != 2`
/// joints the per-joint figures are `q<j>.png`, `e<j>.png`, `s<j>.png` and
/// `u<j>.png` for each joint `j`, the gains and observer figures a column
/// per joint.
///
/// # Errors
/// If the bundled font is invalid, or a file or `dir` cannot be written; the
/// message names the path.
pub fn write_figures<const N: usize>(
    dir: &Path,
    logs: &[Log<N>],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use plant_sim::log::Sample;
    use plotters::prelude::{BitMapBackend, IntoDrawingArea, WHITE};

    /// `n` synthetic logs of 2 s at 250 Hz: controller `k` tracks with an
    /// error and torque of amplitude `k + 1` (a sine), and the even ones
    /// have an observer (a non-zero estimate).
    fn logs(n: usize) -> Vec<Log> {
        (0..n)
            .map(|k| {
                let a = (k + 1) as f64;
                let rows = (0..=500)
                    .map(|i| {
                        let t = f64::from(i) * 4e-3;
                        let w = (7.0 * t).sin();
                        Sample {
                            t,
                            q: [w, -w],
                            qd: [w, -w],
                            e: [0.01 * a * w, 0.02 * a * w],
                            s: [0.1 * a * w, 0.1 * w],
                            u: [a * w, -a * w],
                            tau_d: [w, w],
                            tau_hat: if k % 2 == 0 { [0.9 * w, w] } else { [0.0; 2] },
                            k1: [a, a],
                            k2: [t, t],
                            ..Sample::default()
                        }
                    })
                    .collect();
                Log {
                    controller: format!("c{k}"),
                    rows,
                }
            })
            .collect()
    }

    /// Width and height from a PNG's IHDR chunk (bytes 16-23).
    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[1..4], b"PNG");
        let be =
            |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        (be(16), be(20))
    }

    /// A fresh directory under the system's temporary directory.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("repro-figures-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    /// The size of a blank white 1000 x 600 PNG from the same encoder: a
    /// figure with anything drawn on it compresses to more.
    fn blank_size(dir: &Path) -> u64 {
        let path = dir.join("blank.png");
        let root = BitMapBackend::new(&path, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).unwrap();
        root.present().unwrap();
        drop(root);
        std::fs::metadata(&path).unwrap().len()
    }

    /// Writes the figures of `n` controllers and checks the set of files,
    /// that each is a PNG with something drawn on it, and each size:
    /// 1000 px wide, 600 px high for one row of panels, 400 px per row
    /// otherwise.
    fn check(n: usize, torque_rows: u32, observer_rows: u32) {
        let dir = scratch(&n.to_string());
        let written = write_figures(&dir, &logs(n)).unwrap();
        let height = |rows: u32| if rows == 1 { 600 } else { 400 * rows };
        let expected = [
            ("fig2_q1.png", 1),
            ("fig3_q2.png", 1),
            ("fig4_e1.png", 2),
            ("fig5_e2.png", 2),
            ("fig6_s1.png", 2),
            ("fig7_s2.png", 2),
            ("fig8_u1.png", torque_rows),
            ("fig9_u2.png", torque_rows),
            ("gains.png", 2),
            ("observer.png", observer_rows),
        ];
        let names: Vec<String> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, expected.map(|(f, _)| f.to_string()));
        let blank = blank_size(&dir);
        for (path, (file, rows)) in written.iter().zip(expected) {
            let bytes = std::fs::read(path).unwrap();
            assert_eq!(png_size(&bytes), (1000, height(rows)), "{file}");
            assert!(
                bytes.len() as u64 > blank,
                "{file}: {} bytes, blank {blank}",
                bytes.len()
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn one_controller_writes_ten_figures_of_the_right_size() {
        // One torque panel (no other line to zoom on); one observer row.
        check(1, 1, 1);
    }

    #[test]
    fn three_controllers_share_the_torque_panel() {
        // Overlaid, no zoom (the widest is 3 wide against 2 of the others);
        // two observers, two rows of the observer figure.
        check(3, 1, 2);
    }

    #[test]
    fn seven_controllers_get_small_multiples_of_torque() {
        // Seven panels, two per row: four rows; four observers.
        check(7, 4, 4);
    }
}
