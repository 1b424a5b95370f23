//! The memory a replay holds, counted by the allocator (issue 33): a recording's
//! window holds at most 60 MB an hour of telemetry, every sample kept. Its own test
//! binary, one test: the count is the whole process's.
#![cfg(feature = "simulator")]

#[path = "support/long_recording.rs"]
mod long_recording;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

use hexa_gcs::recording::{RecordReader, RecordSource};
use hexa_gcs::replay::ReplaySession;
use hexa_gcs::station::Station;
use hexa_protocol::Decoder;

/// The goal: bytes held per hour of telemetry.
const BUDGET_PER_HOUR: f64 = 60e6;

#[global_allocator]
static ALLOCATOR: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn half_an_hour_of_telemetry_opens_within_the_budget_with_every_sample() {
    let dir = std::env::temp_dir().join(format!("hexa-replay-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("half-hour.hexarec");
    let _ = std::fs::remove_file(&path);
    let flight = long_recording::flight(120);
    let tiled = long_recording::write_tiled(&path, &flight, 120.0, 1800.0);
    drop(flight);
    let hours = (tiled.span.1 - tiled.span.0) / 3600.0;

    // Every downlink token in the file, counted by streaming it.
    let mut reader = RecordReader::open(&path).expect("opens");
    let mut decoder = Decoder::downlink();
    let mut tokens = 0usize;
    while let Some(r) = reader.next_record().expect("reads") {
        if r.dir == hexa_gcs::recording::Direction::Rx {
            decoder.feed(&r.bytes, |t| tokens += usize::from(t.is_ok()));
        }
    }
    drop(reader);

    let mut station = Station::new();
    let before = counting_alloc::live();
    counting_alloc::reset_peak();
    let session = ReplaySession::open(&path, &mut station).expect("opens");
    let held = counting_alloc::live().saturating_sub(before);
    let peak = counting_alloc::peak().saturating_sub(before);

    let budget = BUDGET_PER_HOUR * hours;
    println!(
        "{:.2} h, {} MB file, {tokens} values: held {:.1} MB ({:.1} MB/h; store {:.1} MB, checkpoints {:.2} MB), peak {:.1} MB; budget {:.1} MB",
        hours,
        tiled.bytes / 1_000_000,
        held as f64 / 1e6,
        held as f64 / 1e6 / hours,
        station.store.bytes() as f64 / 1e6,
        session.bytes() as f64 / 1e6,
        peak as f64 / 1e6,
        budget / 1e6
    );
    // Every value is there: nothing was dropped to fit.
    assert_eq!(station.store.total_samples(), tokens);
    // The downlink carries some 685 values a second at 115200 baud (PERFORMANCE.md's
    // store figures): far fewer would mean the file is not full telemetry.
    assert!(
        tokens as f64 > 500.0 * 1800.0,
        "{tokens}: not full telemetry"
    );
    assert!((held as f64) <= budget, "held {held} B > {budget} B");
    assert!((peak as f64) <= budget, "peak {peak} B > {budget} B");
}
