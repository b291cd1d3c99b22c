//! The byte-stream abstraction and the in-memory duplex pipe with its
//! seeded fault injector.

use std::collections::VecDeque;
use std::io;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A byte stream to the other side of the link (a serial port, a socket, a
/// [`MemoryPipe`]).
///
/// One [`Transport::send`] call carries one whole frame (delimiter
/// included): a fault-injecting transport applies its faults per call.
pub trait Transport {
    /// Sends `bytes` (one encoded frame, or a lone 0x00).
    fn send(&mut self, bytes: &[u8]) -> io::Result<()>;

    /// Receives into `buf` the bytes available, waiting up to `timeout` for
    /// the first one; returns how many were written. `Ok(0)` means nothing
    /// arrived within `timeout`, or, for a transport whose far end is
    /// simulated synchronously, that nothing more can arrive before the
    /// host sends again: the caller then stops waiting.
    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;

    /// The host has finished one sample period of `dt`. A transport whose
    /// far end runs on simulated time advances that time by `dt`; a real
    /// transport does nothing (the default).
    fn advance(&mut self, dt: Duration) {
        let _ = dt;
    }
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        (**self).send(bytes)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        (**self).recv(buf, timeout)
    }

    fn advance(&mut self, dt: Duration) {
        (**self).advance(dt);
    }
}

/// Per-frame fault rates of one direction of a [`MemoryPipe`], each a
/// probability in [0, 1] drawn independently per frame from a ChaCha8
/// generator seeded with `seed` (the same seed gives the same faults).
///
/// Order per frame: drop (nothing else happens), else corrupt, truncate and
/// duplicate independently. A frame of one byte (a lone delimiter) is never
/// faulted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultConfig {
    /// Probability that the frame is lost.
    pub drop: f64,
    /// Probability that 1 to 3 bits of the frame (not its delimiter) are
    /// flipped; a flip never makes a byte 0x00, so the frame stays one
    /// frame.
    pub corrupt: f64,
    /// Probability that the frame is cut short (at least one byte before
    /// its delimiter is removed; the delimiter is kept).
    pub truncate: f64,
    /// Probability that the frame (as damaged, if it is) is delivered twice.
    pub duplicate: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl FaultConfig {
    /// A perfect link.
    pub const NONE: FaultConfig = FaultConfig {
        drop: 0.0,
        corrupt: 0.0,
        truncate: 0.0,
        duplicate: 0.0,
        seed: 0,
    };
}

impl Default for FaultConfig {
    fn default() -> Self {
        Self::NONE
    }
}

/// What a fault injector did, per frame (one [`Transport::send`] call).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct FaultCounts {
    /// Frames offered to the pipe.
    pub frames: u64,
    /// Frames lost because the link was down ([`MemoryPipe::set_down`]).
    pub cut: u64,
    /// Frames dropped by the injector.
    pub dropped: u64,
    /// Frames with flipped bits.
    pub corrupted: u64,
    /// Frames cut short.
    pub truncated: u64,
    /// Frames delivered twice.
    pub duplicated: u64,
    /// Frame copies delivered intact (a duplicate counts twice).
    pub delivered_intact: u64,
    /// Frame copies delivered corrupted or truncated (a duplicate counts
    /// twice): each is one drop at a conforming receiver.
    pub delivered_damaged: u64,
}

/// A seeded per-frame fault injector ([`FaultConfig`]), counting what it
/// did ([`FaultCounts`]).
#[derive(Debug)]
struct Injector {
    faults: FaultConfig,
    rng: ChaCha8Rng,
    counts: FaultCounts,
}

impl Injector {
    fn new(faults: FaultConfig) -> Self {
        Self {
            faults,
            rng: ChaCha8Rng::seed_from_u64(faults.seed),
            counts: FaultCounts::default(),
        }
    }

