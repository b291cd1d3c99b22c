//! The board interface the firmware's main loop runs on, and its
//! implementations.
//!
//! A board provides a byte link to the host (received bytes buffered by an
//! interrupt, written bytes sent in order), what the shared time base of
//! the [`hil_bridge::Device`] ([`Clock`], a [`hil_bridge::TickSource`]) needs
//! of it (its [`clock::Timing`]), the actuator output the torque goes to
//! (callable from any context, so that the one [`Board::emergency_stop`]
//! of every board zeroes it from the panic and fault handlers), and a way
//! to sleep until the next interrupt.
//!
//! One board is built, chosen by a cargo feature: `board-mps2-an386`
//! (the default: QEMU's `mps2-an386`, a Cortex-M4 with the CMSDK
//! peripherals, `mps2_an386.rs`), `board-mps2-an385` (QEMU's `mps2-an385`:
//! the same MPS2 board and peripherals with a Cortex-M3, so the same
//! module), `board-stm32f405` (the STM32F405RG, on a motor board or
//! QEMU's `netduinoplus2`) or `board-microbit` (QEMU's `microbit`, a
//! Cortex-M0, semihosting link only, `microbit.rs`). [`ActiveBoard`] is the
//! chosen one. The UART boards share the receive ring buffer (`rx_ring.rs`),
//! the QEMU boards the RAM torque output (`ram_output.rs`); all share the
//! SysTick time base ([`systick`], [`clock`]).

use crate::controllers::JOINTS;

#[cfg(any(
    all(feature = "board-mps2-an386", feature = "board-mps2-an385"),
    all(feature = "board-mps2-an386", feature = "board-stm32f405"),
    all(feature = "board-mps2-an385", feature = "board-stm32f405"),
    all(feature = "board-microbit", feature = "board-mps2-an386"),
    all(feature = "board-microbit", feature = "board-mps2-an385"),
    all(feature = "board-microbit", feature = "board-stm32f405"),
))]
compile_error!(
    "choose one board feature: board-mps2-an386, board-mps2-an385, board-stm32f405 or board-microbit"
);
#[cfg(not(any(
    feature = "board-mps2-an386",
    feature = "board-mps2-an385",
    feature = "board-stm32f405",
    feature = "board-microbit"
)))]
compile_error!(
    "choose a board feature: board-mps2-an386, board-mps2-an385, board-stm32f405 or board-microbit"
);

pub mod clock;
// The MPS2 board with either image (AN386 or AN385): one module for both.
#[cfg(feature = "board-microbit")]
pub mod microbit;
#[cfg(any(feature = "board-mps2-an386", feature = "board-mps2-an385"))]
pub mod mps2_an386;
#[cfg(not(feature = "board-stm32f405"))]
pub mod ram_output;
#[cfg(not(feature = "board-microbit"))]
pub mod rx_ring;
#[cfg(feature = "board-stm32f405")]
pub mod stm32f405;
pub mod systick;

pub use clock::Clock;

#[cfg(feature = "board-microbit")]
pub use microbit::Microbit as ActiveBoard;
#[cfg(any(feature = "board-mps2-an386", feature = "board-mps2-an385"))]
pub use mps2_an386::Mps2An386 as ActiveBoard;
#[cfg(feature = "board-stm32f405")]
pub use stm32f405::Stm32f405 as ActiveBoard;

/// The time base of [`ActiveBoard`].
pub type ActiveClock = Clock<<ActiveBoard as Board>::Timing>;

/// What [`hil_bridge::TickSource::cycles`] counts, and so
/// `Command.step_cycles`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepCounter {
    /// SysTick ticks of the processor clock (QEMU: the instruction count
    /// times `2^shift` ns over the tick, under `-icount`).
    SysTickTicks,
    /// CPU cycles of the DWT cycle counter (silicon).
    #[cfg_attr(
        any(
            feature = "board-mps2-an386",
            feature = "board-mps2-an385",
            feature = "board-microbit"
        ),
        allow(dead_code)
    )]
    DwtCycles,
}

impl StepCounter {
    /// The name in `pil-target.txt`.
    pub fn as_str(self) -> &'static str {
        match self {
            StepCounter::SysTickTicks => "systick",
            StepCounter::DwtCycles => "dwt_cycles",
        }
    }
}

/// What the main loop needs from a board.
pub trait Board: Sized {
    /// What the board's [`Clock`] takes from it: its processor clock and
    /// step counter.
    type Timing: clock::Timing;

    /// Sets the board up (clocks, link, actuator output, time base); call
    /// once. `None` if the device peripherals were already taken.
    fn init(core: cortex_m::Peripherals) -> Option<(Self, Clock<Self::Timing>)>;

    /// Moves up to `buf.len()` received bytes, in arrival order, into
    /// `buf`; returns how many.
    fn read(&mut self, buf: &mut [u8]) -> usize;

    /// Sends `bytes` to the host, in order (blocks while the transmitter is
    /// full).
    fn write(&mut self, bytes: &[u8]);

    /// Applies `torque` (N m, per joint) to the actuators, written whole;
    /// callable from any context (the panic and HardFault handlers, through
    /// [`Board::emergency_stop`]) without the board instance.
    fn set_torque(torque: [f32; JOINTS]);

    /// Sleeps until the next interrupt, unless received bytes are already
    /// waiting (no wake-up is lost between the check and the sleep).
    fn wait_for_input(&mut self);

    /// Received bytes lost because the receive buffer was full.
    fn rx_overruns(&self) -> u32;

    /// Sets the actuator output to zero torque from any context (the panic
    /// and HardFault handlers), without needing the board instance: the one
    /// emergency stop of every board.
    fn emergency_stop() {
        Self::set_torque([0.0; JOINTS]);
    }
}
