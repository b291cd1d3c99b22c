//! The 64-bit time base both boards share: SysTick on the processor clock,
//! full 24-bit period, extended to 64 bits by counting its wraps in the
//! SysTick exception.
//!
//! The period is the full 24 bits (0.67 s at 25 MHz, 0.1 s at 168 MHz), so
//! that a step, which runs with interrupts masked, never spans two wraps
//! (only one pending wrap can be seen). A real board polls its watchdog
//! from the main loop's wake-ups; under QEMU's `-icount ... sleep=off`
//! virtual time jumps to the next timer deadline whenever the CPU sleeps,
//! so a faster tick would not make the watchdog meaningful there anyway
//! (`firmware/README.md`).

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::interrupt;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{SCB, SYST};
use cortex_m_rt::exception;

/// SysTick period in ticks: the full 24 bits.
const SYST_PERIOD: u32 = 1 << 24;

/// SysTick wraps so far (the high bits of the 64-bit tick count).
static SYST_WRAPS: AtomicU32 = AtomicU32::new(0);

/// Starts SysTick on the processor clock with its wrap interrupt.
pub fn start(mut syst: SYST) {
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(SYST_PERIOD - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
}

/// The 64-bit tick count: SysTick wraps and the down-counter, read
/// consistently whether or not a wrap is pending.
pub fn ticks() -> u64 {
    interrupt::free(|_| {
        // Both counter reads happen on every call, so that the instruction
        // count of a read does not depend on whether a wrap is pending
        // (`step_cycles` stays data-independent).
        let wraps = SYST_WRAPS.load(Ordering::Relaxed);
        let first = SYST::get_current();
        let pending = SCB::is_pendst_pending();
        let second = SYST::get_current();
        // A pending wrap has not been counted yet; `second`, read after the
        // pending bit, is after it. Selected without a branch, so that a
        // wrap that fell inside a step (interrupts masked) does not add the
        // taken path's instructions to that step's count: the UART link,
        // unlike the semihosting one, does not keep steps clear of wraps
        // ([`clear_of_wrap`]) when the next frame is already there.
        let p = u32::from(pending);
        let mask = p.wrapping_neg();
        let wraps = wraps.wrapping_add(p);
        let cvr = (first & !mask) | (second & mask);
        u64::from(wraps) * u64::from(SYST_PERIOD) + u64::from((SYST_PERIOD - 1).saturating_sub(cvr))
    })
}

/// How close to its next wrap SysTick may be when [`clear_of_wrap`]
/// returns: 2^20 ticks, far more than receiving a frame and stepping take
/// (under 10 000 instructions, 64 000 ticks on `mps2-an386` and 430 000 on
/// the STM32F405 under QEMU).
const WRAP_MARGIN: u32 = 1 << 20;

/// Returns once the next SysTick wrap is at least [`WRAP_MARGIN`] ticks
/// away, spinning through the wrap (and its exception) when it is closer;
/// call with interrupts enabled. The link that stops the emulation while
/// it waits for the host (semihosting) calls this before it handles what
/// it read, so that no step spans a wrap: the counter read around a step
/// takes a different path when a wrap is pending, which would change that
/// step's count by a few instructions. (Over the UART, QEMU's `-icount
/// sleep=off` jumps to the next wrap whenever the firmware sleeps, so a
/// step starts just after a wrap anyway.) Up to `WRAP_MARGIN` ticks of
/// spinning once per period; not for silicon, where it would delay a step.
pub fn clear_of_wrap() {
    let wraps = SYST_WRAPS.load(Ordering::Relaxed);
    while SYST_WRAPS.load(Ordering::Relaxed) == wraps && SYST::get_current() < WRAP_MARGIN {}
}

#[exception]
fn SysTick() {
    // A load and a store, not `fetch_add`: ARMv6-M (the Cortex-M0 of
    // `board-microbit`) has no atomic read-modify-write, and this handler
    // is the only writer (the main loop only loads).
    SYST_WRAPS.store(
        SYST_WRAPS.load(Ordering::Relaxed).wrapping_add(1),
        Ordering::Relaxed,
    );
}
