//! Host simulator of a serial manipulator of `N` joints (the paper's 2-link
//! arm or the 6-joint PUMA 560, [`arm`]): the plant with its disturbance
//! and actuator-fault models, the reference trajectory, the sampled loop
//! (zero-order hold, RK4), plant-only effects (friction, payload, actuator
//! saturation, sensor quantisation and delay), scenario files, the run log
//! and the metrics.
//!
//! Every type with a joint count has it as a const parameter defaulting to
//! the paper's 2 (`Log` is `Log<2>`, `Scenario` the 2-link scenario). A
//! file of any arm is read and run with [`AnyScenario`]:
//!
//! ```no_run
//! use plant_sim::{AnyScenario, RunId};
//! let sc = AnyScenario::load("scenarios/puma560.toml".as_ref()).unwrap();
//! let runs = sc.run::<f64>(&[RunId::OFASTSMC_DIGITAL]).unwrap();
//! for (id, csv, joints) in runs.summaries() {
//!     println!("{id}: {} joints, e_max_1s of joint 1 {}", joints.len(), joints[0].e_max_1s);
//!     let _ = csv;
//! }
//! ```

pub mod arm;
pub mod board;
pub mod closed_loop;
pub mod disturbance;
pub mod effects;
pub mod fault;
pub mod limits;
pub mod log;
pub mod metrics;
pub mod per_joint;
pub mod plant;
pub mod state;
pub mod trajectory;

pub use arm::{ArmKind, ArmModel, ArmSection, Puma560};
pub use board::BoardSection;
pub use closed_loop::{run, MeasurementNoise, PlantSetup, Timing};
pub use disturbance::{Disturbance, DisturbanceTerm};
pub use effects::{ActuatorSaturation, CoulombFriction, Payload, SensorChain, SensorModel};
pub use fault::{ActuatorFault, FaultSet};
pub use log::{Log, Sample, JOINTS};
pub use plant::{JointState, Plant, SingularInertia};
pub use trajectory::{Reference, Trajectory};
pub mod scenario;
pub use scenario::{
    check_distinct, parse_run_ids, AnyRuns, AnyScenario, RunController, RunId, Scenario,
    ScenarioError, ScenarioRun,
};
