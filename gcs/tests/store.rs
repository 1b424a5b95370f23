//! The telemetry store: decimation keeps every extreme; memory stays within budget.

use hexa_gcs::store::{Series, TelemetryStore};
use hexa_protocol::TokenId;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every column's min and max are exactly the min and max of the samples in it,
    /// so no spike is ever lost, and no column shows a value that was not there.
    #[test]
    fn decimation_keeps_every_min_and_max(
        values in proptest::collection::vec(-1000.0f32..1000.0, 1..20_000),
        columns in 1usize..400,
        start in 0.0f64..1.0,
        span in 0.01f64..1.2,
    ) {
        let mut s = Series::new(1 << 20);
        let n = values.len();
        for (i, v) in values.iter().enumerate() {
            s.push(i as f64 / n as f64, *v);
        }
        // A sample's time is stored as an f32 offset from its chunk's start: within half
        // the offset's last bit of the time pushed (offsets here are under 1 s), and the
        // columns are exact on the times as stored.
        let stored: Vec<(f64, f32)> = s.iter().collect();
        prop_assert_eq!(stored.len(), n);
        for (i, (t, v)) in stored.iter().enumerate() {
            let pushed = i as f64 / n as f64;
            prop_assert!((t - pushed).abs() <= pushed * f64::from(f32::EPSILON) / 2.0 + 1e-15,
                "sample {} at {} stored at {}", i, pushed, t);
            prop_assert_eq!(*v, values[i]);
        }
        let (t0, t1) = (start, start + span);
        let cols = s.decimate(t0, t1, columns);
        let dt = (t1 - t0) / columns as f64;
        for c in &cols {
            let k = ((c.t - t0) / dt).floor() as usize;
            let a = t0 + dt * k as f64;
            let b = if k + 1 == columns { t1 + f64::EPSILON } else { a + dt };
            let inside: Vec<f32> = stored.iter()
                .filter(|(t, _)| *t >= a && *t < b)
                .map(|(_, v)| *v).collect();
            prop_assert!(!inside.is_empty());
            let min = inside.iter().copied().fold(f32::INFINITY, f32::min);
            let max = inside.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            prop_assert_eq!(c.min, min);
            prop_assert_eq!(c.max, max);
        }
        // Every sample in the window lands in some column.
        let in_window = stored.iter().filter(|(t, _)| *t >= t0 && *t <= t1).count();
        prop_assert!(in_window == 0 || !cols.is_empty());
        prop_assert!(cols.len() <= columns);
    }
}

#[test]
fn a_single_spike_survives_any_zoom() {
    let mut s = Series::new(1 << 22);
    for i in 0..3_600_000u32 {
        let v = if i == 1_234_567 { 99.0 } else { (i % 7) as f32 };
        s.push(f64::from(i) / 1000.0, v);
    }
    for columns in [10, 100, 1000] {
        let cols = s.decimate(0.0, 3600.0, columns);
        assert!(cols.iter().any(|c| c.max == 99.0), "{columns} columns");
        assert_eq!(cols.iter().map(|c| c.max).fold(0.0, f32::max), 99.0);
    }
}

#[test]
fn memory_per_point_and_an_hour_of_full_telemetry() {
    // What the vehicle sends at 115200 baud: every downlink token at its tier's rate
    // (30 Hz fast tiers, 10 Hz slower, 5 Hz slow, 1 Hz slowest) ≈ 550 tokens/s; this
    // uses 150 Hz for the 12 fastest series and 30 Hz for everything else to leave margin.
    let mut store = TelemetryStore::default();
    let fast: Vec<TokenId> = TokenId::on(hexa_protocol::Link::Downlink)
        .take(12)
        .collect();
    let rest: Vec<TokenId> = TokenId::on(hexa_protocol::Link::Downlink)
        .skip(12)
        .collect();
    let seconds = 3600u32;
    for k in 0..(seconds * 150) {
        let t = f64::from(k) / 150.0;
        for &id in &fast {
            store.record(t, id, (k % 1000) as i32);
        }
        if k % 5 == 0 {
            for &id in &rest {
                store.record(t, id, id.entry().min);
            }
        }
    }
    let points = store.total_samples();
    let bytes = store.bytes();
    let per_point = bytes as f64 / points as f64;
    println!(
        "{points} points, {:.1} MB, {per_point:.2} bytes/point",
        bytes as f64 / 1e6
    );
    // An f32 value and an f32 time offset (8 bytes), the min/max summaries (8 bytes per
    // 16 and per 256 samples: 0.53) and the chunks' own headers (issue 33: it was
    // about 100 bytes in the window, with f64 times).
    assert!(per_point < 9.0, "{per_point} bytes per point");
    assert!(bytes < 200_000_000, "{bytes} bytes for an hour");
}

