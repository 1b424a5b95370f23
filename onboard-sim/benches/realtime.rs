//! Real-time factor of a headless run with every sensor and noise source on.
//!
//! `cargo bench -p hexa-sim --bench realtime`: one iteration simulates one second of
//! position-hold flight (plant at 1 kHz, both IMUs, magnetometer, ultrasonic, camera,
//! battery, firmware loops); real-time factor = 1 s / time per iteration.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::{Vehicle, VehicleConfig};

fn bench(c: &mut Criterion) {
    let mut v = Vehicle::new(&VehicleConfig::default()).expect("default parameters are valid");
    v.run_for(5.0);
    v.hold_behind_target(1.5, 1.0);
    v.run_for(10.0);
    c.bench_function("simulate_1s_hover_all_noise", |b| {
        b.iter(|| {
            v.run_for(1.0);
            black_box(v.truth())
        })
    });
    let mut ground = Vehicle::new(&VehicleConfig::default()).expect("default parameters are valid");
    c.bench_function("simulate_1s_on_ground", |b| {
        b.iter(|| {
            ground.run_for(1.0);
            black_box(ground.truth())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
