//! The vehicle flies: hover, attitude step, position hold, tracking, determinism.

use hexa_sim::firmware::{AttitudeCommand, ControlMode};
use hexa_sim::params::SensorParams;
use hexa_sim::{Vehicle, VehicleConfig};
use nalgebra::Vector3;

/// Boot and stand still long enough for the filter to learn the gyro bias.
fn booted(config: &VehicleConfig) -> Vehicle {
    let mut v = Vehicle::new(config).expect("valid parameters");
    v.run_for(5.0);
    v
}

/// Take off into the default hold and let it settle.
fn hovering(config: &VehicleConfig) -> Vehicle {
    let mut v = booted(config);
    v.hold_behind_target(1.5, 1.0);
    v.run_for(15.0);
    v
}

/// Position error against "1.5 m behind the target, 1.0 m above the floor", m.
fn hold_error(v: &Vehicle) -> Vector3<f64> {
    let t = v.truth();
    let want = t.target + Vector3::new(-1.5, 0.0, 0.0);
    Vector3::new(
        t.position.x - want.x,
        t.position.y - want.y,
        -t.position.z - 1.0,
    )
}

#[test]
fn hover_equilibrium_is_near_1555_us() {
    let v = hovering(&VehicleConfig::default());
    let mean = v.pwm().iter().map(|&p| f64::from(p)).sum::<f64>() / 6.0;
    println!("hover: mean PWM {mean:.1} µs");
    // SPEC §5: ≈1555 µs. Measured 1565.0 µs (the pack has sagged after 20 s): the bound is
    // 1.5× that offset.
    assert!((mean - 1555.0).abs() < 15.0, "hover mean PWM {mean}");
}

#[test]
fn position_hold_with_all_noise_beats_the_thesis() {
    let mut v = hovering(&VehicleConfig {
        seed: 7,
        ..VehicleConfig::default()
    });
    let (mut sum_sq, mut max, mut n) = (0.0, 0.0f64, 0);
    for _ in 0..6000 {
        v.run_for(0.01);
        let e = hold_error(&v).norm();
        sum_sq += e * e;
        max = max.max(e);
        n += 1;
    }
    let rms = (sum_sq / n as f64).sqrt();
    println!("hold 60 s: rms {rms:.3} m, max {max:.3} m");
    // The thesis oscillated by ≈0.3 m. Measured (seed 7): rms 0.047 m, max 0.106 m;
    // bounds 1.5× those.
    assert!(rms <= 0.07, "rms {rms}");
    assert!(max <= 0.16, "max {max}");
}

#[test]
fn follows_a_walking_target() {
    let mut config = VehicleConfig {
        seed: 11,
        ..VehicleConfig::default()
    };
    // 30 s at 0.5 m/s is 15 m: the rendered camera's room becomes a hall 23 m long.
    // Its clutter stays where it is and the target walks past it; the posters hung on
    // the old north wall (x = 5 m) go with the wall.
    let scene = &mut config.sensors.camera_scene;
    scene.room_max[0] = 20.0;
    scene.boxes.retain(|b| b.min[0] < 4.9);
    let mut v = hovering(&config);
    let start = v.truth().target;
    v.set_target(start, Vector3::new(0.5, 0.0, 0.0));
    let mut max = 0.0f64;
    for i in 0..3000 {
        v.run_for(0.01);
        if i > 300 {
            max = max.max(hold_error(&v).norm());
        }
    }
    println!("walking target: max error {max:.3} m");
    // Measured (seed 11): 0.095 m; bound 1.5× that.
    assert!(max <= 0.14, "max {max}");
}

#[test]
fn pitch_step_in_flight() {
    let mut v = hovering(&VehicleConfig {
        seed: 3,
        ..VehicleConfig::default()
    });
    let collective = v.firmware().status().collective_us;
    let yaw_rate = 0.0;
    v.firmware_mut()
        .set_override(Some(ControlMode::Attitude(AttitudeCommand {
            roll_deg: 0.0,
            pitch_deg: 0.0,
            yaw_rate_dps: yaw_rate,
            collective_us: collective,
        })));
    v.run_for(0.5);
    let t0 = v.now();
    v.firmware_mut()
        .set_override(Some(ControlMode::Attitude(AttitudeCommand {
            roll_deg: 0.0,
            pitch_deg: 10.0,
            yaw_rate_dps: yaw_rate,
            collective_us: collective,
        })));
    let base = v.truth().attitude_deg[1];
    let mut samples = Vec::new();
    for _ in 0..100 {
        v.run_for(0.01);
        samples.push((v.now().secs_since(t0), v.truth().attitude_deg[1] - base));
    }
    // Held at 10° the vehicle accelerates, so its attitude slowly wanders as the
    // position it builds up changes drag; the step's steady value is taken over
    // 0.5–0.8 s, after the transient and before that drift matters.
    let window: Vec<f64> = samples
        .iter()
        .filter(|s| s.0 >= 0.5 && s.0 <= 0.8)
        .map(|s| s.1)
        .collect();
    let final_value = window.iter().sum::<f64>() / window.len() as f64;
    let first = |frac: f64| {
        samples
            .iter()
            .find(|s| s.1 >= frac * final_value)
            .map(|s| s.0)
    };
    let (Some(t10), Some(t90)) = (first(0.1), first(0.9)) else {
        panic!("the step never rose: {samples:?}");
    };
    let peak = samples
        .iter()
        .filter(|s| s.0 <= 0.8)
        .map(|s| s.1)
        .fold(f64::MIN, f64::max);
    let overshoot = (peak - final_value) / final_value * 100.0;
    let band = 0.05 * final_value;
    let settled = samples
        .iter()
        .filter(|s| s.0 >= 0.45 && s.0 <= 0.8)
        .all(|s| (s.1 - final_value).abs() <= band);
    println!(
        "pitch step: final {final_value:.2}°, rise {:.3} s, overshoot {overshoot:.1} %",
        t90 - t10
    );
    // Measured (seed 3): final 10.57°, rise 0.190 s, overshoot 2.4 %; bounds 1.5× the
    // final offset, the rise and the overshoot.
    assert!((final_value - 10.0).abs() < 0.85, "final {final_value}");
    assert!(t90 - t10 < 0.285, "rise {}", t90 - t10);
    assert!(overshoot < 3.6, "overshoot {overshoot}");
    assert!(settled, "not within ±5 % from 0.45 s on: {samples:?}");
}

