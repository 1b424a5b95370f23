//! Components on their own: thrust curve, mixer, filter, parameters, the firmware line.

use hexa_sim::Vehicle;
use hexa_sim::clock::Micros;
use hexa_sim::firmware::dcm::Dcm;
use hexa_sim::firmware::mixer::{Demand, Mixer};
use hexa_sim::params::{PlantParams, SensorParams, VehicleConfig};
use hexa_sim::plant::motors::{KGF, LAYOUT, Motors, ThrustCurve};
use nalgebra::Vector3;

#[test]
fn thrust_curve_matches_the_thesis() {
    let c = ThrustCurve::from_params(&PlantParams::default());
    assert!((c.thrust_n(1400.0) / KGF - 0.2).abs() < 1e-9);
    assert!((c.thrust_n(1800.0) / KGF - 1.2).abs() < 1e-9);
    assert!((c.thrust_n(1600.0) / KGF - 0.7).abs() < 1e-9);
    assert_eq!(c.thrust_n(1000.0), 0.0);
    assert!(
        (c.thrust_n(1950.0) / KGF - 1.2).abs() < 1e-9,
        "flat above the linear range"
    );
    // Hover: 3.53 kg on six motors.
    let hover = c.pwm_for(3.53 * KGF / 6.0);
    assert!((hover - 1555.0).abs() < 2.0, "hover PWM {hover}");
    // Monotonic.
    let mut last = -1.0;
    for pwm in (900..=2100).step_by(5) {
        let t = c.thrust_n(f64::from(pwm));
        assert!(t >= last);
        last = t;
    }
}

/// Torque of a set of motor outputs around hover, N·m.
fn torque_of(pwm: &[f64; 6]) -> Vector3<f64> {
    let p = PlantParams::default();
    let mut m = Motors::new(&p);
    let rounded: [u16; 6] = pwm.map(|v| v.round() as u16);
    m.settle(&rounded);
    m.torque_nm()
}

#[test]
fn mixer_moves_the_right_motors_the_right_way() {
    let mixer = Mixer::new(1150.0, 1800.0);
    let base = Demand {
        collective: 1555.0,
        ..Demand::default()
    };
    let (hover, _) = mixer.mix(base);
    assert!(hover.iter().all(|&p| p == 1555.0));
    let hover_torque = torque_of(&hover);
    assert!(hover_torque.norm() < 1e-9);

    // Roll right: right motors (M1 at 90°, M5 at 30°, M4 at 150°) slow down.
    let (roll, _) = mixer.mix(Demand { roll: 50.0, ..base });
    for (i, (deg, _)) in LAYOUT.iter().enumerate() {
        let side = deg.to_radians().sin();
        assert!((roll[i] - 1555.0) * side <= 0.0, "M{} {}", i + 1, roll[i]);
    }
    let t = torque_of(&roll);
    assert!(
        t.x > 0.1 && t.y.abs() < 1e-6 && t.z.abs() < 1e-6,
        "roll torque {t:?}"
    );
    // Pitch up: front motors (M3 at −30°, M5 at 30°) speed up, rear slow down, M1/M2 unchanged.
    let (pitch, _) = mixer.mix(Demand {
        pitch: 50.0,
        ..base
    });
    assert!(pitch[2] > 1555.0 && pitch[4] > 1555.0 && pitch[3] < 1555.0 && pitch[5] < 1555.0);
    assert_eq!((pitch[0], pitch[1]), (1555.0, 1555.0));
    let t = torque_of(&pitch);
    assert!(
        t.y > 0.1 && t.x.abs() < 1e-6 && t.z.abs() < 1e-6,
        "pitch torque {t:?}"
    );
    // Yaw right (positive about down): counter-clockwise props speed up.
    let (yaw, _) = mixer.mix(Demand { yaw: 50.0, ..base });
    for (i, (_, spin)) in LAYOUT.iter().enumerate() {
        assert!((yaw[i] - 1555.0) * spin > 0.0, "M{}", i + 1);
    }
    let t = torque_of(&yaw);
    assert!(
        t.z > 0.01 && t.x.abs() < 1e-6 && t.y.abs() < 1e-6,
        "yaw torque {t:?}"
    );
    // Differential demands do not change the total thrust.
    for out in [roll, pitch, yaw] {
        let sum: f64 = out.iter().sum();
        assert!((sum - 6.0 * 1555.0).abs() < 1e-9);
    }
}

