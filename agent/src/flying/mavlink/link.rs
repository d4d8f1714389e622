//! The byte pipe to the autopilot, in the `mavlink` crate's address syntax. UDP (what a
//! companion computer, SITL and Wi-Fi links use) is read here datagram by datagram, so every
//! byte that is not part of a valid frame is counted; TCP and serial go through the crate's own
//! connections, which skip bad bytes without telling (their garbage is not counted).

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MavConnection, MavHeader, MavlinkVersion, Message};
use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// A connection string, checked: `udpin:HOST:PORT` (listen; reply to the autopilot once it
/// has spoken), `udpout:HOST:PORT` (send first), `tcpout:HOST:PORT`, `tcpin:HOST:PORT`,
/// `serial:PORT:BAUD`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkAddress {
    UdpIn(SocketAddr),
    UdpOut(SocketAddr),
    /// Handed to the crate as written (it resolves and connects).
    Stream(String),
}

#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("bad MAVLink address {address:?}: {why} (expected udpin:HOST:PORT, udpout:HOST:PORT, tcpout:HOST:PORT, tcpin:HOST:PORT or serial:PORT:BAUD)")]
    BadAddress { address: String, why: String },
    #[error("port in use: {address} (is another ground station or aerie listening?)")]
    PortInUse { address: String },
    #[error("cannot open {address}: {source}")]
    Open { address: String, source: io::Error },
    #[error("sending on {address} failed: {source}")]
    Send { address: String, source: io::Error },
}

impl LinkAddress {
    pub fn parse(address: &str) -> Result<Self, LinkError> {
        let bad = |why: &str| LinkError::BadAddress {
            address: address.to_string(),
            why: why.to_string(),
        };
        let (scheme, rest) = address
            .split_once(':')
            .ok_or_else(|| bad("no scheme before ':'"))?;
        let socket = |rest: &str| -> Result<SocketAddr, LinkError> {
            let (host, port) = rest
                .rsplit_once(':')
                .ok_or_else(|| bad("no :PORT after the host"))?;
            port.parse::<u16>()
                .map_err(|_| bad(&format!("port {port:?} is not a number from 0 to 65535")))?;
            rest.to_socket_addrs()
                .ok()
                .and_then(|mut a| a.next())
                .ok_or_else(|| bad(&format!("host {host:?} does not resolve")))
        };
        match scheme {
            "udpin" => Ok(Self::UdpIn(socket(rest)?)),
            "udpout" => Ok(Self::UdpOut(socket(rest)?)),
            "tcpin" | "tcpout" => {
                socket(rest)?;
                Ok(Self::Stream(address.to_string()))
            }
            "serial" => {
                let (port, baud) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| bad("serial needs PORT:BAUD"))?;
                if port.is_empty() {
                    return Err(bad("no serial port named"));
                }
                baud.parse::<u32>()
                    .ok()
                    .filter(|b| *b > 0)
                    .ok_or_else(|| bad(&format!("baud rate {baud:?} is not a positive number")))?;
                Ok(Self::Stream(address.to_string()))
            }
            other => Err(bad(&format!("unknown scheme {other:?}"))),
        }
    }
}

/// Counters the link keeps as it reads; read at any time from any thread.
#[derive(Debug, Default)]
pub struct LinkCounters {
    pub frames: AtomicU64,
    /// Bytes outside any CRC-valid frame (noise, truncated or corrupted frames).
    pub garbage_bytes: AtomicU64,
    /// CRC-valid frames whose message this dialect does not know or cannot decode.
    pub undecodable_frames: AtomicU64,
}

enum Transport {
    Udp {
        socket: UdpSocket,
        /// Where replies go: fixed for udpout, learned (and then pinned) for udpin.
        peer: Mutex<Option<SocketAddr>>,
    },
    Stream(Box<dyn MavConnection<MavMessage> + Send + Sync>),
}

/// One frame as received: who sent it, from where (UDP only), and what.
#[derive(Debug, Clone)]
pub struct Received {
    pub header: MavHeader,
    pub from: Option<SocketAddr>,
    pub message: MavMessage,
}

pub struct Link {
    address: String,
    transport: Transport,
    pub counters: LinkCounters,
}

