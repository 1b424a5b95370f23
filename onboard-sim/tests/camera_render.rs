//! The plant's camera and the firmware's pipeline on its frames (issue 15): what the
//! renderer draws is what its truth says, a seed fixes every byte, the scene faults do
//! what they are named for, and the pipeline finds the target in the rendered room —
//! and nothing when the target is not there.

use hexa_sim::firmware::vision::target_in_body;
use hexa_sim::hal::RgbdFrame;
use hexa_sim::onboard::vision_pipeline::{Pipeline, VisionConfig, VisionResult};
use hexa_sim::plant::camera::{CameraPose, CameraRenderer, CameraSceneParams, RenderTruth};
use nalgebra::{UnitQuaternion, Vector3};

/// The SPEC's hold: 1.5 m behind the target, at its height, level.
fn hold_pose() -> CameraPose {
    CameraPose {
        position: Vector3::new(0.0, 0.0, -1.0),
        attitude: UnitQuaternion::identity(),
        body_rate: Vector3::zeros(),
    }
}

const TARGET: [f64; 3] = [1.5, 0.0, -1.0];

fn render(
    cam: &mut CameraRenderer,
    pose: &CameraPose,
    target: [f64; 3],
    t: f64,
) -> (RgbdFrame, RenderTruth) {
    let mut f = RgbdFrame::kinect();
    let truth = cam.render(pose, Vector3::from(target), t, &mut f);
    (f, truth)
}

fn detect(frame: &RgbdFrame) -> VisionResult {
    Pipeline::new(VisionConfig::default())
        .process(frame)
        .expect("a 640×480 frame")
}

fn mean_rgb(f: &RgbdFrame) -> f64 {
    f.rgb.iter().map(|&b| f64::from(b)).sum::<f64>() / f.rgb.len() as f64
}

