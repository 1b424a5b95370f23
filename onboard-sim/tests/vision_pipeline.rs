//! The colour-target pipeline on painted frames (SPEC §8): a ray-traced red sphere over
//! clutter, and `hexa-sim vision detect` on frames written to disk.

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::process::Command;

use hexa_sim::firmware::vision::target_in_body;
use hexa_sim::frames_io;
use hexa_sim::hal::{FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame};
use hexa_sim::onboard::vision_pipeline::{
    ColourThresholds, Pipeline, VisionConfig, VisionError, hsv,
};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use support::scene::{Ball, background, paint_rect, scene};

/// Counts this thread's allocations, to check that a frame after the first allocates
/// nothing (the tests run in parallel threads; each counts its own).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.try_with(|n| n.set(n.get() + 1)).ok();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.try_with(|n| n.set(n.get() + 1)).ok();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn pipeline() -> Pipeline {
    Pipeline::new(VisionConfig::default())
}

#[test]
fn the_sphere_is_found_where_it_is_at_near_far_and_off_axis_positions() {
    let mut p = pipeline();
    for (i, centre) in [
        [1.2, 0.0, 0.0],
        [2.0, 0.3, -0.1],
        [3.0, -0.8, 0.5],
        [1.5, 0.6, 0.45],
    ]
    .into_iter()
    .enumerate()
    {
        let ball = Ball::red(centre);
        let r = p.process(&scene(&ball, 10 + i as u64)).expect("640×480");
        let d = r.detection.expect("target detected");
        let (u, v) = ball.pixel();
        let pixel_err = ((d.px - u).powi(2) + (d.py - v).powi(2)).sqrt();
        let range_err = (d.depth_m - ball.range()).abs();
        let pos_err = (target_in_body(&d) - Vector3::from(centre)).norm();
        println!(
            "{centre:?}: area {} px, pixel error {pixel_err:.3} px, range error {range_err:.4} m, position error {pos_err:.4} m",
            r.area_px
        );
        // Measured: pixel ≤ 1.17 px, range ≤ 0.0058 m, position ≤ 0.0065 m, the worst
        // all at 1.5 m and 27° off axis, where a sphere's image is an ellipse whose
        // centre lies outward of the centre's projection (≈ f·tan θ·(r/d)²).
        assert!(pixel_err < 1.8, "pixel error {pixel_err}");
        assert!(range_err < 0.009, "range error {range_err}");
        assert!(pos_err < 0.010, "position error {pos_err}");
        assert_eq!(r.blobs, 1, "the orange and magenta patches are not red");
    }
}

#[test]
fn clutter_alone_gives_no_detection() {
    let r = pipeline().process(&background(3)).expect("640×480");
    assert_eq!(r.detection, None);
    assert_eq!(r.area_px, 0);
    assert_eq!(r.blobs, 0);
}

#[test]
fn a_red_blob_below_500_px_alone_is_not_a_target() {
    let mut f = background(4);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    // 22 × 22 = 484 px, above the morphology's reach but below the least area.
    paint_rect(&mut f, 200, 200, 22, 22, [220, 25, 30], &mut rng);
    let r = pipeline().process(&f).expect("640×480");
    assert_eq!(r.area_px, 484);
    assert_eq!(r.detection, None);
    // One more row is 506 px: detected.
    paint_rect(&mut f, 200, 222, 22, 1, [220, 25, 30], &mut rng);
    let r = pipeline().process(&f).expect("640×480");
    assert_eq!(r.area_px, 506);
    assert!(r.detection.is_some());
}

#[test]
fn the_target_wins_over_a_smaller_red_distractor() {
    let ball = Ball::red([2.0, -0.4, 0.0]);
    let mut f = scene(&ball, 5);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // 30 × 30 px of the same red, on the wall: above the least area, smaller than the ball.
    paint_rect(&mut f, 400, 150, 30, 30, [220, 25, 30], &mut rng);
    let r = pipeline().process(&f).expect("640×480");
    assert_eq!(r.blobs, 2);
    let d = r.detection.expect("target");
    let (u, v) = ball.pixel();
    // Measured: 0.29 px and 1.2 mm off.
    assert!(
        (d.px - u).abs() < 0.45 && (d.py - v).abs() < 0.45,
        "{d:?} vs {u} {v}"
    );
    assert!((d.depth_m - ball.range()).abs() < 0.002, "{d:?}");
}

