//! MAVLink bridge latency: from a telemetry cycle's last attitude token written to the
//! station's serial port (a real pty) to its ATTITUDE arriving at a client's UDP
//! socket, through the station's link thread, its core thread and the bridge's socket
//! thread. Measured twice in one run, on the same tokens: with the core stepping on
//! its 5 ms grid only (the station before issue 31: the baseline) and with the core
//! woken by the link as tokens arrive (the station now). Beside each, the time until
//! the token is in the station's telemetry store, which is where a window's plot would
//! read it. This loop alternates between looking at the store and at the socket,
//! which bounds how finely it can tell them apart (tens of µs).
//!
//! `cargo bench -p hexa-gcs --bench bridge_latency`

use std::io::Write;
use std::net::UdpSocket;
use std::os::fd::AsFd;
use std::time::{Duration, Instant};

use hexa_gcs::bridge::{Bridge, BridgeConfig};
use hexa_gcs::station::{LinkTarget, Station};
use hexa_gcs::station_core::{CoreThread, Pacing, SharedCore, StationCore};
use hexa_protocol::{Link, TokenId, push_token};
use mavlink::dialects::common::MavMessage;

const SAMPLES: usize = 600;
/// About one cycle every 20–25 ms, near the vehicle's 30 Hz attitude and slower than
/// the 5 ms core step, so each is measured on its own.
const PERIOD: Duration = Duration::from_millis(20);
/// The loop sees each result right after a core step, so a fixed pause would land
/// every token at the same phase of the core's grid, and the baseline would be what
/// that one phase costs: each pause adds k × 1.37 ms modulo 5 ms, every phase in turn.
fn phase(k: usize) -> Duration {
    Duration::from_micros((k as u64 * 1370) % 5000)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// Store and client latencies, ms, of every token measured with the core paced so.
fn measure(pacing: Pacing) -> (Vec<f64>, Vec<f64>) {
    let pty = nix::pty::openpty(None, None).expect("openpty");
    for fd in [pty.master.as_fd(), pty.slave.as_fd()] {
        let mut t = nix::sys::termios::tcgetattr(fd).expect("tcgetattr");
        nix::sys::termios::cfmakeraw(&mut t);
        nix::sys::termios::tcsetattr(fd, nix::sys::termios::SetArg::TCSANOW, &t).expect("raw");
    }
    let path = nix::unistd::ttyname(pty.slave.as_fd())
        .expect("ttyname")
        .display()
        .to_string();
    let mut master = std::fs::File::from(pty.master);
    let client = UdpSocket::bind("127.0.0.1:0").expect("client");
    let mut station = Station::new();
    station.connect(LinkTarget::Serial {
        path,
        baud: 115_200,
    });
    let mut core = StationCore::new(station);
    core.bridge = Some(
        Bridge::open(BridgeConfig {
            endpoints: vec![
                format!("udpout:{}", client.local_addr().expect("addr"))
                    .parse()
                    .expect("endpoint"),
            ],
            commands: false,
            sysid: 1,
            signing_key: None,
        })
        .expect("bridge"),
    );
    let core = CoreThread::spawn_paced(SharedCore::new(core), None, pacing).expect("core");
    std::thread::sleep(Duration::from_millis(500));
    let (mut to_store, mut to_mavlink) = (Vec::new(), Vec::new());
    let mut buf = [0u8; 2048];
    client
        .set_read_timeout(Some(Duration::from_micros(200)))
        .expect("timeout");
    for k in 0..SAMPLES {
        // A cycle: `tm`, then the attitude (ATTITUDE goes out on its last token, `ez`);
        // a distinct roll each time, in 0.01°, says which ATTITUDE carries it.
        let wire = (k % 9000) as i32 + 1;
        let mut head = Vec::new();
        push_token(
            &mut head,
            Link::Downlink,
            TokenId::Clock,
            k as i32 * 20,
            true,
        )
        .expect("tm");
        push_token(&mut head, Link::Downlink, TokenId::EstRoll, wire, true).expect("ex");
        push_token(&mut head, Link::Downlink, TokenId::EstPitch, 0, true).expect("ey");
        let mut last = Vec::new();
        push_token(&mut last, Link::Downlink, TokenId::EstYaw, 0, true).expect("ez");
        master.write_all(&head).expect("write");
        std::thread::sleep(Duration::from_millis(2));
        let t0 = Instant::now();
        master.write_all(&last).expect("write");
        let mut stored = None;
        let mut sent = None;
        while t0.elapsed() < Duration::from_millis(500) && (sent.is_none() || stored.is_none()) {
            let in_store = || {
                let c = core.shared().lock();
                c.station.store.cycle_of_latest(TokenId::EstYaw) == Some(k as i32 * 20)
            };
            if stored.is_none() && in_store() {
                stored = Some(t0.elapsed());
            }
            if let Ok(n) = client.recv(&mut buf) {
                let got = hexa_gcs::bridge::transport::parse_datagram(&buf[..n]).0;
                for (_, m) in got {
                    if let MavMessage::ATTITUDE(a) = m
                        && sent.is_none()
                        && ((f64::from(a.roll).to_degrees() * 100.0).round() as i32) == wire
                    {
                        sent = Some(t0.elapsed());
                    }
                }
            }
        }
        if let (Some(s), Some(m)) = (stored, sent) {
            to_store.push(s.as_secs_f64() * 1e3);
            to_mavlink.push(m.as_secs_f64() * 1e3);
        }
        std::thread::sleep(PERIOD + phase(k));
    }
    for v in [&mut to_store, &mut to_mavlink] {
        v.sort_by(f64::total_cmp);
    }
    let c = core.shared().lock();
    assert!(
        !to_mavlink.is_empty(),
        "no ATTITUDE came back: link {:?} ({}), bridge {}",
        c.station.link_state(),
        c.station.port_detail(),
        c.bridge
            .as_ref()
            .map_or(String::new(), |b| b.status_line(0.0)),
    );
    (to_store, to_mavlink)
}

fn main() {
    let mut medians = Vec::new();
    for (pacing, name) in [
        (Pacing::GridOnly, "core on its 5 ms grid (baseline)"),
        (Pacing::GridAndEvents, "core woken by the link (now)"),
    ] {
        let (store, mavlink) = measure(pacing);
        println!("{name}: {} of {SAMPLES} tokens measured", mavlink.len());
        println!(
            "  pty → station store:   median {:.2} ms  p90 {:.2} ms  p99 {:.2} ms",
            percentile(&store, 0.5),
            percentile(&store, 0.9),
            percentile(&store, 0.99)
        );
        println!(
            "  pty → MAVLink client:  median {:.2} ms  p90 {:.2} ms  p99 {:.2} ms",
            percentile(&mavlink, 0.5),
            percentile(&mavlink, 0.9),
            percentile(&mavlink, 0.99)
        );
        medians.push(percentile(&mavlink, 0.5));
    }
    println!(
        "median pty → client: {:.2} ms → {:.2} ms ({:.1}× faster)",
        medians[0],
        medians[1],
        medians[0] / medians[1]
    );
}
