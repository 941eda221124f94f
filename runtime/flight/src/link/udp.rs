//! UDP socket options the standard library lacks, for NatNet's multicast: `SO_REUSEADDR`
//! before `bind` (several clients on one host share the data port, as Motive's own clients
//! do) and `IP_MULTICAST_IF` (the interface a sender's multicast leaves by: `127.0.0.1` makes a
//! stream to 239.255.42.99 stay on loopback, for the emulator and the tests).

use std::io;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::os::fd::{AsRawFd, FromRawFd};

fn check(rc: libc::c_int) -> io::Result<()> {
    if rc < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(())
    }
}

fn in_addr(ip: Ipv4Addr) -> libc::in_addr {
    libc::in_addr {
        s_addr: u32::from_ne_bytes(ip.octets()),
    }
}

/// A UDP socket bound to `addr` (IPv4) with `SO_REUSEADDR` set before the bind.
pub fn bind_reuse(addr: SocketAddrV4) -> io::Result<UdpSocket> {
    // SAFETY: socket(2) with constant arguments; the descriptor is owned by the UdpSocket
    // built from it below (closed on every error path by its drop).
    let fd = unsafe { libc::socket(libc::AF_INET, libc::SOCK_DGRAM | libc::SOCK_CLOEXEC, 0) };
    check(fd)?;
    // SAFETY: `fd` is a fresh, valid descriptor that nothing else owns.
    let socket = unsafe { UdpSocket::from_raw_fd(fd) };
    let one: libc::c_int = 1;
    // SAFETY: setsockopt(2) on a valid descriptor with a pointer to a live c_int and its size.
    check(unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_REUSEADDR,
            (&one as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    })?;
    let sa = libc::sockaddr_in {
        sin_family: libc::AF_INET as libc::sa_family_t,
        sin_port: addr.port().to_be(),
        sin_addr: in_addr(*addr.ip()),
        sin_zero: [0; 8],
    };
    // SAFETY: bind(2) with a pointer to a live sockaddr_in and its size.
    check(unsafe {
        libc::bind(
            socket.as_raw_fd(),
            (&sa as *const libc::sockaddr_in).cast(),
            std::mem::size_of::<libc::sockaddr_in>() as libc::socklen_t,
        )
    })?;
    Ok(socket)
}

/// Sets the interface multicast datagrams leave `socket` by (`IP_MULTICAST_IF`).
pub fn set_multicast_if(socket: &UdpSocket, interface: Ipv4Addr) -> io::Result<()> {
    let addr = in_addr(interface);
    // SAFETY: setsockopt(2) on a valid descriptor with a pointer to a live in_addr and its size.
    check(unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::IPPROTO_IP,
            libc::IP_MULTICAST_IF,
            (&addr as *const libc::in_addr).cast(),
            std::mem::size_of::<libc::in_addr>() as libc::socklen_t,
        )
    })
}

/// A sender socket bound to `from` (port 0: any); when `to` is a multicast group, its
/// datagrams leave by `from`'s address (or the kernel's choice for 0.0.0.0), with loop-back on
/// so receivers on this host get them too.
pub fn sender(from: SocketAddr, to: SocketAddr) -> io::Result<UdpSocket> {
    let socket = UdpSocket::bind(from)?;
    if let (SocketAddr::V4(from), SocketAddr::V4(to)) = (from, to) {
        if to.ip().is_multicast() {
            if !from.ip().is_unspecified() {
                set_multicast_if(&socket, *from.ip())?;
            }
            socket.set_multicast_loop_v4(true)?;
            socket.set_multicast_ttl_v4(1)?;
        }
    }
    Ok(socket)
}
