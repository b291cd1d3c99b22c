//! Cortex-M4F firmware: the [`hil_bridge::Device`] loop around a
//! `controller-core` controller in `f32`, for processor-in-the-loop runs on
//! QEMU (`cargo xtask pil`: `mps2-an386`, or the STM32F405's
//! `netduinoplus2`) and for an STM32F405 board; the board is a cargo
//! feature ([`board`]).
//!
//! The main loop moves the bytes that the UART receive interrupt buffered
//! (or, with `link=semihosting` under QEMU, what one semihosting read
//! returned: [`link`]) into [`Device::receive`], applies the device's torque to the actuator
//! output, writes each answer frame back, calls [`Device::poll`] (watchdog)
//! on every wake-up, and sleeps with WFI when no byte is waiting (a real
//! board would also wake every millisecond for the watchdog poll; see
//! [`board::systick`] for why the QEMU runs do not).
//!
//! The controller is chosen at boot from the semihosting command line (the
//! first argument that is a run id, `ofastsmc-digital` when none is;
//! `ts_us=N` for the sample time, 1000 by default; `watchdog=N` for the
//! watchdog in sample periods, 3 by default; the board the controller is
//! told, `torque_limit=`, `q_resolution=`, `delay=`, `velocity=`, `dq_noise=`, see
//! [`boot_args::board_arg`]; the paper's ideal board by default; the
//! fault policy and the start, `fault=zero|hold-last|gravity` and
//! `start=bumpless|law`, see [`boot_args::behaviour_arg`], `zero` and
//! `bumpless` by default; `link=semihosting` for the semihosting link),
//! see [`controllers`]. The
//! panic handler and the HardFault handler set the
//! torque output to zero and end the emulation with a non-zero exit code
//! (101 and 102); a boot failure exits with 2 or 3. `defmt` logs go to the
//! semihosting console ([`log`]).
//!
//! Each `Device::receive` runs with interrupts masked, so no interrupt
//! handler's instructions land in the `step_cycles` of a step (received
//! bytes wait in the UART meanwhile).
#![no_std]
#![no_main]
#![warn(missing_docs)]

mod board;
mod controllers;
mod link;
mod log;
mod report;
mod semihost;
mod stack;

use core::num::NonZeroU32;

use controller_core::{Controller, StepInput};
use cortex_m::interrupt;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use hil_bridge::{max_frame_len, ControllerId, Device, DeviceConfig, DeviceState, TickSource};
use nalgebra::SVector;

use board::{ActiveBoard, ActiveClock, Board};
use controllers::boot_args::{self, Behaviour, Start};
use controllers::{FirmwareController, JOINTS};
use link::Link;

/// The run id used when the command line names none.
const DEFAULT_RUN_ID: &str = "ofastsmc-digital";

/// Exit code: the semihosting command line names no controller this
/// firmware can build.
const EXIT_BAD_CONTROLLER: i32 = 2;
/// Exit code: the core or device peripherals were taken twice.
const EXIT_NO_PERIPHERALS: i32 = 3;
/// Exit code: `link=semihosting` and the host's named pipes cannot be
/// opened.
const EXIT_NO_LINK: i32 = 4;
/// Exit code of the panic handler.
#[cfg(not(feature = "no-panic-proof"))]
const EXIT_PANIC: i32 = 101;
/// Exit code of the HardFault handler.
const EXIT_HARD_FAULT: i32 = 102;

/// Stops the actuators and ends the emulation with `code`.
fn fatal(code: i32) -> ! {
    ActiveBoard::emergency_stop();
    semihost::exit(code)
}

/// What the semihosting command line asks for.
struct BootArgs {
    /// The first argument that is a run id.
    id: ControllerId,
    /// `ts_us=N`: the sample time in microseconds (default 1000).
    ts_us: u32,
    /// `watchdog=N`: the watchdog timeout in sample periods (default 3).
    watchdog: NonZeroU32,
    /// The board the controller is told ([`boot_args::board_arg`]).
    board: controller_core::Board<f32, JOINTS>,
    /// The fault policy and the start ([`boot_args::behaviour_arg`]).
    behaviour: Behaviour,
    /// `link=semihosting`: frames over semihosting ([`link`]), not the
    /// UART.
    semihosting_link: bool,
}

