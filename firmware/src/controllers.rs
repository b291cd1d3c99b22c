//! The controllers this firmware carries, chosen at boot by run id.
//!
//! One ELF holds all the paper's run ids of `cargo xtask sil`. The
//! [`hil_bridge::Device`] takes one controller at construction and refuses a
//! `Configure` naming another, so the firmware picks the controller once at
//! boot (from the semihosting command line on QEMU; on a real board from a
//! build setting or a configuration word) and wraps the two controller types
//! in [`FirmwareController`], an enum implementing
//! `Controller<f32, JOINTS>`: one `Device` type, no trait object, no allocation,
//! and a single well-predicted branch per step. Building one ELF per
//! controller would give the same timing and five times the build and flash
//! work.
//!
//! Parameter set 0 is the `Default` of each parameter struct of
//! `controller-core` in `f32`, with the nominal model [`nominal_model`]:
//! `Planar2Dof::default()`, the values of `scenarios/paper.toml` (the
//! scenario loader starts from the same `Default`s and the file repeats
//! them); with the feature `arm-puma560` the arm is the 6-joint PUMA 560
//! ([`JOINTS`], [`Model`]) with the same parameter `Default`s, those of
//! `scenarios/arms/puma560.toml`. So the firmware and `cargo xtask sil
//! --scalar f32` step identical controllers.
//!
//! The controllers are driven through the API a firmware user is told to
//! use (`controller-core`'s `fallback` module and `Ofastsmc::reset_with`),
//! with what the host chose at boot ([`Behaviour`], the boot arguments
//! `fault=` and `start=`; the protocol has no field for them):
//!
//! - every controller is wrapped in `WithFallback` with the chosen
//!   `FaultPolicy` (`fault=zero|hold-last|gravity`; default `zero`, the
//!   policy's own default and what the controllers do alone);
//! - OFASTSMC takes over after each reset, that is after every
//!   `Configure` and `Arm` of the device ([`Start::Bumpless`], `start=`
//!   `bumpless`, the default): its first step takes over, by
//!   `reset_with`, the torque the device held until then, zero (the device
//!   holds zero outside `Armed`), or the sample's measured applied torque
//!   when it has one (the wire's `Sample` has none). `start=law` gives the
//!   law's own first torque, as `cargo xtask sil` does, and `cargo xtask
//!   pil` boots with it. The takeover is bumpless with the ESO
//!   (`ofastsmc-eso`, `ofastsmc-digital`); with the printed observer (7)
//!   `reset_with` has no estimate to preload, and AGITSMC has no takeover:
//!   those start with their law's torque.
//!
//! `set_params` is not used: the device has no run-time parameter path (a
//! `Configure` must name the parameter set the controller was built with,
//! another is refused with `UNKNOWN_PARAM_SET`, `docs/protocol.md` 7.3).
//!
//! Which run ids the firmware carries follows from the registry
//! (`controller_core::registry`): every run whose [`Kind`] it can build
//! ([`carries`]). `cargo xtask pil` and its tests compile this file too
//! (the same table on the host).

// `ArmBoard`: what a controller is told about its hardware (limits, encoder
// resolution, delay, velocity source); this crate's `board` is the chip's.
use controller_core::board::Board as ArmBoard;
use controller_core::{
    Agitsmc, AgitsmcParams, Controller, FaultPolicy, Kind, Ofastsmc, OfastsmcParams, ParamError,
    Real, Registry, RunId, StepInput, StepOutput, Takeover, Telemetry, VelocitySource,
    WithFallback,
};
use hil_bridge::ControllerId;
use nalgebra::SVector;

