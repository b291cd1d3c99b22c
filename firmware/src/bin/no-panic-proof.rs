//! Link-time proof that the five controllers' `new`, `step` and `reset` on
//! the target have no panic path: built with the feature `no-panic-proof`,
//! whose panic handler calls a function that does not exist. The linker
//! keeps the handler only if some code can reach it, so this binary links
//! if and only if no panic path survives optimisation (release, fat LTO)
//! in the code below: building each controller with parameter set 0 and
//! stepping and resetting it on inputs the optimiser cannot know (volatile
//! reads), on the ideal board and on a board the optimiser cannot know
//! either (the digital law's estimator and delay predictor).
//!
//! `cargo build --release --features no-panic-proof --bin no-panic-proof`
//! (run by `cargo xtask test`). The same feature on the firmware itself
//! (`--bin ofastsmc-firmware`) extends the proof to the whole device loop;
//! see `firmware/README.md` for where that stands.
#![no_std]
#![no_main]

#[path = "../controllers.rs"]
#[allow(dead_code)]
mod controllers;

// The STM32F405 build links the device crate's interrupt vectors, which
// cortex-m-rt requires once the device crate's `rt` feature is on.
#[cfg(feature = "board-stm32f405")]
use stm32f4 as _;

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

use controller_core::{Board, Controller, StepInput, VelocitySource};
use cortex_m_rt::entry;
use nalgebra::Vector2;

use controllers::{FirmwareController, PAPER_TS_US, RUN_IDS};

/// Inputs, written by nobody the compiler can see.
static mut INPUT: [f32; 11] = [0.0; 11];
/// A board (limits, resolutions, delay, differenced velocity), written by
/// nobody the compiler can see.
static mut BOARD: [f32; 6] = [0.0; 6];
/// Outputs, read by nobody the compiler can see.
static mut OUTPUT: [f32; 4] = [0.0; 4];

fn input() -> StepInput<f32, 2> {
    // SAFETY: a plain static, single-threaded.
    let v = unsafe { read_volatile(addr_of!(INPUT)) };
    StepInput {
        t: v[0],
        q: Vector2::new(v[1], v[2]),
        dq: Vector2::new(v[3], v[4]),
        qd: Vector2::new(v[5], v[6]),
        dqd: Vector2::new(v[7], v[8]),
        ddqd: Vector2::new(v[9], v[10]),
        tau_applied: None,
    }
}

#[entry]
fn main() -> ! {
    // SAFETY: a plain static, single-threaded.
    let b = unsafe { read_volatile(addr_of!(BOARD)) };
    let board = Board {
        torque_limit: Some(Vector2::new(b[0], b[1])),
        q_resolution: Vector2::new(b[2], b[3]),
        delay: b[4] as usize,
        velocity: if b[5] > 0.0 {
            VelocitySource::Differenced
        } else {
            VelocitySource::Measured
        },
    };
    let mut all = RUN_IDS.map(|(_, id)| FirmwareController::build(id, PAPER_TS_US, Board::ideal()));
    let mut on_board = RUN_IDS.map(|(_, id)| FirmwareController::build(id, PAPER_TS_US, board));
    loop {
        let x = input();
        for c in all
            .iter_mut()
            .chain(on_board.iter_mut())
            .flatten()
            .flatten()
        {
            let out = c.step(&x);
            // SAFETY: a plain static, single-threaded.
            unsafe {
                write_volatile(
                    addr_of_mut!(OUTPUT),
                    [out.torque.x, out.torque.y, out.s.x, out.s.y],
                )
            };
            if x.t < 0.0 {
                c.reset();
            }
        }
    }
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    extern "Rust" {
        fn ofastsmc_firmware_has_a_panic_path() -> !;
    }
    // SAFETY: never runs; the symbol does not exist (see the crate docs).
    unsafe { ofastsmc_firmware_has_a_panic_path() }
}