/// Parses the semihosting command line.
fn read_boot_args() -> BootArgs {
    let mut id = None;
    let mut ts_us = controllers::PAPER_TS_US;
    let mut watchdog = DeviceConfig::DEFAULT_WATCHDOG_PERIODS;
    let mut board = controller_core::Board::ideal();
    let mut behaviour = Behaviour::default();
    let mut semihosting_link = false;
    let mut buf = [0u8; 256];
    let line = semihost::cmdline(&mut buf).unwrap_or_default();
    for arg in line
        .split(|&b| b == b' ')
        .filter_map(|a| core::str::from_utf8(a).ok())
    {
        if let Some(v) = arg.strip_prefix("ts_us=") {
            ts_us = v.parse().unwrap_or(0);
        } else if arg == "link=semihosting" {
            semihosting_link = true;
        } else if let Some(v) = arg.strip_prefix("watchdog=") {
            watchdog = v.parse().unwrap_or(watchdog);
        } else if boot_args::board_arg(&mut board, arg)
            .and_then(|b| Ok(b || boot_args::behaviour_arg(&mut behaviour, arg)?))
            .unwrap_or_else(|key| {
                defmt::error!("boot argument {}: the value does not parse", key);
                fatal(EXIT_BAD_CONTROLLER)
            })
        {
        } else if id.is_none() {
            id = controllers::controller_id(arg);
        }
    }
    let default = controllers::controller_id(DEFAULT_RUN_ID);
    BootArgs {
        id: id.or(default).unwrap_or(ControllerId::OFASTSMC_DIGITAL),
        ts_us,
        watchdog,
        board,
        behaviour,
        semihosting_link,
    }
}

/// A representative step input (mid-trajectory, non-zero errors): joint
/// `i` takes entry `i % 2` of each pair, so that the 2-joint probe is the
/// same on every arm.
fn probe_input() -> StepInput<f32, JOINTS> {
    let v = |pair: [f32; 2]| SVector::from_fn(|i, _| if i % 2 == 0 { pair[0] } else { pair[1] });
    StepInput {
        t: 1.234,
        q: v([0.31, -0.42]),
        dq: v([0.5, -0.25]),
        qd: v([0.3, -0.4]),
        dqd: v([0.45, -0.3]),
        ddqd: v([-1.0, 2.0]),
        tau_applied: None,
    }
}

