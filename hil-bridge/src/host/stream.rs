//! Transports over real byte streams: TCP (the emulator's UART), a serial
//! port (a motor board), and a pseudo-terminal pair (the serial path
//! without hardware).

use std::io::{self, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

use serialport::{SerialPort, TTYPort};

use super::pipe::Transport;

/// The shortest read timeout a stream is given: a zero timeout means "block
/// forever" to `set_read_timeout`, and "return at once" to
/// [`Transport::recv`].
const MIN_TIMEOUT: Duration = Duration::from_micros(1);

/// How long a send may block before it fails with
/// [`io::ErrorKind::TimedOut`] (a peer that stopped reading, a full kernel
/// buffer): 100 ms, far above a frame's time on any link of section 8.6 and
/// a bound on how long a dead peer can hold a sender.
pub const WRITE_TIMEOUT: Duration = Duration::from_millis(100);

/// `Ok(0)` for the errors that mean "nothing arrived in time".
fn timed_out(r: io::Result<usize>) -> io::Result<usize> {
    match r {
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock
            ) =>
        {
            Ok(0)
        }
        Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(0),
        // A closed stream is an error here: `Ok(0)` would read as a
        // timeout and the caller would wait on a dead link forever.
        Ok(0) => Err(io::Error::new(
            io::ErrorKind::UnexpectedEof,
            "the far end closed the link",
        )),
        r => r,
    }
}

/// A TCP connection with Nagle's algorithm off (`TCP_NODELAY`): without it
/// a 40-byte frame waits for the peer's delayed ACK and a round trip takes
/// tens of milliseconds. Sends time out after [`WRITE_TIMEOUT`].
#[derive(Debug)]
pub struct TcpTransport {
    stream: TcpStream,
}

impl TcpTransport {
    /// Wraps a connected stream and sets `TCP_NODELAY` and the write
    /// timeout [`WRITE_TIMEOUT`] on it.
    pub fn new(stream: TcpStream) -> io::Result<Self> {
        stream.set_nodelay(true)?;
        stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
        Ok(Self { stream })
    }

    /// Sets how long a send may block (`None`: forever).
    pub fn set_write_timeout(&mut self, timeout: Option<Duration>) -> io::Result<()> {
        self.stream.set_write_timeout(timeout)
    }

    /// Connects to `addr` (a device server, or an emulator whose UART
    /// listens there).
    pub fn connect(addr: impl ToSocketAddrs) -> io::Result<Self> {
        Self::new(TcpStream::connect(addr)?)
    }

    /// The stream.
    pub fn stream(&self) -> &TcpStream {
        &self.stream
    }
}

impl Transport for TcpTransport {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.stream.write_all(bytes)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.stream
            .set_read_timeout(Some(timeout.max(MIN_TIMEOUT)))?;
        timed_out(self.stream.read(buf))
    }
}

/// A serial port (or one end of a pseudo-terminal pair), 8N1, raw. Sends
/// time out after [`WRITE_TIMEOUT`] (the port's timeout is set to it for
/// each send, to the receive timeout for each receive).
pub struct SerialTransport {
    port: Box<dyn SerialPort>,
    write_timeout: Duration,
}

impl std::fmt::Debug for SerialTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialTransport")
            .field("name", &self.port.name())
            .field("baud", &self.port.baud_rate().ok())
            .finish()
    }
}

impl SerialTransport {
    /// Opens `path` (`/dev/ttyUSB0`, say) at `baud`, 8 data bits, no
    /// parity, one stop bit, no flow control.
    pub fn open(path: &str, baud: u32) -> io::Result<Self> {
        let port = serialport::new(path, baud)
            .data_bits(serialport::DataBits::Eight)
            .parity(serialport::Parity::None)
            .stop_bits(serialport::StopBits::One)
            .flow_control(serialport::FlowControl::None)
            .open()?;
        Ok(Self::from_port(port))
    }

    /// Wraps an open port.
    pub fn from_port(port: Box<dyn SerialPort>) -> Self {
        Self {
            port,
            write_timeout: WRITE_TIMEOUT,
        }
    }

    /// Sets how long a send may block.
    pub fn set_write_timeout(&mut self, timeout: Duration) {
        self.write_timeout = timeout.max(MIN_TIMEOUT);
    }

    /// A pseudo-terminal pair, both ends raw: the first for the host, the
    /// second for a device (a [`DeviceServer`](super::DeviceServer) thread,
    /// or a program given [`SerialTransport::name`] of it).
    pub fn pty_pair() -> io::Result<(SerialTransport, SerialTransport)> {
        let (host, device) = TTYPort::pair()?;
        Ok((
            Self::from_port(Box::new(host)),
            Self::from_port(Box::new(device)),
        ))
    }

    /// The port's device path, when it has one.
    pub fn name(&self) -> Option<String> {
        self.port.name()
    }
}

impl Transport for SerialTransport {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.port.set_timeout(self.write_timeout)?;
        self.port.write_all(bytes)?;
        self.port.flush()
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.port.set_timeout(timeout.max(MIN_TIMEOUT))?;
        timed_out(self.port.read(buf))
    }
}
