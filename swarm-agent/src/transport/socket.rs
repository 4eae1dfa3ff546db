//! Unix datagram socket helpers both ends of the socket transport use.

/// Whether a receive error only means "nothing yet" (no data, a timeout, or a signal).
pub fn is_idle(err: &std::io::Error) -> bool {
    matches!(
        err.kind(),
        std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::Interrupted
    )
}

/// Receives one datagram without blocking (MSG_DONTWAIT), whatever the socket's mode.
pub fn try_recv(
    socket: &std::os::unix::net::UnixDatagram,
    buf: &mut [u8],
) -> std::io::Result<Option<usize>> {
    use std::os::fd::AsRawFd;
    // SAFETY: recv writes at most buf.len() bytes into buf, which we own.
    let n = unsafe {
        libc::recv(
            socket.as_raw_fd(),
            buf.as_mut_ptr().cast(),
            buf.len(),
            libc::MSG_DONTWAIT,
        )
    };
    if n >= 0 {
        return Ok(Some(n as usize));
    }
    let err = std::io::Error::last_os_error();
    if matches!(
        err.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
    ) {
        Ok(None)
    } else {
        Err(err)
    }
}

/// Waits until `socket` has a datagram to read or `timeout` passes (`ppoll`, whose timeout
/// is a high-resolution timer: a socket's own receive timeout counts in jiffies, 4 ms here).
/// True if there is something to read; false on timeout or a signal.
pub fn wait_readable(
    socket: &std::os::unix::net::UnixDatagram,
    timeout: std::time::Duration,
) -> std::io::Result<bool> {
    use std::os::fd::AsRawFd;
    let mut fd = libc::pollfd {
        fd: socket.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: timeout.as_secs() as libc::time_t,
        tv_nsec: timeout.subsec_nanos() as libc::c_long,
    };
    // SAFETY: one pollfd and one timespec we own; no signal mask is passed.
    let r = unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
    if r >= 0 {
        return Ok(r > 0);
    }
    let err = std::io::Error::last_os_error();
    if err.kind() == std::io::ErrorKind::Interrupted {
        Ok(false)
    } else {
        Err(err)
    }
}

/// The address a datagram came from ([`recv_from`]): the sender's bound path, or nothing for
/// a sender that never bound one (or bound an abstract name).
pub struct Sender {
    addr: libc::sockaddr_un,
    len: libc::socklen_t,
}

impl Sender {
    /// The sender's socket path as bytes; empty for an unbound (or abstract) sender.
    pub fn path(&self) -> &[u8] {
        let start = std::mem::offset_of!(libc::sockaddr_un, sun_path);
        let n = (self.len as usize)
            .saturating_sub(start)
            .min(self.addr.sun_path.len());
        // SAFETY: sun_path is n ≤ its length c_chars, read as the bytes they are.
        let bytes: &[u8] =
            unsafe { std::slice::from_raw_parts(self.addr.sun_path.as_ptr().cast(), n) };
        match bytes.iter().position(|&b| b == 0) {
            Some(end) => &bytes[..end],
            None => bytes,
        }
    }
}

/// Receives one datagram and the address it came from (`recvfrom` with `flags`: 0 blocks
/// as the socket is set up, `MSG_DONTWAIT` never blocks). Errors as `recv`'s: a timeout or
/// an empty non-blocking socket is an error [`is_idle`] accepts.
pub fn recv_from(
    socket: &std::os::unix::net::UnixDatagram,
    buf: &mut [u8],
    flags: libc::c_int,
) -> std::io::Result<(usize, Sender)> {
    use std::os::fd::AsRawFd;
    // SAFETY: an all-zero sockaddr_un is a valid (empty) address.
    let mut addr: libc::sockaddr_un = unsafe { std::mem::zeroed() };
    let mut len = std::mem::size_of::<libc::sockaddr_un>() as libc::socklen_t;
    // SAFETY: recvfrom writes at most buf.len() bytes into buf and at most len bytes into
    // addr, both ours, and stores the address's length in len.
    let n = unsafe {
        libc::recvfrom(
            socket.as_raw_fd(),
            buf.as_mut_ptr().cast(),
            buf.len(),
            flags,
            (&mut addr as *mut libc::sockaddr_un).cast(),
            &mut len,
        )
    };
    if n < 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok((n as usize, Sender { addr, len }))
}

/// [`recv_from`] without blocking: `None` when nothing is waiting.
pub fn try_recv_from(
    socket: &std::os::unix::net::UnixDatagram,
    buf: &mut [u8],
) -> std::io::Result<Option<(usize, Sender)>> {
    match recv_from(socket, buf, libc::MSG_DONTWAIT) {
        Ok(got) => Ok(Some(got)),
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
            ) =>
        {
            Ok(None)
        }
        Err(e) => Err(e),
    }
}