#[entry]
fn main() -> ! {
    let Some(cp) = cortex_m::Peripherals::take() else {
        fatal(EXIT_NO_PERIPHERALS)
    };
    let Some((mut board, mut clock)) = ActiveBoard::init(cp) else {
        fatal(EXIT_NO_PERIPHERALS)
    };
    let step_counter = clock.step_counter();
    let BootArgs {
        id,
        ts_us,
        watchdog,
        board: arm_board,
        behaviour,
        semihosting_link,
    } = read_boot_args();
    let run_id = controllers::run_id(id);
    let Some(param_set) = controllers::param_set(ts_us) else {
        defmt::error!("no parameter set for ts_us={}", ts_us);
        fatal(EXIT_BAD_CONTROLLER)
    };
    let mut controller = match FirmwareController::build(id, ts_us, arm_board) {
        Some(Ok(c)) => c.with_behaviour(behaviour),
        Some(Err(e)) => {
            defmt::error!("{}: invalid parameters: {}", run_id, e.field());
            fatal(EXIT_BAD_CONTROLLER)
        }
        None => fatal(EXIT_BAD_CONTROLLER),
    };
    // The stack one step takes, on a painted stack; then back to the
    // initial state (Configure and Arm reset it again).
    let input = probe_input();
    let (_, step_stack_bytes) = stack::measure(|| controller.step(&input));
    controller.reset();
    // With interrupts masked, as around a step: an interrupt between the
    // two reads (the UART's first bytes, a SysTick wrap) once made this
    // 416 ticks instead of 90 on mps2-an385, and every count 51
    // instructions low.
    let cycles_read_overhead = interrupt::free(|_| match (clock.cycles(), clock.cycles()) {
        (Some(a), Some(b)) => b.wrapping_sub(a),
        _ => 0,
    });
    // From here on the high-water mark covers the whole firmware.
    stack::paint();
    defmt::info!(
        "firmware up: {} (controller id {}, Ts {} us, parameter set {}, watchdog {} periods, fault policy {}, bumpless start {}), step stack {} B, tick read {} ticks",
        run_id,
        id.0,
        ts_us,
        param_set,
        watchdog.get(),
        behaviour.fault,
        behaviour.start == Start::Bumpless,
        step_stack_bytes,
        cycles_read_overhead
    );

    let link = if semihosting_link {
        let Some(link) = Link::semihosting() else {
            defmt::error!("link=semihosting: the host's named pipes cannot be opened");
            fatal(EXIT_NO_LINK)
        };
        link
    } else {
        Link::Uart
    };

    let config = DeviceConfig {
        watchdog_periods: watchdog,
        ..DeviceConfig::new(id, param_set)
    };
    let mut device: Device<FirmwareController, ActiveClock, JOINTS> =
        Device::new(controller, clock, config);
    let mut rx = [0u8; 64];
    let mut out = [0u8; max_frame_len(JOINTS)];
    let mut was_armed = false;
    loop {
        let n = link.read(&mut board, &mut rx);
        let mut rest = rx.get(..n).unwrap_or_default();
        while !rest.is_empty() {
            let r = interrupt::free(|_| device.receive(rest, &mut out));
            ActiveBoard::set_torque(device.torque());
            link.write(&mut board, out.get(..r.written).unwrap_or_default());
            rest = r.remaining;
        }
        let w = device.poll(&mut out);
        ActiveBoard::set_torque(device.torque());
        link.write(&mut board, out.get(..w).unwrap_or_default());

        let armed = device.state() == DeviceState::Armed;
        if was_armed && !armed {
            let report = report::TargetReport {
                run_id,
                ticks_per_second: device.ticks_mut().ticks_per_second(),
                step_counter,
                cycles_read_overhead,
                step_stack_bytes,
                stack_high_water_bytes: stack::high_water_bytes(),
                stack_region_bytes: stack::region_bytes(),
                rx_overruns: board.rx_overruns(),
            };
            let written = report.write();
            defmt::info!(
                "disarmed: stack high-water {} B of {} B, rx overruns {}, report written {}",
                report.stack_high_water_bytes,
                report.stack_region_bytes,
                report.rx_overruns,
                written
            );
        }
        was_armed = armed;
        if n == 0 && link.idle(&mut board) {
            // The host closed the semihosting link: the run is over.
            ActiveBoard::emergency_stop();
            semihost::exit(0);
        }
    }
}

#[cfg(not(feature = "no-panic-proof"))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    ActiveBoard::emergency_stop();
    defmt::error!("panic: torque output set to zero");
    fatal(EXIT_PANIC)
}

/// The `no-panic-proof` build: a panic handler that calls a function no
/// one defines. The linker drops the handler when nothing can reach it; if
/// any panic path is left, the link fails with an undefined
/// `ofastsmc_firmware_has_a_panic_path`.
#[cfg(feature = "no-panic-proof")]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    extern "Rust" {
        fn ofastsmc_firmware_has_a_panic_path() -> !;
    }
    // SAFETY: never runs; the symbol does not exist (see above).
    unsafe { ofastsmc_firmware_has_a_panic_path() }
}

#[exception]
unsafe fn HardFault(_frame: &ExceptionFrame) -> ! {
    ActiveBoard::emergency_stop();
    semihost::exit(EXIT_HARD_FAULT)
}
