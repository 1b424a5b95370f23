//! The bridge's sockets: one reader and one writer thread per endpoint, so that a
//! slow or silent MAVLink peer can never hold up the station core (its heartbeats and
//! kill repeats). Framing is the `mavlink` crate's; this file only moves datagrams and
//! stream bytes, filters peers and counts.

use std::io::{self, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender, TrySendError, bounded};
use mavlink::dialects::common::MavMessage;
use mavlink::error::MessageReadError;
use mavlink::{MAVLinkMessageRaw, MavHeader, MavlinkReader, Message, SigningData};

use super::endpoint::{Endpoint, Mode};
use super::signing::{Admission, admit};
use crate::wake::Wake;

/// Frames waiting to be written per endpoint; past this a frame is dropped and counted
/// (a peer that stops reading must not grow the station's memory).
pub const OUT_QUEUE: usize = 512;
/// How often blocked threads look at the stop flag.
const POLL: Duration = Duration::from_millis(100);
/// A TCP client that does not take a frame within this is dropped.
const TCP_WRITE_TIMEOUT: Duration = Duration::from_millis(200);

/// A message from a peer, parsed.
#[derive(Debug, Clone)]
pub struct Inbound {
    pub endpoint: usize,
    pub peer: SocketAddr,
    pub header: MavHeader,
    pub msg: MavMessage,
}

/// Counters of one endpoint (shown in the connection bar and by `monitor`).
#[derive(Debug, Default)]
pub struct EndpointStats {
    /// MAVLink messages parsed from the peer.
    pub messages_in: AtomicU64,
    /// Datagrams without one valid MAVLink message, and frames that did not parse.
    pub garbage_in: AtomicU64,
    /// Datagrams from an address other than the udpout peer, and frames with our own
    /// system and component id, ignored.
    pub foreign_in: AtomicU64,
    /// Messages dropped because the station core did not take them in time.
    pub overflow_in: AtomicU64,
    /// With a signing key: messages without a signature, dropped.
    pub unsigned_in: AtomicU64,
    /// With a signing key: messages with a wrong, replayed or stale signature, dropped.
    pub bad_signature_in: AtomicU64,
    pub messages_out: AtomicU64,
    /// Frames dropped because the peer did not take them in time.
    pub dropped_out: AtomicU64,
    /// TCP clients connected now.
    pub tcp_clients: AtomicU64,
}

impl EndpointStats {
    pub fn get(c: &AtomicU64) -> u64 {
        c.load(Ordering::Relaxed)
    }
    fn add(c: &AtomicU64) {
        c.fetch_add(1, Ordering::Relaxed);
    }
}

/// One open endpoint.
pub struct Transport {
    pub endpoint: Endpoint,
    /// The address the socket is bound to (an OS-chosen port for udpout).
    pub local: SocketAddr,
    pub stats: Arc<EndpointStats>,
    out: Sender<Vec<u8>>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl Transport {
    /// Bind `endpoint`; parsed messages go to `inbound` tagged with `index`, taken in
    /// as `intake` says.
    pub fn open(
        index: usize,
        endpoint: Endpoint,
        inbound: Sender<Inbound>,
        intake: Intake,
    ) -> io::Result<Transport> {
        let stats = Arc::new(EndpointStats::default());
        let stop = Arc::new(AtomicBool::new(false));
        let (out, out_rx) = bounded::<Vec<u8>>(OUT_QUEUE);
        let ctx = Ctx {
            index,
            inbound,
            stats: stats.clone(),
            stop: stop.clone(),
            intake,
        };
        let (local, threads) = match endpoint.mode {
            Mode::UdpOut | Mode::UdpIn => open_udp(&endpoint, ctx, out_rx)?,
            Mode::TcpIn => open_tcp(&endpoint, ctx, out_rx)?,
        };
        Ok(Transport {
            endpoint,
            local,
            stats,
            out,
            stop,
            threads,
        })
    }

    /// Queue one frame; never blocks.
    pub fn send(&self, frame: Vec<u8>) {
        match self.out.try_send(frame) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => EndpointStats::add(&self.stats.dropped_out),
            Err(TrySendError::Disconnected(_)) => {}
        }
    }
}

