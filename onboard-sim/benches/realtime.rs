//! Real-time factor of a headless run with every sensor and noise source on.
//!
//! `cargo bench -p hexa-sim --bench realtime`:
//! - `simulate_1s_hover_all_noise` / `simulate_1s_on_ground`: one iteration simulates one
//!   second of position-hold flight (plant at 1 kHz, both IMUs, magnetometer, ultrasonic,
//!   camera, battery, firmware loops) or of standing; real-time factor = 1 s / time per
//!   iteration. These and the mission below use the detection-model camera
//!   (`--camera model`), as every figure before issue 15 did.
//! - `simulate_1s_hover_rendered_camera`: the same second of hover with the default
//!   camera: 30 rendered 640×480 RGB-D frames, each through the onboard vision pipeline
//!   (issue 15's goal: ≥ 20× real time); `…_cpu`: the same timed by the thread's CPU
//!   clock, so that other processes on a shared machine do not count.
//! - `run_600s_mission_with_csv`: what `hexa-sim run --script
//!   assets/scenarios/mission_600s.txt --out FILE --seed 1` does — a fresh vehicle, the
//!   ten-minute script, 60 000 CSV rows through a `BufWriter` to a file; real-time factor =
//!   600 s / time per iteration.
//! - `run_600s_mission_with_csv_cpu`: the same, timed by the thread's CPU clock
//!   (user + kernel time of the run, file writes included) instead of the wall clock, so
//!   that the other processes on a shared machine do not count; compare the two.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::params::CameraMode;
use hexa_sim::{Vehicle, VehicleConfig, script};

const MISSION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../assets/scenarios/mission_600s.txt"
);

/// The default vehicle with the detection-model camera.
fn model_camera() -> VehicleConfig {
    let mut config = VehicleConfig::default();
    config.sensors.camera = CameraMode::Model;
    config
}

fn hovering(config: &VehicleConfig) -> Vehicle {
    let mut v = Vehicle::new(config).expect("default parameters are valid");
    v.run_for(5.0);
    v.hold_behind_target(1.5, 1.0);
    v.run_for(10.0);
    v
}

fn bench(c: &mut Criterion) {
    let mut v = hovering(&model_camera());
    c.bench_function("simulate_1s_hover_all_noise", |b| {
        b.iter(|| {
            v.run_for(1.0);
            black_box(v.truth())
        })
    });
    let mut rendered = hovering(&VehicleConfig::default());
    c.bench_function("simulate_1s_hover_rendered_camera", |b| {
        b.iter(|| {
            rendered.run_for(1.0);
            black_box(rendered.truth())
        })
    });
    c.bench_function("simulate_1s_hover_rendered_camera_cpu", |b| {
        b.iter_custom(|iters| {
            cpu_clock::cpu_timed(iters, || {
                rendered.run_for(1.0);
                black_box(rendered.truth());
            })
        })
    });
    let mut ground = Vehicle::new(&model_camera()).expect("default parameters are valid");
    c.bench_function("simulate_1s_on_ground", |b| {
        b.iter(|| {
            ground.run_for(1.0);
            black_box(ground.truth())
        })
    });

    let lines = script::parse_file(std::path::Path::new(MISSION)).expect("the 600 s mission");
    let out = std::env::temp_dir().join(format!("hexa-bench-mission-{}.csv", std::process::id()));
    let config = VehicleConfig {
        seed: 1,
        ..model_camera()
    };
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("run_600s_mission_with_csv", |b| {
        b.iter(|| {
            let mut vehicle = Vehicle::new(&config).expect("default parameters are valid");
            let file = std::fs::File::create(&out).expect("temporary CSV");
            let summary = script::run(&mut vehicle, &lines, std::io::BufWriter::new(file))
                .expect("the mission runs");
            assert_eq!(summary.rows, 60_000, "one row per 10 ms for 600 s");
            black_box(summary)
        })
    });
    group.bench_function("run_600s_mission_with_csv_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for _ in 0..iters {
                let mut vehicle = Vehicle::new(&config).expect("default parameters are valid");
                let file = std::fs::File::create(&out).expect("temporary CSV");
                let summary = script::run(&mut vehicle, &lines, std::io::BufWriter::new(file))
                    .expect("the mission runs");
                black_box(summary);
            }
            thread_cpu_time().saturating_sub(start)
        })
    });
    group.finish();
    let _ = std::fs::remove_file(&out);
}

#[path = "support/cpu_clock.rs"]
mod cpu_clock;
use cpu_clock::thread_cpu_time;

criterion_group!(benches, bench);
criterion_main!(benches);
