//! A link over two named pipes (FIFOs) on this host: what `cargo xtask pil
//! --link semihosting` talks to, the firmware on QEMU reading and writing
//! the pipes through semihosting (`firmware/src/link.rs`).

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::thread;
use std::time::Duration;

use super::pipe::Transport;

/// The host's ends of the two named pipes.
///
/// A reader thread moves what arrives from the device into a channel, so
/// that [`Transport::recv`] can wait with a timeout. A send writes one
/// frame (at most 63 bytes for 2 joints, 183 for 8) into the pipe's buffer (64 KiB on Linux): it
/// blocks only if the device has stopped reading more than 350
/// frames ago, which a lockstep host (one `Sample` per reply, re-sent every
/// few seconds at most) never reaches.
#[derive(Debug)]
pub struct FifoTransport {
    tx: File,
    rx: Receiver<io::Result<Vec<u8>>>,
    /// Received and not yet returned.
    pending: Vec<u8>,
}

impl FifoTransport {
    /// Opens `to_device` for writing, then `from_device` for reading (the
    /// order the firmware opens them in: each open waits for the other
    /// side), waiting at most `timeout` for the device to open its ends.
    /// On a timeout the opening thread stays blocked until the device
    /// opens the pipes or this process ends.
    pub fn open(to_device: &Path, from_device: &Path, timeout: Duration) -> io::Result<Self> {
        let (to, from): (PathBuf, PathBuf) = (to_device.into(), from_device.into());
        let (opened, wait) = mpsc::channel();
        thread::spawn(move || {
            let files = OpenOptions::new()
                .write(true)
                .open(&to)
                .and_then(|tx| Ok((tx, File::open(&from)?)));
            let _ = opened.send(files);
        });
        let (tx, rx_file) = match wait.recv_timeout(timeout) {
            Ok(files) => files?,
            Err(_) => {
                return Err(io::Error::new(
                    io::ErrorKind::TimedOut,
                    format!("the device did not open its named pipes within {timeout:?}"),
                ))
            }
        };
        let (chunks, rx) = mpsc::channel();
        thread::spawn(move || read_into(rx_file, &chunks));
        Ok(Self {
            tx,
            rx,
            pending: Vec::new(),
        })
    }
}

/// Moves what `file` delivers into `chunks` until the end of the file (sent
/// as an `UnexpectedEof` error), a read error, or the receiver is gone.
fn read_into(mut file: File, chunks: &mpsc::Sender<io::Result<Vec<u8>>>) {
    let mut buf = [0u8; 512];
    loop {
        let chunk = match file.read(&mut buf) {
            Ok(0) => Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "the far end closed the link",
            )),
            Ok(n) => Ok(buf.get(..n).unwrap_or_default().to_vec()),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => Err(e),
        };
        let last = chunk.is_err();
        if chunks.send(chunk).is_err() || last {
            return;
        }
    }
}

impl Transport for FifoTransport {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.tx.write_all(bytes)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        if self.pending.is_empty() {
            match self.rx.recv_timeout(timeout) {
                Ok(chunk) => self.pending = chunk?,
                Err(RecvTimeoutError::Timeout) => return Ok(0),
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(io::Error::new(
                        io::ErrorKind::UnexpectedEof,
                        "the far end closed the link",
                    ))
                }
            }
        }
        let n = buf.len().min(self.pending.len());
        buf.get_mut(..n)
            .unwrap_or_default()
            .copy_from_slice(self.pending.get(..n).unwrap_or_default());
        self.pending.drain(..n);
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Command;

    /// Two fresh named pipes in a new temporary directory.
    fn fifos(name: &str) -> (PathBuf, PathBuf) {
        let dir =
            std::env::temp_dir().join(format!("hil-bridge-fifo-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("to"), dir.join("from"));
        for p in [&a, &b] {
            assert!(Command::new("mkfifo").arg(p).status().unwrap().success());
        }
        (a, b)
    }

    #[test]
    fn frames_cross_both_pipes_and_a_closed_far_end_is_an_error() {
        let (to, from) = fifos("echo");
        let (t, f) = (to.clone(), from.clone());
        // The far end: opens in the firmware's order, echoes one chunk.
        let device = thread::spawn(move || {
            let mut rx = File::open(&t).unwrap();
            let mut tx = OpenOptions::new().write(true).open(&f).unwrap();
            let mut buf = [0u8; 16];
            let n = rx.read(&mut buf).unwrap();
            tx.write_all(&buf[..n]).unwrap();
        });
        let mut host = FifoTransport::open(&to, &from, Duration::from_secs(10)).unwrap();
        host.send(&[1, 2, 3, 0]).unwrap();
        let mut got = Vec::new();
        let mut buf = [0u8; 2];
        while got.len() < 4 {
            let n = host.recv(&mut buf, Duration::from_secs(10)).unwrap();
            assert!(n > 0, "timed out");
            got.extend_from_slice(&buf[..n]);
        }
        assert_eq!(got, [1, 2, 3, 0]);
        device.join().unwrap();
        let e = host.recv(&mut buf, Duration::from_secs(10)).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::UnexpectedEof);
    }

    #[test]
    fn a_device_that_never_opens_its_ends_times_out() {
        let (to, from) = fifos("absent");
        let e = FifoTransport::open(&to, &from, Duration::from_millis(50)).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::TimedOut);
    }
}
