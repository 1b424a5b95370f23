//! Hours of telemetry (issue 33): a flight tiled into recordings of 1, 4 and 8 hours,
//! then opened as the window's replay opens them, and exported to CSV — each beside the
//! way the station did it before (the whole file read into memory first), in the same
//! run. Memory is the allocator's count (bytes live, and the peak); time is wall clock.
//!
//! `cargo bench -p hexa-gcs --bench long_recording [-- HOURS…]` (default 1 4 8).
//! With `HEXA_LONG_RECORDING_DIR=DIR` the recordings are written there and kept (to
//! open them in the window: `hexa-gcs --replay DIR/8h.hexarec`).

#[path = "../tests/support/long_recording.rs"]
mod long_recording;

#[path = "../tests/support/counting_alloc.rs"]
mod counting_alloc;

use std::time::Instant;

use hexa_gcs::recording::{RecordReader, Recording};
use hexa_gcs::replay::{ReplaySession, replay_all};
use hexa_gcs::station::Station;

#[global_allocator]
static ALLOCATOR: counting_alloc::Counting = counting_alloc::Counting;

/// Run `f`; its wall time, s, the bytes it left allocated and its peak above the start.
fn measure<T>(f: impl FnOnce() -> T) -> (T, f64, f64, f64) {
    let before = counting_alloc::live();
    counting_alloc::reset_peak();
    let start = Instant::now();
    let out = f();
    let secs = start.elapsed().as_secs_f64();
    let held = counting_alloc::live().saturating_sub(before) as f64 / 1e6;
    let peak = counting_alloc::peak().saturating_sub(before) as f64 / 1e6;
    (out, secs, held, peak)
}

fn main() -> anyhow::Result<()> {
    let hours: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let hours = if hours.is_empty() {
        vec![1.0, 4.0, 8.0]
    } else {
        hours
    };
    let kept = std::env::var_os("HEXA_LONG_RECORDING_DIR").map(std::path::PathBuf::from);
    let dir = kept.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("hexa-long-recording-{}", std::process::id()))
    });
    std::fs::create_dir_all(&dir)?;
    let flight = long_recording::flight(600);
    println!(
        "| recording | file | open: streamed (held, peak) | open: read whole first (held, peak) | seek back 1 h | export CSV: streamed (peak) | export: read whole first (peak) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for h in hours {
        let path = dir.join(format!("{h}h.hexarec"));
        let _ = std::fs::remove_file(&path);
        let tiled = long_recording::write_tiled(&path, &flight, 600.0, h * 3600.0);

        let ((session, station), open_s, open_held, open_peak) = measure(|| {
            let mut station = Station::new();
            let session = ReplaySession::open(&path, &mut station);
            (session, station)
        });
        let mut session = session?;
        let mut station = station;
        // Back an hour and a second from the end: just short of a checkpoint (they fall
        // on whole five minutes here), so the seek reads the most it can, 299 s.
        let (_, seek_s, _, _) = measure(|| {
            let (_, end) = session.span();
            session.seek(&mut station, end - 3601.0);
        });
        drop((session, station));

        // Before: the file read into memory, then replayed (the station's store as now).
        let (whole, whole_s, whole_held, whole_peak) = measure(|| {
            let rec = Recording::open(&path);
            let mut station = Station::new();
            if let Ok(rec) = &rec {
                replay_all(&mut station, rec);
            }
            (rec, station)
        });
        drop(whole);

        // Each export twice, in the order A B B A (the second write of a file costs
        // differently from the first); the faster of each pair is reported.
        let csv = dir.join(format!("{h}h.csv"));
        let streamed = || {
            measure(|| -> anyhow::Result<u64> {
                let mut records = RecordReader::open(&path)?;
                let out =
                    std::io::BufWriter::with_capacity(256 * 1024, std::fs::File::create(&csv)?);
                hexa_gcs::export::write_csv(&mut records, out)
            })
        };
        let whole = || {
            measure(|| -> anyhow::Result<u64> {
                let rec = Recording::open(&path)?;
                let out =
                    std::io::BufWriter::with_capacity(256 * 1024, std::fs::File::create(&csv)?);
                hexa_gcs::export::write_csv(&mut rec.records.iter(), out)
            })
        };
        let (rows, a1, _, export_peak) = streamed();
        let (rows_whole, b1, _, export_whole_peak) = whole();
        let (_, b2, _, _) = whole();
        let (_, a2, _, _) = streamed();
        let (export_s, export_whole_s) = (a1.min(a2), b1.min(b2));
        let rows = rows?;
        anyhow::ensure!(rows_whole? == rows, "the two exports differ");
        println!(
            "| {h} h | {:.0} MB | {open_s:.2} s ({open_held:.0} MB, {open_peak:.0} MB) | {whole_s:.2} s ({whole_held:.0} MB, {whole_peak:.0} MB) | {seek_s:.3} s | {export_s:.2} s ({export_peak:.1} MB) | {export_whole_s:.2} s ({export_whole_peak:.0} MB) |",
            tiled.bytes as f64 / 1e6
        );
        if kept.is_none() {
            let _ = std::fs::remove_file(&path);
        }
        let _ = std::fs::remove_file(&csv);
    }
    Ok(())
}
