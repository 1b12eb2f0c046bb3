//! The live source: frames as UDP datagrams ([`super::datagram`]), locked to
//! one sender.

use super::{
    encode_datagram, parse_datagram, ForeignDatagrams, MocapError, MocapFrame, MocapSender,
    MocapSource,
};
use std::io::ErrorKind;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime};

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
    /// Datagrams from another sender than the one the source is locked to
    /// (another address, or another stream id from the same address):
    /// dropped, see [`UdpMocap::foreign`].
    pub foreign: u64,
}

/// A UDP socket receiving frame datagrams from the mocap bridge.
///
/// **One sender per source.** The source locks to the first sender it hears
/// (its address and the datagrams' stream id), or to the address given to
/// [`Self::lock_to`]; a datagram from anyone else is dropped and counted
/// ([`UdpStats::foreign`], [`Self::foreign`]): the loop that reads the source
/// decides when that is a fault. Frames of the locked stream whose number is
/// not above the newest returned are dropped and counted
/// ([`UdpStats::stale`]); a malformed datagram of the locked sender is
/// returned as [`MocapError::Datagram`] and counted, and the source stays
/// usable.
#[derive(Debug)]
pub struct UdpMocap {
    socket: UdpSocket,
    newest: Option<u64>,
    stats: UdpStats,
    /// The pinned address (before any datagram) or the locked sender.
    lock: Option<MocapSender>,
    first_foreign: Option<MocapSender>,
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
            lock: None,
            first_foreign: None,
            buf: Box::new([0; 2048]),
        })
    }

    /// Take datagrams only from `sender` (the bridge's address and port);
    /// the first valid one fixes the stream id.
    pub fn lock_to(mut self, sender: SocketAddr) -> Self {
        self.lock = Some(MocapSender {
            addr: sender,
            stream: None,
        });
        self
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
    /// the mocap software restarted its count). The sender lock stays.
    pub fn reset_sequence(&mut self) {
        self.newest = None;
    }

    /// One `recv_from` waiting at most `wait` (zero = don't wait); `None` on timeout.
    fn recv(&mut self, wait: Duration) -> Result<Option<(usize, SocketAddr)>, MocapError> {
        if wait.is_zero() {
            self.socket.set_nonblocking(true)?;
        } else {
            self.socket.set_nonblocking(false)?;
            self.socket.set_read_timeout(Some(wait))?;
        }
        match self.socket.recv_from(&mut self.buf[..]) {
            Ok(got) => Ok(Some(got)),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(None),
            // A previous send to a closed port reported back (ICMP); not ours.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// Counts a datagram of another sender (its stream id if it has one).
    fn refuse(&mut self, addr: SocketAddr, stream: Option<u64>) {
        self.stats.foreign += 1;
        self.first_foreign
            .get_or_insert(MocapSender { addr, stream });
    }
}

impl MocapSource for UdpMocap {
    fn next_frame(&mut self, timeout: Duration) -> Result<Option<MocapFrame>, MocapError> {
        let deadline = Instant::now() + timeout;
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            let Some((n, from)) = self.recv(wait)? else {
                return Ok(None);
            };
            let frame = match (self.lock, parse_datagram(&self.buf[..n])) {
                (Some(lock), parsed) if lock.addr != from => {
                    self.refuse(from, parsed.ok().map(|d| d.stream));
                    None
                }
                (_, Err(e)) => {
                    self.stats.malformed += 1;
                    return Err(e.into());
                }
                (
                    Some(MocapSender {
                        stream: Some(s), ..
                    }),
                    Ok(d),
                ) if d.stream != s => {
                    self.refuse(from, Some(d.stream));
                    None
                }
                (_, Ok(d)) => {
                    // The first valid datagram locks the sender.
                    self.lock = Some(MocapSender {
                        addr: from,
                        stream: Some(d.stream),
                    });
                    Some(d.frame)
                }
            };
            if let Some(f) = frame {
                match self.newest {
                    Some(newest) if f.frame <= newest => self.stats.stale += 1,
                    newest => {
                        if let Some(newest) = newest {
                            self.stats.skipped += f.frame - newest - 1;
                        }
                        self.newest = Some(f.frame);
                        self.stats.received += 1;
                        return Ok(Some(f));
                    }
                }
            }
            // Dropped: keep draining what is queued (non-blocking), or wait
            // out the rest of the timeout.
            if !wait.is_zero() && Instant::now() >= deadline {
                return Ok(None);
            }
        }
    }

    /// The sender the source is locked to (`stream` still `None` while a
    /// pinned address has sent nothing valid).
    fn sender(&self) -> Option<MocapSender> {
        self.lock
    }

    fn foreign(&self) -> Option<ForeignDatagrams> {
        Some(ForeignDatagrams {
            count: self.stats.foreign,
            locked: self.lock?,
            first: self.first_foreign?,
        })
    }
}

/// A stream id no other sender is likely to have: the process, the clock
/// and a per-process counter through SplitMix64 (never 0).
fn new_stream_id() -> u64 {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let mut z = nanos
        ^ (u64::from(std::process::id()) << 32)
        ^ COUNT
            .fetch_add(1, Ordering::Relaxed)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)).max(1)
}

/// Sends frames as datagrams to a [`UdpMocap`]: for tests, the virtual rig
/// and bridges from the mocap vendor's SDK. Each sender has its own stream id.
#[derive(Debug)]
pub struct UdpMocapSender {
    socket: UdpSocket,
    stream: u64,
}

impl UdpMocapSender {
    /// A sender to `target`, from an ephemeral port of the same address
    /// family, with a new stream id.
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
        Ok(UdpMocapSender {
            socket,
            stream: new_stream_id(),
        })
    }

    /// The same sender with stream id `stream` (tests: a restarted bridge
    /// on the same port; 0 is sent as is and refused by receivers).
    pub fn with_stream(mut self, stream: u64) -> Self {
        self.stream = stream;
        self
    }

    /// This sender's stream id.
    pub fn stream(&self) -> u64 {
        self.stream
    }

    /// The local address datagrams leave from.
    pub fn local_addr(&self) -> Result<SocketAddr, MocapError> {
        Ok(self.socket.local_addr()?)
    }

    /// Send one frame.
    pub fn send(&self, frame: &MocapFrame) -> Result<(), MocapError> {
        self.send_raw(&encode_datagram(self.stream, frame))
    }

    /// Send raw bytes (to test a receiver with malformed datagrams).
    pub fn send_raw(&self, bytes: &[u8]) -> Result<(), MocapError> {
        self.socket.send(bytes)?;
        Ok(())
    }
}