#[test]
fn saturation_keeps_attitude_authority() {
    let mixer = Mixer::new(1150.0, 1800.0);
    // Near full throttle a roll demand still produces its full differential: the
    // collective gives way.
    let (out, limits) = mixer.mix(Demand {
        roll: 100.0,
        collective: 1790.0,
        ..Demand::default()
    });
    assert!(limits.collective_moved && !limits.roll_pitch_scaled);
    assert!(out.iter().all(|&p| (1150.0..=1800.0).contains(&p)));
    assert!(
        (out[1] - out[0] - 200.0).abs() < 1e-9,
        "full roll differential kept: {out:?}"
    );
    // Yaw gives way before roll/pitch.
    let (out, limits) = mixer.mix(Demand {
        roll: 300.0,
        yaw: 300.0,
        collective: 1500.0,
        ..Demand::default()
    });
    assert!(limits.yaw_limited && !limits.roll_pitch_scaled);
    assert!(
        (out[1] - out[0]).abs() > 590.0,
        "roll kept ahead of yaw: {out:?}"
    );
    // Beyond the range roll/pitch are scaled, never clipped unevenly.
    let (out, limits) = mixer.mix(Demand {
        roll: 1000.0,
        collective: 1500.0,
        ..Demand::default()
    });
    assert!(limits.roll_pitch_scaled);
    assert!((out[1] - 1800.0).abs() < 1e-9 && (out[0] - 1150.0).abs() < 1e-9);
}

fn with_gyro_bias(bias_dps: f64, seed: u64) -> VehicleConfig {
    VehicleConfig {
        sensors: SensorParams {
            gyro_bias_max_dps: bias_dps,
            ..SensorParams::default()
        },
        seed,
        ..VehicleConfig::default()
    }
}

#[test]
fn filter_level_and_still_with_gyro_bias() {
    for seed in 0..4 {
        let mut v = Vehicle::new(&with_gyro_bias(0.5, seed)).expect("valid");
        v.run_for(10.0);
        let s = v.firmware().status();
        assert!(
            s.attitude_deg[0].abs() < 0.5 && s.attitude_deg[1].abs() < 0.5,
            "seed {seed}: {:?}",
            s.attitude_deg
        );
    }
}

#[test]
fn filter_tracks_a_constant_rate_rotation() {
    // Feed the filter a pure yaw rotation at 30 °/s with a consistent field and gravity.
    let mut dcm = Dcm::new(0.08, 0.002, 3.0, 1.0);
    let field = Vector3::new(20.0, 0.0, 45.0);
    let up = Vector3::new(0.0, 0.0, -1.0);
    dcm.initialise(&up, Some(&field), Micros(0));
    let rate = 30f64.to_radians();
    for k in 1..=150 * 20 {
        let t = k as f64 / 150.0;
        let yaw = rate * t;
        let r = nalgebra::Rotation3::from_euler_angles(0.0, 0.0, yaw);
        let mag_body = r.inverse() * field;
        dcm.update(
            Micros::from_secs_f64(t),
            &Vector3::new(0.0, 0.0, rate),
            Some(&up),
            Some(&mag_body),
        );
        let (_, _, est) = dcm.euler();
        let err = hexa_sim::firmware::pid::wrap_deg((est - yaw).to_degrees());
        assert!(err.abs() < 0.5, "t {t}: yaw error {err}°");
    }
}

