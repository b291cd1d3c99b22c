//! The receive ring buffer both boards share: the UART's receive interrupt
//! pushes each byte, the main loop takes them out in arrival order, and a
//! byte that finds the buffer full is counted as an overrun.

use core::cell::RefCell;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::interrupt::{self, CriticalSection, Mutex};
use heapless::Deque;

/// Capacity of the receive ring buffer: four `Sample` frames.
const RX_CAPACITY: usize = 256;

/// Bytes received and not yet read by the main loop.
static RX: Mutex<RefCell<Deque<u8, RX_CAPACITY>>> = Mutex::new(RefCell::new(Deque::new()));
/// Bytes lost to a full [`RX`].
static RX_OVERRUNS: AtomicU32 = AtomicU32::new(0);

/// Stores `byte` (from the receive interrupt, in its critical section);
/// counts it as an overrun if the buffer is full.
pub fn push(cs: &CriticalSection, byte: u8) {
    let stored = RX
        .borrow(cs)
        .try_borrow_mut()
        .is_ok_and(|mut rx| rx.push_back(byte).is_ok());
    if !stored {
        RX_OVERRUNS.fetch_add(1, Ordering::Relaxed);
    }
}

/// Counts a byte the UART lost before the interrupt could take it (a
/// hardware overrun).
#[cfg_attr(
    any(feature = "board-mps2-an386", feature = "board-mps2-an385"),
    allow(dead_code)
)]
pub fn count_lost() {
    RX_OVERRUNS.fetch_add(1, Ordering::Relaxed);
}

/// Moves up to `buf.len()` buffered bytes into `buf`; returns how many.
pub fn read(buf: &mut [u8]) -> usize {
    interrupt::free(|cs| {
        // Never borrowed elsewhere here (interrupts are masked): the `Err`
        // arm only keeps a panic path out of the binary.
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

/// Sleeps with WFI unless bytes are waiting. With interrupts masked, an
/// interrupt that arrives after the check stays pending and ends the WFI
/// at once, so no wake-up is lost.
pub fn wait_for_input() {
    interrupt::free(|cs| {
        if RX.borrow(cs).try_borrow().is_ok_and(|rx| rx.is_empty()) {
            cortex_m::asm::wfi();
        }
    });
}

/// Received bytes lost because the buffer was full, or by the UART.
pub fn overruns() -> u32 {
    RX_OVERRUNS.load(Ordering::Relaxed)
}