/// The scalar the controllers compute in; the one place that selects it.
///
/// `f32` (default): on the Cortex-M4F boards in the FPU, on the Cortex-M3
/// (`board-mps2-an385`, `thumbv7m-none-eabi`) in software (the compiler's
/// IEEE single-precision routines), in both cases the operations `cargo
/// xtask sil --scalar f32` performs on the host. With the feature
/// `scalar-fixed`: `controller_core::real::Q32` (Q32.32 fixed point,
/// integer arithmetic only), the wire's `f32` converted at the boundary of
/// [`FirmwareController`]'s `Controller<f32, JOINTS>` by integer operations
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
fn wire_in(input: &StepInput<f32, JOINTS>) -> StepInput<Scalar, JOINTS> {
    *input
}
/// The output in the wire's `f32` (unchanged for `f32`).
#[cfg(not(feature = "scalar-fixed"))]
#[inline(always)]
fn wire_out(out: StepOutput<Scalar, JOINTS>) -> StepOutput<f32, JOINTS> {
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
fn wire_in(input: &StepInput<f32, JOINTS>) -> StepInput<Scalar, JOINTS> {
    controller_core::real::f32_boundary::input_from_f32(input)
}
/// The output in the wire's `f32` (integer-only conversion).
#[cfg(feature = "scalar-fixed")]
#[inline(always)]
fn wire_out(out: StepOutput<Scalar, JOINTS>) -> StepOutput<f32, JOINTS> {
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
/// `torque_limit=L1:L2:...`, `q_resolution=R1:R2:...` and
/// `dq_noise=N1:N2:...` ([`JOINTS`]
/// values, each the bits of an `f32` in hexadecimal, so that the value is
/// exactly the host's `f32`; colons, since QEMU's `-semihosting-config`
/// takes commas as its own separator), `delay=N` (samples) and
/// `velocity=differenced|measured`. `Ok(false)`: not a board argument;
/// `Err(key)`: a board argument whose value does not parse (or has another
/// number of values than [`JOINTS`]).
pub fn board_arg(board: &mut ArmBoard<f32, JOINTS>, arg: &str) -> Result<bool, &'static str> {
    let pair = |v: &str| -> Option<[f32; JOINTS]> {
        // `split_once`, not `split`: `split`'s searcher keeps a panic path
        // (a slice index) that the whole-firmware no-panic proof refuses.
        let mut out = [0.0; JOINTS];
        let mut rest = Some(v);
        for o in &mut out {
            let (x, tail) = match rest?.split_once(':') {
                Some((x, tail)) => (x, Some(tail)),
                None => (rest?, None),
            };
            *o = u32::from_str_radix(x, 16).ok().map(f32::from_bits)?;
            rest = tail;
        }
        rest.is_none().then_some(out)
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
        "dq_noise" => board.dq_noise = pair(value).ok_or("dq_noise")?.into(),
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

/// How OFASTSMC starts after a reset of the device (`Configure`, `Arm`);
/// see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// The first step after a reset takes over the torque the device held
    /// (`Ofastsmc::reset_with`): zero, or the sample's measured applied
    /// torque. The default.
    #[default]
    Bumpless,
    /// The law's own first torque (a plain reset), as `cargo xtask sil`,
    /// whose simulated arm starts at rest, held at its initial position.
    Law,
}

/// What the host chooses at boot about the controller's behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Behaviour {
    /// The torque of a fault step (`fault=`; default `zero`).
    pub fault: FaultPolicy,
    /// How OFASTSMC starts after a reset (`start=`; default `bumpless`).
    pub start: Start,
}

/// Applies one behaviour argument of the boot command line to `b`:
/// `fault=zero|hold-last|gravity` and `start=bumpless|law`. `Ok(false)`:
/// not a behaviour argument; `Err(key)`: one whose value is not one of
/// these.
pub fn behaviour_arg(b: &mut Behaviour, arg: &str) -> Result<bool, &'static str> {
    let Some((key, value)) = arg.split_once('=') else {
        return Ok(false);
    };
    match key {
        "fault" => {
            b.fault = match value {
                "zero" => FaultPolicy::Zero,
                "hold-last" => FaultPolicy::HoldLast,
                "gravity" => FaultPolicy::Gravity,
                _ => return Err("fault"),
            }
        }
        "start" => {
            b.start = match value {
                "bumpless" => Start::Bumpless,
                "law" => Start::Law,
                _ => return Err("start"),
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// The joints of the arm this firmware is built for: 2, the paper's
/// planar arm, by default; 6, the PUMA 560, with the feature
/// `arm-puma560`. The one place (with [`Model`] and [`nominal_model`]) that
/// selects the arm.
#[cfg(not(feature = "arm-puma560"))]
pub const JOINTS: usize = 2;
/// See the 2-joint [`JOINTS`].
#[cfg(feature = "arm-puma560")]
pub const JOINTS: usize = 6;

/// The controllers' nominal model: the paper's planar arm.
#[cfg(not(feature = "arm-puma560"))]
pub type Model = controller_core::Planar2Dof<Scalar>;
/// The controllers' nominal model: the PUMA 560 as a serial chain.
#[cfg(feature = "arm-puma560")]
pub type Model = controller_core::SerialChain<Scalar, JOINTS>;

/// The nominal model of parameter set 0: `Planar2Dof::default()`, the
/// values of `scenarios/paper.toml`.
#[cfg(not(feature = "arm-puma560"))]
pub fn nominal_model() -> Model {
    controller_core::Planar2Dof::default()
}
/// The nominal model of parameter set 0: `controller_core::puma560` in
/// `f64` rounded to [`Scalar`], as `cargo xtask sil --scalar f32` builds it
/// from `scenarios/arms/puma560.toml` (`plant_sim::Puma560::cast`), so
/// that the two step identical controllers (the table built in `f32`
/// directly rounds its inertia bound differently).
#[cfg(feature = "arm-puma560")]
pub fn nominal_model() -> Model {
    controller_core::puma560::<f64>().cast()
}

#[cfg(all(feature = "arm-puma560", feature = "scalar-fixed"))]
compile_error!(
    "the feature `arm-puma560` is built for `f32` only: `scalar-fixed` (Q32.32) is not supported for the 6-joint PUMA 560"
);
#[cfg(all(feature = "arm-puma560", feature = "board-stm32f405"))]
compile_error!(
    "the feature `arm-puma560` needs a board with 6 torque outputs: `board-stm32f405` drives 2 (TIM3 CH1, CH2)"
);

/// `ts_us` in seconds, rounded once to [`Scalar`] from the correctly
/// rounded `f64` quotient, as the host rounds its `f64` sample time.
fn seconds(ts_us: u32) -> Scalar {
    Scalar::c(f64::from(ts_us) / 1e6)
}

/// A controller of the firmware behind the chosen fault policy.
pub type Fallback<C> = WithFallback<C, Model, Scalar, JOINTS>;

/// Any of the firmware's controllers, in [`Scalar`] for the 2-DOF arm,
/// each behind the fault policy chosen at boot.
// One instance lives for the whole run and there is no heap to box the
// larger variant into: the enum is as large as OFASTSMC (with the board
// estimator's state) whatever its layout.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum FirmwareController {
    /// OFASTSMC (any law and observer), with its start.
    Ofastsmc(Fallback<StartOnReset>),
    /// AGITSMC (reconstruction).
    Agitsmc(Fallback<Agitsmc<Scalar, Model, JOINTS>>),
}

/// OFASTSMC with the [`Start`] chosen at boot: after each reset, the first
/// step with a finite input takes over (`reset_with`) the torque held until
/// then when the start is [`Start::Bumpless`]. A fault step (a non-finite
/// input) leaves the takeover to the next step.
#[derive(Debug, Clone)]
pub struct StartOnReset {
    controller: Ofastsmc<Scalar, Model, JOINTS>,
    start: Start,
    /// The next step with a finite input takes over.
    take_over: bool,
}

impl StartOnReset {
    /// `controller` with `start`; the first takeover waits for a reset (the
    /// device resets at every `Configure` and `Arm`, before any step).
    pub fn new(controller: Ofastsmc<Scalar, Model, JOINTS>, start: Start) -> Self {
        Self {
            controller,
            start,
            take_over: false,
        }
    }
}

impl StartOnReset {
    /// The takeover at `input` when it is finite, once per reset: out of
    /// line, with its finiteness check, so that the other steps carry
    /// neither (the check inlined cost ~50 instructions a step on the
    /// Cortex-M4F: the compiler evaluated it before the flag).
    #[cold]
    #[inline(never)]
    fn take_over(&mut self, input: &StepInput<Scalar, JOINTS>) {
        if !input.is_finite() {
            return;
        }
        self.take_over = false;
        // The device held zero torque outside `Armed`; a board that
        // measures the applied torque says so itself.
        let torque = input.tau_applied.unwrap_or_else(SVector::zeros);
        self.controller.reset_with(&Takeover {
            input: *input,
            torque,
            gains: None,
        });
    }
}

impl Controller<Scalar, JOINTS> for StartOnReset {
    #[inline]
    fn step(&mut self, input: &StepInput<Scalar, JOINTS>) -> StepOutput<Scalar, JOINTS> {
        if self.take_over {
            self.take_over(input);
        }
        self.controller.step(input)
    }

    fn reset(&mut self) {
        self.controller.reset();
        self.take_over = self.start == Start::Bumpless;
    }

    fn sample_time(&self) -> Scalar {
        self.controller.sample_time()
    }

    fn telemetry(&self) -> Telemetry {
        self.controller.telemetry()
    }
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
    /// (`with_board`; [`ArmBoard::ideal`] for the paper's simulation), with
    /// the default [`Behaviour`] (see [`FirmwareController::with_behaviour`]);
    /// `None` for an id this firmware does not carry.
    pub fn build(
        id: ControllerId,
        ts_us: u32,
        board: ArmBoard<f32, JOINTS>,
    ) -> Option<Result<Self, ParamError>> {
        Self::build_run(Registry::STANDARD.by_protocol_id(id.0)?, ts_us, board)
    }

    /// The same controller with `behaviour` (before its first step).
    pub fn with_behaviour(mut self, behaviour: Behaviour) -> Self {
        match &mut self {
            Self::Ofastsmc(c) => {
                c.set_policy(behaviour.fault);
                c.inner_mut().start = behaviour.start;
            }
            Self::Agitsmc(c) => c.set_policy(behaviour.fault),
        }
        self
    }

    /// Builds run `id` (of any registry) as [`FirmwareController::build`]
    /// does; `None` when this firmware does not carry its kind.
    pub fn build_run(
        id: RunId,
        ts_us: u32,
        board: ArmBoard<f32, JOINTS>,
    ) -> Option<Result<Self, ParamError>> {
        let Behaviour { fault, start } = Behaviour::default();
        let model = nominal_model();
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
                Ofastsmc::new(params, model)
                    .and_then(|c| c.with_board(board))
                    .map(|c| {
                        let c = StartOnReset::new(c, start);
                        Self::Ofastsmc(WithFallback::new(c, model, fault))
                    })
            }
            Kind::Agitsmc => {
                let params = AgitsmcParams::<Scalar> {
                    ts,
                    ..Default::default()
                };
                Agitsmc::new(params, model)
                    .and_then(|c| c.with_board(board))
                    .map(|c| Self::Agitsmc(WithFallback::new(c, model, fault)))
            }
            _ => return None,
        })
    }
}