impl Drop for Transport {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        for t in self.threads.drain(..) {
            if t.join().is_err() {
                log::error!("a MAVLink socket thread panicked");
            }
        }
    }
}

#[derive(Clone)]
struct Ctx {
    index: usize,
    inbound: Sender<Inbound>,
    stats: Arc<EndpointStats>,
    stop: Arc<AtomicBool>,
    intake: Intake,
}

/// How an endpoint takes messages in: shared by all of a bridge's endpoints.
#[derive(Clone, Default)]
pub struct Intake {
    /// With a key, only messages it admits.
    pub signing: Option<Arc<SigningData>>,
    /// The station core's doorbell, rung per message once the bridge is attached.
    pub wake: Arc<Mutex<Option<Wake>>>,
    /// Our own system and component: a frame claiming them is ours coming back (a
    /// loop, or a captured signed frame replayed: its stream is not one we track).
    pub own: Option<(u32, u8)>,
}

impl Ctx {
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Acquire)
    }

    fn deliver(&self, peer: SocketAddr, header: MavHeader, msg: MavMessage) {
        EndpointStats::add(&self.stats.messages_in);
        let m = Inbound {
            endpoint: self.index,
            peer,
            header,
            msg,
        };
        if let Err(TrySendError::Full(_)) = self.inbound.try_send(m) {
            EndpointStats::add(&self.stats.overflow_in);
        }
        // A request is answered now, not at the core's next grid step.
        if let Some(w) = self
            .intake
            .wake
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
        {
            w.notify();
        }
    }
}

/// What one datagram (or stretch of a stream) held.
#[derive(Debug, Default)]
pub struct Parsed {
    pub messages: Vec<(MavHeader, MavMessage)>,
    /// Frames that passed the checksum but did not parse (or a datagram without one).
    pub garbage: u64,
    pub unsigned: u64,
    pub bad_signature: u64,
    /// Frames with our own system and component id.
    pub own: u64,
}

/// The message in a raw frame the signing admitted, or what to count instead.
fn decode(raw: &MAVLinkMessageRaw, intake: &Intake, p: &mut Parsed) {
    if intake.own == Some((raw.system_id(), raw.component_id())) {
        p.own += 1;
        return;
    }
    match admit(raw, intake.signing.as_deref()) {
        Admission::Admitted => {}
        Admission::Unsigned => return p.unsigned += 1,
        Admission::BadSignature => return p.bad_signature += 1,
    }
    match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
        Ok(msg) => p.messages.push((
            MavHeader {
                system_id: raw.system_id(),
                component_id: raw.component_id(),
                sequence: raw.sequence(),
            },
            msg,
        )),
        Err(_) => p.garbage += 1,
    }
}

/// Every message in one datagram, in order, and what was dropped; a datagram without
/// any frame counts as garbage. Frames with a bad checksum are skipped by the crate's
/// framing; with a key, only the frames it admits are messages.
pub fn parse_datagram_with(bytes: &[u8], intake: &Intake) -> Parsed {
    let mut reader = MavlinkReader::new(bytes);
    let mut p = Parsed::default();
    loop {
        match reader.read_any_raw_message::<MavMessage>() {
            Ok(raw) => decode(&raw, intake, &mut p),
            Err(MessageReadError::Parse(_)) => p.garbage += 1,
            Err(MessageReadError::Io(_)) => break,
        }
    }
    if p.messages.is_empty() && p.garbage + p.unsigned + p.bad_signature + p.own == 0 {
        p.garbage = 1;
    }
    p
}

/// [`parse_datagram_with`] without a key: the messages and the garbage count.
pub fn parse_datagram(bytes: &[u8]) -> (Vec<(MavHeader, MavMessage)>, u64) {
    let p = parse_datagram_with(bytes, &Intake::default());
    (p.messages, p.garbage)
}

