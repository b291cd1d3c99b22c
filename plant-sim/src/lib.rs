//! Host simulator of the paper's manipulator: the plant with its disturbance
//! and actuator-fault models, the reference trajectory, the sampled loop
//! (zero-order hold, RK4), plant-only effects (friction, payload, actuator
//! saturation, sensor quantisation and delay), scenario files, the run log
//! and the metrics.

pub mod board;
pub mod closed_loop;
pub mod disturbance;
pub mod effects;
pub mod fault;
pub mod limits;
pub mod log;
pub mod metrics;
pub mod plant;
pub mod state;
pub mod trajectory;

pub use board::BoardSection;
pub use closed_loop::{run, MeasurementNoise, PlantSetup, Timing};
pub use disturbance::{Disturbance, DisturbanceTerm};
pub use effects::{ActuatorSaturation, CoulombFriction, Payload, SensorChain, SensorModel};
pub use fault::{ActuatorFault, FaultSet};
pub use log::{Log, Sample, JOINTS};
pub use plant::{JointState, Plant};
pub use trajectory::{Reference, Trajectory};
pub mod scenario;
pub use scenario::{check_distinct, parse_run_ids, RunController, RunId, Scenario, ScenarioError};
