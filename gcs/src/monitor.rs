//! `hexa-gcs monitor`: a headless station — the same core as the window (connect,
//! heartbeats, record), a status line per second, a clean stop on Ctrl-C.

use std::io::Write;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::bridge::Bridge;
use crate::station::{LinkTarget, Station};
use crate::station_core::{CoreThread, Pacing, SharedCore, StationCore};

/// One status line: mode, battery, the vehicle's clock, link quality.
pub fn status_line(s: &Station, now: f64) -> String {
    let mode = s.mode().map_or("?", |m| m.name());
    let flags: Vec<&str> = s
        .failsafe()
        .map(|f| f.names().collect())
        .unwrap_or_default();
    let bat = s
        .battery_volts()
        .map_or("?".to_owned(), |v| format!("{v:.2} V"));
    // The vehicle's own clock (`tm`): beside `t=` it shows a vehicle that runs slow
    // (a flight controller behind the wall clock) or restarted.
    let vehicle_clock = s
        .vehicle_clock()
        .map_or("?".to_owned(), |v| format!("{v:.3} s"));
    let q = &s.quality;
    let c = q.counters;
    let silence = q
        .silence_s(now)
        .map_or("never".to_owned(), |t| format!("{:.1} s ago", t));
    // Only when something was: a full queue is a fault, not a steady figure.
    let drops = if q.drops.total() > 0 {
        format!(
            " queue-full-dropped(events={} commands={})",
            q.drops.events, q.drops.commands
        )
    } else {
        String::new()
    };
    format!(
        "t={now:.1} link={} mode={mode} flags={} battery={bat} vehicle_clock={vehicle_clock} rx={:.0} tok/s {:.0} B/s tx={:.0} B/s errors(syntax={} overflow={} checksum={} unknown={} range={}) heard={silence}{drops}",
        s.link_state_at(now).label(),
        if flags.is_empty() {
            "none".into()
        } else {
            flags.join("+")
        },
        q.tokens_per_s(),
        q.rx_bytes_per_s(),
        q.tx_bytes_per_s(),
        c.syntax,
        c.overflow,
        c.checksum,
        c.unknown,
        c.range,
    )
}

/// Run the station core on its own thread (as the window does) and print a status
/// line per second until Ctrl-C.
pub fn run(mut station: Station, target: LinkTarget, bridge: Option<Bridge>) -> anyhow::Result<()> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))?;
    station.connect(target);
    if let Some(p) = &station.recording_path {
        eprintln!("recording to {}", p.display());
    }
    let mut core = StationCore::new(station);
    core.bridge = bridge;
    // Diagnostic (docs/PERFORMANCE.md): HEXA_CORE_PACING=grid steps the core on its
    // 5 ms grid only, as before issue 31, to measure what waking it costs.
    let pacing = if std::env::var("HEXA_CORE_PACING").as_deref() == Ok("grid") {
        Pacing::GridOnly
    } else {
        Pacing::GridAndEvents
    };
    let core = CoreThread::spawn_paced(SharedCore::new(core), None, pacing)?;
    let mut next_line = 1.0;
    let out = std::io::stdout();
    while !stop.load(Ordering::Relaxed) {
        let line = {
            let c = core.shared().lock();
            let now = c.station.clock.now();
            (now >= next_line).then(|| {
                next_line += 1.0;
                let mut line = status_line(&c.station, now);
                if let Some(b) = &c.bridge {
                    line.push_str(" | ");
                    line.push_str(&b.status_line(now));
                }
                line
            })
        };
        if let Some(line) = line {
            let mut o = out.lock();
            writeln!(o, "{line}")?;
            o.flush()?;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    core.shared().lock().disconnect();
    drop(core);
    eprintln!("monitor stopped");
    Ok(())
}
