//! The boards the firmware is built for and QEMU models: their target,
//! CPU, clocks, memory, and where the firmware's build puts the ELF.

use std::path::PathBuf;

use clap::ValueEnum;

/// A board the firmware is built for and QEMU models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Board {
    /// ARM MPS2 with the AN386 image (Cortex-M4, CMSDK UART, 25 MHz).
    #[value(name = "mps2-an386")]
    Mps2An386,
    /// Netduino Plus 2: an STM32F405RG (Cortex-M4F, USART2, 168 MHz).
    #[value(name = "netduinoplus2")]
    Netduinoplus2,
    /// ARM MPS2 with the AN385 image (Cortex-M3, no FPU: `f32` in
    /// software; the AN386's CMSDK UART and memory map, 25 MHz).
    #[value(name = "mps2-an385")]
    Mps2An385,
    /// BBC micro:bit: an nRF51822 (Cortex-M0, ARMv6-M, no FPU, 16 MHz);
    /// the firmware has no UART driver for it: `--link semihosting` only.
    #[value(name = "microbit")]
    Microbit,
}

impl Board {
    /// Every board with a UART link (every board but [`Board::Microbit`],
    /// whose firmware talks over semihosting only).
    pub const ALL: [Board; 3] = [Board::Mps2An386, Board::Netduinoplus2, Board::Mps2An385];

    /// `false` for the board whose firmware has no UART driver (the
    /// semihosting link only).
    pub fn has_uart(self) -> bool {
        self != Board::Microbit
    }

    /// The `-machine` name (also the CLI name).
    pub fn machine(self) -> &'static str {
        match self {
            Board::Mps2An386 => "mps2-an386",
            Board::Netduinoplus2 => "netduinoplus2",
            Board::Mps2An385 => "mps2-an385",
            Board::Microbit => "microbit",
        }
    }

    /// The `-cpu` QEMU is given (`None`: the machine's only CPU).
    pub fn cpu(self) -> Option<&'static str> {
        match self {
            Board::Mps2An386 => Some("cortex-m4"),
            Board::Mps2An385 => Some("cortex-m3"),
            Board::Netduinoplus2 | Board::Microbit => None,
        }
    }

    /// The firmware's target triple: hard-float Cortex-M4F, the Cortex-M3
    /// without an FPU (soft-float ABI, `f32` in software), or ARMv6-M.
    pub fn target(self) -> &'static str {
        match self {
            Board::Mps2An386 | Board::Netduinoplus2 => "thumbv7em-none-eabihf",
            Board::Mps2An385 => "thumbv7m-none-eabi",
            Board::Microbit => "thumbv6m-none-eabi",
        }
    }

    /// `-C target-cpu` for the firmware.
    pub fn target_cpu(self) -> &'static str {
        match self {
            Board::Mps2An386 | Board::Netduinoplus2 => "cortex-m4",
            Board::Mps2An385 => "cortex-m3",
            Board::Microbit => "cortex-m0",
        }
    }

    /// `true` when the core has a single-precision FPU (the controllers'
    /// `f32` in hardware).
    pub fn has_fpu(self) -> bool {
        !matches!(self, Board::Mps2An385 | Board::Microbit)
    }

    /// The chip, for reports.
    pub fn chip(self) -> &'static str {
        match self {
            Board::Mps2An386 => "Cortex-M4 of the AN386 image",
            Board::Netduinoplus2 => "STM32F405RG",
            Board::Mps2An385 => "Cortex-M3 of the AN385 image, no FPU",
            Board::Microbit => "nRF51822 (Cortex-M0, no FPU)",
        }
    }

    /// The clock SysTick counts under QEMU (Hz): the processor clock.
    pub fn systick_hz(self) -> f64 {
        match self {
            Board::Mps2An386 | Board::Mps2An385 => 25e6,
            Board::Netduinoplus2 => 168e6,
            Board::Microbit => 16e6,
        }
    }

    /// The firmware's target directory for this board, under `firmware/`.
    pub fn target_dir(self) -> &'static str {
        match self {
            Board::Mps2An386 => "target",
            Board::Netduinoplus2 => "target-stm32f405",
            Board::Mps2An385 => "target-mps2-an385",
            Board::Microbit => "target-microbit",
        }
    }

    /// The firmware's cargo feature for this board.
    pub fn feature(self) -> &'static str {
        match self {
            Board::Mps2An386 => "board-mps2-an386",
            Board::Netduinoplus2 => "board-stm32f405",
            Board::Mps2An385 => "board-mps2-an385",
            Board::Microbit => "board-microbit",
        }
    }

    /// The memory the firmware may use on this board (its `memory.x`):
    /// flash and RAM, bytes.
    pub fn memory(self) -> (u64, u64) {
        match self {
            // mps2-an386: the STM32F407's sizes, so that an overflow shows
            // on the emulator too; STM32F405RG: 1 MiB flash, SRAM1 + SRAM2.
            Board::Mps2An386 | Board::Netduinoplus2 => (1 << 20, 128 << 10),
            // mps2-an385: a Cortex-M3 part's, the STM32F103xE.
            Board::Mps2An385 => (512 << 10, 64 << 10),
            // The nRF51822-QFAA's.
            Board::Microbit => (256 << 10, 16 << 10),
        }
    }

    /// The real core the counts are scaled to: its clock (Hz) and name.
    pub fn target_clock(self) -> (f64, &'static str) {
        match self {
            Board::Mps2An386 | Board::Netduinoplus2 => (168e6, "168 MHz (STM32F405/F407)"),
            Board::Mps2An385 => (72e6, "72 MHz (STM32F103)"),
            Board::Microbit => (16e6, "16 MHz (nRF51822)"),
        }
    }

    /// The firmware ELF for this board.
    pub fn elf(self) -> PathBuf {
        firmware_dir()
            .join(self.target_dir())
            .join(self.target())
            .join("release/ofastsmc-firmware")
    }
}

/// The firmware's directory.
pub fn firmware_dir() -> PathBuf {
    repro::runs::workspace_root().join("firmware")
}