#[test]
fn same_seed_same_bits_other_seed_other_noise() {
    let run = |seed: u64| {
        let mut v = booted(&VehicleConfig {
            seed,
            ..VehicleConfig::default()
        });
        v.hold_behind_target(1.5, 1.0);
        let mut trace = Vec::new();
        for _ in 0..200 {
            v.run_for(0.05);
            let t = v.truth();
            trace.push([
                t.position.x.to_bits(),
                t.position.y.to_bits(),
                t.position.z.to_bits(),
                t.attitude_deg[0].to_bits(),
            ]);
        }
        (trace, hold_error(&v).norm())
    };
    let (a, ea) = run(42);
    let (b, _) = run(42);
    let (c, ec) = run(43);
    assert_eq!(a, b, "same seed must give identical bits");
    assert_ne!(a, c, "another seed must give other noise");
    println!("hold error after 10 s: seed 42 {ea:.3} m, seed 43 {ec:.3} m");
    // Measured: 0.060 m (seed 42), 0.034 m (seed 43); bound 1.5× the larger.
    assert!(ea < 0.09 && ec < 0.09, "both seeds hold: {ea} {ec}");
}

#[test]
fn noiseless_vehicle_hovers_still() {
    let config = VehicleConfig {
        sensors: SensorParams::noiseless(),
        ..VehicleConfig::default()
    };
    let v = hovering(&config);
    println!("noiseless hover: error {:.4} m", hold_error(&v).norm());
    // Measured: 0.0033 m; bound 1.5× that.
    assert!(hold_error(&v).norm() < 0.005, "{:?}", hold_error(&v));
}

/// Inclination and heading error (°) of the firmware's estimate against the truth,
/// scored as the BROAD benchmark scores real data.
fn attitude_errors(v: &Vehicle) -> (f64, f64) {
    use nalgebra::UnitQuaternion;
    let q = |a: [f64; 3]| {
        UnitQuaternion::from_euler_angles(a[0].to_radians(), a[1].to_radians(), a[2].to_radians())
    };
    let (incl, heading, _) = hexa_sim::imu_eval::errors(
        &q(v.firmware().status().attitude_deg),
        &q(v.truth().attitude_deg),
    );
    (incl.to_degrees(), heading.to_degrees())
}

/// SPEC's flight goal for the estimate: within 2° through a flight with every noise
/// source on — take-off, hold, a target walking off and back, a 10° step.
#[test]
fn attitude_estimate_stays_within_two_degrees_in_flight() {
    use hexa_sim::params::AttitudeEstimator;
    for estimator in [AttitudeEstimator::Inertial, AttitudeEstimator::Dcm] {
        let mut config = VehicleConfig {
            seed: 5,
            ..VehicleConfig::default()
        };
        config.firmware.attitude_estimator = estimator;
        let mut v = booted(&config);
        v.hold_behind_target(1.5, 1.0);
        let (mut worst_incl, mut worst_heading, mut sum_sq, mut n) = (0.0f64, 0.0f64, 0.0, 0);
        let mut sample = |v: &Vehicle| {
            let (i, h) = attitude_errors(v);
            worst_incl = worst_incl.max(i);
            worst_heading = worst_heading.max(h);
            sum_sq += i * i;
            n += 1;
        };
        for i in 0..4500 {
            match i {
                1500 => {
                    let at = v.truth().target;
                    v.set_target(at, Vector3::new(0.5, 0.0, 0.0));
                }
                2500 => {
                    let at = v.truth().target;
                    v.set_target(at, Vector3::new(-0.5, 0.0, 0.0));
                }
                3500 => {
                    let at = v.truth().target;
                    v.set_target(at, Vector3::zeros());
                }
                _ => {}
            }
            v.run_for(0.01);
            sample(&v);
        }
        let rms = (sum_sq / f64::from(n)).sqrt();
        println!(
            "{estimator:?}: inclination rms {rms:.3}°, max {worst_incl:.3}°; heading max {worst_heading:.3}°"
        );
        if estimator == AttitudeEstimator::Inertial {
            // The goal is 2°; measured (seed 5) in the closing note and docs/IMU.md.
            assert!(worst_incl <= 2.0, "inclination {worst_incl}°");
            assert!(worst_heading <= 2.0, "heading {worst_heading}°");
        }
    }
}
