//! The time base of every board: [`Clock`], the one
//! [`hil_bridge::TickSource`] the boards hand to the [`hil_bridge::Device`].
//! It counts on the shared SysTick ([`super::systick`]) and takes from a
//! board only its processor clock and what its step counter reads
//! ([`Timing`]): the low 32 bits of the SysTick count on the QEMU boards,
//! the DWT cycle counter on an STM32F405 where it counts.

use hil_bridge::TickSource;

use super::{systick, StepCounter};

/// What [`Clock`] takes from a board: its processor clock and what its
/// [`TickSource::cycles`] reads around a step.
pub trait Timing {
    /// The processor (and SysTick) clock, Hz.
    const SYSCLK_HZ: u32;

    /// The count read around a step; by default the low 32 bits of the
    /// SysTick count, which wrap every `2^32 / SYSCLK_HZ` seconds (172 s at
    /// 25 MHz, 25.6 s at 168 MHz): a step's difference, taken with
    /// `wrapping_sub`, is exact across one wrap.
    fn cycles(&mut self) -> u32 {
        systick::ticks() as u32
    }

    /// What [`Timing::cycles`] counts.
    fn step_counter(&self) -> StepCounter {
        StepCounter::SysTickTicks
    }
}

/// The time base of every board: [`systick::ticks`] for `now`, the board's
/// [`Timing::cycles`] for `cycles`.
pub struct Clock<T: Timing> {
    timing: T,
}

impl<T: Timing> Clock<T> {
    /// The time base of a board with `timing`, once SysTick runs
    /// ([`systick::start`]).
    pub fn new(timing: T) -> Self {
        Self { timing }
    }

    /// What [`TickSource::cycles`] counts, and so `Command.step_cycles`.
    pub fn step_counter(&self) -> StepCounter {
        self.timing.step_counter()
    }
}

impl<T: Timing> TickSource for Clock<T> {
    fn ticks_per_second(&self) -> u32 {
        T::SYSCLK_HZ
    }

    fn now(&mut self) -> u64 {
        systick::ticks()
    }

    fn cycles(&mut self) -> Option<u32> {
        Some(self.timing.cycles())
    }
}

/// The [`Timing`] of a board whose step counter is SysTick itself, on a
/// processor clock of `HZ`: the QEMU boards (QEMU 7.2 models no DWT cycle
/// counter; the nRF51 has none).
#[cfg(not(feature = "board-stm32f405"))]
pub struct SysTickTiming<const HZ: u32>;

#[cfg(not(feature = "board-stm32f405"))]
impl<const HZ: u32> Timing for SysTickTiming<HZ> {
    const SYSCLK_HZ: u32 = HZ;
}