#[test]
fn holes_and_garbage_in_the_depth_are_ignored_and_no_depth_is_no_detection() {
    let ball = Ball::red([2.5, 0.2, 0.1]);
    let mut f = scene(&ball, 6);
    let clean = pipeline().process(&f).expect("640×480");
    let bbox = clean.blob_bbox.expect("blob");
    let (x0, y0, x1, y1) = (
        bbox.0 as usize,
        bbox.1 as usize,
        bbox.2 as usize,
        bbox.3 as usize,
    );
    let mut holed = 0;
    for row in y0..=y1 {
        for col in x0..=x1 {
            let i = row * FRAME_WIDTH + col;
            // A third of the readings missing, a few out of the sensor's range.
            f.depth_mm[i] = match (row + col) % 9 {
                0..=2 => 0,
                3 if col % 2 == 0 => 300,
                4 if col % 2 == 0 => 9000,
                _ => continue,
            };
            holed += 1;
        }
    }
    assert!(holed > 500, "{holed}");
    let r = pipeline().process(&f).expect("640×480");
    let (a, b) = (
        clean.detection.expect("clean").depth_m,
        r.detection.expect("holed").depth_m,
    );
    // Measured: 0.18 mm apart; the holed frame 1.5 mm from the truth.
    assert!((a - b).abs() < 0.0003, "{a} vs {b}");
    assert!((b - ball.range()).abs() < 0.0023, "{b}");

    for row in y0..=y1 {
        for col in x0..=x1 {
            f.depth_mm[row * FRAME_WIDTH + col] = 0;
        }
    }
    let r = pipeline().process(&f).expect("640×480");
    assert_eq!(r.detection, None, "no depth, no guess");
    assert_eq!(r.depth_m, None);
    assert_eq!(r.area_px, clean.area_px);
}

#[test]
fn wrong_sizes_are_errors() {
    let mut p = pipeline();
    assert_eq!(
        p.process(&RgbdFrame::blank(320, 240)),
        Err(VisionError::WrongSize {
            width: 320,
            height: 240
        })
    );
    let mut f = RgbdFrame::kinect();
    f.depth_mm.pop();
    assert!(matches!(
        p.process(&f),
        Err(VisionError::BufferMismatch { .. })
    ));
    f.rgb.clear();
    assert!(matches!(
        p.process(&f),
        Err(VisionError::BufferMismatch { .. })
    ));
}

#[test]
fn a_frame_after_the_first_allocates_nothing_and_the_mask_shows_the_blob() {
    let ball = Ball::red([2.0, 0.0, 0.0]);
    let (a, b) = (scene(&ball, 8), scene(&Ball::red([1.5, 0.2, 0.1]), 9));
    let mut p = pipeline();
    p.process(&a).expect("640×480");
    p.process(&b).expect("640×480");
    let before = ALLOCATIONS.with(Cell::get);
    let r = p.process(&a).expect("640×480");
    p.process(&b).expect("640×480");
    let r2 = p.process(&a).expect("640×480");
    assert_eq!(ALLOCATIONS.with(Cell::get), before);
    assert_eq!(r, r2, "the same frame, the same result");
    let set = p.mask().iter().filter(|&&m| m == 255).count();
    assert_eq!(set as u32, r.area_px);
    assert_eq!(p.mask().len(), FRAME_WIDTH * FRAME_HEIGHT);
}