#[test]
fn dcm_stays_orthonormal_through_an_hour_of_flight() {
    // The model camera: an hour of rendered frames would cost many minutes of test
    // time, and the rotation's numerics do not depend on where detections come from.
    let mut config = VehicleConfig::default();
    config.sensors.camera = hexa_sim::params::CameraMode::Model;
    let mut v = Vehicle::new(&config).expect("valid");
    v.run_for(5.0);
    v.hold_behind_target(1.5, 1.0);
    let mut worst = 0.0f64;
    for minute in 0..60 {
        // Keep it moving: the target walks a square.
        let dir = [(0.3, 0.0), (0.0, 0.3), (-0.3, 0.0), (0.0, -0.3)][minute % 4];
        let pos = v.truth().target;
        v.set_target(pos, Vector3::new(dir.0, dir.1, 0.0));
        for _ in 0..60 {
            v.run_for(1.0);
            worst = worst.max(v.firmware().controller().ahrs().orthonormality_error());
        }
    }
    assert!(worst < 1e-6, "‖RRᵀ−I‖ reached {worst:e}");
    assert!(v.truth().position.z < -0.5, "still flying after an hour");
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let names = |c: &VehicleConfig| -> Vec<&'static str> {
        match Vehicle::new(c) {
            Ok(_) => Vec::new(),
            Err(e) => e.0.iter().map(|p| p.name).collect(),
        }
    };
    let mut c = VehicleConfig::default();
    c.plant.mass_kg = -3.0;
    let e = Vehicle::new(&c).expect_err("negative mass refused");
    assert_eq!(e.first().map(|p| p.name), Some("plant.mass_kg"));
    assert!(e.to_string().contains("plant.mass_kg"));

    let mut c = VehicleConfig::default();
    c.sensors.gyro_hz = 0.0;
    assert_eq!(names(&c), ["sensors.gyro_hz"]);

    let mut c = VehicleConfig::default();
    c.sensors.accel_noise_g_rthz = f64::NAN;
    assert_eq!(names(&c), ["sensors.accel_noise_g_rthz"]);

    let mut c = VehicleConfig::default();
    c.firmware.roll.p = f64::INFINITY;
    assert_eq!(names(&c), ["firmware.roll"]);

    let mut c = VehicleConfig::default();
    c.firmware.accel_average_len = 0;
    assert_eq!(names(&c), ["firmware.accel_average_len"]);
    c.firmware.accel_average_len = 65;
    assert_eq!(names(&c), ["firmware.accel_average_len"]);
}

/// Every problem is reported, plant and firmware alike, not only the first found.
#[test]
fn every_bad_parameter_is_reported_at_once() {
    let mut c = VehicleConfig::default();
    c.plant.mass_kg = -3.0;
    c.sensors.camera_hz = 0.0;
    c.firmware.attitude_hz = f64::NAN;
    c.firmware.tracking_height_m = 9.0;
    let e = Vehicle::new(&c).expect_err("refused");
    let names: Vec<&str> = e.0.iter().map(|p| p.name).collect();
    assert_eq!(
        names,
        [
            "plant.mass_kg",
            "sensors.camera_hz",
            "firmware.attitude_hz",
            "firmware.tracking_height_m"
        ]
    );
    let text = e.to_string();
    assert!(text.contains("plant.mass_kg") && text.contains("firmware.tracking_height_m"));
}

/// The names under `[dependencies]` (and target-specific dependency tables) of a
/// manifest.
fn dependencies(manifest: &str) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).expect("manifest");
    let mut in_deps = false;
    let mut names = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]" || line.ends_with(".dependencies]");
            continue;
        }
        if in_deps && let Some((name, _)) = line.split_once('=') {
            let name = name.trim().trim_end_matches(".workspace").to_owned();
            if !name.starts_with('#') && !name.is_empty() {
                names.push(name);
            }
        }
    }
    names
}

/// The crate graph keeps the plant out of the flight software: the firmware depends on
/// the protocol and on embedded maths and containers only (a new dependency — the
/// plant's maths, rand, anything std-only — shows here before it shows on the MCU).
#[test]
fn the_firmware_depends_on_nothing_that_knows_the_plant() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let firmware = dependencies(&format!("{dir}/firmware/Cargo.toml"));
    assert_eq!(
        firmware,
        [
            "hexa-protocol",
            "nalgebra",
            "heapless",
            "libm",
            "log",
            "thiserror"
        ],
        "hexa-firmware's dependencies changed: it must stay no_std and plant-free"
    );
    // The images are the firmware, the Cortex-M runtime, semihosting (the PIL channel)
    // and the F405's register map: no onboard computer, no plant in them.
    let fc = dependencies(&format!("{dir}/fc/Cargo.toml"));
    assert_eq!(
        fc,
        [
            "hexa-firmware",
            "cortex-m",
            "cortex-m-rt",
            "heapless",
            "cortex-m-semihosting",
            "stm32f4"
        ],
        "{fc:?}"
    );
}