#[test]
fn a_seed_fixes_every_byte_and_another_seed_draws_another_room() {
    let params = CameraSceneParams::default();
    let frames = |seed| {
        let mut cam = CameraRenderer::new(&params, seed).expect("valid scene");
        (0..3)
            .map(|k| render(&mut cam, &hold_pose(), TARGET, k as f64 / 30.0).0)
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (frames(5), frames(5), frames(6));
    assert_eq!(a, b, "same seed, same frames");
    assert_ne!(a[0].rgb, c[0].rgb, "another seed, another noise and tint");
    assert_ne!(a[0].rgb, a[1].rgb, "noise changes frame to frame");
}

#[test]
fn the_target_is_drawn_where_the_truth_says_with_its_depth() {
    let mut cam = CameraRenderer::new(&CameraSceneParams::clean(), 1).expect("valid scene");
    let (f, truth) = render(&mut cam, &hold_pose(), TARGET, 0.0);
    let (u, v) = truth.centre_px.expect("in front of the lens");
    assert!(
        (u - 320.0).abs() < 1e-9 && (v - 240.0).abs() < 1e-9,
        "{u} {v}"
    );
    assert!(truth.in_view && truth.visible_area_px > 3000, "{truth:?}");
    let i = 240 * 640 + 320;
    let px = &f.rgb[3 * i..3 * i + 3];
    assert!(
        px[0] > 150 && px[1] < 60 && px[2] < 60,
        "red at the centre: {px:?}"
    );
    // The sphere's nearest point: 1.5 m − 0.1 m, planar depth.
    assert!(f.depth_mm[i].abs_diff(1400) <= 2, "{}", f.depth_mm[i]);
    // The wall behind it is beyond the Kinect's 4 m: no reading.
    assert_eq!(f.depth_mm[240 * 640 + 5], 0, "north wall 5 m away");
}

#[test]
fn the_scene_faults_do_what_they_say() {
    let params = CameraSceneParams {
        lighting_swing: 0.0,
        ..CameraSceneParams::default()
    };
    let base = CameraRenderer::new(&params, 3).expect("valid scene");
    let (nominal, _) = render(&mut base.clone(), &hold_pose(), TARGET, 1.0);

    let mut dim = base.clone();
    dim.faults.lighting_gain = 0.5;
    let (dark, truth) = render(&mut dim, &hold_pose(), TARGET, 1.0);
    let ratio = mean_rgb(&dark) / mean_rgb(&nominal);
    assert!(
        (0.45..0.6).contains(&ratio),
        "half the light: ratio {ratio}"
    );
    assert_eq!(truth.lighting_gain, 0.5);

    let mut hidden = base.clone();
    hidden.faults.target_hidden_until_s = 2.0;
    let (f, truth) = render(&mut hidden, &hold_pose(), TARGET, 1.0);
    assert!(!truth.in_view, "the occluder covers the target");
    assert_eq!(detect(&f).detection, None);
    let (_, truth) = render(&mut hidden, &hold_pose(), TARGET, 2.5);
    assert!(truth.in_view, "visible again once the fault has run out");

    let mut noisy = base.clone();
    noisy.faults.rgb_noise_scale = 3.0;
    let (f, _) = render(&mut noisy, &hold_pose(), TARGET, 1.0);
    let spread = |f: &RgbdFrame| {
        // Neighbouring pixels on the flat floor differ by the noise alone.
        let row = 470 * 640;
        (0..600)
            .map(|c| f64::from(f.rgb[3 * (row + c)]) - f64::from(f.rgb[3 * (row + c + 1)]))
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt()
    };
    assert!(spread(&f) > 2.0 * spread(&nominal), "three times the noise");
}

#[test]
fn no_target_in_view_gives_no_detection_whatever_the_light() {
    // The target behind the camera: the orange, magenta and green clutter in view.
    let mut cam = CameraRenderer::new(&CameraSceneParams::default(), 9).expect("valid scene");
    for (k, gain) in [0.6, 1.0, 1.4].into_iter().enumerate() {
        cam.faults.lighting_gain = gain;
        let (f, truth) = render(&mut cam, &hold_pose(), [-2.0, 0.0, -1.0], k as f64);
        assert!(!truth.in_view);
        let r = detect(&f);
        assert_eq!(r.detection, None, "gain {gain}: {r:?}");
    }
}

#[test]
fn a_red_distractor_below_500_px_alone_is_no_target() {
    let mut cam = CameraRenderer::new(&CameraSceneParams::default(), 4).expect("valid scene");
    cam.faults.distractor = true;
    // Look at the grey box the distractor sits on, with the target behind the camera.
    let pose = CameraPose {
        position: Vector3::new(1.0, 0.5, -0.7),
        ..hold_pose()
    };
    let (f, _) = render(&mut cam, &pose, [-2.0, 0.0, -1.0], 0.0);
    let r = detect(&f);
    // In view (a blob of it survives the opening), and below the area a target needs:
    // a distractor out of view would pass the second check for nothing.
    assert!(r.area_px > 0, "the distractor is not in view: {r:?}");
    assert!(r.area_px < 500, "{r:?}");
    assert_eq!(r.detection, None);
}

#[test]
fn the_target_wins_over_the_red_distractor_beside_and_behind_it() {
    let mut cam = CameraRenderer::new(&CameraSceneParams::default(), 4).expect("valid scene");
    cam.faults.distractor = true;
    // From the hold the distractor (on the grey box, 3.5 m out) is in view at about
    // (548, 309) px, apart from the target; with the target at (1.5, 0.6, −0.8) it is
    // right behind the target's disc.
    for target in [TARGET, [1.5, 0.6, -0.8]] {
        let (f, truth) = render(&mut cam, &hold_pose(), target, 0.0);
        let r = detect(&f);
        let d = r.detection.expect("the target is found");
        let (u, v) = truth.centre_px.expect("in view");
        assert!(
            (d.px - u).abs() < 4.0 && (d.py - v).abs() < 4.0,
            "{d:?} vs {u} {v}"
        );
        let err = (target_in_body(&d) - Vector3::from(truth.target_body_m)).norm();
        assert!(err < 0.08, "target {target:?}: 3-D error {err} m");
    }
}