#[test]
fn latest_values_and_commands_share_the_time_axis() {
    let mut store = TelemetryStore::default();
    store.record(1.0, TokenId::EstRoll, 1250);
    store.record_command(1.5, TokenId::TakeOff, 1);
    store.record(2.0, TokenId::EstRoll, -50);
    assert_eq!(store.latest(TokenId::EstRoll), Some((2.0, -50)));
    assert_eq!(store.latest_physical(TokenId::EstRoll), Some(-0.5));
    assert_eq!(store.commands()[0].t, 1.5);
    let s: Vec<(f64, f32)> = store.series(TokenId::EstRoll).iter().collect();
    assert_eq!(s, vec![(1.0, 12.5), (2.0, -0.5)]);
    // A clock that steps back does not break the order.
    store.record(1.9, TokenId::EstRoll, 0);
    assert_eq!(store.series(TokenId::EstRoll).last(), Some((2.0, 0.0)));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The frame-to-frame cache gives exactly what a fresh computation gives, while
    /// samples keep arriving and the window follows the clock.
    #[test]
    fn cached_columns_equal_fresh_ones(
        values in proptest::collection::vec(-100.0f32..100.0, 50..3000),
        rate in 10.0f64..300.0,
        window in 0.5f64..20.0,
        columns in 5usize..300,
        frames in 2usize..30,
    ) {
        let mut s = Series::new(1 << 20);
        let mut cache = hexa_gcs::store::ColumnCache::default();
        let per_frame = values.len() / frames + 1;
        let mut fed = 0;
        for _ in 0..frames {
            for v in values.iter().skip(fed).take(per_frame) {
                s.push(fed as f64 / rate, *v);
                fed += 1;
            }
            let now = fed as f64 / rate;
            let cached = s.decimate_cached(&mut cache, now - window, now, columns);
            let fresh = s.decimate_cached(&mut hexa_gcs::store::ColumnCache::default(), now - window, now, columns);
            prop_assert_eq!(&cached, &fresh);
            // And every column is the true min/max of its aligned bucket.
            let dt = window / columns as f64;
            for c in &fresh {
                let k = (c.t / dt).floor();
                let (a, b) = (k * dt, (k + 1.0) * dt);
                let inside: Vec<f32> = s.iter().filter(|(t, _)| *t >= a && *t < b).map(|(_, v)| v).collect();
                prop_assert!(!inside.is_empty());
                prop_assert_eq!(c.min, inside.iter().copied().fold(f32::INFINITY, f32::min));
                prop_assert_eq!(c.max, inside.iter().copied().fold(f32::NEG_INFINITY, f32::max));
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A store rewound to a mark holds exactly what a store fed only up to the mark
    /// holds, wherever the mark falls in its chunks and blocks (a replay going back).
    #[test]
    fn a_rewound_store_equals_one_fed_up_to_the_mark(
        n in 1usize..12_000,
        cut in 0.0f64..1.0,
        seed in any::<u64>(),
    ) {
        let ids = [TokenId::GyroX, TokenId::Clock, TokenId::EstRoll];
        let at = ((n as f64) * cut) as usize;
        let mut full = TelemetryStore::default();
        let mut prefix = TelemetryStore::default();
        let mut mark = None;
        let mut x = seed | 1;
        for k in 0..n {
            if k == at {
                mark = Some(full.mark());
            }
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let id = ids[(x % 3) as usize];
            let t = k as f64 * 0.004 + 1000.0;
            let v = (x >> 40) as i32 % 2000 - 1000;
            full.record(t, id, v);
            if k % 97 == 0 {
                full.record_command(t, TokenId::TakeOff, 1);
            }
            if k < at {
                prefix.record(t, id, v);
                if k % 97 == 0 {
                    prefix.record_command(t, TokenId::TakeOff, 1);
                }
            }
        }
        let mark = mark.unwrap_or_else(|| full.mark());
        if at >= n {
            prefix = full.clone();
        }
        prop_assert!(full.rewind(&mark));
        for id in ids {
            let a: Vec<(f64, f32)> = full.series(id).iter().collect();
            let b: Vec<(f64, f32)> = prefix.series(id).iter().collect();
            prop_assert_eq!(a, b);
            prop_assert_eq!(full.latest(id), prefix.latest(id));
            prop_assert_eq!(full.cycle_of_latest(id), prefix.cycle_of_latest(id));
            // The summaries were cut too: every zoom's min/max is the prefix's.
            for columns in [1, 7, 300] {
                prop_assert_eq!(
                    full.series(id).decimate(1000.0, 1000.0 + n as f64 * 0.004, columns),
                    prefix.series(id).decimate(1000.0, 1000.0 + n as f64 * 0.004, columns)
                );
            }
        }
        prop_assert_eq!(full.commands(), prefix.commands());
        // Pushing on after the rewind is pushing on the prefix.
        full.record(2000.0, TokenId::GyroX, 7);
        prefix.record(2000.0, TokenId::GyroX, 7);
        let a: Vec<(f64, f32)> = full.series(TokenId::GyroX).iter().collect();
        let b: Vec<(f64, f32)> = prefix.series(TokenId::GyroX).iter().collect();
        prop_assert_eq!(a, b);
    }
}

/// A mark from before the store dropped samples at its cap cannot be rewound to: the
/// store says so and empties itself (the replay then reads its file from the start).
#[test]
fn a_mark_older_than_what_the_cap_kept_is_refused() {
    let mut store = TelemetryStore::with_cap(8192);
    store.record(0.0, TokenId::GyroX, 1);
    let early = store.mark();
    for k in 1..20_000 {
        store.record(f64::from(k) * 0.01, TokenId::GyroX, k);
    }
    assert!(store.series(TokenId::GyroX).dropped() > 0);
    let recent = store.mark();
    let held = store.series(TokenId::GyroX).len();
    store.record(500.0, TokenId::GyroX, 3);
    assert!(store.rewind(&recent));
    assert_eq!(store.series(TokenId::GyroX).len(), held);
    let (t, _) = store.series(TokenId::GyroX).last().expect("samples");
    assert!((t - 199.99).abs() < 1e-4, "{t}");
    assert!(!store.rewind(&early));
    assert_eq!(store.total_samples(), 0);
}

proptest! {
    /// `iter_from(t)` is the full history from the sample a view at `t` starts with: the
    /// first exactly at `t`, else the last before it — across chunks and repeated times.
    #[test]
    fn iter_from_starts_with_the_state_at_t(
        steps in proptest::collection::vec(0u8..4, 1..9000),
        at in -1.0f64..40.0,
        exact in any::<bool>(),
        pick in any::<proptest::sample::Index>(),
    ) {
        let mut s = Series::new(1 << 20);
        let mut t = 0.0;
        for (k, d) in steps.iter().enumerate() {
            t += f64::from(*d) * 0.002;
            s.push(t, k as f32);
        }
        let all: Vec<(f64, f32)> = s.iter().collect();
        // Half the cases start exactly at a stored time (repeated ones among them).
        let at = if exact { all[pick.index(all.len())].0 } else { at };
        // The first sample exactly at `at`, else the last one before it, else the first.
        let start = all
            .iter()
            .position(|(ts, _)| *ts == at)
            .or_else(|| all.iter().rposition(|(ts, _)| *ts < at))
            .unwrap_or(0);
        let got: Vec<(f64, f32)> = s.iter_from(at).collect();
        prop_assert_eq!(&got[..], &all[start..]);
    }
}
