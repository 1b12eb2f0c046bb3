//! The live source: frames as UDP datagrams ([`super::datagram`]).

use super::{encode_datagram, parse_datagram, MocapError, MocapFrame, MocapSource};
use std::io::ErrorKind;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

/// Counters of a [`UdpMocap`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UdpStats {
    /// Frames returned.
    pub received: u64,
    /// Frames dropped because their number was not above the newest seen
    /// (reordered or duplicated datagrams).
    pub stale: u64,
    /// Frame numbers skipped between two returned frames (lost datagrams,
    /// or frames the sender did not send).
    pub skipped: u64,
    /// Datagrams that did not parse (each also returned as an error).
    pub malformed: u64,
}

/// A UDP socket receiving frame datagrams from the mocap bridge.
///
/// Frames whose number is not above the newest returned are dropped and
/// counted ([`UdpStats::stale`]); a malformed datagram is returned as
/// [`MocapError::Datagram`] and counted, and the source stays usable.
#[derive(Debug)]
pub struct UdpMocap {
    socket: UdpSocket,
    newest: Option<u64>,
    stats: UdpStats,
    buf: Box<[u8; 2048]>,
}

impl UdpMocap {
    /// Bind to a local address, e.g. `"0.0.0.0:51001"` or `"127.0.0.1:0"`
    /// (any free port, see [`local_addr`](Self::local_addr)).
    pub fn bind(addr: impl ToSocketAddrs) -> Result<Self, MocapError> {
        let socket = UdpSocket::bind(addr)?;
        Ok(UdpMocap {
            socket,
            newest: None,
            stats: UdpStats::default(),
            buf: Box::new([0; 2048]),
        })
    }

    /// The bound address (with the port chosen for port 0).
    pub fn local_addr(&self) -> Result<SocketAddr, MocapError> {
        Ok(self.socket.local_addr()?)
    }

    /// The counters so far.
    pub fn stats(&self) -> UdpStats {
        self.stats
    }

    /// Number of the newest frame returned.
    pub fn newest_frame(&self) -> Option<u64> {
        self.newest
    }

    /// Forget the newest frame number (accept any number next, e.g. after
    /// the mocap software restarted its count).
    pub fn reset_sequence(&mut self) {
        self.newest = None;
    }

    /// One `recv` waiting at most `wait` (zero = don't wait); `None` on timeout.
    fn recv(&mut self, wait: Duration) -> Result<Option<usize>, MocapError> {
        if wait.is_zero() {
            self.socket.set_nonblocking(true)?;
        } else {
            self.socket.set_nonblocking(false)?;
            self.socket.set_read_timeout(Some(wait))?;
        }
        match self.socket.recv(&mut self.buf[..]) {
            Ok(n) => Ok(Some(n)),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(None),
            // A previous send to a closed port reported back (ICMP); not ours.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Ok(None),
            Err(e) => Err(e.into()),
        }
    }
}

impl MocapSource for UdpMocap {
    fn next_frame(&mut self, timeout: Duration) -> Result<Option<MocapFrame>, MocapError> {
        let deadline = Instant::now() + timeout;
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            let Some(n) = self.recv(wait)? else {
                return Ok(None);
            };
            let frame = match parse_datagram(&self.buf[..n]) {
                Ok(f) => f,
                Err(e) => {
                    self.stats.malformed += 1;
                    return Err(e.into());
                }
            };
            match self.newest {
                Some(newest) if frame.frame <= newest => {
                    self.stats.stale += 1;
                    if wait.is_zero() {
                        // Non-blocking: keep draining what is queued.
                        continue;
                    }
                    if Instant::now() >= deadline {
                        return Ok(None);
                    }
                }
                _ => {
                    if let Some(newest) = self.newest {
                        self.stats.skipped += frame.frame - newest - 1;
                    }
                    self.newest = Some(frame.frame);
                    self.stats.received += 1;
                    return Ok(Some(frame));
                }
            }
        }
    }
}

/// Sends frames as datagrams to a [`UdpMocap`]: for tests, the virtual rig
/// and bridges from the mocap vendor's SDK.
#[derive(Debug)]
pub struct UdpMocapSender {
    socket: UdpSocket,
}

impl UdpMocapSender {
    /// A sender to `target`, from an ephemeral port of the same address family.
    pub fn new(target: impl ToSocketAddrs) -> Result<Self, MocapError> {
        let target = target
            .to_socket_addrs()?
            .next()
            .ok_or_else(|| std::io::Error::new(ErrorKind::InvalidInput, "no address to send to"))?;
        let local: SocketAddr = if target.is_ipv4() {
            "0.0.0.0:0".parse().expect("literal address")
        } else {
            "[::]:0".parse().expect("literal address")
        };
        let socket = UdpSocket::bind(local)?;
        socket.connect(target)?;
        Ok(UdpMocapSender { socket })
    }

    /// Send one frame.
    pub fn send(&self, frame: &MocapFrame) -> Result<(), MocapError> {
        self.send_raw(&encode_datagram(frame))
    }

    /// Send raw bytes (to test a receiver with malformed datagrams).
    pub fn send_raw(&self, bytes: &[u8]) -> Result<(), MocapError> {
        self.socket.send(bytes)?;
        Ok(())
    }
}
