//! `hexa-gcs export REC OUT.tlog` (SPEC §10): a recording as a MAVLink telemetry log,
//! the format of MAVProxy's, QGroundControl's and mavlogdump's `.tlog` — each record an
//! 8-byte big-endian wall-clock time in µs since the Unix epoch, then one MAVLink frame.
//!
//! The messages are the live bridge's own: the recording is played into a station as
//! the replay plays it, and [`Telemetry`] — the code the bridge runs on every core step —
//! turns it into messages at each record's time and at each 1 Hz round between records.
//! So a log holds what a client connected during that session would have received
//! (no answers to requests: nobody asked).

use std::io::{self, Write};

use mavlink::MavHeader;
use mavlink::dialects::common::MavMessage;

use super::{COMPONENT_ID, Telemetry, frame};
use crate::link::StationClock;
use crate::recording::{Record, RecordSource, Scan, Tail};
use crate::replay::Feeder;
use crate::station::Station;
use crate::store::TelemetryStore;

/// Where station time meets the wall clock: station time `station_s` was `unix_us`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallAnchor {
    pub station_s: f64,
    pub unix_us: u64,
}

impl WallAnchor {
    /// The wall-clock time of station time `t`, µs since the Unix epoch.
    pub fn at(&self, t: f64) -> u64 {
        let us = self.unix_us as f64 + (t - self.station_s) * 1e6;
        us.round().clamp(0.0, u64::MAX as f64) as u64
    }
}

/// The anchor of a recording file: its modification time is the time of its last
/// record (the recorder appends to the end and flushes every 0.1 s). A recording holds
/// station time only; a copy that did not keep the time moves every timestamp by the
/// same amount, never their order or spacing. A recording damaged midway lost its end,
/// so its last record read is not the file's last: then the start time the station
/// put in the file's name (local time, to the millisecond) anchors its first record.
pub fn anchor_from_file(path: &std::path::Path, scan: &Scan) -> io::Result<WallAnchor> {
    if matches!(scan.tail, Tail::Damaged { .. }) {
        if let (Some(unix_us), Some((start, _))) = (start_in_name(path), scan.span) {
            log::warn!(
                "{}: damaged midway; times from the start in its name",
                path.display()
            );
            return Ok(WallAnchor {
                station_s: start,
                unix_us,
            });
        }
        log::warn!(
            "{}: damaged midway and no start time in its name: times are late by what was lost",
            path.display()
        );
    }
    let modified = std::fs::metadata(path)?.modified()?;
    let unix_us = modified
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX));
    Ok(WallAnchor {
        station_s: scan.span.map_or(0.0, |(_, end)| end),
        unix_us,
    })
}

/// The start time in a station recording's name (`hexa-2026-12-21_18-02-58.123.hexarec`,
/// local time), µs since the Unix epoch.
fn start_in_name(path: &std::path::Path) -> Option<u64> {
    let stem = path.file_name()?.to_str()?.strip_prefix("hexa-")?;
    let stamp = stem.strip_suffix(".hexarec")?;
    let naive = chrono::NaiveDateTime::parse_from_str(stamp, "%Y-%m-%d_%H-%M-%S%.3f").ok()?;
    let local = naive.and_local_timezone(chrono::Local).earliest()?;
    u64::try_from(local.timestamp_micros()).ok()
}

/// What an export wrote.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TlogSummary {
    pub messages: u64,
    pub heartbeats: u64,
}

/// Samples the export's station keeps per quantity: the bridge's messages read the
/// latest values, never the history, so the export runs in the same memory for a
/// minute and for eight hours.
const EXPORT_CAP_SAMPLES: usize = 8192;

/// Write `records` as a `.tlog` to `out`, system id `sysid`, times from `anchor`. It
/// streams: a record in, its messages out.
pub fn write_tlog<S: RecordSource, W: Write>(
    records: &mut S,
    sysid: u8,
    anchor: WallAnchor,
    mut out: W,
) -> io::Result<TlogSummary> {
    let mut station = Station::with_clock(StationClock::manual());
    station.store = TelemetryStore::with_cap(EXPORT_CAP_SAMPLES);
    let mut feeder = Feeder::default();
    let mut telemetry = Telemetry::default();
    let mut sequence = 0u8;
    let mut summary = TlogSummary::default();
    let mut msgs = Vec::new();
    let mut emit = |t: f64, msgs: &mut Vec<MavMessage>, out: &mut W| -> io::Result<()> {
        for m in msgs.drain(..) {
            let header = MavHeader {
                system_id: u32::from(sysid),
                component_id: COMPONENT_ID,
                sequence,
            };
            sequence = sequence.wrapping_add(1);
            let Some(f) = frame(header, &m) else {
                continue;
            };
            out.write_all(&anchor.at(t).to_be_bytes())?;
            out.write_all(&f)?;
            summary.messages += 1;
            summary.heartbeats += u64::from(matches!(m, MavMessage::HEARTBEAT(_)));
        }
        Ok(())
    };
    // A record's messages see every record up to its time: those after it at the same
    // time (or earlier: a clock that stepped back) are applied first, as the replay's
    // player does. `next` is the first record later than the group being applied.
    let mut next: Option<Record> = records.next_record()?.cloned();
    let mut group: Vec<f64> = Vec::new();
    while let Some(r) = next.take() {
        // The rounds due before this record: the bridge's 1 Hz runs on between records.
        while telemetry.next_round() < r.t {
            let t = telemetry.next_round();
            telemetry.step(t, &station, &mut msgs);
            emit(t, &mut msgs, &mut out)?;
        }
        group.clear();
        group.push(r.t);
        feeder.apply(&mut station, &r);
        while let Some(n) = records.next_record()? {
            if n.t > r.t {
                next = Some(n.clone());
                break;
            }
            group.push(n.t);
            feeder.apply(&mut station, n);
        }
        for &t in &group {
            while telemetry.next_round() < t {
                let round = telemetry.next_round();
                telemetry.step(round, &station, &mut msgs);
                emit(round, &mut msgs, &mut out)?;
            }
            telemetry.step(t, &station, &mut msgs);
            emit(t, &mut msgs, &mut out)?;
        }
    }
    out.flush()?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recordings_name_gives_its_start() {
        let t = start_in_name(std::path::Path::new(
            "/x/hexa-2026-12-21_18-02-58.123.hexarec",
        ))
        .expect("parses");
        let back = chrono::DateTime::from_timestamp_micros(t as i64)
            .expect("valid")
            .with_timezone(&chrono::Local);
        assert_eq!(
            back.format("%Y-%m-%d_%H-%M-%S%.3f").to_string(),
            "2026-12-21_18-02-58.123"
        );
        assert!(start_in_name(std::path::Path::new("/x/flight.hexarec")).is_none());
        assert!(start_in_name(std::path::Path::new("/x/hexa-garbage.hexarec")).is_none());
    }

    #[test]
    fn the_anchor_maps_station_time_to_the_wall_clock() {
        let a = WallAnchor {
            station_s: 10.0,
            unix_us: 1_800_000_000_000_000,
        };
        assert_eq!(a.at(10.0), 1_800_000_000_000_000);
        assert_eq!(a.at(10.5), 1_800_000_000_500_000);
        assert_eq!(a.at(9.0), 1_799_999_999_000_000);
    }
}
