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
        let (t0, t1) = (start, start + span);
        let cols = s.decimate(t0, t1, columns);
        let dt = (t1 - t0) / columns as f64;
        for c in &cols {
            let k = ((c.t - t0) / dt).floor() as usize;
            let a = t0 + dt * k as f64;
            let b = if k + 1 == columns { t1 + f64::EPSILON } else { a + dt };
            let inside: Vec<f32> = values.iter().enumerate()
                .filter(|(i, _)| { let t = *i as f64 / n as f64; t >= a && t < b })
                .map(|(_, v)| *v).collect();
            prop_assert!(!inside.is_empty());
            let min = inside.iter().copied().fold(f32::INFINITY, f32::min);
            let max = inside.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            prop_assert_eq!(c.min, min);
            prop_assert_eq!(c.max, max);
        }
        // Every sample in the window lands in some column.
        let in_window = (0..n).filter(|i| { let t = *i as f64 / n as f64; t >= t0 && t <= t1 }).count();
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
    assert!(per_point < 14.0, "{per_point} bytes per point");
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
