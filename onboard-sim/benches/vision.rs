//! The colour-target pipeline per 640×480 frame, one core, each stage beside a baseline
//! measured in the same run.
//!
//! `cargo bench -p hexa-sim --bench vision`:
//! - `threshold/exact_int` vs `threshold/float_reference`: RGB → HSV → three thresholds
//!   → AND, ours (no division) vs the straightforward `f64` formula;
//! - `morphology/packed` vs `morphology/imageproc`: opening then closing, 3×3 (ours
//!   includes packing the byte mask and unpacking the result for the station);
//! - `blobs/runs` vs `blobs/imageproc`: 8-connected components and the largest one's
//!   area (imageproc labels per pixel; its areas take one more pass);
//! - `pipeline/ours` vs `pipeline/baseline`: the whole frame (threshold, morphology,
//!   blobs, depth mean), ours vs float threshold + imageproc morphology and labelling.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::firmware::vision_pipeline::{
    ColourThresholds, Pipeline, VisionConfig, blobs::Labeller, hsv, morphology::BitMask,
    morphology::Morphology,
};
use hexa_sim::hal::{DEPTH_MAX_MM, DEPTH_MIN_MM, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame};
use image::{GrayImage, Luma};
use imageproc::distance_transform::Norm;
use imageproc::region_labelling::{Connectivity, connected_components};

#[path = "../tests/support/scene.rs"]
mod scene;

const W: usize = FRAME_WIDTH;
const H: usize = FRAME_HEIGHT;

/// The baseline pipeline: float HSV, imageproc's open/close and labelling.
fn baseline(frame: &RgbdFrame, t: &ColourThresholds, mask: &mut [u8]) -> Option<(u32, f64)> {
    hsv::reference::threshold_into_f64(&frame.rgb, t, mask);
    let img = GrayImage::from_raw(W as u32, H as u32, mask.to_vec())?;
    let img = imageproc::morphology::close(&imageproc::morphology::open(&img, Norm::LInf, 1), Norm::LInf, 1);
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

    let mut g = c.benchmark_group("threshold");
    g.bench_function("exact_int", |b| {
        b.iter(|| hsv::threshold_into(black_box(&frame.rgb), &t, &mut mask))
    });
    g.bench_function("float_reference", |b| {
        b.iter(|| hsv::reference::threshold_into_f64(black_box(&frame.rgb), &t, &mut mask))
    });
    g.finish();

    hsv::threshold_into(&frame.rgb, &t, &mut mask);
    let mut packed = BitMask::default();
    let mut morph = Morphology::default();
    let mut unpacked = Vec::new();
    let mut g = c.benchmark_group("morphology");
    g.bench_function("packed", |b| {
        b.iter(|| {
            packed.pack_from(black_box(&mask), W, H);
            morph.open_close(&mut packed);
            packed.unpack_into(&mut unpacked);
        })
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

    packed.pack_from(&mask, W, H);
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
        b.iter(|| largest(&connected_components(black_box(&cleaned), Connectivity::Eight, Luma([0u8]))))
    });
    g.finish();

    let mut pipeline = Pipeline::new(VisionConfig::default());
    let mut g = c.benchmark_group("pipeline");
    g.bench_function("ours", |b| b.iter(|| pipeline.process(black_box(&frame))));
    g.bench_function("baseline", |b| b.iter(|| baseline(black_box(&frame), &t, &mut mask)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
