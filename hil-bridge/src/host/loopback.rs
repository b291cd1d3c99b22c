//! A [`Device`] behind a [`MemoryPipe`], driven synchronously on simulated
//! time: the transport of a bridge run without hardware.

use std::io;
use std::time::Duration;

use controller_core::Controller;

use super::pipe::{FaultConfig, MemoryPipe, Transport};
use crate::device::{Device, DeviceConfig, TickSource};
use crate::frame::{max_frame_len, MAX_JOINTS};

/// A simulated device clock: ticks advance only through
/// [`Loopback`]'s [`Transport::advance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimClock {
    now: u64,
    ticks_per_second: u32,
}

impl SimClock {
    /// A clock at tick 0 counting `ticks_per_second`.
    pub const fn new(ticks_per_second: u32) -> Self {
        Self {
            now: 0,
            ticks_per_second,
        }
    }
}

impl TickSource for SimClock {
    fn ticks_per_second(&self) -> u32 {
        self.ticks_per_second
    }
    fn now(&mut self) -> u64 {
        self.now
    }
}

/// The host end of a [`MemoryPipe`] whose device end is served by a
/// [`Device`] owned here, run synchronously: [`Transport::recv`] first lets
/// the device handle every byte it has received (its answers go back
/// through the pipe), then returns what reached the host;
/// [`Transport::advance`] moves the device's [`SimClock`] by one sample
/// period in `polls_per_period` equal steps, polling the device (watchdog)
/// after each.
#[derive(Debug)]
/// `N` is the joint count (default 2).
pub struct Loopback<C, const N: usize = 2> {
    host: MemoryPipe,
    device_end: MemoryPipe,
    device: Device<C, SimClock, N>,
    polls_per_period: u32,
    out: [u8; max_frame_len(MAX_JOINTS)],
}

impl<C: Controller<f32, N>, const N: usize> Loopback<C, N> {
    /// Ticks per second of the simulated device clock: 1 MHz.
    pub const TICKS_PER_SECOND: u32 = 1_000_000;

    /// A device running `controller` with `config` on a [`SimClock`] of
    /// [`Loopback::TICKS_PER_SECOND`], polled 10 times per sample period,
    /// behind a pipe with the faults `to_device` (host to device) and
    /// `to_host`.
    pub fn new(
        controller: C,
        config: DeviceConfig,
        to_device: FaultConfig,
        to_host: FaultConfig,
    ) -> Self {
        let (host, device_end) = MemoryPipe::pair(to_device, to_host);
        Self {
            host,
            device_end,
            device: Device::new(controller, SimClock::new(Self::TICKS_PER_SECOND), config),
            polls_per_period: 10,
            out: [0; max_frame_len(MAX_JOINTS)],
        }
    }

    /// The device.
    pub fn device(&self) -> &Device<C, SimClock, N> {
        &self.device
    }

    /// The host end of the pipe (its [`MemoryPipe::tx_faults`] are the
    /// host-to-device faults; [`MemoryPipe::set_down`] cuts that direction).
    pub fn host_pipe(&self) -> &MemoryPipe {
        &self.host
    }

    /// The device end of the pipe (device-to-host faults and cut).
    pub fn device_pipe(&self) -> &MemoryPipe {
        &self.device_end
    }

    /// The simulated device time in ticks.
    pub fn now(&mut self) -> u64 {
        self.device.ticks_mut().now
    }

    /// Lets the device handle every byte it has received.
    fn serve(&mut self) -> io::Result<()> {
        let mut buf = [0u8; 256];
        loop {
            let n = self.device_end.recv(&mut buf, Duration::ZERO)?;
            if n == 0 {
                return Ok(());
            }
            let mut rest = buf.get(..n).unwrap_or_default();
            while !rest.is_empty() {
                let r = self.device.receive(rest, &mut self.out);
                if let Some(frame) = self.out.get(..r.written).filter(|f| !f.is_empty()) {
                    self.device_end.send(frame)?;
                }
                rest = r.remaining;
            }
        }
    }
}

impl<C: Controller<f32, N>, const N: usize> Transport for Loopback<C, N> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.host.send(bytes)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.serve()?;
        self.host.recv(buf, timeout)
    }

    fn advance(&mut self, dt: Duration) {
        let tps = u128::from(self.device.ticks_mut().ticks_per_second);
        let ticks = dt.as_nanos() * tps / 1_000_000_000;
        let polls = u128::from(self.polls_per_period.max(1));
        let mut done = 0u128;
        for i in 1..=polls {
            let target = ticks * i / polls;
            let clock = self.device.ticks_mut();
            clock.now = clock
                .now
                .saturating_add(u64::try_from(target - done).unwrap_or(u64::MAX));
            done = target;
            let n = self.device.poll(&mut self.out);
            if let Some(frame) = self.out.get(..n).filter(|f| !f.is_empty()) {
                // In-memory sends cannot fail.
                let _ = self.device_end.send(frame);
            }
        }
    }
}