impl Controller<f32, JOINTS> for FirmwareController {
    // Inlined into the device loop, as before the wrappers: a call here
    // made the caller copy the 108-byte output, ~130 instructions a step.
    #[inline(always)]
    fn step(&mut self, input: &StepInput<f32, JOINTS>) -> StepOutput<f32, JOINTS> {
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

// Run on the host by `cargo test -p xtask` (which compiles this file; the
// firmware itself has no test harness).
#[cfg(test)]
mod tests {
    use super::*;
    use controller_core::{Manipulator, Planar2Dof};
    use nalgebra::Vector2;

    /// A sample where the law commands tens of N m (the arm held away from
    /// the reference).
    fn sample(t: f32) -> StepInput<f32, 2> {
        StepInput {
            t,
            q: Vector2::new(0.4, -0.3),
            dq: Vector2::new(0.2, 0.1),
            qd: Vector2::new(0.42, -0.28),
            dqd: Vector2::zeros(),
            ddqd: Vector2::zeros(),
            tau_applied: None,
        }
    }

    fn build(id: ControllerId, behaviour: Behaviour) -> FirmwareController {
        let c = FirmwareController::build(id, PAPER_TS_US, ArmBoard::ideal());
        c.and_then(Result::ok)
            .expect("carried")
            .with_behaviour(behaviour)
    }

    const LAW: Behaviour = Behaviour {
        fault: FaultPolicy::Zero,
        start: Start::Law,
    };

    #[test]
    fn the_law_start_steps_as_the_plain_controller_sil_runs() {
        // What `cargo xtask pil` relies on (it boots with `start=law`).
        let params = OfastsmcParams::<f32> {
            law: controller_core::ControlLaw::Digital,
            observer: controller_core::ObserverKind::Eso,
            ..Default::default()
        };
        let plain = Ofastsmc::new(params, Planar2Dof::default()).unwrap();
        same_steps(build(ControllerId::OFASTSMC_DIGITAL, LAW), plain, 300);
    }

    /// `a` and `b`, reset, give the same outputs for `n` steps.
    fn same_steps(mut a: impl Controller<f32, 2>, mut b: impl Controller<f32, 2>, n: usize) {
        a.reset();
        b.reset();
        for k in 0..n {
            let x = sample(k as f32 * 1e-3);
            assert_eq!(a.step(&x), b.step(&x), "step {k}");
        }
    }

    #[test]
    fn the_bumpless_start_takes_over_the_held_zero_torque_after_every_reset() {
        let mut law = build(ControllerId::OFASTSMC_DIGITAL, LAW);
        let mut c = build(ControllerId::OFASTSMC_DIGITAL, Behaviour::default());
        assert_eq!(Behaviour::default().start, Start::Bumpless);
        for _ in 0..2 {
            law.reset();
            c.reset();
            let first = c.step(&sample(0.0)).torque;
            // X - fl(X - 0) within 4 roundings of |X| < 64 N m in f32
            // (controller-core/tests/api.rs): 3.1e-5 N m.
            assert!(first.amax() <= 3.1e-5, "first torque {first}");
            // The law's own first torque is far from zero.
            assert!(law.step(&sample(0.0)).torque.amax() > 1.0);
            // Then the observer lets the law's torque in: it moves off zero.
            let second = c.step(&sample(1e-3)).torque;
            assert!(second.amax() > first.amax(), "second torque {second}");
        }
    }

    #[test]
    fn a_bumpless_start_waits_for_a_finite_sample() {
        let mut c = build(ControllerId::OFASTSMC_DIGITAL, Behaviour::default());
        c.reset();
        let mut bad = sample(0.0);
        bad.q.x = f32::NAN;
        assert!(c.step(&bad).status.is_fault());
        assert!(c.step(&sample(0.0)).torque.amax() <= 3.1e-5);
    }

    #[test]
    fn agitsmc_and_the_printed_observer_start_with_their_law_whatever_the_start() {
        for id in [
            ControllerId::AGITSMC,
            ControllerId::OFASTSMC_PAPER,
            ControllerId::OFASTSMC_CORRECTED,
        ] {
            same_steps(build(id, LAW), build(id, Behaviour::default()), 50);
        }
    }

    #[test]
    fn a_fault_step_commands_the_policy_chosen_at_boot() {
        let good = sample(0.0);
        let mut bad = sample(1e-3);
        bad.dq.y = f32::INFINITY;
        let g = Planar2Dof::<f32>::default()
            .dynamics(&bad.q, &Vector2::zeros())
            .g;
        for id in [ControllerId::OFASTSMC_DIGITAL, ControllerId::AGITSMC] {
            for fault in [
                FaultPolicy::Zero,
                FaultPolicy::HoldLast,
                FaultPolicy::Gravity,
            ] {
                let mut c = build(id, Behaviour { fault, ..LAW });
                c.reset();
                let last = c.step(&good).torque;
                assert!(last.amax() > 1.0);
                let out = c.step(&bad);
                assert!(out.status.is_fault());
                let want = match fault {
                    FaultPolicy::HoldLast => last,
                    FaultPolicy::Gravity => g,
                    _ => Vector2::zeros(),
                };
                assert_eq!(out.torque, want, "{id:?} {fault:?}");
            }
        }
    }

    #[test]
    fn board_arguments_take_one_value_per_joint_and_name_a_wrong_count() {
        let mut b = ArmBoard::<f32, JOINTS>::ideal();
        let (x, y) = (1.5f32.to_bits(), (-0.25f32).to_bits());
        assert_eq!(
            board_arg(&mut b, &format!("torque_limit={x:08x}:{y:08x}")),
            Ok(true)
        );
        assert_eq!(b.torque_limit, Some(Vector2::new(1.5, -0.25)));
        for bad in [
            format!("torque_limit={x:08x}"),
            format!("torque_limit={x:08x}:{y:08x}:{y:08x}"),
            format!("torque_limit={x:08x}:"),
            format!("torque_limit=:{y:08x}"),
            "torque_limit=".to_string(),
        ] {
            assert_eq!(board_arg(&mut b, &bad), Err("torque_limit"), "{bad}");
        }
        assert_eq!(
            board_arg(&mut b, &format!("q_resolution={y:08x}:zz")),
            Err("q_resolution")
        );
        // A refused argument leaves the board as it was.
        assert_eq!(b.torque_limit, Some(Vector2::new(1.5, -0.25)));
        assert_eq!(b.q_resolution, Vector2::zeros());
    }

    #[test]
    fn behaviour_arguments_parse_and_name_a_bad_value() {
        let mut b = Behaviour::default();
        assert_eq!(behaviour_arg(&mut b, "fault=hold-last"), Ok(true));
        assert_eq!(behaviour_arg(&mut b, "start=law"), Ok(true));
        assert_eq!(
            b,
            Behaviour {
                fault: FaultPolicy::HoldLast,
                start: Start::Law
            }
        );
        assert_eq!(behaviour_arg(&mut b, "fault=gravity"), Ok(true));
        assert_eq!(b.fault, FaultPolicy::Gravity);
        assert_eq!(behaviour_arg(&mut b, "fault=hold"), Err("fault"));
        assert_eq!(behaviour_arg(&mut b, "start=soft"), Err("start"));
        assert_eq!(behaviour_arg(&mut b, "delay=2"), Ok(false));
        assert_eq!(behaviour_arg(&mut b, "ofastsmc-eso"), Ok(false));
        assert_eq!(b.fault, FaultPolicy::Gravity);
    }
}
