//! MAVLink bridge latency: from a telemetry token written to the station's serial port
//! (a real pty) to its MAVLink message arriving at a client's UDP socket, through the
//! station's link thread, its core thread (which steps every 5 ms) and the bridge's
//! socket thread. The baseline, measured in the same run on the same tokens: the time
//! until the token is in the station's telemetry store, which is where a window's
//! plot would read it — so the difference is what the bridge adds. The bridge runs in
//! the core step that takes the token into the store, so the two are close: this loop
//! alternates between looking at the store and at the socket, which bounds how finely
//! it can tell them apart (tens of µs).
//!
//! `cargo bench -p hexa-gcs --bench bridge_latency`

use std::io::Write;
use std::net::UdpSocket;
use std::os::fd::AsFd;
use std::time::{Duration, Instant};

use hexa_gcs::bridge::{Bridge, BridgeConfig};
use hexa_gcs::station::{LinkTarget, Station};
use hexa_gcs::station_core::{CoreThread, SharedCore, StationCore};
use hexa_protocol::{Link, TokenId, push_token};
use mavlink::dialects::common::MavMessage;

const SAMPLES: usize = 600;
/// Tokens are written at 50 Hz, faster than the vehicle's 30 Hz attitude, slower than
/// the 5 ms core step, so each one is measured on its own.
const PERIOD: Duration = Duration::from_millis(20);

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() {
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
    client
        .set_read_timeout(Some(Duration::from_millis(200)))
        .expect("timeout");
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
    let core = CoreThread::spawn(SharedCore::new(core), None).expect("core");
    std::thread::sleep(Duration::from_millis(500));
    let (mut to_store, mut to_mavlink) = (Vec::new(), Vec::new());
    let mut buf = [0u8; 2048];
    for k in 0..SAMPLES {
        // A distinct roll each time, in 0.01°: the ATTITUDE that carries it is this one.
        let wire = (k % 9000) as i32 + 1;
        let mut bytes = Vec::new();
        push_token(&mut bytes, Link::Downlink, TokenId::EstRoll, wire, true).expect("token");
        let t0 = Instant::now();
        master.write_all(&bytes).expect("write");
        let mut stored = None;
        let mut sent = None;
        while t0.elapsed() < Duration::from_millis(500) && (sent.is_none() || stored.is_none()) {
            if stored.is_none()
                && core
                    .shared()
                    .lock()
                    .station
                    .store
                    .latest_value(TokenId::EstRoll)
                    == Some(wire)
            {
                stored = Some(t0.elapsed());
            }
            client
                .set_read_timeout(Some(Duration::from_micros(200)))
                .expect("timeout");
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
        std::thread::sleep(PERIOD);
    }
    for v in [&mut to_store, &mut to_mavlink] {
        v.sort_by(f64::total_cmp);
    }
    {
        let c = core.shared().lock();
        assert!(
            !to_mavlink.is_empty(),
            "no ATTITUDE came back: link {:?} ({}), roll in the store {:?}, bridge {}",
            c.station.link_state(),
            c.station.port_detail(),
            c.station.store.latest_value(TokenId::EstRoll),
            c.bridge
                .as_ref()
                .map_or(String::new(), |b| b.status_line(0.0)),
        );
    }
    println!("{} of {SAMPLES} tokens measured", to_mavlink.len());
    println!(
        "pty → station store (baseline):  median {:.2} ms  p99 {:.2} ms",
        percentile(&to_store, 0.5),
        percentile(&to_store, 0.99)
    );
    println!(
        "pty → MAVLink client (bridge):   median {:.2} ms  p99 {:.2} ms",
        percentile(&to_mavlink, 0.5),
        percentile(&to_mavlink, 0.99)
    );
}
