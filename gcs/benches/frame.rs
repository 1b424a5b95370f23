//! CPU time per frame of the main window (layout + tessellation, headless) with
//! 12 series × 1 h at 150 Hz in the store, against the same with 10 s, the plots
//! showing the whole hour; and the store's memory after an hour of full telemetry.
//!
//! `cargo bench -p hexa-gcs --bench frame`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_gcs::app::StationApp;
use hexa_gcs::station::Station;
use hexa_protocol::TokenId;

const SERIES: [TokenId; 12] = [
    TokenId::EstRoll,
    TokenId::EstPitch,
    TokenId::EstYaw,
    TokenId::RefRoll,
    TokenId::RefPitch,
    TokenId::RefYaw,
    TokenId::GyroX,
    TokenId::GyroY,
    TokenId::GyroZ,
    TokenId::AccelX,
    TokenId::AccelY,
    TokenId::AccelZ,
];

fn app_with(seconds: f64) -> StationApp {
    let mut station = Station::new();
    let n = (seconds * 150.0) as u32;
    for k in 0..n {
        let t = f64::from(k) / 150.0;
        for (i, &id) in SERIES.iter().enumerate() {
            let v = ((t * 0.7 + i as f64).sin() * 3000.0) as i32 + (k % 17) as i32;
            station.store.record(t, id, v);
        }
    }
    let mut app = StationApp::new(station);
    app.fixed_now = Some(seconds);
    app.tabs.plots.view.window_s = seconds.max(10.0);
    app.tabs.plots.view.paused_at = Some(seconds);
    app
}

fn frame(ctx: &egui::Context, app: &mut StationApp) -> usize {
    app.headless_frame(ctx, egui::vec2(1600.0, 1000.0)).len()
}

fn bench(c: &mut Criterion) {
    let mut short = app_with(10.0);
    let mut long = app_with(3600.0);
    let ctx_short = egui::Context::default();
    let ctx_long = egui::Context::default();
    // Warm up fonts and layout caches.
    for _ in 0..3 {
        frame(&ctx_short, &mut short);
        frame(&ctx_long, &mut long);
    }
    let mut g = c.benchmark_group("frame");
    g.bench_function("store_10s", |b| {
        b.iter(|| black_box(frame(&ctx_short, &mut short)))
    });
    g.bench_function("store_1h", |b| {
        b.iter(|| black_box(frame(&ctx_long, &mut long)))
    });
    // Live: each frame 1/30 s later, with the samples that arrived meanwhile, the
    // window following the clock.
    let mut live = app_with(3600.0);
    live.tabs.plots.view.paused_at = None;
    let ctx_live = egui::Context::default();
    let mut k: u32 = 3600 * 150;
    let mut live_frame = |app: &mut StationApp| {
        for _ in 0..5 {
            let t = f64::from(k) / 150.0;
            for &id in &SERIES {
                app.core().station.store.record(t, id, (k % 1000) as i32);
            }
            k += 1;
        }
        app.fixed_now = Some(f64::from(k) / 150.0);
        frame(&ctx_live, app)
    };
    live.tabs.plots.view.window_s = 3600.0;
    for _ in 0..3 {
        live_frame(&mut live);
    }
    g.bench_function("store_1h_following", |b| {
        b.iter(|| black_box(live_frame(&mut live)))
    });
    g.finish();

    // p95 over plain repeated frames, which criterion's summary does not give.
    for (name, ctx, app) in [
        ("10 s", &ctx_short, &mut short),
        ("1 h", &ctx_long, &mut long),
    ] {
        let mut times: Vec<f64> = (0..200)
            .map(|_| {
                let t = std::time::Instant::now();
                black_box(frame(ctx, app));
                t.elapsed().as_secs_f64() * 1000.0
            })
            .collect();
        times.sort_by(f64::total_cmp);
        eprintln!(
            "frame with {name} in the store: p50 {:.2} ms, p95 {:.2} ms",
            times[100], times[190]
        );
    }
    let hour = app_with(3600.0);
    let core = hour.core();
    eprintln!(
        "store after 1 h of 12 series at 150 Hz: {} samples, {:.1} MB",
        core.station.store.total_samples(),
        core.station.store.bytes() as f64 / 1e6
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
