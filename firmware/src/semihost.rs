//! The few ARM semihosting calls the firmware makes under QEMU (`bkpt
//! 0xAB` with the operation in r0 and a parameter block in r1, as the Arm
//! semihosting specification defines them): open, read, write and close a
//! host file (`":tt"` is the console), read the command line, exit with a
//! code.
//!
//! Written here rather than taken from a crate so that no call has a panic
//! path (the `no-panic-proof` build of the whole firmware depends on it).
//! On a real board without a debugger attached, `bkpt` faults, so every
//! call is skipped (fails, and `exit` parks the core) until the board
//! module has said the firmware runs on QEMU ([`set_available`]).

use core::ffi::CStr;
use core::sync::atomic::{AtomicBool, Ordering};

/// Semihosting may be used: set by the board at boot.
static AVAILABLE: AtomicBool = AtomicBool::new(false);

/// Says whether a semihosting host (QEMU) is there; until this is called
/// with `true`, every call fails without trapping.
pub fn set_available(available: bool) {
    AVAILABLE.store(available, Ordering::Relaxed);
}

const SYS_OPEN: u32 = 0x01;
const SYS_CLOSE: u32 = 0x02;
const SYS_WRITE: u32 = 0x05;
const SYS_READ: u32 = 0x06;
const SYS_GET_CMDLINE: u32 = 0x15;
const SYS_EXIT_EXTENDED: u32 = 0x20;
/// `ADP_Stopped_ApplicationExit`: the reason of a normal exit.
const ADP_STOPPED_APPLICATION_EXIT: u32 = 0x2_0026;
/// Open mode `"w"`: write, create, truncate.
const MODE_WRITE: u32 = 4;
/// Open mode `"rb"`: read.
const MODE_READ: u32 = 1;

/// One semihosting call.
///
/// # Safety
/// `block` must point to the parameter block `op` expects, valid (and
/// writable where the host writes) for the call.
unsafe fn call(op: u32, block: *const u32) -> i32 {
    if !AVAILABLE.load(Ordering::Relaxed) {
        return -1;
    }
    let r: i32;
    // SAFETY: the caller's contract; `bkpt 0xAB` traps to the emulator,
    // which reads and writes only the parameter block and what it names.
    unsafe {
        core::arch::asm!(
            "bkpt 0xab",
            inout("r0") op => r,
            in("r1") block,
            options(nostack, preserves_flags)
        );
    }
    r
}

/// A host file opened for writing or reading.
#[derive(Debug, Clone, Copy)]
pub struct File(u32);

impl File {
    /// Creates (or truncates) `name` on the host; `":tt"` is the console
    /// (QEMU's standard output). `None` when the host refuses.
    pub fn create(name: &CStr) -> Option<File> {
        Self::open_with(name, MODE_WRITE)
    }

    /// Opens `name` on the host for reading (a named pipe: waits until
    /// the host has opened its end). `None` when the host refuses.
    pub fn open(name: &CStr) -> Option<File> {
        Self::open_with(name, MODE_READ)
    }

    fn open_with(name: &CStr, mode: u32) -> Option<File> {
        let block = [name.as_ptr() as u32, mode, name.to_bytes().len() as u32];
        // SAFETY: SYS_OPEN's block: name, mode, name length.
        let handle = unsafe { call(SYS_OPEN, block.as_ptr()) };
        u32::try_from(handle).ok().map(File)
    }

    /// Reads up to `buf.len()` bytes (from a named pipe: waits for at
    /// least one, the emulation standing still meanwhile); returns how
    /// many, 0 at the end of the file or on an error.
    pub fn read(&self, buf: &mut [u8]) -> usize {
        let block = [self.0, buf.as_mut_ptr() as u32, buf.len() as u32];
        // SAFETY: SYS_READ's block: handle, buffer, length; the host writes
        // at most that many bytes and returns how many it did not.
        let not_read = unsafe { call(SYS_READ, block.as_ptr()) };
        usize::try_from(not_read)
            .ok()
            .and_then(|rest| buf.len().checked_sub(rest))
            .unwrap_or(0)
    }

    /// Writes all of `bytes`; `false` if the host wrote fewer.
    pub fn write(&self, bytes: &[u8]) -> bool {
        let block = [self.0, bytes.as_ptr() as u32, bytes.len() as u32];
        // SAFETY: SYS_WRITE's block: handle, data, length; the host only
        // reads the data.
        unsafe { call(SYS_WRITE, block.as_ptr()) == 0 }
    }

    /// Closes the file.
    pub fn close(self) {
        let block = [self.0];
        // SAFETY: SYS_CLOSE's block: the handle.
        unsafe {
            call(SYS_CLOSE, block.as_ptr());
        }
    }
}

/// The command line (QEMU: the `arg=` values of `-semihosting-config`,
/// joined by spaces) in `buf`; `None` when the host has none or it does
/// not fit.
pub fn cmdline(buf: &mut [u8]) -> Option<&[u8]> {
    let mut block = [buf.as_mut_ptr() as u32, buf.len() as u32];
    // SAFETY: SYS_GET_CMDLINE's block: buffer and its length; the host
    // writes at most that many bytes and the length it wrote.
    let r = unsafe { call(SYS_GET_CMDLINE, block.as_mut_ptr()) };
    if r != 0 {
        return None;
    }
    let len = usize::try_from(block[1]).ok()?;
    buf.get(..len)
}

/// Ends the emulation with exit status `code`; without a semihosting host
/// (a board), parks the core (the caller has stopped the actuators).
pub fn exit(code: i32) -> ! {
    let block = [ADP_STOPPED_APPLICATION_EXIT, code as u32];
    loop {
        // SAFETY: SYS_EXIT_EXTENDED's block: reason and code. The call does
        // not return under QEMU; the loop covers a host that ignores it,
        // and a board, where the call is skipped.
        unsafe {
            call(SYS_EXIT_EXTENDED, block.as_ptr());
        }
        cortex_m::asm::wfi();
    }
}