impl Ctx {
    fn count(&self, p: &Parsed) {
        for (n, c) in [
            (p.garbage, &self.stats.garbage_in),
            (p.unsigned, &self.stats.unsigned_in),
            (p.bad_signature, &self.stats.bad_signature_in),
            (p.own, &self.stats.foreign_in),
        ] {
            c.fetch_add(n, Ordering::Relaxed);
        }
    }
}

fn open_udp(
    endpoint: &Endpoint,
    ctx: Ctx,
    out_rx: Receiver<Vec<u8>>,
) -> io::Result<(SocketAddr, Vec<JoinHandle<()>>)> {
    let socket = match endpoint.mode {
        // Bound where the peer can be reached from: loopback for a loopback peer.
        Mode::UdpOut => {
            let ip: std::net::IpAddr = match endpoint.addr {
                SocketAddr::V4(a) if a.ip().is_loopback() => std::net::Ipv4Addr::LOCALHOST.into(),
                SocketAddr::V4(_) => std::net::Ipv4Addr::UNSPECIFIED.into(),
                SocketAddr::V6(a) if a.ip().is_loopback() => std::net::Ipv6Addr::LOCALHOST.into(),
                SocketAddr::V6(_) => std::net::Ipv6Addr::UNSPECIFIED.into(),
            };
            UdpSocket::bind(SocketAddr::new(ip, 0))?
        }
        _ => UdpSocket::bind(endpoint.addr)?,
    };
    socket.set_read_timeout(Some(POLL))?;
    let local = socket.local_addr()?;
    let writer_socket = socket.try_clone()?;
    // udpout: the peer is fixed; udpin: whoever last sent a valid message.
    let fixed_peer = (endpoint.mode == Mode::UdpOut).then_some(endpoint.addr);
    let peer = Arc::new(Mutex::new(fixed_peer));
    let reader = {
        let (ctx, peer) = (ctx.clone(), peer.clone());
        std::thread::Builder::new()
            .name("hexa-mavlink-rx".into())
            .spawn(move || udp_reader(socket, fixed_peer, peer, ctx))?
    };
    let writer = std::thread::Builder::new()
        .name("hexa-mavlink-tx".into())
        .spawn(move || udp_writer(writer_socket, peer, out_rx, ctx))?;
    Ok((local, vec![reader, writer]))
}

fn udp_reader(
    socket: UdpSocket,
    fixed_peer: Option<SocketAddr>,
    peer: Arc<Mutex<Option<SocketAddr>>>,
    ctx: Ctx,
) {
    let mut buf = vec![0u8; 65_536];
    while !ctx.stopped() {
        let (n, from) = match socket.recv_from(&mut buf) {
            Ok(x) => x,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                continue;
            }
            // ICMP port unreachable from a peer not listening yet, and the like.
            Err(e) => {
                log::debug!("MAVLink {}: {e}", ctx.index);
                std::thread::sleep(POLL);
                continue;
            }
        };
        if fixed_peer.is_some_and(|p| p != from) {
            EndpointStats::add(&ctx.stats.foreign_in);
            continue;
        }
        let parsed = parse_datagram_with(&buf[..n], &ctx.intake);
        ctx.count(&parsed);
        if !parsed.messages.is_empty() && fixed_peer.is_none() {
            // Only a sender that speaks MAVLink (signed, with a key) becomes the one
            // answered.
            *peer.lock().unwrap_or_else(|p| p.into_inner()) = Some(from);
        }
        for (h, m) in parsed.messages {
            ctx.deliver(from, h, m);
        }
    }
}

fn udp_writer(
    socket: UdpSocket,
    peer: Arc<Mutex<Option<SocketAddr>>>,
    out_rx: Receiver<Vec<u8>>,
    ctx: Ctx,
) {
    while !ctx.stopped() {
        let Ok(frame) = out_rx.recv_timeout(POLL) else {
            continue;
        };
        let to = *peer.lock().unwrap_or_else(|p| p.into_inner());
        // udpin before any client: nobody to tell.
        let Some(to) = to else { continue };
        match socket.send_to(&frame, to) {
            Ok(_) => EndpointStats::add(&ctx.stats.messages_out),
            Err(e) => {
                // A peer not listening yet (connection refused) loses the frame.
                log::debug!("MAVLink {} to {to}: {e}", ctx.index);
                EndpointStats::add(&ctx.stats.dropped_out);
            }
        }
    }
}

