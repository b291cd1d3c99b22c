//! The controllers this firmware carries, chosen at boot by run id.
//!
//! One ELF holds all the paper's run ids of `cargo xtask sil`. The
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
//!
//! Which run ids the firmware carries follows from the registry
//! (`controller_core::registry`): every run whose [`Kind`] it can build
//! ([`carries`]). `cargo xtask pil` and its tests compile this file too
//! (the same table on the host).

// `ArmBoard`: what a controller is told about its hardware (limits, encoder
// resolution, delay, velocity source); this crate's `board` is the chip's.
use controller_core::board::Board as ArmBoard;
use controller_core::{
    Agitsmc, AgitsmcParams, Controller, Kind, Ofastsmc, OfastsmcParams, ParamError, Planar2Dof,
    Real, Registry, RunId, StepInput, StepOutput, Telemetry, VelocitySource,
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

/// `true` for the kinds of controller this firmware builds: OFASTSMC (any
/// law and observer) and AGITSMC.
pub const fn carries(kind: Kind) -> bool {
    matches!(kind, Kind::Ofastsmc { .. } | Kind::Agitsmc)
}

/// The runs of `registry` this firmware carries, in registry order.
pub fn carried(registry: Registry) -> impl Iterator<Item = RunId> {
    registry
        .ids()
        .iter()
        .copied()
        .filter(|id| carries(id.kind()))
}

/// How many runs of the project's registry the firmware carries.
const CARRIED: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < RunId::ALL.len() {
        if carries(RunId::ALL[i].kind()) {
            n += 1;
        }
        i += 1;
    }
    n
};

/// The run ids this firmware carries and their protocol ids
/// (`docs/protocol.md` section 7.3): [`carried`] of the project's registry.
pub const RUN_IDS: [(&str, ControllerId); CARRIED] = {
    let mut out = [("", ControllerId(0)); CARRIED];
    let (mut i, mut n) = (0, 0);
    while i < RunId::ALL.len() {
        let id = RunId::ALL[i];
        if carries(id.kind()) {
            out[n] = (id.as_str(), ControllerId::of(id));
            n += 1;
        }
        i += 1;
    }
    out
};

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

/// Applies one board argument of the boot command line to `board`:
/// `torque_limit=L1:L2` and `q_resolution=R1:R2` (each the bits of an `f32`
/// in hexadecimal, so that the value is exactly the host's `f32`; a colon,
/// since QEMU's `-semihosting-config` takes commas as its own separator),
/// `delay=N` (samples) and `velocity=differenced|measured`. `Ok(false)`: not
/// a board argument; `Err(key)`: a board argument whose value does not parse.
pub fn board_arg(board: &mut ArmBoard<f32, 2>, arg: &str) -> Result<bool, &'static str> {
    let pair = |v: &str| -> Option<[f32; 2]> {
        let (a, b) = v.split_once(':')?;
        let f = |x: &str| u32::from_str_radix(x, 16).ok().map(f32::from_bits);
        Some([f(a)?, f(b)?])
    };
    let Some((key, value)) = arg.split_once('=') else {
        return Ok(false);
    };
    match key {
        "torque_limit" => {
            let l = pair(value).ok_or("torque_limit")?;
            board.torque_limit = Some(l.into());
        }
        "q_resolution" => board.q_resolution = pair(value).ok_or("q_resolution")?.into(),
        "delay" => board.delay = value.parse().map_err(|_| "delay")?,
        "velocity" => {
            board.velocity = match value {
                "differenced" => VelocitySource::Differenced,
                "measured" => VelocitySource::Measured,
                _ => return Err("velocity"),
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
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

/// The protocol id of run id `name`, `None` for an unknown name or one
/// this firmware does not carry.
pub fn controller_id(name: &str) -> Option<ControllerId> {
    controller_id_in(Registry::STANDARD, name)
}

/// [`controller_id`] in `registry`.
pub fn controller_id_in(registry: Registry, name: &str) -> Option<ControllerId> {
    carried(registry)
        .find(|id| id.as_str() == name)
        .map(ControllerId::of)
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
    /// time `ts_us` (see [`param_set`]), told its hardware `board`
    /// (`with_board`; [`ArmBoard::ideal`] for the paper's simulation);
    /// `None` for an id this firmware does not carry.
    pub fn build(
        id: ControllerId,
        ts_us: u32,
        board: ArmBoard<f32, 2>,
    ) -> Option<Result<Self, ParamError>> {
        Self::build_run(Registry::STANDARD.by_protocol_id(id.0)?, ts_us, board)
    }

    /// Builds run `id` (of any registry) as [`FirmwareController::build`]
    /// does; `None` when this firmware does not carry its kind.
    pub fn build_run(
        id: RunId,
        ts_us: u32,
        board: ArmBoard<f32, 2>,
    ) -> Option<Result<Self, ParamError>> {
        let ts = seconds(ts_us);
        // The wire's `f32` board in the controllers' scalar (the identity
        // for `f32`; for `Q32` through `f64`, once at boot).
        let board = board.cast::<Scalar>();
        Some(match id.kind() {
            Kind::Ofastsmc { law, observer } => {
                let params = OfastsmcParams::<Scalar> {
                    ts,
                    law,
                    observer,
                    ..Default::default()
                };
                Ofastsmc::new(params, Planar2Dof::default())
                    .and_then(|c| c.with_board(board))
                    .map(Self::Ofastsmc)
            }
            Kind::Agitsmc => {
                let params = AgitsmcParams::<Scalar> {
                    ts,
                    ..Default::default()
                };
                Agitsmc::new(params, Planar2Dof::default())
                    .and_then(|c| c.with_board(board))
                    .map(Self::Agitsmc)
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
