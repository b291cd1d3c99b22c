//! Link-time proof that the five controllers' `new`, `step` and `reset` on
//! the target have no panic path: built with the feature `no-panic-proof`,
//! whose panic handler calls a function that does not exist. The linker
//! keeps the handler only if some code can reach it, so this binary links
//! if and only if no panic path survives optimisation (release, fat LTO)
//! in the code below: building each controller with parameter set 0 and
//! stepping and resetting it on inputs the optimiser cannot know (volatile
//! reads), on the ideal board and on a board the optimiser cannot know
//! either (the digital law's estimator and delay predictor). For the
//! arm the firmware is built for ([`controllers::JOINTS`]): the 2-link arm,
//! or with the feature `arm-puma560` the 6-joint PUMA 560
//! (`SerialChain<f32, 6>`).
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
use nalgebra::SVector;

use controllers::{FirmwareController, JOINTS, PAPER_TS_US, RUN_IDS};

/// Inputs (`t`, then `q`, `q'`, `q_d`, `q_d'`, `q_d''`, [`JOINTS`] each),
/// written by nobody the compiler can see.
static mut INPUT: [f32; 1 + 5 * JOINTS] = [0.0; 1 + 5 * JOINTS];
/// A board (limits and resolutions per joint, delay, differenced
/// velocity, velocity noise per joint), written by nobody the compiler can
/// see.
static mut BOARD: [f32; 3 * JOINTS + 2] = [0.0; 3 * JOINTS + 2];
/// Outputs (torque and `s` per joint), read by nobody the compiler can
/// see.
static mut OUTPUT: [f32; 2 * JOINTS] = [0.0; 2 * JOINTS];

/// The `JOINTS` values of `v` from `start` on.
fn joints(v: &[f32], start: usize) -> SVector<f32, JOINTS> {
    SVector::from_fn(|i, _| v.get(start + i).copied().unwrap_or(0.0))
}

fn input() -> StepInput<f32, JOINTS> {
    // SAFETY: a plain static, single-threaded.
    let v = unsafe { read_volatile(addr_of!(INPUT)) };
    StepInput {
        t: v[0],
        q: joints(&v, 1),
        dq: joints(&v, 1 + JOINTS),
        qd: joints(&v, 1 + 2 * JOINTS),
        dqd: joints(&v, 1 + 3 * JOINTS),
        ddqd: joints(&v, 1 + 4 * JOINTS),
        tau_applied: None,
    }
}

#[entry]
fn main() -> ! {
    // SAFETY: a plain static, single-threaded.
    let b = unsafe { read_volatile(addr_of!(BOARD)) };
    let board = Board {
        torque_limit: Some(joints(&b, 0)),
        q_resolution: joints(&b, JOINTS),
        delay: b[2 * JOINTS] as usize,
        velocity: if b[2 * JOINTS + 1] > 0.0 {
            VelocitySource::Differenced
        } else {
            VelocitySource::Measured
        },
        dq_noise: joints(&b, 2 * JOINTS + 2),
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
            let mut o = [0.0; 2 * JOINTS];
            for (i, v) in o.iter_mut().enumerate() {
                let x = if i < JOINTS {
                    out.torque.get(i)
                } else {
                    out.s.get(i - JOINTS)
                };
                *v = x.copied().unwrap_or(0.0);
            }
            // SAFETY: a plain static, single-threaded.
            unsafe { write_volatile(addr_of_mut!(OUTPUT), o) };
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