    /// A uniform draw in [0, 1) below `p`.
    fn chance(&mut self, p: f64) -> bool {
        let u = (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        u < p
    }

    /// A uniform index in `0..n` (`n > 0`).
    fn index(&mut self, n: usize) -> usize {
        (self.rng.next_u64() % n as u64) as usize
    }

    /// The bytes delivered for one frame sent: nothing, the frame, a
    /// damaged copy, or two copies.
    fn apply(&mut self, frame: &[u8], down: bool) -> Vec<u8> {
        let c = &mut self.counts;
        c.frames += 1;
        if down {
            c.cut += 1;
            return Vec::new();
        }
        if frame.len() <= 1 {
            return frame.to_vec();
        }
        if self.chance(self.faults.drop) {
            self.counts.dropped += 1;
            return Vec::new();
        }
        let mut f = frame.to_vec();
        let mut damaged = false;
        if self.chance(self.faults.corrupt) {
            self.corrupt(&mut f);
            self.counts.corrupted += 1;
            damaged = true;
        }
        if self.chance(self.faults.truncate) {
            // Content (before the delimiter) of `len - 1` bytes; keep
            // 0 ..= len - 2 of them.
            let keep = self.index(f.len() - 1);
            f.truncate(keep);
            f.push(0);
            self.counts.truncated += 1;
            damaged = true;
        }
        let copies = if self.chance(self.faults.duplicate) {
            self.counts.duplicated += 1;
            2
        } else {
            1
        };
        // A truncation to nothing leaves an empty frame, which a receiver
        // ignores without counting.
        let counted = if damaged && f.len() > 1 { copies } else { 0 };
        let intact = if damaged { 0 } else { copies };
        self.counts.delivered_damaged += counted;
        self.counts.delivered_intact += intact;
        f.repeat(copies as usize)
    }

    /// Flips 1 to 3 distinct bits in the non-zero bytes before the
    /// delimiter, never producing a 0x00 byte.
    fn corrupt(&mut self, f: &mut [u8]) {
        let n = 1 + self.index(3);
        let content = f.len() - 1;
        let mut flipped = 0;
        let mut attempts = 0;
        while flipped < n && attempts < 64 {
            attempts += 1;
            let i = self.index(content);
            let bit = 1u8 << self.index(8);
            if let Some(b) = f.get_mut(i) {
                if *b != 0 && *b ^ bit != 0 {
                    *b ^= bit;
                    flipped += 1;
                }
            }
        }
    }
}

/// One direction of the pipe: the bytes in flight and the injector.
#[derive(Debug)]
struct Channel {
    bytes: VecDeque<u8>,
    injector: Injector,
    down: bool,
}

impl Channel {
    fn new(faults: FaultConfig) -> Self {
        Self {
            bytes: VecDeque::new(),
            injector: Injector::new(faults),
            down: false,
        }
    }

    fn push(&mut self, frame: &[u8]) {
        let delivered = self.injector.apply(frame, self.down);
        self.bytes.extend(delivered);
    }
}

fn lock(c: &Mutex<Channel>) -> std::sync::MutexGuard<'_, Channel> {
    c.lock().unwrap_or_else(PoisonError::into_inner)
}

/// One end of an in-memory duplex byte pipe ([`MemoryPipe::pair`]), with a
/// seeded fault injector on each direction. Non-blocking: [`Transport::recv`]
/// returns what the other end has sent so far, `Ok(0)` at once when nothing.
#[derive(Debug, Clone)]
pub struct MemoryPipe {
    tx: Arc<Mutex<Channel>>,
    rx: Arc<Mutex<Channel>>,
}

impl MemoryPipe {
    /// Two connected ends `(a, b)`: what `a` sends, `b` receives through
    /// the faults `a_to_b`, and the other way through `b_to_a`.
    pub fn pair(a_to_b: FaultConfig, b_to_a: FaultConfig) -> (MemoryPipe, MemoryPipe) {
        let ab = Arc::new(Mutex::new(Channel::new(a_to_b)));
        let ba = Arc::new(Mutex::new(Channel::new(b_to_a)));
        (
            MemoryPipe {
                tx: Arc::clone(&ab),
                rx: Arc::clone(&ba),
            },
            MemoryPipe { tx: ba, rx: ab },
        )
    }

    /// Takes the outgoing direction down (every frame this end sends is
    /// lost, counted in [`FaultCounts::cut`]) or back up.
    pub fn set_down(&self, down: bool) {
        lock(&self.tx).down = down;
    }

    /// What the injector did to the frames this end sent.
    pub fn tx_faults(&self) -> FaultCounts {
        lock(&self.tx).injector.counts
    }
}

impl Transport for MemoryPipe {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        lock(&self.tx).push(bytes);
        Ok(())
    }

    fn recv(&mut self, buf: &mut [u8], _timeout: Duration) -> io::Result<usize> {
        let mut rx = lock(&self.rx);
        let n = buf.len().min(rx.bytes.len());
        for (dst, src) in buf.iter_mut().zip(rx.bytes.drain(..n)) {
            *dst = src;
        }
        Ok(n)
    }
}

/// Any transport with a seeded fault injector on what it sends (one
/// [`Transport::send`] call is one frame): faults on a real link, TCP or a
/// pty, for tests and `cargo xtask hil --fault-rate`.
#[derive(Debug)]
pub struct Faulty<T> {
    inner: T,
    injector: Injector,
}

impl<T: Transport> Faulty<T> {
    /// `inner`, each frame it sends going through `faults`.
    pub fn new(inner: T, faults: FaultConfig) -> Self {
        Self {
            inner,
            injector: Injector::new(faults),
        }
    }

    /// What the injector did to the frames sent so far.
    pub fn faults(&self) -> FaultCounts {
        self.injector.counts
    }

    /// The wrapped transport.
    pub fn inner(&self) -> &T {
        &self.inner
    }
}

impl<T: Transport> Transport for Faulty<T> {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        let delivered = self.injector.apply(bytes, false);
        if delivered.is_empty() {
            return Ok(());
        }
        self.inner.send(&delivered)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.inner.recv(buf, timeout)
    }

    fn advance(&mut self, dt: Duration) {
        self.inner.advance(dt);
    }
}
