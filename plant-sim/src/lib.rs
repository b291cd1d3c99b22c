//! Host simulator of the paper's manipulator: the plant with its disturbance
//! and actuator-fault models, the reference trajectory, the sampled loop
//! (zero-order hold, RK4), scenario files, the run log and the metrics.
#![warn(missing_docs)]

pub mod log;
pub mod metrics;

pub use log::{Log, Sample, JOINTS};
