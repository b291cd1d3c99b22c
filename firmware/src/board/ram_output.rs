//! The actuator output of the boards without a motor driver (QEMU's MPS2
//! and micro:bit machines): one word of RAM per joint holding the torque's
//! `f32` bits, written whole from the main loop or from the emergency stop
//! of the panic and fault handlers. On a real board this is where the PWM
//! compare registers would be written.

use core::sync::atomic::{AtomicU32, Ordering};

use crate::controllers::JOINTS;

/// The actuator output, f32 bits per joint.
static TORQUE_OUT: [AtomicU32; JOINTS] = [const { AtomicU32::new(0) }; JOINTS];

/// Writes `torque` (N m, per joint) to the output.
pub fn set(torque: [f32; JOINTS]) {
    for (out, u) in TORQUE_OUT.iter().zip(torque) {
        out.store(u.to_bits(), Ordering::Relaxed);
    }
}
