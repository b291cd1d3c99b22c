//! The board interface the firmware's main loop runs on, and its
//! implementations.
//!
//! A board provides a byte link to the host (received bytes buffered by an
//! interrupt, written bytes sent in order), a time base for the
//! [`hil_bridge::Device`] (a [`TickSource`]), the actuator output the
//! torque goes to, a way to sleep until the next interrupt, and an
//! emergency stop callable from the panic and fault handlers.
//!
//! [`mps2_an386`] is QEMU's `mps2-an386` (a Cortex-M4 with the CMSDK
//! peripherals). A real board, an STM32F407 say, would be one more module of
//! the same shape: USART2 with its RXNE interrupt instead of the CMSDK UART,
//! the DWT cycle counter for [`TickSource::cycles`], a timer or SysTick for
//! [`TickSource::now`], and the torque written to the PWM compare registers
//! of the motor driver.

use hil_bridge::TickSource;

pub mod mps2_an386;

/// What the main loop needs from a board.
pub trait Board {
    /// The board's time base, handed to the [`hil_bridge::Device`].
    type Clock: TickSource;

    /// Moves up to `buf.len()` received bytes, in arrival order, into
    /// `buf`; returns how many.
    fn read(&mut self, buf: &mut [u8]) -> usize;

    /// Sends `bytes` to the host, in order (blocks while the transmitter is
    /// full).
    fn write(&mut self, bytes: &[u8]);

    /// Applies `torque` (N m, per joint) to the actuators.
    fn set_torque(&mut self, torque: [f32; 2]);

    /// Sleeps until the next interrupt, unless received bytes are already
    /// waiting (no wake-up is lost between the check and the sleep).
    fn wait_for_input(&mut self);

    /// Received bytes lost because the receive buffer was full.
    fn rx_overruns(&self) -> u32;

    /// Sets the actuator output to zero torque from any context (the panic
    /// and HardFault handlers), without needing the board instance.
    fn emergency_stop();
}
