//! QEMU's `microbit` machine: the BBC micro:bit's nRF51822 (Cortex-M0,
//! ARMv6-M: no 32 x 32 -> 64 multiply, no hardware division, no FPU;
//! 16 MHz; 256 kB flash, 16 kB RAM; `thumbv6m-none-eabi`).
//!
//! - Link: **semihosting only** (`link=semihosting`, `cargo xtask pil
//!   --board microbit --link semihosting`): this module has no driver for
//!   the nRF51's UART, so [`Board::read`] has nothing to return and
//!   [`Board::write`] nowhere to send; `cargo xtask pil` refuses this
//!   board with the UART link. The board exists to count the controller's
//!   step on an ARMv6-M core (issue 15), which the semihosting link does
//!   exactly as the UART link does on the other boards.
//! - Time base: SysTick on the processor clock (16 MHz, [`super::systick`],
//!   [`super::clock`];
//!   QEMU's nRF51 model clocks it from its 16 MHz system clock). Under
//!   `-icount shift=8` an instruction is 256 ns, 4.096 ticks: a tick
//!   difference converts to the exact instruction count (within 0.25 of
//!   an instruction before rounding). The nRF51 has no DWT cycle counter.
//! - Actuator output: a word of RAM per joint ([`super::ram_output`]).

use super::clock::{Clock, SysTickTiming};
use super::{ram_output, systick, Board};
use crate::semihost;

/// The nRF51's system (and SysTick) clock, Hz.
pub const SYSCLK_HZ: u32 = 16_000_000;

/// The board: SysTick and the actuator output (no UART driver).
pub struct Microbit {
    _private: (),
}

impl Board for Microbit {
    type Timing = SysTickTiming<SYSCLK_HZ>;

    /// Starts SysTick; enables semihosting (this build runs on QEMU only).
    fn init(core: cortex_m::Peripherals) -> Option<(Self, Clock<Self::Timing>)> {
        semihost::set_available(true);
        systick::start(core.SYST);
        Some((Self { _private: () }, Clock::new(SysTickTiming)))
    }

    /// No UART driver: nothing is ever received (module docs).
    fn read(&mut self, _buf: &mut [u8]) -> usize {
        0
    }

    /// No UART driver: the bytes are dropped (module docs).
    fn write(&mut self, _bytes: &[u8]) {}

    fn set_torque(torque: [f32; crate::controllers::JOINTS]) {
        ram_output::set(torque);
    }

    /// Sleeps until the next interrupt (SysTick's wrap: no UART interrupt
    /// exists here).
    fn wait_for_input(&mut self) {
        cortex_m::asm::wfi();
    }

    fn rx_overruns(&self) -> u32 {
        0
    }
}
