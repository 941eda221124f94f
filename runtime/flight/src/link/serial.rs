//! Serial ports and the [`Link`] that moves frames over them: the USB serial connections of
//! thesis §10.1 (the wireless links "failed to achieve the required performance"), one to the
//! flight controller (MSP, 340 Hz, §10.3.3) and one to the arm MCU (200 Hz, §10.3.2).
//!
//! [`open_serial`] opens a port (a `/dev/ttyUSB*`, `/dev/ttyACM*`, or a pty of the emulator) 8N1
//! without flow control, exclusively, with a short read timeout. On Linux and the BSDs the
//! `serialport` crate puts the tty in raw mode (`cfmakeraw`: no echo, no line editing, no
//! CR/LF translation, no XON/XOFF), which binary protocols need.
//!
//! Latency knobs that stay the user's (they need root or udev rules, not this code):
//! - FTDI adapters buffer up to 16 ms by default:
//!   `echo 1 > /sys/bus/usb-serial/devices/ttyUSB0/latency_timer`.
//! - The kernel's `ASYNC_LOW_LATENCY` flag: `setserial /dev/ttyUSB0 low_latency`.
//! - CDC-ACM devices (the STM32 flight controller's USB, `/dev/ttyACM*`) have neither and
//!   deliver within the 1 ms USB frame.

use std::io::{self, Read, Write};
use std::time::{Duration, Instant};

use super::stream::{Framing, StreamParser, StreamStats};

/// Read timeout of [`open_serial`]'s ports unless told otherwise: short enough to poll inside
/// a 340 Hz cycle (2.9 ms).
pub const DEFAULT_READ_TIMEOUT: Duration = Duration::from_millis(1);

/// Bytes read per [`Link::poll`].
const READ_CHUNK: usize = 4096;

/// Errors of the serial links.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("cannot open serial port {path} at {baud} baud: {source}")]
    Open {
        path: String,
        baud: u32,
        source: serialport::Error,
    },
    #[error("serial link I/O: {0}")]
    Io(#[from] io::Error),
    #[error("cannot encode frame: {0}")]
    Encode(String),
}

/// Opens `path` at `baud`, 8N1, no flow control, exclusive access, raw mode, with `timeout` on
/// reads and writes.
pub fn open_serial(path: &str, baud: u32, timeout: Duration) -> Result<Port, LinkError> {
    serialport::new(path, baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(timeout)
        .open_native()
        .map(|tty| Port {
            timeout_ms: timeout.as_millis().min(i32::MAX as u128) as i32,
            tty,
        })
        .map_err(|source| LinkError::Open {
            path: path.to_string(),
            baud,
            source,
        })
}

/// An open serial port whose reads and writes never allocate, so that the real-time threads
/// can poll it every cycle: `serialport`'s own `read` reports "nothing yet" as an
/// `io::Error::new(TimedOut, "Operation timed out")`, a heap allocation per empty read. Here
/// readiness is asked of `poll(2)` first (waiting at most the timeout), "nothing yet" is the
/// allocation-free `ErrorKind::WouldBlock`, and OS errors (a hang-up: `EIO`) are
/// `io::Error::last_os_error()`.
pub struct Port {
    tty: serialport::TTYPort,
    timeout_ms: i32,
}

impl Port {
    /// A second, independent handle of the same port (a `dup` of its descriptor): the motor
    /// guard's.
    pub fn try_clone(&self) -> Result<Port, LinkError> {
        let tty = self
            .tty
            .try_clone_native()
            .map_err(|e| LinkError::Io(io::Error::other(e)))?;
        Ok(Port {
            tty,
            timeout_ms: self.timeout_ms,
        })
    }

    /// The same port waiting at most `timeout` per read or write.
    pub fn with_timeout(mut self, timeout: Duration) -> Self {
        self.timeout_ms = timeout.as_millis().min(i32::MAX as u128) as i32;
        self
    }

    /// Waits at most the timeout for `events`; true when ready (or hung up: the read or write
    /// then reports it).
    fn ready(&self, events: libc::c_short) -> io::Result<bool> {
        use std::os::fd::AsRawFd;
        let mut fd = libc::pollfd {
            fd: self.tty.as_raw_fd(),
            events,
            revents: 0,
        };
        // SAFETY: one valid pollfd, for a descriptor this port owns.
        match unsafe { libc::poll(&mut fd, 1, self.timeout_ms) } {
            r if r < 0 => {
                let e = io::Error::last_os_error();
                if e.kind() == io::ErrorKind::Interrupted {
                    Ok(false)
                } else {
                    Err(e)
                }
            }
            0 => Ok(false),
            _ => Ok(true),
        }
    }
}

impl Read for Port {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        use std::os::fd::AsRawFd;
        if !self.ready(libc::POLLIN)? {
            return Err(io::ErrorKind::WouldBlock.into());
        }
        // SAFETY: `buf` is valid for `buf.len()` bytes; the descriptor is this port's.
        let n = unsafe { libc::read(self.tty.as_raw_fd(), buf.as_mut_ptr().cast(), buf.len()) };
        if n < 0 {
            Err(io::Error::last_os_error())
        } else if n == 0 && !buf.is_empty() {
            // Readable with no bytes: the other end is gone.
            Err(io::ErrorKind::BrokenPipe.into())
        } else {
            Ok(n as usize)
        }
    }
}

