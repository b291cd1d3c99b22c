//! Stack high-water marks by painting: fill the unused stack with a pattern,
//! run, and find the lowest word that no longer holds it.
//!
//! The stack grows down from `_stack_start` (the top of RAM) towards
//! `_stack_end` (the end of `.bss`), symbols of `cortex-m-rt`'s `link.x`.

use core::ptr::{addr_of, read_volatile, write_volatile};

/// The paint pattern.
const PAINT: u32 = 0xC5AC_CE55;
/// Words left unpainted below the painting function's own stack pointer.
const GUARD_WORDS: usize = 16;

// Linker symbols; only their addresses are used.
extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

fn stack_top() -> usize {
    addr_of!(_stack_start) as usize
}

fn stack_bottom() -> usize {
    addr_of!(_stack_end) as usize
}

/// The stack region's size in bytes.
pub fn region_bytes() -> usize {
    stack_top() - stack_bottom()
}

/// Paints every stack word from the bottom of the stack up to a guard below
/// the current stack pointer.
#[inline(never)]
pub fn paint() {
    let sp = cortex_m::register::msp::read() as usize;
    let end = sp.saturating_sub(GUARD_WORDS * 4) & !3;
    let mut p = (stack_bottom() + 3) & !3;
    while p < end {
        // SAFETY: a word of the unused stack, below every live frame.
        unsafe { write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// The lowest stack address written since [`paint`] (the top of the stack
/// when nothing below the guard was touched).
pub fn lowest_touched() -> usize {
    let mut p = (stack_bottom() + 3) & !3;
    let top = stack_top();
    while p < top {
        // SAFETY: a word of the stack region.
        if unsafe { read_volatile(p as *const u32) } != PAINT {
            return p;
        }
        p += 4;
    }
    top
}

/// Bytes of stack in use at the deepest point since [`paint`].
pub fn high_water_bytes() -> usize {
    stack_top() - lowest_touched()
}

/// Runs `f` on freshly painted stack and returns the bytes it used below
/// the caller's stack pointer (the call itself included).
#[inline(never)]
pub fn measure<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let sp = cortex_m::register::msp::read() as usize;
    paint();
    let r = f();
    (r, sp.saturating_sub(lowest_touched()))
}
