//! Resident memory after an hour of full telemetry: the simulated vehicle flies for an
//! hour (simulated, as fast as the CPU allows) at 115200 baud, its downlink is decoded
//! and stored exactly as the station does; RSS is read before and after.
//!
//! `cargo bench -p hexa-gcs --bench memory`

use hexa_gcs::store::TelemetryStore;
use hexa_protocol::{Decoder, Link, TokenId, push_token};
use hexa_sim::{Vehicle, VehicleConfig};

fn rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let before = rss_mb();
    let mut vehicle = Vehicle::new(&VehicleConfig::default()).expect("default parameters");
    let mut store = TelemetryStore::default();
    let mut dec = Decoder::downlink();
    let mut buf = Vec::new();
    let mut tokens = 0u64;
    let seconds = 3600u64;
    for step in 0..seconds * 1000 {
        if step % 100 == 0 {
            let mut hb = Vec::new();
            let _ = push_token(
                &mut hb,
                Link::Uplink,
                TokenId::Heartbeat,
                (step / 100) as i32,
                true,
            );
            if step == 3000 {
                let _ = push_token(&mut hb, Link::Uplink, TokenId::TakeOff, 1, true);
            }
            vehicle.receive(&hb);
        }
        vehicle.step();
        vehicle.take_transmitted(&mut buf);
        let t = step as f64 / 1000.0;
        dec.feed(&buf, |r| {
            if let Ok(tok) = r {
                store.record(t, tok.id, tok.value);
                tokens += 1;
            }
        });
        buf.clear();
    }
    let after = rss_mb();
    println!(
        "1 h of telemetry at 115200 baud: {tokens} tokens ({:.0}/s), store {:.1} MB ({:.2} B/point), RSS {before:.1} → {after:.1} MB (+{:.1} MB); final mode {}",
        tokens as f64 / seconds as f64,
        store.bytes() as f64 / 1e6,
        store.bytes() as f64 / store.total_samples() as f64,
        after - before,
        vehicle.firmware().state().name()
    );
}
