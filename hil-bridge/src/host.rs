//! The host half of the bridge (feature `std`): transports, the in-memory
//! link with fault injection, and a [`Controller<f64, 2>`] whose steps run
//! on a device, so that `plant_sim::run` drives a hardware-in-the-loop run
//! unchanged.
//!
//! - [`Transport`]: a byte stream (send one frame; receive with a timeout).
//! - [`MemoryPipe`]: an in-memory duplex pair with a seeded per-frame fault
//!   injector ([`FaultConfig`]: drop, corrupt bits, truncate, duplicate;
//!   [`FaultCounts`]: what it did).
//! - [`Loopback`]: a [`Device`](crate::Device) behind a [`MemoryPipe`],
//!   served synchronously on a simulated clock ([`SimClock`]) that
//!   advances one sample period per step.
//! - [`TcpTransport`] (`TCP_NODELAY` set), [`SerialTransport`] (a serial
//!   port via the `serialport` crate, or a pseudo-terminal pair,
//!   [`SerialTransport::pty_pair`]): real byte streams.
//! - [`DeviceServer`]: a [`Device`](crate::Device) on a thread, in real
//!   time on the [`WallClock`], over any transport (the far end of a TCP or
//!   pty link when no board is attached).
//! - [`BridgeController`]: connects (lone 0x00, `Ping`, `Configure`, `Arm`,
//!   each retried), then each [`Controller::step`] rounds the
//!   [`StepInput`](controller_core::StepInput) to `f32` with `as f32` (as
//!   `Real::c` does for an `f32` controller), sends it as a `Sample`, waits
//!   for the `Command` that echoes its sequence number, checks it, and
//!   returns its torque and `s` (and with [`BridgeConfig::telemetry`] the
//!   observer estimate and the gains; else those are zero) widened to
//!   `f64`, with its status. Over a fault-free link the trajectories are
//!   bit-identical to the direct `f32` run.
//! - [`LinkStats`]: frames sent and received, corrupt frames by reason,
//!   missing, refused ([`Refusals`]), late and duplicated replies,
//!   round-trip latency and the gaps between paced sends.
//!
//! # Checked replies
//!
//! A `Command` is refused (never applied, counted in
//! [`LinkStats::refused`], the step handled like a missing reply) when a
//! torque or `s` is not finite, a torque exceeds
//! [`BridgeConfig::torque_limit`], it answers no `Sample` the host sent, or
//! it is flagged `DISARMED`, `WATCHDOG` or with a controller fault yet
//! carries a non-zero torque. A transport error ends the exchanges
//! ([`BridgeController::failure`]); [`BridgeController::link_failure`] also
//! calls a link failed when too many replies were missing or refused.
//!
//! # Lockstep
//!
//! With [`BridgeConfig::lockstep`] no reply is ever missing for lack of
//! time: the host re-sends the same `Sample` (same `seq`) every reply
//! timeout until its `Command` comes (the device answers a duplicate
//! without stepping again), and declares the device dead only after the
//! dead limit. Results then do not depend on the wall clock (an emulator
//! on a loaded machine).
//!
//! # Missing or late replies
//!
//! A step whose `Command` (matched by `sample_seq`) has not arrived within
//! [`BridgeConfig::reply_timeout`] (default one sample period; a
//! [`Loopback`] answers at once or never), or was refused:
//!
//! 1. for the first [`BridgeConfig::hold_samples`] (default 2) such steps
//!    in a row, the bridge **holds the last torque** and sets
//!    [`link_status::REPLY_HELD`] in the status;
//! 2. from the next one on, it outputs **zero torque** with
//!    [`link_status::REPLY_LOST`], until a reply arrives (the held torque
//!    is then forgotten).
//!
//! Each such step counts in [`LinkStats::replies_missing`] (and in `held`
//! or `zeroed`). A `Command` that arrives after its step is **never
//! applied**: it is counted as `late` (or `duplicates` if its sample was
//! answered already). The default hold of 2 matches the device's default
//! watchdog of 3 sample periods: after 3 lost exchanges both sides are at
//! zero torque. A `Command` with the `DISARMED` flag (device in the safe
//! state) is applied as sent, zero torque, and flagged
//! [`link_status::DEVICE_SAFE`]; the bridge does not re-arm on its own
//! ([`BridgeController::arm`] does).
//!
//! [`Controller<f64, 2>`]: controller_core::Controller
//! [`Controller::step`]: controller_core::Controller::step

mod bridge;
mod fifo;
mod loopback;
mod pipe;
mod server;
mod stats;
mod stream;

pub use bridge::{link_status, BridgeConfig, BridgeController, BridgeError};
pub use fifo::FifoTransport;
pub use loopback::{Loopback, SimClock};
pub use pipe::{FaultConfig, FaultCounts, Faulty, MemoryPipe, Transport};
pub use server::{DeviceServer, ServerReport, WallClock};
pub use stats::{Latency, LinkStats, Refusals};
pub use stream::{SerialTransport, TcpTransport, WRITE_TIMEOUT};
