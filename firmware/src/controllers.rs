//! The controllers this firmware carries, chosen at boot by run id.
//!
//! One ELF holds all five run ids of `cargo xtask sil`. The
//! [`hil_bridge::Device`] takes one controller at construction and refuses a
//! `Configure` naming another, so the firmware picks the controller once at
//! boot (from the semihosting command line on QEMU; on a real board from a
//! build setting or a configuration word) and wraps the two controller types
//! in [`FirmwareController`], an enum implementing
//! `Controller<f32, 2>`: one `Device` type, no trait object, no allocation,
//! and a single well-predicted branch per step. Building one ELF per
//! controller would give the same timing and five times the build and flash
//! work.
//!
//! Parameter set 0 is the `Default` of each parameter struct of
//! `controller-core` in `f32`, with the nominal model `Planar2Dof::default()`:
//! these are the values of `scenarios/paper.toml` (the scenario loader starts
//! from the same `Default`s and the file repeats them), so the firmware and
//! `cargo xtask sil --scalar f32` step identical controllers.

use controller_core::{
    Agitsmc, AgitsmcParams, ControlLaw, Controller, ObserverKind, Ofastsmc, OfastsmcParams,
    ParamError, Planar2Dof, Real, StepInput, StepOutput, Telemetry,
};
use hil_bridge::ControllerId;

/// The scalar the controllers compute in; the one place that selects it.
///
/// `f32` (default): on the Cortex-M4F boards in the FPU, on the Cortex-M3
/// (`board-mps2-an385`, `thumbv7m-none-eabi`) in software (the compiler's
/// IEEE single-precision routines), in both cases the operations `cargo
/// xtask sil --scalar f32` performs on the host. With the feature
/// `scalar-fixed`: `controller_core::real::Q32` (Q32.32 fixed point,
/// integer arithmetic only), the wire's `f32` converted at the boundary of
/// [`FirmwareController`]'s `Controller<f32, 2>` by integer operations
/// ([`wire_in`], [`wire_out`]), as `cargo xtask sil --scalar fixed`'s
/// `F32Boundary` does on the host.
#[cfg(not(feature = "scalar-fixed"))]
pub type Scalar = f32;
/// See the `f32` alias.
#[cfg(feature = "scalar-fixed")]
pub type Scalar = controller_core::real::Q32;

/// The wire's sample in [`Scalar`] (unchanged for `f32`).
#[cfg(not(feature = "scalar-fixed"))]
#[inline(always)]
fn wire_in(input: &StepInput<f32, 2>) -> StepInput<Scalar, 2> {
    *input
}
/// The output in the wire's `f32` (unchanged for `f32`).
#[cfg(not(feature = "scalar-fixed"))]
#[inline(always)]
fn wire_out(out: StepOutput<Scalar, 2>) -> StepOutput<f32, 2> {
    out
}
/// A value in the wire's `f32` (unchanged for `f32`).
#[cfg(not(feature = "scalar-fixed"))]
#[inline(always)]
fn wire_scalar(x: Scalar) -> f32 {
    x
}
/// A value in the wire's `f32` (integer-only conversion).
#[cfg(feature = "scalar-fixed")]
#[inline(always)]
fn wire_scalar(x: Scalar) -> f32 {
    x.to_f32()
}
/// The wire's sample in [`Scalar`] (integer-only conversion).
#[cfg(feature = "scalar-fixed")]
#[inline(always)]
fn wire_in(input: &StepInput<f32, 2>) -> StepInput<Scalar, 2> {
    controller_core::real::f32_boundary::input_from_f32(input)
}
/// The output in the wire's `f32` (integer-only conversion).
#[cfg(feature = "scalar-fixed")]
#[inline(always)]
fn wire_out(out: StepOutput<Scalar, 2>) -> StepOutput<f32, 2> {
    controller_core::real::f32_boundary::output_to_f32(&out)
}

/// Run ids and their protocol ids (`docs/protocol.md` section 7.3).
pub const RUN_IDS: [(&str, ControllerId); 5] = [
    ("ofastsmc-paper", ControllerId::OFASTSMC_PAPER),
    ("ofastsmc-corrected", ControllerId::OFASTSMC_CORRECTED),
    ("ofastsmc-eso", ControllerId::OFASTSMC_ESO),
    ("ofastsmc-digital", ControllerId::OFASTSMC_DIGITAL),
    ("agitsmc", ControllerId::AGITSMC),
];

