//! A [`Device`] served on its own thread in real time, over any
//! [`Transport`]: the far end of a TCP or pseudo-terminal link when no
//! board is attached.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use controller_core::Controller;

use super::pipe::Transport;
use crate::device::{Device, DeviceConfig, TickSource};
use crate::frame::{max_frame_len, MAX_JOINTS};
use crate::message::{DeviceState, StatusReport};

/// The host's monotonic clock in microseconds, as a device time base.
#[derive(Debug, Clone, Copy)]
pub struct WallClock {
    origin: Instant,
}

impl WallClock {
    /// Ticks per second: 1 MHz.
    pub const TICKS_PER_SECOND: u32 = 1_000_000;

    /// A clock at tick 0 now.
    pub fn new() -> Self {
        Self {
            origin: Instant::now(),
        }
    }
}

impl Default for WallClock {
    fn default() -> Self {
        Self::new()
    }
}

impl TickSource for WallClock {
    fn ticks_per_second(&self) -> u32 {
        Self::TICKS_PER_SECOND
    }

    fn now(&mut self) -> u64 {
        u64::try_from(self.origin.elapsed().as_micros()).unwrap_or(u64::MAX)
    }
}

/// Sends one answer frame unless an earlier send of this turn timed out
/// (a peer that stopped reading): then the frame is not sent, so that one
/// turn blocks for at most one write timeout.
fn send_answer<T: Transport>(
    transport: &mut T,
    frame: &[u8],
    stalled: &mut bool,
) -> io::Result<()> {
    if *stalled || frame.is_empty() {
        return Ok(());
    }
    match transport.send(frame) {
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock
            ) =>
        {
            *stalled = true;
            Ok(())
        }
        r => r,
    }
}

/// One turn of the server loop: receive for up to [`DeviceServer::POLL`],
/// hand the bytes to the device, send its answers, then poll it. A turn
/// takes at most `POLL` plus one write timeout of the transport, so the
/// watchdog runs and a stop request is seen whatever the peer does.
fn serve_once<C: Controller<f32, N>, T: Transport, const N: usize>(
    device: &mut Device<C, WallClock, N>,
    transport: &mut T,
    buf: &mut [u8; 256],
    out: &mut [u8],
) -> io::Result<()> {
    let n = transport.recv(buf, DeviceServer::POLL)?;
    let mut rest = buf.get(..n).unwrap_or_default();
    let mut stalled = false;
    while !rest.is_empty() {
        let r = device.receive(rest, out);
        send_answer(
            transport,
            out.get(..r.written).unwrap_or_default(),
            &mut stalled,
        )?;
        rest = r.remaining;
    }
    let n = device.poll(out);
    send_answer(transport, out.get(..n).unwrap_or_default(), &mut stalled)
}

/// Whether `e` means the far end closed the link.
fn hung_up(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::UnexpectedEof | io::ErrorKind::BrokenPipe | io::ErrorKind::ConnectionReset
    )
}

/// What the device had done when its server stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ServerReport {
    /// The device's last state.
    pub state: DeviceState,
    /// Its counters.
    pub status: StatusReport,
}

/// A [`Device`] on a thread: it polls its transport every
/// [`DeviceServer::POLL`] (receive with that timeout, then
/// [`Device::poll`]), so its watchdog runs on the wall clock whether or not
/// bytes arrive. An answer whose send times out (the peer stopped reading;
/// the transports' [`WRITE_TIMEOUT`](super::WRITE_TIMEOUT)) is not sent, and
/// the device goes on.
#[derive(Debug)]
pub struct DeviceServer {
    stop: Arc<AtomicBool>,
    done: Option<Receiver<io::Result<ServerReport>>>,
}

impl DeviceServer {
    /// The receive timeout of the loop, hence the resolution of the
    /// watchdog and heartbeat: 100 µs.
    pub const POLL: Duration = Duration::from_micros(100);

    /// The longest [`DeviceServer::stop`] waits for the thread: one turn
    /// of its loop takes at most `POLL` plus one write timeout (100 ms by
    /// default), so a healthy thread ends well within this.
    pub const STOP_TIMEOUT: Duration = Duration::from_secs(1);

    /// Starts a thread serving a device that runs `controller` with
    /// `config` over `transport`, for the joint count `N` of the
    /// controller.
    pub fn spawn<C, T, const N: usize>(
        controller: C,
        config: DeviceConfig,
        mut transport: T,
    ) -> Self
    where
        C: Controller<f32, N> + Send + 'static,
        T: Transport + Send + 'static,
    {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let (tx, done) = mpsc::channel();
        thread::spawn(move || {
            let serve = || {
                let mut device: Device<C, WallClock, N> =
                    Device::new(controller, WallClock::new(), config);
                let mut out = [0u8; max_frame_len(MAX_JOINTS)];
                let mut buf = [0u8; 256];
                while !flag.load(Ordering::Relaxed) {
                    match serve_once(&mut device, &mut transport, &mut buf, &mut out) {
                        Ok(()) => {}
                        // The host hung up (a closed socket reads EOF; the
                        // master of a closed pty reports a hang-up): a
                        // normal end of a run.
                        Err(e) if hung_up(&e) => break,
                        Err(e) => return Err(e),
                    }
                }
                Ok(ServerReport {
                    state: device.state(),
                    status: device.status_report(),
                })
            };
            // The receiver may be gone (a server dropped after a timed-out
            // stop): nothing left to tell.
            let _ = tx.send(serve());
        });
        Self {
            stop,
            done: Some(done),
        }
    }

    /// Stops the thread and returns the device's last state, or the
    /// transport error that ended it; returns within
    /// [`DeviceServer::STOP_TIMEOUT`] whatever the peer does (an error
    /// then, the thread left to end on its own).
    pub fn stop(mut self) -> io::Result<ServerReport> {
        self.finish()
    }

    fn finish(&mut self) -> io::Result<ServerReport> {
        self.stop.store(true, Ordering::Relaxed);
        let Some(done) = self.done.take() else {
            return Err(io::Error::other("the device server was stopped already"));
        };
        match done.recv_timeout(Self::STOP_TIMEOUT) {
            Ok(r) => r,
            Err(RecvTimeoutError::Timeout) => Err(io::Error::new(
                io::ErrorKind::TimedOut,
                format!(
                    "the device thread did not stop within {:?}",
                    Self::STOP_TIMEOUT
                ),
            )),
            Err(RecvTimeoutError::Disconnected) => {
                Err(io::Error::other("the device thread panicked"))
            }
        }
    }
}

impl Drop for DeviceServer {
    fn drop(&mut self) {
        if self.done.is_some() {
            let _ = self.finish();
        }
    }
}
