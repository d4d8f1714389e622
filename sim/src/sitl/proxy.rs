//! A UDP relay that can drop everything for a while: the cut link of the recovery bench and
//! tests. It still reads what it drops, so it can tell when the twin changed mode while the
//! peer heard nothing.

use aerie_agent::flying::mavlink::link::{decode_datagram, LinkCounters};
use mavlink::dialects::ardupilotmega::MavMessage;
use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub struct DroppingProxy {
    /// The port the peer should talk to (on 127.0.0.1).
    pub port: u16,
    cut: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    modes: Arc<Mutex<Vec<(Instant, u32)>>>,
    thread: Option<JoinHandle<()>>,
}

impl DroppingProxy {
    /// Relays between whoever talks to `port` and the vehicle at `vehicle`.
    pub fn new(vehicle: SocketAddr) -> io::Result<Self> {
        let front = UdpSocket::bind("127.0.0.1:0")?;
        let back = UdpSocket::bind("127.0.0.1:0")?;
        back.connect(vehicle)?;
        for s in [&front, &back] {
            s.set_nonblocking(true)?;
        }
        let port = front.local_addr()?.port();
        let cut = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        let modes = Arc::new(Mutex::new(Vec::new()));
        let (c, s, m) = (cut.clone(), stop.clone(), modes.clone());
        let thread = std::thread::spawn(move || {
            let mut peer = None;
            let mut buf = [0u8; 2048];
            let counters = LinkCounters::default();
            let mut last_mode = None;
            while !s.load(Ordering::Relaxed) {
                let mut idle = true;
                while let Ok((n, from)) = front.recv_from(&mut buf) {
                    idle = false;
                    peer = Some(from);
                    if !c.load(Ordering::Relaxed) {
                        let _ = back.send(&buf[..n]);
                    }
                }
                while let Ok(n) = back.recv(&mut buf) {
                    idle = false;
                    for f in decode_datagram(&buf[..n], None, &counters) {
                        if let MavMessage::HEARTBEAT(hb) = f.message {
                            if last_mode != Some(hb.custom_mode) {
                                last_mode = Some(hb.custom_mode);
                                if let Ok(mut m) = m.lock() {
                                    m.push((Instant::now(), hb.custom_mode));
                                }
                            }
                        }
                    }
                    if let (false, Some(to)) = (c.load(Ordering::Relaxed), peer) {
                        let _ = front.send_to(&buf[..n], to);
                    }
                }
                if idle {
                    std::thread::sleep(Duration::from_micros(200));
                }
            }
        });
        Ok(Self {
            port,
            cut,
            stop,
            modes,
            thread: Some(thread),
        })
    }

    pub fn set_cut(&self, cut: bool) {
        self.cut.store(cut, Ordering::Relaxed);
    }

    /// Each change of the vehicle's heartbeat custom_mode, and when the proxy saw it.
    pub fn modes_seen(&self) -> Vec<(Instant, u32)> {
        self.modes.lock().map(|m| m.clone()).unwrap_or_default()
    }
}

impl Drop for DroppingProxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
