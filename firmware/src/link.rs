//! The firmware's link to the host: the board's UART (the default, as on a
//! motor board), or, under QEMU only, two host named pipes through
//! semihosting (`link=semihosting` on the command line; `cargo xtask pil
//! --link semihosting`).
//!
//! Over the UART every received byte is one interrupt, and QEMU's UART
//! models take the next byte only once the firmware has read the last,
//! a hand-off between two QEMU threads per byte (docs/performance.md).
//! Over semihosting one `SYS_READ` takes what the host has written (a whole
//! `Sample`) and one `SYS_WRITE` sends a whole reply; QEMU executes both in
//! the vCPU thread, and the emulation stands still (no instruction, no
//! virtual time) while a read waits. The protocol device, the controller
//! and the step it counts are the same code on both links; the semihosting
//! link does not exercise the UART driver (interrupt, ring buffer).

use core::ffi::CStr;

use crate::board::{systick, Board};
use crate::semihost::File;

/// The named pipe the host writes to, in QEMU's working directory.
pub const TO_DEVICE: &CStr = c"link-to-device";
/// The named pipe the host reads from.
pub const FROM_DEVICE: &CStr = c"link-from-device";

/// Where frames come from and go to.
pub enum Link {
    /// The board's UART (interrupt-driven receive).
    Uart,
    /// Two host named pipes through semihosting.
    Semihosting {
        /// [`TO_DEVICE`], opened for reading.
        rx: File,
        /// [`FROM_DEVICE`], opened for writing.
        tx: File,
    },
}

impl Link {
    /// Opens the semihosting link: [`TO_DEVICE`] first, then
    /// [`FROM_DEVICE`] (the order the host opens them in); each open waits
    /// for the host's end. `None` if the host refuses either.
    pub fn semihosting() -> Option<Self> {
        let rx = File::open(TO_DEVICE)?;
        let tx = File::create(FROM_DEVICE)?;
        Some(Link::Semihosting { rx, tx })
    }

    /// Moves received bytes into `buf`; returns how many. The UART link
    /// returns at once (0 when nothing is buffered); the semihosting link
    /// waits for the host and returns 0 only when the host closed its end.
    pub fn read<B: Board>(&self, board: &mut B, buf: &mut [u8]) -> usize {
        match self {
            Link::Uart => board.read(buf),
            Link::Semihosting { rx, .. } => {
                let n = rx.read(buf);
                systick::clear_of_wrap();
                n
            }
        }
    }

    /// Sends `bytes` to the host.
    pub fn write<B: Board>(&self, board: &mut B, bytes: &[u8]) {
        match self {
            Link::Uart => board.write(bytes),
            Link::Semihosting { tx, .. } => {
                // A host that closed its end is seen by the next read.
                let _ = tx.write(bytes);
            }
        }
    }

    /// Nothing was received: sleeps until the next interrupt (UART), or
    /// reports that the host closed the link (semihosting: `true`).
    pub fn idle<B: Board>(&self, board: &mut B) -> bool {
        match self {
            Link::Uart => {
                board.wait_for_input();
                false
            }
            Link::Semihosting { .. } => true,
        }
    }
}
