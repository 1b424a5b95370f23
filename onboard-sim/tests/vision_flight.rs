//! The vision pipeline in flight on the rendered camera (issue 15): over a seeded
//! flight in the cluttered room with its light swinging ±40 %, every frame the onboard
//! computer processed is compared with what the renderer drew. The firmware never sees
//! the truth; the test reads it from the plant's camera by exposure time.

use hexa_sim::firmware::vision::target_in_body;
use hexa_sim::params::CameraMode;
use hexa_sim::{Vehicle, VehicleConfig};
use nalgebra::Vector3;

struct Score {
    /// Frames with the target clearly in view (≥ 800 px drawn), and those detected.
    visible: u32,
    detected: u32,
    /// Frames without the target in view, and detections in them (must be none).
    unseen: u32,
    false_detections: u32,
    errors_m: Vec<f64>,
}

/// Fly `seconds` and score every processed frame.
fn fly_and_score(
    v: &mut Vehicle,
    seconds: f64,
    mut each_step: impl FnMut(&mut Vehicle, f64),
) -> Score {
    let mut s = Score {
        visible: 0,
        detected: 0,
        unseen: 0,
        false_detections: 0,
        errors_m: Vec::new(),
    };
    let mut seen_seq = 0;
    let start = v.now().as_secs_f64();
    while v.now().as_secs_f64() - start < seconds {
        v.step();
        each_step(v, v.now().as_secs_f64() - start);
        let Some(p) = v.onboard().vision().last() else {
            continue;
        };
        if p.seq == seen_seq {
            continue;
        }
        seen_seq = p.seq;
        let truth = v
            .sensors()
            .render_truth(p.exposed)
            .expect("the renderer keeps the truth of frames in flight");
        let detection = p.result.and_then(|r| r.detection);
        if truth.visible_area_px >= 800 {
            s.visible += 1;
            if let Some(d) = detection {
                s.detected += 1;
                let err = (target_in_body(&d) - Vector3::from(truth.target_body_m)).norm();
                s.errors_m.push(err);
            }
        } else if !truth.in_view {
            s.unseen += 1;
            s.false_detections += u32::from(detection.is_some());
        }
    }
    s
}

fn percentile(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

#[test]
fn the_pipeline_finds_the_target_in_flight_in_clutter_and_changing_light() {
    let config = VehicleConfig {
        seed: 21,
        ..VehicleConfig::default()
    };
    assert_eq!(
        config.sensors.camera,
        CameraMode::Rendered,
        "the default camera"
    );
    let mut v = Vehicle::new(&config).expect("valid parameters");
    v.run_for(5.0);
    v.hold_behind_target(1.5, 1.0);
    v.run_for(10.0);
    // The target walks a square of 1.2 m at 0.4 m/s (the vehicle follows it): the view
    // sweeps across the orange, magenta and green clutter and the posters.
    let start = v.truth().target;
    let legs = [
        Vector3::new(0.4, 0.0, 0.0),
        Vector3::new(0.0, 0.4, 0.0),
        Vector3::new(-0.4, 0.0, 0.0),
        Vector3::new(0.0, -0.4, 0.0),
    ];
    v.set_target(start, legs[0]);
    let mut leg = 0;
    let s = fly_and_score(&mut v, 24.0, |v, t| {
        let due = ((t / 3.0) as usize) % 4;
        if due != leg {
            leg = due;
            let p = v.truth().target;
            v.set_target(p, legs[leg]);
        }
    });
    let rate = f64::from(s.detected) / f64::from(s.visible.max(1));
    let (median, p95, max) = (
        percentile(&s.errors_m, 0.5),
        percentile(&s.errors_m, 0.95),
        percentile(&s.errors_m, 1.0),
    );
    println!(
        "vision in flight: {} of {} visible frames detected ({:.1} %), 3-D error median {:.3} m, \
         p95 {:.3} m, max {:.3} m; {} frames without the target, {} detections in them",
        s.detected,
        s.visible,
        100.0 * rate,
        median,
        p95,
        max,
        s.unseen,
        s.false_detections
    );
    assert!(s.visible > 600, "the target stays in view: {}", s.visible);
    assert!(rate >= 0.99, "detection rate {rate}");
    assert!(median <= 0.03, "median error {median} m");
    assert!(p95 <= 0.06, "p95 error {p95} m");
    assert_eq!(s.false_detections, 0);
}

#[test]
fn an_occluded_target_is_lost_not_guessed_and_found_again() {
    let mut v = Vehicle::new(&VehicleConfig {
        seed: 4,
        ..VehicleConfig::default()
    })
    .expect("valid parameters");
    v.run_for(5.0);
    v.hold_behind_target(1.5, 1.0);
    v.run_for(10.0);
    v.apply_fault(hexa_sim::faults::Fault::TargetOccluded(1.0));
    let s = fly_and_score(&mut v, 1.0, |_, _| {});
    assert!(s.unseen >= 25, "hidden for a second: {} frames", s.unseen);
    assert_eq!(s.false_detections, 0, "no position from the occluder");
    let s = fly_and_score(&mut v, 2.0, |_, _| {});
    assert!(s.detected >= 50, "found again: {} frames", s.detected);
}