impl Link {
    /// Opens the link; `poll` bounds how long one `recv` blocks, so the reading thread can
    /// notice that it should stop. A zero `poll` makes a UDP link's `recv` return at once (a
    /// loop with its own pace, like `aerie sitl`: the kernel rounds read timeouts up to its
    /// tick, several milliseconds).
    pub fn open(address: &str, poll: Duration) -> Result<Self, LinkError> {
        let parsed = LinkAddress::parse(address)?;
        let open_err = |source: io::Error| match source.kind() {
            io::ErrorKind::AddrInUse => LinkError::PortInUse {
                address: address.to_string(),
            },
            _ => LinkError::Open {
                address: address.to_string(),
                source,
            },
        };
        let transport = match parsed {
            LinkAddress::UdpIn(at) => {
                let socket = UdpSocket::bind(at).map_err(open_err)?;
                set_poll(&socket, poll).map_err(open_err)?;
                Transport::Udp {
                    socket,
                    peer: Mutex::new(None),
                }
            }
            LinkAddress::UdpOut(to) => {
                let local: SocketAddr = if to.is_ipv4() {
                    ([0, 0, 0, 0], 0).into()
                } else {
                    (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
                };
                let socket = UdpSocket::bind(local).map_err(open_err)?;
                set_poll(&socket, poll).map_err(open_err)?;
                Transport::Udp {
                    socket,
                    peer: Mutex::new(Some(to)),
                }
            }
            LinkAddress::Stream(s) => {
                let mut conn = mavlink::connect::<MavMessage>(&s).map_err(open_err)?;
                conn.set_protocol_version(MavlinkVersion::V2);
                conn.set_allow_recv_any_version(true);
                Transport::Stream(Box::new(conn))
            }
        };
        Ok(Self {
            address: address.to_string(),
            transport,
            counters: LinkCounters::default(),
        })
    }

    pub fn address(&self) -> &str {
        &self.address
    }

    /// The local address of a UDP link (tests and `aerie sitl` bind port 0).
    pub fn local_addr(&self) -> Option<SocketAddr> {
        match &self.transport {
            Transport::Udp { socket, .. } => socket.local_addr().ok(),
            Transport::Stream(_) => None,
        }
    }

    /// From now on replies go to `peer` only (udpin: the autopilot, once identified, so a
    /// second system on the port cannot steal the setpoints).
    pub fn pin_peer(&self, peer: SocketAddr) {
        if let Transport::Udp { peer: p, .. } = &self.transport {
            if let Ok(mut p) = p.lock() {
                *p = Some(peer);
            }
        }
    }

    pub fn peer(&self) -> Option<SocketAddr> {
        match &self.transport {
            Transport::Udp { peer, .. } => peer.lock().ok().and_then(|p| *p),
            Transport::Stream(_) => None,
        }
    }

    /// Sends one message as MAVLink 2. Without a peer yet (udpin before anyone spoke) it is
    /// dropped, as a radio with nobody listening would.
    pub fn send(&self, header: MavHeader, message: &MavMessage) -> Result<(), LinkError> {
        let send_err = |source: io::Error| LinkError::Send {
            address: self.address.clone(),
            source,
        };
        match &self.transport {
            Transport::Udp { socket, peer } => {
                let Some(to) = peer.lock().ok().and_then(|p| *p) else {
                    return Ok(());
                };
                let mut buf = Vec::with_capacity(280);
                mavlink::write_versioned_msg(&mut buf, MavlinkVersion::V2, header, message)
                    .map_err(|e| send_err(io::Error::other(e.to_string())))?;
                socket.send_to(&buf, to).map_err(send_err)?;
                Ok(())
            }
            Transport::Stream(conn) => conn
                .send(&header, message)
                .map(|_| ())
                .map_err(|e| send_err(io::Error::other(e.to_string()))),
        }
    }

    /// Whatever arrived within the poll time (possibly several frames from one datagram).
    pub fn recv(&self) -> Vec<Received> {
        match &self.transport {
            Transport::Udp { socket, .. } => {
                let mut buf = [0u8; 65_536];
                match socket.recv_from(&mut buf) {
                    Ok((n, from)) => decode_datagram(&buf[..n], Some(from), &self.counters),
                    Err(_) => Vec::new(),
                }
            }
            Transport::Stream(conn) => match conn.recv() {
                Ok((header, message)) => {
                    self.counters.frames.fetch_add(1, Ordering::Relaxed);
                    vec![Received {
                        header,
                        from: None,
                        message,
                    }]
                }
                Err(mavlink::error::MessageReadError::Parse(_)) => {
                    self.counters
                        .undecodable_frames
                        .fetch_add(1, Ordering::Relaxed);
                    Vec::new()
                }
                Err(_) => {
                    // A read timeout (TCP polls every 100 ms) or a closed port; the heartbeat
                    // watch reports a link that stays silent.
                    std::thread::sleep(Duration::from_millis(5));
                    Vec::new()
                }
            },
        }
    }
}

fn set_poll(socket: &UdpSocket, poll: Duration) -> io::Result<()> {
    if poll.is_zero() {
        socket.set_nonblocking(true)
    } else {
        socket.set_read_timeout(Some(poll))
    }
}

/// Every valid frame in one datagram; the rest of its bytes are counted as garbage.
///
/// The crate's reader is made for streams: noise that starts like a frame whose claimed
/// length runs past the end of the datagram makes it wait for bytes that never come, and a
/// real frame inside that span would be lost. So when a pass ends short, decoding starts again
/// one byte after that stuck candidate (only the last frame's length of a datagram can hold
/// one, so this stays linear).
pub fn decode_datagram(
    bytes: &[u8],
    from: Option<SocketAddr>,
    counters: &LinkCounters,
) -> Vec<Received> {
    let mut out = Vec::new();
    let mut framed = 0usize;
    let mut start = 0usize;
    while start < bytes.len() {
        let rest = &bytes[start..];
        let mut reader = mavlink::MavlinkReader::new(rest);
        // Where the frames found so far end, within `rest`.
        let mut accounted = 0usize;
        while let Ok(raw) = reader.read_any_raw_message::<MavMessage>() {
            let frame = match &raw {
                mavlink::MAVLinkMessageRaw::V1(m) => m.raw_bytes(),
                mavlink::MAVLinkMessageRaw::V2(m) => m.raw_bytes(),
            };
            if let Some(at) = find(&rest[accounted..], frame) {
                accounted += at + frame.len();
            }
            framed += frame.len();
            match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
                Ok(message) => {
                    counters.frames.fetch_add(1, Ordering::Relaxed);
                    out.push(Received {
                        header: MavHeader {
                            system_id: raw.system_id(),
                            component_id: raw.component_id(),
                            sequence: raw.sequence(),
                        },
                        from,
                        message,
                    });
                }
                Err(_) => {
                    counters.undecodable_frames.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
        match overrunning_candidate(rest, accounted) {
            Some(at) => start += at + 1,
            None => break,
        }
    }
    let garbage = bytes.len().saturating_sub(framed) as u64;
    counters.garbage_bytes.fetch_add(garbage, Ordering::Relaxed);
    out
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    if needle.is_empty() || needle.len() > haystack.len() {
        return None;
    }
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// The first magic byte at or after `from` whose frame, by the length its header claims,
/// would end past the datagram: where a stream reader stalls.
fn overrunning_candidate(bytes: &[u8], from: usize) -> Option<usize> {
    const MAGIC_V1: u8 = 0xFE;
    const MAGIC_V2: u8 = 0xFD;
    const SIGNED: u8 = 0x01;
    (from..bytes.len()).find(|&i| {
        let claimed = match bytes[i] {
            MAGIC_V1 => bytes.get(i + 1).map(|&n| 8 + n as usize),
            MAGIC_V2 => bytes.get(i + 1).map(|&n| {
                let signed = bytes.get(i + 2).is_some_and(|f| f & SIGNED != 0);
                12 + n as usize + if signed { 13 } else { 0 }
            }),
            _ => return false,
        };
        // A magic byte as the very last byte claims nothing yet: it overruns too.
        claimed.is_none_or(|len| i + len > bytes.len())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::ardupilotmega::HEARTBEAT_DATA;

    fn heartbeat_bytes() -> Vec<u8> {
        let mut buf = Vec::new();
        mavlink::write_versioned_msg(
            &mut buf,
            MavlinkVersion::V2,
            MavHeader {
                system_id: 1,
                component_id: 1,
                sequence: 0,
            },
            &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()),
        )
        .unwrap();
        buf
    }

    #[test]
    fn bad_addresses_are_named() {
        for (address, why) in [
            ("udp:127.0.0.1:14540", "unknown scheme"),
            ("127.0.0.1:14540", "unknown scheme"),
            ("udpin:127.0.0.1", "no :PORT"),
            ("udpin:127.0.0.1:99999", "not a number"),
            ("serial:/dev/ttyUSB0", "PORT:BAUD"),
            ("serial:/dev/ttyUSB0:fast", "baud rate"),
            ("nothing", "no scheme"),
        ] {
            let err = LinkAddress::parse(address).unwrap_err().to_string();
            assert!(err.contains(why), "{address}: {err}");
            assert!(err.contains("bad MAVLink address"), "{err}");
        }
        assert!(matches!(
            LinkAddress::parse("udpin:127.0.0.1:14540"),
            Ok(LinkAddress::UdpIn(_))
        ));
        assert!(matches!(
            LinkAddress::parse("serial:/dev/ttyACM0:57600"),
            Ok(LinkAddress::Stream(_))
        ));
    }

    #[test]
    fn a_port_in_use_is_named() {
        let taken = UdpSocket::bind("127.0.0.1:0").unwrap();
        let address = format!("udpin:{}", taken.local_addr().unwrap());
        let err = Link::open(&address, Duration::from_millis(10))
            .err()
            .unwrap();
        assert!(matches!(err, LinkError::PortInUse { .. }), "{err}");
        assert!(err.to_string().contains("port in use"));
    }

    #[test]
    fn garbage_and_truncated_frames_are_counted_not_decoded() {
        let counters = LinkCounters::default();
        let good = heartbeat_bytes();
        let mut datagram = vec![0xAB, 0xFD, 0x00, 0x13];
        datagram.extend_from_slice(&good);
        datagram.extend_from_slice(&good[..good.len() - 3]);
        let frames = decode_datagram(&datagram, None, &counters);
        assert_eq!(frames.len(), 1);
        assert_eq!(counters.frames.load(Ordering::Relaxed), 1);
        assert_eq!(
            counters.garbage_bytes.load(Ordering::Relaxed) as usize,
            4 + good.len() - 3
        );
        // A corrupted checksum is garbage too.
        let mut bad = good.clone();
        let last = bad.len() - 1;
        bad[last] ^= 0xFF;
        assert!(decode_datagram(&bad, None, &counters).is_empty());
    }

    #[test]
    fn a_frame_after_noise_that_claims_a_long_frame_is_still_found() {
        // 0xFD with a payload length of 255 asks for 267 bytes; the datagram has 24. A stream
        // reader waits for the rest and never sees the heartbeat behind it.
        let counters = LinkCounters::default();
        let mut datagram = vec![0xFD, 0xFF, 0x00];
        datagram.extend_from_slice(&heartbeat_bytes());
        let mut stream_reader = mavlink::MavlinkReader::new(&datagram[..]);
        assert!(
            stream_reader.read_any_raw_message::<MavMessage>().is_err(),
            "the crate's reader alone now finds it: the restart is no longer needed"
        );
        let frames = decode_datagram(&datagram, None, &counters);
        assert_eq!(frames.len(), 1);
        assert_eq!(counters.garbage_bytes.load(Ordering::Relaxed), 3);
    }

    #[test]
    fn random_bytes_around_a_frame_never_panic_and_the_frame_is_found() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let good = heartbeat_bytes();
        for _ in 0..5_000 {
            let len = rng.random_range(0..300);
            let mut d: Vec<u8> = (0..len).map(|_| rng.random()).collect();
            // Noise that starts like a frame (a MAVLink 2 magic byte) is the hard case.
            if rng.random_bool(0.3) && !d.is_empty() {
                d[0] = 0xFD;
            }
            let with_frame = rng.random_bool(0.5);
            if with_frame {
                let at = rng.random_range(0..=d.len());
                d.splice(at..at, good.iter().copied());
            }
            let counters = LinkCounters::default();
            let frames = decode_datagram(&d, None, &counters);
            let garbage = counters.garbage_bytes.load(Ordering::Relaxed) as usize;
            assert!(garbage <= d.len());
            if with_frame {
                // Noise before it may swallow it only by posing as a longer frame that
                // happens to pass the checksum: vanishingly rare with a 16-bit CRC.
                assert!(
                    frames
                        .iter()
                        .any(|f| matches!(f.message, MavMessage::HEARTBEAT(_))),
                    "lost the heartbeat in {d:02x?}"
                );
            }
        }
    }
}
