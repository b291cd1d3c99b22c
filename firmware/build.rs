//! Puts the chosen board's memory layout on the linker's search path as
//! `memory.x` (`memory-stm32f405.x` for `board-stm32f405`,
//! `memory-mps2-an385.x` for `board-mps2-an385`, `memory-microbit.x` for
//! `board-microbit`, else
//! `memory-mps2-an386.x`) and rebuilds when it changes. No file in this
//! directory may be called `memory.x`: the linker looks in its working
//! directory first.

use std::env;
use std::fs;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let layout = if env::var_os("CARGO_FEATURE_BOARD_STM32F405").is_some() {
        "memory-stm32f405.x"
    } else if env::var_os("CARGO_FEATURE_BOARD_MICROBIT").is_some() {
        "memory-microbit.x"
    } else if env::var_os("CARGO_FEATURE_BOARD_MPS2_AN385").is_some() {
        "memory-mps2-an385.x"
    } else {
        "memory-mps2-an386.x"
    };
    fs::copy(layout, out.join("memory.x")).expect("the memory layout is readable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory-microbit.x");
    println!("cargo:rerun-if-changed=memory-mps2-an385.x");
    println!("cargo:rerun-if-changed=memory-mps2-an386.x");
    println!("cargo:rerun-if-changed=memory-stm32f405.x");
    println!("cargo:rerun-if-changed=build.rs");
}