/// The sample time of parameter set 0 (the paper's), microseconds.
pub const PAPER_TS_US: u32 = 1000;

/// The parameter set of the paper's parameters at sample time `ts_us`:
/// set 0 is the paper's 1 ms; set `n` in 1..=65535 (other than 1000) is the
/// same parameters at `Ts = n` us (the sample-time study of
/// `cargo xtask sil`). `None` when `ts_us` has no set.
pub fn param_set(ts_us: u32) -> Option<u16> {
    if ts_us == PAPER_TS_US {
        Some(0)
    } else {
        u16::try_from(ts_us).ok().filter(|&n| n != 0)
    }
}

/// `ts_us` in seconds, rounded once to [`Scalar`] from the correctly
/// rounded `f64` quotient, as the host rounds its `f64` sample time.
fn seconds(ts_us: u32) -> Scalar {
    Scalar::c(f64::from(ts_us) / 1e6)
}

/// Any of the firmware's controllers, in [`Scalar`] for the 2-DOF arm.
// One instance lives for the whole run and there is no heap to box the
// larger variant into: the enum is as large as OFASTSMC (with the board
// estimator's state) whatever its layout.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum FirmwareController {
    /// OFASTSMC (any law and observer).
    Ofastsmc(Ofastsmc<Scalar, Planar2Dof<Scalar>, 2>),
    /// AGITSMC (reconstruction).
    Agitsmc(Agitsmc<Scalar, Planar2Dof<Scalar>, 2>),
}

/// The protocol id of run id `name`, `None` for an unknown name.
pub fn controller_id(name: &str) -> Option<ControllerId> {
    RUN_IDS.iter().find(|(n, _)| *n == name).map(|&(_, id)| id)
}

/// The run id of protocol id `id` (`"?"` when unknown).
pub fn run_id(id: ControllerId) -> &'static str {
    RUN_IDS
        .iter()
        .find(|(_, i)| *i == id)
        .map_or("?", |&(n, _)| n)
}

impl FirmwareController {
    /// Builds the controller `id` with the paper's parameters at sample
    /// time `ts_us` (see [`param_set`]); `None` for an id this firmware
    /// does not carry.
    pub fn build(id: ControllerId, ts_us: u32) -> Option<Result<Self, ParamError>> {
        let ts = seconds(ts_us);
        let ofastsmc = |law, observer| {
            let params = OfastsmcParams::<Scalar> {
                ts,
                law,
                observer,
                ..Default::default()
            };
            Ofastsmc::new(params, Planar2Dof::default()).map(Self::Ofastsmc)
        };
        Some(match id {
            ControllerId::OFASTSMC_PAPER => ofastsmc(ControlLaw::Paper, ObserverKind::Paper),
            ControllerId::OFASTSMC_CORRECTED => {
                ofastsmc(ControlLaw::Corrected, ObserverKind::Paper)
            }
            ControllerId::OFASTSMC_ESO => ofastsmc(ControlLaw::Paper, ObserverKind::Eso),
            ControllerId::OFASTSMC_DIGITAL => ofastsmc(ControlLaw::Digital, ObserverKind::Eso),
            ControllerId::AGITSMC => {
                let params = AgitsmcParams::<Scalar> {
                    ts,
                    ..Default::default()
                };
                Agitsmc::new(params, Planar2Dof::default()).map(Self::Agitsmc)
            }
            _ => return None,
        })
    }
}

impl Controller<f32, 2> for FirmwareController {
    #[inline]
    fn step(&mut self, input: &StepInput<f32, 2>) -> StepOutput<f32, 2> {
        let input = wire_in(input);
        wire_out(match self {
            Self::Ofastsmc(c) => c.step(&input),
            Self::Agitsmc(c) => c.step(&input),
        })
    }

    fn reset(&mut self) {
        match self {
            Self::Ofastsmc(c) => c.reset(),
            Self::Agitsmc(c) => c.reset(),
        }
    }

    fn sample_time(&self) -> f32 {
        let ts = match self {
            Self::Ofastsmc(c) => c.sample_time(),
            Self::Agitsmc(c) => c.sample_time(),
        };
        wire_scalar(ts)
    }

    fn telemetry(&self) -> Telemetry {
        match self {
            Self::Ofastsmc(c) => c.telemetry(),
            Self::Agitsmc(c) => c.telemetry(),
        }
    }
}
