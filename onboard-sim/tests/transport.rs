//! The in-process pipe carries the same bytes as a serial line, in real time.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use hexa_protocol::{Decoder, Link, TokenId, push_token};
use hexa_sim::transport::{self, Port};
use hexa_sim::{Vehicle, VehicleConfig};

#[test]
fn embedded_vehicle_over_an_in_process_pipe() {
    let (mut vehicle_end, mut station_end) = transport::pipe();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let handle = std::thread::spawn(move || {
        let mut v = Vehicle::new(&VehicleConfig::default()).expect("valid");
        transport::run_realtime(&mut v, &mut vehicle_end, &s).map(|_| v.now())
    });
    let mut hb = Vec::new();
    push_token(&mut hb, Link::Uplink, TokenId::Heartbeat, 77, true).expect("hb");
    station_end.send(&hb).expect("send");
    let mut dec = Decoder::downlink();
    let mut echo = false;
    let mut bytes = 0;
    let start = Instant::now();
    let mut buf = [0u8; 4096];
    while start.elapsed() < Duration::from_millis(700) {
        let n = station_end
            .read_timeout(&mut buf, Duration::from_millis(20))
            .expect("read");
        bytes += n;
        dec.feed(
            &buf[..n],
            |r| echo |= matches!(r, Ok(t) if t.id == TokenId::HeartbeatEcho && t.value == 77),
        );
    }
    stop.store(true, Ordering::Relaxed);
    let sim_time = handle
        .join()
        .expect("vehicle thread")
        .expect("no link error");
    assert!(echo, "heartbeat echoed through the pipe");
    assert!(dec.counters().ok > 100 && dec.counters().dropped() == 0);
    // Real time: about as much simulated time as wall time, paced at 115200 baud.
    let t = sim_time.as_secs_f64();
    assert!(
        (0.5..1.5).contains(&t),
        "simulated {t} s in 0.7 s of wall time"
    );
    assert!(bytes as f64 <= 11_520.0 * t, "{bytes} bytes in {t} s");
}
