//! `no_std`, allocation-free OFASTSMC and AGITSMC controllers for robot
//! manipulators.
//!
//! - [`Ofastsmc`]: observer-based finite-time adaptive reinforced
//!   super-twisting sliding mode control, paper (4)-(9), with the printed and
//!   the corrected control law ([`ControlLaw`]).
//! - [`Agitsmc`]: a reconstruction of the paper's AGITSMC baseline.
//! - Textbook baselines behind the same interface: [`Pid`] (with gravity
//!   compensation), [`ComputedTorque`], [`BoundarySmc`] (classic sliding
//!   mode with `sat(s/phi)`) and [`SuperTwisting`] (Levant's STA).
//! - [`Manipulator`]: the dynamics (1), with [`Planar2Dof`], the paper's arm
//!   (35)-(37), used both as the controllers' nominal model and by the plant
//!   simulator; [`SerialChain`], any serial arm of revolute joints from a
//!   Denavit-Hartenberg link table (composite-rigid-body inertia,
//!   Christoffel Coriolis matrix, Newton-Euler gravity and inverse
//!   dynamics), with the PUMA 560 of the Robotics Toolbox ([`puma560()`]).
//!
//! Everything is generic over the scalar ([`Real`]: `f32` and `f64`) and the
//! number of joints `N` (a const generic). Each controller implements
//! [`Controller`]: `step(&mut self, &StepInput) -> StepOutput`, which never
//! panics, never allocates, runs in a time bounded independently of the data,
//! and answers a non-finite input with zero torque and a fault flag.
//!
//! Parameters are plain structs whose `Default` holds the paper's values; the
//! constructors validate them and name the offending field in a
//! [`ParamError`].
#![no_std]

pub mod agitsmc;
pub mod board;
pub mod boundary_smc;
pub mod computed_torque;
pub mod controller;
pub mod differentiator;
pub mod error;
pub mod eso;
pub mod fallback;
pub mod linalg;
pub mod model;
pub mod ofastsmc;
mod params;
pub mod pid;
pub mod predictor;
pub mod puma560;
pub mod real;
pub mod registry;
pub mod serial_chain;
mod spatial;
pub mod super_twisting;
pub mod velocity_filter;

pub use agitsmc::{Agitsmc, AgitsmcParams, AgitsmcState};
pub use board::{Board, VelocitySource};
pub use boundary_smc::{BoundarySmc, BoundarySmcParams};
pub use computed_torque::{ComputedTorque, ComputedTorqueParams};
pub use controller::{Controller, Status, StepInput, StepOutput, Telemetry, Terms};
pub use error::ParamError;
pub use eso::{EsoParams, EsoState};
pub use fallback::{FaultPolicy, WithFallback};
pub use model::{Dynamics, Manipulator, ModelTerms, Planar2Dof};
pub use ofastsmc::{ControlLaw, ObserverKind, Ofastsmc, OfastsmcParams, OfastsmcState, Takeover};
pub use pid::{Pid, PidParams, PidState};
pub use puma560::puma560;
pub use real::Real;
pub use registry::{Kind, Registry, RunId};
pub use serial_chain::{Link, SerialChain};
pub use super_twisting::{SuperTwisting, SuperTwistingParams, SuperTwistingState};
