//! The plant's camera: one 640×480 RGB-D frame of the flight scene, against the naive
//! per-pixel ray-cast of the same scene (`support/naive_camera.rs`) in the same run.
//!
//! `cargo bench -p hexa-sim --bench camera`:
//! - `render_flight_scene`: the renderer as the simulator runs it — hold pose 1.5 m
//!   behind the target, all noise, holes and light swing on, no blur (slow body rate).
//! - `render_flight_scene_blurred`: the same at a 2 rad/s yaw rate (blur drawn).
//! - `render_clean`: the geometry alone (no noise, no holes).
//! - `naive_raycast_flight_scene`: the baseline, with its normal draws per pixel.
//! - `naive_raycast_clean`: the baseline without noise.
//!
//! Budget: issue 15's 20× real time with the rendered camera leaves 1.6 ms a frame for
//! the renderer and the pipeline together (docs/PERFORMANCE.md). Every figure is timed
//! by the thread's CPU clock (`CLOCK_THREAD_CPUTIME_ID`), not the wall clock, so that the other
//! processes on a shared machine do not count.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::hal::RgbdFrame;
use hexa_sim::plant::camera::{CameraPose, CameraRenderer, CameraSceneParams};
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[path = "support/cpu_clock.rs"]
mod cpu_clock;
#[path = "support/naive_camera.rs"]
mod naive_camera;
use cpu_clock::cpu_timed;

fn hold_pose(yaw_rate: f64) -> CameraPose {
    CameraPose {
        position: Vector3::new(0.0, 0.0, -1.0),
        attitude: UnitQuaternion::from_euler_angles(0.01, -0.02, 0.05),
        body_rate: Vector3::new(0.0, 0.0, yaw_rate),
    }
}

fn bench(c: &mut Criterion) {
    let target = Vector3::new(1.5, 0.0, -1.0);
    let params = CameraSceneParams::default();
    let mut cam = CameraRenderer::new(&params, 1).expect("the flight scene is valid");
    let mut clean =
        CameraRenderer::new(&CameraSceneParams::clean(), 1).expect("the clean scene is valid");
    let mut blurred = cam.clone();
    let mut frame = RgbdFrame::kinect();
    let mut t = 0.0;
    for (name, cam, rate) in [
        ("render_flight_scene", &mut cam, 0.1),
        ("render_flight_scene_blurred", &mut blurred, 2.0),
        ("render_clean", &mut clean, 0.0),
    ] {
        let pose = hold_pose(rate);
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                cpu_timed(iters, || {
                    t += 1.0 / 30.0;
                    black_box(cam.render(&pose, target, t, &mut frame));
                })
            })
        });
    }
    let scene = cam.scene().clone();
    let noise = naive_camera::NaiveNoise {
        rgb_sigma_levels: params.rgb_noise_sigma * 255.0,
        depth_frac: params.depth_noise_frac,
        hole_fraction: params.random_hole_fraction,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pose = hold_pose(0.1);
    c.bench_function("naive_raycast_flight_scene", |b| {
        b.iter_custom(|iters| {
            cpu_timed(iters, || {
                let noise = Some((&noise, &mut rng));
                naive_camera::render(&scene, &pose, &target, 1.0, noise, &mut frame);
                black_box(frame.depth_mm[0]);
            })
        })
    });
    c.bench_function("naive_raycast_clean", |b| {
        b.iter_custom(|iters| {
            cpu_timed(iters, || {
                naive_camera::render(&scene, &pose, &target, 1.0, None, &mut frame);
                black_box(frame.depth_mm[0]);
            })
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