/// The workspace's own crates a crate reaches through its `[dependencies]`, itself
/// excluded, found by reading the members' manifests (`name` → folder under
/// `onboard-sim/`, or the protocol).
fn workspace_closure(root: &str) -> Vec<String> {
    let dir = env!("CARGO_MANIFEST_DIR");
    let manifest = |name: &str| match name {
        "hexa-sim" => Some(format!("{dir}/Cargo.toml")),
        "hexa-protocol" => Some(format!("{dir}/../protocol/Cargo.toml")),
        "hexa-firmware" => Some(format!("{dir}/firmware/Cargo.toml")),
        "hexa-kinect" => Some(format!("{dir}/kinect/Cargo.toml")),
        "hexa-onboard" => Some(format!("{dir}/onboard/Cargo.toml")),
        "hexa-plant" => Some(format!("{dir}/plant/Cargo.toml")),
        "hexa-fc" => Some(format!("{dir}/fc/Cargo.toml")),
        "hexa-gcs" => Some(format!("{dir}/../gcs/Cargo.toml")),
        _ => None,
    };
    let mut seen: Vec<String> = Vec::new();
    let mut todo = vec![root.to_owned()];
    while let Some(name) = todo.pop() {
        let Some(path) = manifest(&name) else {
            assert!(
                !name.starts_with("hexa-"),
                "{name}: a workspace crate this test does not know; add its manifest"
            );
            continue;
        };
        for dep in dependencies(&path) {
            if dep.starts_with("hexa-") && !seen.contains(&dep) {
                seen.push(dep.clone());
                todo.push(dep);
            }
        }
    }
    seen.retain(|n| n != root);
    seen.sort();
    seen
}

/// The plant is a HAL backend: it knows the flight controller through the firmware's HAL
/// types and the onboard computer through the Kinect's frames, never the onboard
/// computer's code, the simulator above it (its CLI, formats, configuration) or the
/// station; and the onboard computer does not know the plant. An edge added either way
/// fails here.
#[test]
fn the_plant_knows_the_computers_only_through_their_interfaces() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let plant = dependencies(&format!("{dir}/plant/Cargo.toml"));
    assert_eq!(
        plant,
        [
            "hexa-firmware",
            "hexa-kinect",
            "hexa-protocol",
            "nalgebra",
            "rand",
            "rand_chacha",
            "rand_distr",
            "multiversion",
            "thiserror"
        ],
        "hexa-plant's dependencies changed: it may know the HAL types, not the computers or the simulator"
    );
    let kinect = dependencies(&format!("{dir}/kinect/Cargo.toml"));
    assert_eq!(
        kinect,
        ["hexa-firmware", "hexa-protocol", "nalgebra"],
        "hexa-kinect is the sensor's types only"
    );
    assert_eq!(
        workspace_closure("hexa-plant"),
        ["hexa-firmware", "hexa-kinect", "hexa-protocol"],
        "the plant reaches no onboard computer, simulator or station"
    );
    let onboard = workspace_closure("hexa-onboard");
    assert_eq!(
        onboard,
        ["hexa-firmware", "hexa-kinect", "hexa-protocol"],
        "the onboard computer reaches neither the plant nor the simulator"
    );
    // And the simulator is where they meet.
    let sim = workspace_closure("hexa-sim");
    for needed in ["hexa-plant", "hexa-onboard", "hexa-firmware"] {
        assert!(sim.iter().any(|n| n == needed), "hexa-sim: {sim:?}");
    }
}

#[test]
fn the_vehicle_rests_on_the_floor() {
    let mut v = Vehicle::new(&VehicleConfig::default()).expect("valid");
    v.run_for(3.0);
    assert_eq!(v.truth().position.z, 0.0);
    assert_eq!(v.pwm(), [1000; 6]);
}

#[test]
fn motor_current_follows_thrust_to_the_power_1_5() {
    let p = PlantParams::default();
    let mut m = Motors::new(&p);
    let max = m.curve().high_n;
    for pwm in (1000..=2000).step_by(25) {
        m.settle(&[pwm; 6]);
        let per_motor: f64 = m
            .thrust_n()
            .iter()
            .map(|&f| p.motor_current_at_max_a * (f / max).max(0.0).powf(1.5))
            .sum();
        let got = m.current_a();
        assert!(
            (got - per_motor).abs() <= 1e-12 * per_motor.max(1.0),
            "{pwm} µs: {got} A, thrust^1.5 gives {per_motor} A"
        );
    }
    m.settle(&[2000; 6]);
    assert!(
        (m.current_a() - 6.0 * p.motor_current_at_max_a).abs() < 1e-9,
        "full thrust draws the rated current on each motor"
    );
}
