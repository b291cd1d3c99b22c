//! The `defmt` global logger: frames written to the semihosting console
//! (QEMU's standard output with `-semihosting-config target=native`),
//! decoded on the host with `defmt-print -e <elf>`.
//!
//! It has no panic path (a nested log, which only a fault during a log
//! could cause, is dropped), so the `no-panic-proof` build of the whole
//! firmware can link with logging in place.

use core::cell::UnsafeCell;

use critical_section::RestoreState;

use crate::semihost::File;

#[defmt::global_logger]
struct Logger;

struct State {
    /// Nesting depth of `acquire` (only depth 1 writes).
    depth: u32,
    restore: RestoreState,
    encoder: defmt::Encoder,
    out: Option<File>,
}

struct Shared(UnsafeCell<State>);

// SAFETY: `State` is touched only between `acquire` and `release`, inside a
// critical section on this single-core target.
unsafe impl Sync for Shared {}

static STATE: Shared = Shared(UnsafeCell::new(State {
    depth: 0,
    restore: RestoreState::invalid(),
    encoder: defmt::Encoder::new(),
    out: None,
}));

/// Writes encoded bytes to the console; a failed write loses the log line
/// and nothing else.
fn emit(out: &mut Option<File>, bytes: &[u8]) {
    if let Some(h) = out {
        h.write(bytes);
    }
}

// SAFETY: every access to `STATE` happens with interrupts masked by the
// critical section taken in `acquire` and given back in the matching
// `release`.
unsafe impl defmt::Logger for Logger {
    fn acquire() {
        // SAFETY: released in `release` (outer level) or right here (nested).
        let restore = unsafe { critical_section::acquire() };
        // SAFETY: in the critical section.
        let s = unsafe { &mut *STATE.0.get() };
        if s.depth == 0 {
            s.restore = restore;
            if s.out.is_none() {
                s.out = File::create(c":tt");
            }
            let State { encoder, out, .. } = s;
            encoder.start_frame(|b| emit(out, b));
        } else {
            // SAFETY: the nested acquire's own state, given back at once;
            // the outer level still holds the critical section.
            unsafe { critical_section::release(restore) };
        }
        s.depth = s.depth.saturating_add(1);
    }

    unsafe fn flush() {}

    unsafe fn release() {
        // SAFETY: called after `acquire`, in its critical section.
        let s = unsafe { &mut *STATE.0.get() };
        match s.depth {
            0 => {}
            1 => {
                let State { encoder, out, .. } = s;
                encoder.end_frame(|b| emit(out, b));
                s.depth = 0;
                // SAFETY: the state of the outer `acquire`.
                unsafe { critical_section::release(s.restore) };
            }
            _ => s.depth -= 1,
        }
    }

    unsafe fn write(bytes: &[u8]) {
        // SAFETY: called after `acquire`, in its critical section.
        let s = unsafe { &mut *STATE.0.get() };
        if s.depth == 1 {
            let State { encoder, out, .. } = s;
            encoder.write(bytes, |b| emit(out, b));
        }
    }
}
