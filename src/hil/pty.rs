//! Pseudo-terminal pairs standing in for the USB serial ports of thesis §10.1: the emulator
//! keeps the master, `aerovdc fly` opens the slave path like any `/dev/ttyACM*`.
//!
//! The pair is created raw (`cfmakeraw`: no echo, no line discipline), and the master is
//! non-blocking. The emulator also keeps the slave open, so the master never reports a hang-up
//! while `fly` is absent; closing the master hangs up `fly`'s side (the "cable pulled").

use std::fs::File;
use std::io;
use std::os::fd::{FromRawFd, OwnedFd};

/// One pty pair.
pub struct Pty {
    pub master: File,
    /// Held open (see the module doc).
    pub slave: OwnedFd,
    pub slave_path: String,
}

/// Opens a raw pty pair with a non-blocking master.
pub fn open_pty() -> io::Result<Pty> {
    let mut master: libc::c_int = -1;
    let mut slave: libc::c_int = -1;
    let mut name = [0 as libc::c_char; 128];
    // SAFETY: a zeroed termios is valid input to cfmakeraw; openpty writes the two fds and a
    // NUL-terminated name of at most 128 bytes into the buffers given.
    unsafe {
        let mut tio: libc::termios = std::mem::zeroed();
        libc::cfmakeraw(&mut tio);
        libc::cfsetispeed(&mut tio, libc::B115200);
        libc::cfsetospeed(&mut tio, libc::B115200);
        if libc::openpty(
            &mut master,
            &mut slave,
            name.as_mut_ptr(),
            &tio,
            std::ptr::null(),
        ) != 0
        {
            return Err(io::Error::last_os_error());
        }
        let flags = libc::fcntl(master, libc::F_GETFL);
        if flags < 0 || libc::fcntl(master, libc::F_SETFL, flags | libc::O_NONBLOCK) < 0 {
            let e = io::Error::last_os_error();
            libc::close(master);
            libc::close(slave);
            return Err(e);
        }
    }
    // SAFETY: openpty succeeded, so both fds are open and owned by nobody else.
    let (master, slave) = unsafe { (File::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    let bytes: Vec<u8> = name
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    Ok(Pty {
        master,
        slave,
        slave_path: String::from_utf8_lossy(&bytes).into_owned(),
    })
}