impl Write for Port {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        use std::os::fd::AsRawFd;
        if !self.ready(libc::POLLOUT)? {
            return Err(io::ErrorKind::WouldBlock.into());
        }
        // SAFETY: `buf` is valid for `buf.len()` bytes; the descriptor is this port's.
        let n = unsafe { libc::write(self.tty.as_raw_fd(), buf.as_ptr().cast(), buf.len()) };
        if n < 0 {
            Err(io::Error::last_os_error())
        } else {
            Ok(n as usize)
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// A byte stream (a serial port, or anything `Read + Write`) with a protocol's parser on it.
pub struct Link<T, P: Framing> {
    io: T,
    parser: StreamParser<P>,
    read_buf: Vec<u8>,
    write_buf: Vec<u8>,
    last_frame: Option<Instant>,
    last_reject: Option<P::Error>,
}

impl<T: Read + Write, P: Framing> Link<T, P>
where
    P::Error: std::fmt::Display,
{
    pub fn new(io: T, framing: P) -> Self {
        Link {
            io,
            parser: StreamParser::new(framing),
            read_buf: vec![0; READ_CHUNK],
            write_buf: Vec::new(),
            last_frame: None,
            last_reject: None,
        }
    }

    /// Reads what has arrived (waiting at most the port's timeout when nothing has), appends the
    /// frames it completes to `frames` and returns how many. Rejected candidates are counted in
    /// [`Link::stats`] and the latest is kept in [`Link::last_reject`]; a timeout is not an error.
    pub fn poll(&mut self, frames: &mut Vec<P::Frame>) -> Result<usize, LinkError> {
        let n = match self.io.read(&mut self.read_buf) {
            Ok(n) => n,
            Err(e) if is_quiet(&e) => 0,
            Err(e) => return Err(e.into()),
        };
        let before = frames.len();
        for event in self.parser.feed(&self.read_buf[..n]) {
            match event {
                Ok(frame) => frames.push(frame),
                Err(e) => self.last_reject = Some(e),
            }
        }
        if frames.len() > before {
            self.last_frame = Some(Instant::now());
        }
        Ok(frames.len() - before)
    }

    /// Encodes and writes one frame. No flush: a tty write goes straight to the driver, and
    /// `tcdrain` would block until the bytes are on the wire.
    pub fn send(&mut self, frame: &P::Frame) -> Result<(), LinkError> {
        self.write_buf.clear();
        self.parser
            .framing()
            .encode(frame, &mut self.write_buf)
            .map_err(|e| LinkError::Encode(e.to_string()))?;
        self.io.write_all(&self.write_buf)?;
        Ok(())
    }

    /// The parser's counters.
    pub fn stats(&self) -> StreamStats {
        self.parser.stats()
    }

    /// The latest rejected candidate, if any.
    pub fn last_reject(&self) -> Option<&P::Error> {
        self.last_reject.as_ref()
    }

    /// Time since the last valid frame (`None` before the first): the host-side view of the
    /// link timeout (§10.4).
    pub fn since_last_frame(&self) -> Option<Duration> {
        self.last_frame.map(|t| t.elapsed())
    }

    /// Drops a held partial frame, e.g. after a timeout (counted as discarded).
    pub fn reset_parser(&mut self) {
        self.parser.reset();
    }

    pub fn get_ref(&self) -> &T {
        &self.io
    }

    pub fn get_mut(&mut self) -> &mut T {
        &mut self.io
    }
}

fn is_quiet(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}
