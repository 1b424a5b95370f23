//! The colour-target pipeline per 640×480 frame, one core, each stage beside a baseline
//! measured in the same run.
//!
//! `cargo bench -p hexa-sim --bench vision`:
//! - `threshold/packed` vs `threshold/float_reference`: RGB → HSV → three thresholds →
//!   AND, ours (exact integers, no division, 16 pixels a step on AVX2, into the packed
//!   mask) vs the straightforward `f64` formula into a byte mask; `threshold/
//!   packed_portable` is the same integer formula by the portable loop, so the AVX2
//!   lanes' gain stands apart from the formula's;
//! - `morphology/packed` vs `morphology/imageproc`: opening then closing, 3×3, on the
//!   packed mask (copied in first) vs on a byte image; `morphology/unpack` is what the
//!   station's Camera panel costs on top, once a frame it shows;
//! - `blobs/runs` vs `blobs/imageproc`: 8-connected components and the largest one's
//!   area (imageproc labels per pixel; its areas take one more pass);
//! - `pipeline/ours` vs `pipeline/baseline`: the whole frame (threshold, morphology,
//!   blobs, depth mean), ours vs float threshold + imageproc morphology and labelling;
//!   `pipeline/*_rendered_frame`: the same on the plant renderer's frame at the hold
//!   (clutter, noise, holes), what the vehicle runs 30 times a second.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::hal::{DEPTH_MAX_MM, DEPTH_MIN_MM, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame};
use hexa_sim::onboard::vision_pipeline::{
    ColourThresholds, Pipeline, VisionConfig, blobs::Labeller, hsv, morphology::BitMask,
    morphology::Morphology,
};
use hexa_sim::plant::camera::{CameraPose, CameraRenderer, CameraSceneParams};
use image::{GrayImage, Luma};
use imageproc::distance_transform::Norm;
use imageproc::region_labelling::{Connectivity, connected_components};
use nalgebra::{UnitQuaternion, Vector3};

#[path = "../tests/support/scene.rs"]
mod scene;

const W: usize = FRAME_WIDTH;
const H: usize = FRAME_HEIGHT;

/// The baseline pipeline: float HSV, imageproc's open/close and labelling.
fn baseline(frame: &RgbdFrame, t: &ColourThresholds, mask: &mut [u8]) -> Option<(u32, f64)> {
    hsv::reference::threshold_into_f64(&frame.rgb, t, mask);
    let img = GrayImage::from_raw(W as u32, H as u32, mask.to_vec())?;
    let img = imageproc::morphology::close(
        &imageproc::morphology::open(&img, Norm::LInf, 1),
        Norm::LInf,
        1,
    );
    let labels = connected_components(&img, Connectivity::Eight, Luma([0u8]));
    let (label, area) = largest(&labels)?;
    let (mut sum, mut n) = (0u64, 0u64);
    for (l, &d) in labels.pixels().zip(&frame.depth_mm) {
        if l.0[0] == label && (DEPTH_MIN_MM..=DEPTH_MAX_MM).contains(&d) {
            sum += u64::from(d);
            n += 1;
        }
    }
    (n > 0).then(|| (area, sum as f64 / n as f64))
}

fn largest(labels: &image::ImageBuffer<Luma<u32>, Vec<u32>>) -> Option<(u32, u32)> {
    let mut areas = vec![0u32; 1];
    for p in labels.pixels() {
        let l = p.0[0] as usize;
        if l >= areas.len() {
            areas.resize(l + 1, 0);
        }
        areas[l] += 1;
    }
    areas
        .iter()
        .enumerate()
        .skip(1)
        .max_by_key(|&(_, a)| *a)
        .map(|(l, &a)| (l as u32, a))
}

fn bench(c: &mut Criterion) {
    let frame = scene::scene(&scene::Ball::red([2.0, 0.3, -0.1]), 7);
    let t = ColourThresholds::default();
    let mut mask = vec![0u8; W * H];

    let mut packed = BitMask::default();
    let mut g = c.benchmark_group("threshold");
    g.bench_function("packed", |b| {
        b.iter(|| hsv::threshold_packed(black_box(&frame.rgb), W, H, &t, &mut packed))
    });
    // The same integer formula by the portable loop: what the AVX2 lanes alone gain.
    g.bench_function("packed_portable", |b| {
        b.iter(|| hsv::threshold_packed_portable(black_box(&frame.rgb), W, H, &t, &mut packed))
    });
    g.bench_function("float_reference", |b| {
        b.iter(|| hsv::reference::threshold_into_f64(black_box(&frame.rgb), &t, &mut mask))
    });
    g.finish();

    hsv::threshold_into(&frame.rgb, &t, &mut mask);
    let mut thresholded = BitMask::default();
    hsv::threshold_packed(&frame.rgb, W, H, &t, &mut thresholded);
    let mut morph = Morphology::default();
    let mut unpacked = Vec::new();
    let mut g = c.benchmark_group("morphology");
    g.bench_function("packed", |b| {
        b.iter(|| {
            packed.copy_from(black_box(&thresholded));
            morph.open_close(&mut packed);
        })
    });
    g.bench_function("unpack", |b| {
        b.iter(|| black_box(&packed).unpack_into(&mut unpacked))
    });
    let img = GrayImage::from_raw(W as u32, H as u32, mask.clone()).expect("640×480 mask");
    g.bench_function("imageproc", |b| {
        b.iter(|| {
            imageproc::morphology::close(
                &imageproc::morphology::open(black_box(&img), Norm::LInf, 1),
                Norm::LInf,
                1,
            )
        })
    });
    g.finish();

    packed.copy_from(&thresholded);
    morph.open_close(&mut packed);
    let cleaned = GrayImage::from_raw(W as u32, H as u32, {
        packed.unpack_into(&mut unpacked);
        unpacked.clone()
    })
    .expect("640×480 mask");
    let mut labeller = Labeller::default();
    let mut g = c.benchmark_group("blobs");
    g.bench_function("runs", |b| {
        b.iter(|| {
            labeller
                .label(black_box(&packed))
                .iter()
                .map(|b| b.area)
                .max()
        })
    });
    g.bench_function("imageproc", |b| {
        b.iter(|| {
            largest(&connected_components(
                black_box(&cleaned),
                Connectivity::Eight,
                Luma([0u8]),
            ))
        })
    });
    g.finish();

    let mut pipeline = Pipeline::new(VisionConfig::default());
    let mut g = c.benchmark_group("pipeline");
    g.bench_function("ours", |b| b.iter(|| pipeline.process(black_box(&frame))));
    g.bench_function("baseline", |b| {
        b.iter(|| baseline(black_box(&frame), &t, &mut mask))
    });
    // The frame the vehicle sees at its hold, from the plant's renderer: the flight
    // scene with its clutter, noise, holes and the target 1.5 m ahead.
    let mut camera = CameraRenderer::new(&CameraSceneParams::default(), 1).expect("valid scene");
    let mut rendered = RgbdFrame::kinect();
    let pose = CameraPose {
        position: Vector3::new(0.0, 0.0, -1.0),
        attitude: UnitQuaternion::from_euler_angles(0.01, -0.02, 0.05),
        body_rate: Vector3::zeros(),
    };
    camera.render(&pose, Vector3::new(1.5, 0.0, -1.0), 0.0, &mut rendered);
    g.bench_function("ours_rendered_frame", |b| {
        b.iter(|| pipeline.process(black_box(&rendered)))
    });
    g.bench_function("baseline_rendered_frame", |b| {
        b.iter(|| baseline(black_box(&rendered), &t, &mut mask))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
