//! Long recordings for the replay's memory test and benchmark (issue 33): the simulated
//! vehicle flies once, and its session — downlink read in 8 ms chunks as the link
//! thread reads a port, a heartbeat every 100 ms — is tiled end to end into a file of
//! any length, in the station's own format with valid CRCs.
#![allow(dead_code)]

use std::path::Path;

use hexa_gcs::recording::{Direction, Record, Recorder};
use hexa_protocol::{Link, TokenId, push_token};
use hexa_sim::{Vehicle, VehicleConfig};

/// The link thread's read interval the downlink is chunked by, ms (a 115200-baud port
/// read as bytes arrive: some 125 reads a second).
const READ_EVERY_MS: u64 = 8;

/// `seconds` of one flight: at rest, a take-off at 3 s, then hovering.
pub fn flight(seconds: u64) -> Vec<Record> {
    let mut vehicle = match Vehicle::new(&VehicleConfig::default()) {
        Ok(v) => v,
        Err(e) => panic!("default vehicle: {e}"),
    };
    let mut records = Vec::new();
    let mut rx = Vec::new();
    let mut buf = Vec::new();
    for step in 0..seconds * 1000 {
        let t = step as f64 / 1000.0;
        if step % 100 == 0 {
            let mut up = Vec::new();
            let _ = push_token(
                &mut up,
                Link::Uplink,
                TokenId::Heartbeat,
                (step / 100) as i32,
                true,
            );
            if step == 3000 {
                let _ = push_token(&mut up, Link::Uplink, TokenId::TakeOff, 1, true);
            }
            vehicle.receive(&up);
            records.push(Record {
                dir: Direction::Tx,
                t,
                bytes: up,
            });
        }
        vehicle.step();
        vehicle.take_transmitted(&mut buf);
        rx.append(&mut buf);
        if step % READ_EVERY_MS == READ_EVERY_MS - 1 && !rx.is_empty() {
            records.push(Record {
                dir: Direction::Rx,
                t,
                bytes: std::mem::take(&mut rx),
            });
        }
    }
    records
}

/// What [`write_tiled`] wrote.
#[derive(Debug, Clone, Copy)]
pub struct Tiled {
    pub records: u64,
    pub bytes: u64,
    /// Station time of the first and the last record, s.
    pub span: (f64, f64),
}

/// Write `flight` (lasting `flight_s`) over and over to a new recording at `path` until
/// it spans `total_s`.
pub fn write_tiled(path: &Path, flight: &[Record], flight_s: f64, total_s: f64) -> Tiled {
    let mut out = match Recorder::create(path) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let mut span = (f64::INFINITY, f64::NEG_INFINITY);
    let mut bytes = 0u64;
    let mut tile = 0u64;
    'tiles: loop {
        let offset = tile as f64 * flight_s;
        for r in flight {
            let t = offset + r.t;
            if t > total_s {
                break 'tiles;
            }
            out.write(r.dir, t, &r.bytes);
            bytes += r.bytes.len() as u64 + 17;
            span = (span.0.min(t), span.1.max(t));
        }
        tile += 1;
    }
    out.finish();
    Tiled {
        records: out.records,
        bytes,
        span,
    }
}
