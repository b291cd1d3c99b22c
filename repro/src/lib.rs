//! The paper reproduction as a library: everything `cargo xtask sil`,
//! `hil`, `pil`, `sweep` and `report` write that is not argument parsing,
//! building or running an emulator.
//!
//! - [`runs`]: the options, the [`Runner`] trait a task implements to run
//!   a controller (on the host, over the bridge, on the emulated target),
//!   and the results the report is written from.
//! - [`pipeline`]: runs a scenario through a [`Runner`] and writes the CSV
//!   logs, `metrics.json`, `report.md` and the figures.
//! - [`arm_report`]: `report.md` on another arm (the PUMA 560): the
//!   per-joint table and the promises of issue 16.
//! - [`report`]: `report.md`, the paper's claims with their verdicts, the
//!   targets of the digital design, the terminal summary.
//! - [`figures`]: the PNG figures (the paper's Fig. 2-9, gains, observer)
//!   and the sweep's box plots.
//! - [`sweep`]: Monte-Carlo statistics (divergence rule, nearest-rank
//!   percentiles, `runs.csv`, the sweep's `report.md`).
//! - [`scenarios`]: the all-scenarios report of `cargo xtask report`.
//! - [`output`]: outputs written whole or not at all.
//!
//! Nothing here depends on the wall clock or on machine load: the same
//! runs give the same bytes.

pub mod arm_report;
pub mod figures;
pub mod hil;
pub mod output;
pub mod pil;
pub mod pipeline;
pub mod report;
pub mod runs;
pub mod scenarios;
pub mod sweep;

pub use runs::{ArmRunner, Options, RunResult, Runner, SampleTimeRuns};

/// Scalar type the controllers run in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Scalar {
    /// Double precision (the host default).
    F64,
    /// Single precision (what a Cortex-M4F's FPU runs).
    F32,
    /// Q32.32 fixed point, integer arithmetic only (for cores without an
    /// FPU): `controller_core::real::Q32`.
    Fixed,
}

impl Scalar {
    /// The name in file names and on the command line (`f64`, `f32`,
    /// `fixed`).
    pub fn as_str(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::F32 => "f32",
            Scalar::Fixed => "fixed",
        }
    }
}
