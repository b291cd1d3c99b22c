//! QEMU's `mps2-an386` machine: an ARM MPS2 FPGA board with the AN386
//! image (Cortex-M4, 25 MHz system clock, CMSDK APB peripherals).
//!
//! - Link: CMSDK APB UART0 at `0x4000_4000`; its receive interrupt (IRQ 0)
//!   moves each byte into a 256-byte ring buffer, which the main loop
//!   drains. Transmission polls the TX-full bit.
//! - Time base: SysTick on the processor clock (25 MHz), full 24-bit
//!   period, extended to 64 bits by counting its wraps in the SysTick
//!   exception. [`TickSource::cycles`] returns the low 32 bits of the same
//!   count: QEMU 7.2 has no DWT cycle counter (`CYCCNT` reads 0). Under
//!   `-icount shift=N` every instruction advances virtual time by `2^N` ns,
//!   so a difference of these ticks is `instructions * 2^N / 40` (see
//!   `firmware/README.md`).
//! - Actuator output: two words of RAM (`TORQUE_OUT`); the MPS2 has no
//!   motor driver. On a real board this is the PWM compare registers.

use core::cell::RefCell;
use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::interrupt::{self, InterruptNumber, Mutex};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{NVIC, SCB, SYST};
use cortex_m_rt::exception;
use heapless::Deque;
use hil_bridge::TickSource;

use super::Board;

/// The system (and SysTick) clock of the AN386 image, Hz.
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

/// SysTick period in ticks: the full 24 bits (0.67 s at 25 MHz), so that a
/// step, which runs with interrupts masked, never spans two wraps (only one
/// pending wrap can be seen). A real board polls its watchdog from a
/// separate 1 ms timer; under QEMU's `-icount ... sleep=off` virtual time
/// jumps to the next timer deadline whenever the CPU sleeps, so a 1 ms tick
/// would not make the watchdog meaningful there anyway (`firmware/README.md`).
const SYST_PERIOD: u32 = 1 << 24;

/// Capacity of the receive ring buffer: four `Sample` frames.
const RX_CAPACITY: usize = 256;

/// UART0's receive interrupt, IRQ 0 of the AN386 image.
#[derive(Clone, Copy)]
struct Uart0Rx;

// SAFETY: 0 is the AN386's UART0 RX interrupt line, a valid NVIC number.
unsafe impl InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        0
    }
}

/// Bytes received and not yet read by the main loop.
static RX: Mutex<RefCell<Deque<u8, RX_CAPACITY>>> = Mutex::new(RefCell::new(Deque::new()));
/// Bytes lost to a full [`RX`].
static RX_OVERRUNS: AtomicU32 = AtomicU32::new(0);
/// SysTick wraps so far (the high bits of the 64-bit tick count).
static SYST_WRAPS: AtomicU32 = AtomicU32::new(0);
/// The actuator output, f32 bits per joint.
static TORQUE_OUT: [AtomicU32; 2] = [AtomicU32::new(0), AtomicU32::new(0)];

/// The board: UART0, SysTick and the actuator output.
pub struct Mps2An386 {
    _private: (),
}

/// The SysTick-based time base of [`Mps2An386`].
pub struct Clock {
    _private: (),
}

impl Mps2An386 {
    /// Sets up UART0 (interrupt-driven receive) and SysTick; call once.
    pub fn init(mut syst: SYST) -> (Self, Clock) {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(SYST_PERIOD - 1);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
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
        (Self { _private: () }, Clock { _private: () })
    }
}

impl Board for Mps2An386 {
    type Clock = Clock;

    fn read(&mut self, buf: &mut [u8]) -> usize {
        interrupt::free(|cs| {
            // Never borrowed elsewhere here (interrupts are masked): the
            // `Err` arm only keeps a panic path out of the binary.
            let Ok(mut rx) = RX.borrow(cs).try_borrow_mut() else {
                return 0;
            };
            let mut n = 0;
            for slot in buf.iter_mut() {
                match rx.pop_front() {
                    Some(b) => {
                        *slot = b;
                        n += 1;
                    }
                    None => break,
                }
            }
            n
        })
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

    fn set_torque(&mut self, torque: [f32; 2]) {
        for (out, u) in TORQUE_OUT.iter().zip(torque) {
            out.store(u.to_bits(), Ordering::Relaxed);
        }
    }

    fn wait_for_input(&mut self) {
        // With interrupts masked, an interrupt that arrives after the check
        // stays pending and ends the WFI at once.
        interrupt::free(|cs| {
            if RX.borrow(cs).try_borrow().is_ok_and(|rx| rx.is_empty()) {
                cortex_m::asm::wfi();
            }
        });
    }

    fn rx_overruns(&self) -> u32 {
        RX_OVERRUNS.load(Ordering::Relaxed)
    }

    fn emergency_stop() {
        for out in &TORQUE_OUT {
            out.store(0.0f32.to_bits(), Ordering::Relaxed);
        }
    }
}

impl Clock {
    /// The 64-bit tick count: SysTick wraps and the down-counter, read
    /// consistently whether or not a wrap is pending.
    fn ticks() -> u64 {
        interrupt::free(|_| {
            // Both counter reads happen on every call, so that the
            // instruction count of a read does not depend on whether a
            // wrap is pending (`step_cycles` stays data-independent).
            let wraps = SYST_WRAPS.load(Ordering::Relaxed);
            let first = SYST::get_current();
            let pending = SCB::is_pendst_pending();
            let second = SYST::get_current();
            // A pending wrap has not been counted yet; `second`, read after
            // the pending bit, is after it.
            let (wraps, cvr) = if pending {
                (wraps.wrapping_add(1), second)
            } else {
                (wraps, first)
            };
            u64::from(wraps) * u64::from(SYST_PERIOD)
                + u64::from((SYST_PERIOD - 1).saturating_sub(cvr))
        })
    }
}

impl TickSource for Clock {
    fn ticks_per_second(&self) -> u32 {
        SYSCLK_HZ
    }

    fn now(&mut self) -> u64 {
        Self::ticks()
    }

    fn cycles(&mut self) -> Option<u32> {
        // The low 32 bits (wrap every 172 s at 25 MHz).
        Some(Self::ticks() as u32)
    }
}

#[exception]
fn SysTick() {
    SYST_WRAPS.fetch_add(1, Ordering::Relaxed);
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
/// [`RX`]. In this order a byte that arrives during the drain raises the
/// interrupt again; the other order could clear the interrupt of a byte
/// left in DATA, and the UART (which takes no byte while DATA is full)
/// would stall for good.
fn uart0_rx() {
    interrupt::free(|cs| {
        let mut rx = RX.borrow(cs).try_borrow_mut();
        // SAFETY: UART0 registers, see `init`.
        unsafe {
            write_volatile(UART_INTCLEAR as *mut u32, INT_RX);
            while read_volatile(UART_STATE as *const u32) & STATE_RX_FULL != 0 {
                let b = read_volatile(UART_DATA as *const u32) as u8;
                let stored = rx.as_mut().is_ok_and(|rx| rx.push_back(b).is_ok());
                if !stored {
                    RX_OVERRUNS.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    });
}
