//! QEMU's `mps2-an386` machine: an ARM MPS2 FPGA board with the AN386
//! image (Cortex-M4, 25 MHz system clock, CMSDK APB peripherals), and
//! `mps2-an385`, the same board with the AN385 image (Cortex-M3, no FPU).
//! QEMU models both images with one memory map (code memory at 0, data at
//! `0x2000_0000`), the same UARTs at the same addresses and IRQs, the same
//! 25 MHz clock and SysTick (`hw/arm/mps2.c`): only the CPU differs, so
//! this one module is both boards (features `board-mps2-an386` and
//! `board-mps2-an385`), and the CMSDK UART code exists once.
//!
//! - Link: CMSDK APB UART0 at `0x4000_4000`; its receive interrupt (IRQ 0)
//!   moves each byte into the shared ring buffer ([`super::rx_ring`]),
//!   which the main loop drains. Transmission polls the TX-full bit.
//! - Time base: SysTick on the processor clock (25 MHz, [`super::systick`],
//!   [`super::clock`]). `TickSource::cycles` returns the low 32 bits of the
//!   same count: QEMU 7.2 has no DWT cycle counter (`CYCCNT` reads 0). Under
//!   `-icount shift=N` every instruction advances virtual time by `2^N` ns,
//!   so a difference of these ticks is `instructions * 2^N / 40` (see
//!   `firmware/README.md`).
//! - Actuator output: a word of RAM per joint ([`super::ram_output`]); the
//!   MPS2 has no motor driver.

use core::ptr::{read_volatile, write_volatile};

use cortex_m::interrupt::{self, InterruptNumber};
use cortex_m::peripheral::NVIC;
use cortex_m_rt::exception;

use super::clock::{Clock, SysTickTiming};
use super::{ram_output, rx_ring, systick, Board};
use crate::semihost;

/// The system (and SysTick) clock of the AN386 and AN385 images, Hz.
pub const SYSCLK_HZ: u32 = 25_000_000;

/// CMSDK APB UART0 base address.
const UART0: usize = 0x4000_4000;
const UART_DATA: usize = UART0;
const UART_STATE: usize = UART0 + 0x04;
const UART_CTRL: usize = UART0 + 0x08;
const UART_INTCLEAR: usize = UART0 + 0x0C;
const UART_BAUDDIV: usize = UART0 + 0x10;
/// STATE: the transmit buffer is full.
const STATE_TX_FULL: u32 = 1 << 0;
/// STATE: the receive buffer holds a byte.
const STATE_RX_FULL: u32 = 1 << 1;
/// CTRL: transmitter, receiver and receive interrupt enabled.
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_IRQ_EN: u32 = 1 << 3;
/// INTSTATUS/INTCLEAR: the receive interrupt.
const INT_RX: u32 = 1 << 1;
/// The smallest divider the CMSDK UART accepts (QEMU does not model the
/// bit rate).
const BAUDDIV_MIN: u32 = 16;

/// UART0's receive interrupt, IRQ 0 of the AN386 and AN385 images.
#[derive(Clone, Copy)]
struct Uart0Rx;

// SAFETY: 0 is UART0's RX interrupt line (AN386, AN385), a valid NVIC number.
unsafe impl InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        0
    }
}

/// The board: UART0, SysTick and the actuator output.
pub struct Mps2An386 {
    _private: (),
}

impl Board for Mps2An386 {
    type Timing = SysTickTiming<SYSCLK_HZ>;

    /// Sets up UART0 (interrupt-driven receive) and SysTick.
    fn init(core: cortex_m::Peripherals) -> Option<(Self, Clock<Self::Timing>)> {
        // This machine exists only in QEMU.
        semihost::set_available(true);
        systick::start(core.SYST);
        // SAFETY: fixed CMSDK UART0 registers of this machine; nothing else
        // touches them.
        unsafe {
            write_volatile(UART_BAUDDIV as *mut u32, BAUDDIV_MIN);
            write_volatile(
                UART_CTRL as *mut u32,
                CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_IRQ_EN,
            );
            // QEMU's CMSDK UART holds back the first received bytes (about
            // 1 s) until DATA has been read once after RX is enabled.
            let _ = read_volatile(UART_DATA as *const u32);
            write_volatile(UART_INTCLEAR as *mut u32, INT_RX);
            NVIC::unmask(Uart0Rx);
        }
        Some((Self { _private: () }, Clock::new(SysTickTiming)))
    }

    fn read(&mut self, buf: &mut [u8]) -> usize {
        rx_ring::read(buf)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            // SAFETY: UART0 registers, see `init`.
            unsafe {
                while read_volatile(UART_STATE as *const u32) & STATE_TX_FULL != 0 {}
                write_volatile(UART_DATA as *mut u32, u32::from(b));
            }
        }
    }

    fn set_torque(torque: [f32; crate::controllers::JOINTS]) {
        ram_output::set(torque);
    }

    fn wait_for_input(&mut self) {
        rx_ring::wait_for_input();
    }

    fn rx_overruns(&self) -> u32 {
        rx_ring::overruns()
    }
}

/// Every device interrupt lands here (this firmware has no device crate);
/// `irqn` is the IRQ number.
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == 0 {
        uart0_rx();
    }
}

/// Clears the receive interrupt, then moves every byte the UART holds into
/// the ring buffer. In this order a byte that arrives during the drain raises the
/// interrupt again; the other order could clear the interrupt of a byte
/// left in DATA, and the UART (which takes no byte while DATA is full)
/// would stall for good.
fn uart0_rx() {
    interrupt::free(|cs| {
        // SAFETY: UART0 registers, see `init`.
        unsafe {
            write_volatile(UART_INTCLEAR as *mut u32, INT_RX);
            while read_volatile(UART_STATE as *const u32) & STATE_RX_FULL != 0 {
                rx_ring::push(cs, read_volatile(UART_DATA as *const u32) as u8);
            }
        }
    });
}