type Clients = Arc<Mutex<Vec<TcpStream>>>;

fn open_tcp(
    endpoint: &Endpoint,
    ctx: Ctx,
    out_rx: Receiver<Vec<u8>>,
) -> io::Result<(SocketAddr, Vec<JoinHandle<()>>)> {
    let listener = TcpListener::bind(endpoint.addr)?;
    listener.set_nonblocking(true)?;
    let local = listener.local_addr()?;
    let clients: Clients = Arc::new(Mutex::new(Vec::new()));
    let acceptor = {
        let (ctx, clients) = (ctx.clone(), clients.clone());
        std::thread::Builder::new()
            .name("hexa-mavlink-accept".into())
            .spawn(move || tcp_acceptor(listener, clients, ctx))?
    };
    let writer = std::thread::Builder::new()
        .name("hexa-mavlink-tx".into())
        .spawn(move || tcp_writer(clients, out_rx, ctx))?;
    Ok((local, vec![acceptor, writer]))
}

fn tcp_acceptor(listener: TcpListener, clients: Clients, ctx: Ctx) {
    let mut readers: Vec<JoinHandle<()>> = Vec::new();
    while !ctx.stopped() {
        match listener.accept() {
            Ok((stream, from)) => {
                let setup = || -> io::Result<(TcpStream, TcpStream)> {
                    stream.set_nonblocking(false)?;
                    stream.set_read_timeout(Some(POLL))?;
                    stream.set_write_timeout(Some(TCP_WRITE_TIMEOUT))?;
                    stream.set_nodelay(true)?;
                    Ok((stream.try_clone()?, stream))
                };
                match setup() {
                    Ok((reader, writer)) => {
                        log::info!("MAVLink client {from} connected");
                        clients
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .push(writer);
                        let c = ctx.clone();
                        match std::thread::Builder::new()
                            .name("hexa-mavlink-tcp".into())
                            .spawn(move || tcp_reader(reader, from, c))
                        {
                            Ok(h) => readers.push(h),
                            Err(e) => log::error!("MAVLink client {from}: {e}"),
                        }
                    }
                    Err(e) => log::warn!("MAVLink client {from}: {e}"),
                }
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(20))
            }
            Err(e) => {
                log::debug!("MAVLink accept: {e}");
                std::thread::sleep(POLL);
            }
        }
        let n = clients.lock().unwrap_or_else(|p| p.into_inner()).len();
        ctx.stats.tcp_clients.store(n as u64, Ordering::Relaxed);
        readers.retain(|h| !h.is_finished());
    }
    for h in readers {
        let _ = h.join();
    }
}

fn tcp_reader(stream: TcpStream, from: SocketAddr, ctx: Ctx) {
    let mut reader = MavlinkReader::new(stream);
    while !ctx.stopped() {
        match reader.read_any_raw_message::<MavMessage>() {
            Ok(raw) => {
                let mut p = Parsed::default();
                decode(&raw, &ctx.intake, &mut p);
                ctx.count(&p);
                for (h, m) in p.messages {
                    ctx.deliver(from, h, m);
                }
            }
            Err(MessageReadError::Parse(_)) => EndpointStats::add(&ctx.stats.garbage_in),
            Err(MessageReadError::Io(e))
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) => {}
            Err(MessageReadError::Io(_)) => break,
        }
    }
    log::info!("MAVLink client {from} left");
}

fn tcp_writer(clients: Clients, out_rx: Receiver<Vec<u8>>, ctx: Ctx) {
    while !ctx.stopped() {
        let Ok(frame) = out_rx.recv_timeout(POLL) else {
            continue;
        };
        let mut list = clients.lock().unwrap_or_else(|p| p.into_inner());
        let before = list.len();
        list.retain_mut(|s| s.write_all(&frame).is_ok());
        if list.len() < before {
            EndpointStats::add(&ctx.stats.dropped_out);
        }
        if !list.is_empty() {
            EndpointStats::add(&ctx.stats.messages_out);
        }
    }
}
