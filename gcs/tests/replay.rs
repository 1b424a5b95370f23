//! A replay streams its file and goes back in time from checkpoints (issue 33): after
//! any seek, forward or back, the station holds exactly what replaying the recording
//! from its start to that time gives.
#![cfg(feature = "simulator")]

#[path = "support/long_recording.rs"]
mod long_recording;

use hexa_gcs::recording::{Recording, Tail};
use hexa_gcs::replay::{CHECKPOINT_EVERY_S, Player, REPLAY_CAP_SAMPLES, ReplaySession};
use hexa_gcs::station::Station;
use hexa_gcs::store::TelemetryStore;
use hexa_protocol::{Link, TokenId};

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hexa-replay-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("long.hexarec");
    let _ = std::fs::remove_file(&path);
    path
}

/// What the panels read: every series, the commands, the console, the latest values,
/// the link's counters.
fn assert_same(replayed: &Station, reference: &Station, what: &str) {
    for id in TokenId::on(Link::Downlink) {
        let a: Vec<(f64, f32)> = replayed.store.series(id).iter().collect();
        let b: Vec<(f64, f32)> = reference.store.series(id).iter().collect();
        assert!(
            a == b,
            "{what}: {} differs ({} vs {} samples)",
            id.entry().name,
            a.len(),
            b.len()
        );
        assert_eq!(
            replayed.store.latest(id),
            reference.store.latest(id),
            "{what}: latest {}",
            id.entry().name
        );
    }
    assert_eq!(
        replayed.store.commands(),
        reference.store.commands(),
        "{what}: commands"
    );
    assert_eq!(
        replayed.store.gesture_commands(),
        reference.store.gesture_commands(),
        "{what}"
    );
    assert_eq!(replayed.console, reference.console, "{what}: console");
    assert_eq!(
        replayed.quality.counters, reference.quality.counters,
        "{what}: counters"
    );
    assert_eq!(
        replayed.quality.tokens_per_s(),
        reference.quality.tokens_per_s(),
        "{what}: rate"
    );
    assert_eq!(replayed.gestures, reference.gestures, "{what}: gestures");
}

fn reference_at(rec: &Recording, t: f64) -> Station {
    let mut s = Station::new();
    s.store = TelemetryStore::with_cap(REPLAY_CAP_SAMPLES);
    Player::new(rec).advance_to(&mut s, t);
    s
}

#[test]
fn every_seek_gives_what_a_replay_from_the_start_gives() {
    let path = temp("seek");
    let flight = long_recording::flight(100);
    // Twelve minutes: checkpoints at the start and every five minutes after.
    let tiled = long_recording::write_tiled(&path, &flight, 100.0, 720.0);
    let rec = Recording::open(&path).expect("reads back");
    assert_eq!(rec.records.len() as u64, tiled.records);

    let mut station = Station::new();
    let mut session = ReplaySession::open(&path, &mut station).expect("opens");
    assert_eq!(session.span(), tiled.span);
    assert_eq!(session.tail(), &Tail::Clean);
    assert_eq!(session.position, tiled.span.1);
    let expected_checkpoints = 1 + ((tiled.span.1 - tiled.span.0) / CHECKPOINT_EVERY_S) as usize;
    assert_eq!(session.checkpoints(), expected_checkpoints);
    assert_same(&station, &reference_at(&rec, f64::INFINITY), "opened");

    // Back across checkpoints, forward, back to the start, back within one interval,
    // and to a time between two records.
    for t in [430.0, 125.5, 655.0, 0.0, 610.0, 300.0, 299.9995, 720.0] {
        session.seek(&mut station, t);
        assert_eq!(session.position, t.clamp(tiled.span.0, tiled.span.1));
        assert_same(&station, &reference_at(&rec, t), &format!("seek to {t} s"));
    }
    // A seek back really forgot what came after it.
    session.seek(&mut station, 200.0);
    let last = station.store.last_time().expect("telemetry before 200 s");
    assert!(last <= 200.0 && last > 199.0, "{last}");
    // Playing on from there reaches the end again.
    session.playing = true;
    for _ in 0..100 {
        session.tick(&mut station, 1.0 / 60.0 * 600.0);
    }
    assert!(!session.playing);
    assert_same(
        &station,
        &reference_at(&rec, f64::INFINITY),
        "played to the end",
    );
}

#[test]
fn a_cut_file_replays_to_its_last_complete_record_and_a_stranger_is_refused() {
    let path = temp("cut");
    let flight = long_recording::flight(20);
    long_recording::write_tiled(&path, &flight, 20.0, 20.0);
    let data = std::fs::read(&path).expect("read");
    let cut = path.with_file_name("cut.hexarec");
    std::fs::write(&cut, &data[..data.len() - 5]).expect("write");
    let rec = Recording::open(&cut).expect("reads");
    let mut station = Station::new();
    let session = ReplaySession::open(&cut, &mut station).expect("opens");
    assert!(
        matches!(session.tail(), Tail::Truncated { .. }),
        "{:?}",
        session.tail()
    );
    assert_eq!(
        session.span().1,
        rec.records.last().map(|r| r.t).expect("records")
    );
    assert_same(&station, &reference_at(&rec, f64::INFINITY), "cut");

    let stranger = path.with_file_name("stranger.hexarec");
    std::fs::write(&stranger, b"PK\x03\x04 not a recording").expect("write");
    let mut untouched = Station::new();
    let err = ReplaySession::open(&stranger, &mut untouched)
        .err()
        .expect("refused");
    assert!(err.to_string().contains("not a Hexa recording"), "{err}");
    assert_eq!(untouched.store.total_samples(), 0);
}