#[test]
fn the_threshold_pass_equals_the_float_formula_on_a_coarse_grid_of_colours() {
    let mut rgb = Vec::new();
    for r in (0..=255u8).step_by(5) {
        for g in (0..=255u8).step_by(5) {
            for b in 0..=255u8 {
                rgb.extend_from_slice(&[r, g, b]);
            }
        }
    }
    let n = rgb.len() / 3;
    for t in [
        ColourThresholds::default(),
        ColourThresholds {
            hue_from: 50,
            hue_to: 70,
            sat_min: 1,
            val_min: 255,
        },
        ColourThresholds {
            hue_from: 0,
            hue_to: 179,
            sat_min: 255,
            val_min: 0,
        },
    ] {
        let (mut fast, mut slow) = (vec![0u8; n], vec![0u8; n]);
        hsv::threshold_into(&rgb, &t, &mut fast);
        hsv::reference::threshold_into_f64(&rgb, &t, &mut slow);
        let passed = fast.iter().filter(|&&m| m == 255).count();
        assert!(passed > 0 && passed < n, "{t:?}: {passed} of {n}");
        assert!(fast == slow, "{t:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_thresholds_mask_equals_the_float_formula(
        hue_from in 0u8..180, hue_to in 0u8..180, sat_min: u8, val_min: u8,
        colours in proptest::collection::vec(any::<[u8; 3]>(), 1..500),
    ) {
        let t = ColourThresholds { hue_from, hue_to, sat_min, val_min };
        let rgb: Vec<u8> = colours.concat();
        let (mut fast, mut slow) = (vec![0u8; colours.len()], vec![0u8; colours.len()]);
        hsv::threshold_into(&rgb, &t, &mut fast);
        hsv::reference::threshold_into_f64(&rgb, &t, &mut slow);
        prop_assert_eq!(fast, slow);
    }
}

proptest! {
    // Whole frames are large: few cases, each a seeded random scene.
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_frame_is_processed_without_panic_and_the_centre_is_inside(
        seed: u64,
        rects in proptest::collection::vec(
            (0usize..640, 0usize..480, 1usize..300, 1usize..300, any::<[u8; 3]>(), any::<u16>()),
            0..12,
        ),
        noise_rgb: bool,
    ) {
        let mut f = RgbdFrame::kinect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        if noise_rgb {
            use rand::Rng;
            rng.fill(f.rgb.as_mut_slice());
            for d in &mut f.depth_mm {
                *d = rng.random();
            }
        }
        for &(c, r, w, h, rgb, depth) in &rects {
            paint_rect(&mut f, c, r, w, h, rgb, &mut rng);
            for row in r..(r + h).min(FRAME_HEIGHT) {
                for col in c..(c + w).min(FRAME_WIDTH) {
                    f.depth_mm[row * FRAME_WIDTH + col] = depth;
                }
            }
        }
        let res = pipeline().process(&f).expect("640×480");
        if let Some(d) = res.detection {
            prop_assert!((0.0..=640.0).contains(&d.px) && (0.0..=480.0).contains(&d.py));
            prop_assert!(d.depth_m.is_finite() && d.depth_m > 0.0);
            prop_assert!(res.area_px > 500);
            let (x0, y0, x1, y1) = res.blob_bbox.expect("a detection has a blob");
            prop_assert!(f64::from(x0) <= d.px && d.px <= f64::from(x1) + 1.0);
            prop_assert!(f64::from(y0) <= d.py && d.py <= f64::from(y1) + 1.0);
        }
    }
}

// `hexa-sim vision detect`.

const BIN: &str = env!("CARGO_BIN_EXE_hexa-sim");

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hexa-vdetect-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn detect_reports_each_frame_as_json() {
    let dir = temp_dir("good");
    let ball = Ball::red([2.0, 0.3, -0.1]);
    frames_io::write(&dir, "000", &scene(&ball, 1)).expect("write");
    frames_io::write(&dir, "001", &background(2)).expect("write");
    let out = Command::new(BIN)
        .args(["vision", "detect", "--json", "--dir"])
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object a line"))
        .collect();
    assert_eq!(lines.len(), 2);
    let hit = &lines[0];
    assert_eq!(hit["frame"], "000");
    assert_eq!(hit["detected"], true);
    let num = |k: &str| hit[k].as_f64().unwrap_or(f64::NAN);
    let (u, v) = ball.pixel();
    // Measured: 0.19 px; x 2.1 mm, y 0.4 mm, z 0.1 mm off.
    assert!(
        (num("px") - u).abs() < 0.3 && (num("py") - v).abs() < 0.3,
        "{hit}"
    );
    for (k, truth) in [("x_m", 2.0), ("y_m", 0.3), ("z_m", -0.1)] {
        assert!((num(k) - truth).abs() < 0.0031, "{k}: {hit}");
    }
    assert!(num("area_px") > 500.0 && num("ms") >= 0.0, "{hit}");
    assert_eq!(lines[1]["detected"], false);
    assert!(lines[1]["px"].is_null());

    let table = Command::new(BIN)
        .args(["vision", "detect", "--dir"])
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(table.status.success());
    let table = String::from_utf8(table.stdout).expect("utf-8");
    assert!(
        table.lines().next().is_some_and(|h| h.starts_with("frame")),
        "{table}"
    );
    assert_eq!(table.lines().count(), 3, "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn detect_names_bad_and_half_frames_skips_them_and_exits_2() {
    let dir = temp_dir("bad");
    frames_io::write(&dir, "000", &scene(&Ball::red([2.0, 0.0, 0.0]), 1)).expect("write");
    std::fs::write(dir.join("001_rgb.png"), b"not a png").expect("write");
    std::fs::write(dir.join("001_depth.png"), b"nor this").expect("write");
    frames_io::write(&dir, "002", &background(2)).expect("write");
    std::fs::remove_file(dir.join("002_depth.png")).expect("remove");
    frames_io::write(&dir, "003", &RgbdFrame::blank(320, 240)).expect("write");
    let out = Command::new(BIN)
        .args(["vision", "detect", "--json", "--dir"])
        .arg(&dir)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("001_rgb.png"), "{stderr}");
    assert!(
        stderr.contains("002: the depth image is missing"),
        "{stderr}"
    );
    assert!(
        stderr.contains("frame 003") && stderr.contains("320×240"),
        "{stderr}"
    );
    assert!(stderr.contains("3 of 4 frames"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout.lines().count(),
        1,
        "the good frame still runs: {stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn detect_on_a_missing_folder_exits_2() {
    let out = Command::new(BIN)
        .args(["vision", "detect", "--dir", "/nonexistent/hexa-frames"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("/nonexistent/hexa-frames"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
