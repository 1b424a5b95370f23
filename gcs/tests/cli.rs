//! `hexa-gcs` on the command line: wrong input gives a clear message and exit code 2.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_hexa-gcs");

#[test]
fn bad_input_exits_2_with_a_message() {
    let dir = std::env::temp_dir().join(format!("hexa-gcs-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp");
    let not_a_recording = dir.join("x.hexarec");
    std::fs::write(&not_a_recording, b"hello").expect("write");
    // A port in use, for the MAVLink bridge to fail to bind.
    let busy = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind");
    let busy = format!("udpin:{}", busy.local_addr().expect("addr"));
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--mavlink".into(), "14550".into()],
            "must start with udpout:, udpin: or tcpin:",
        ),
        (
            vec!["--mavlink".into(), "udpout::14550".into()],
            "udpout needs the host",
        ),
        (
            vec!["--mavlink".into(), "udpin:127.0.0.1:70000".into()],
            "port must be a number",
        ),
        (vec!["--mavlink-commands".into()], "--mavlink <ENDPOINT>"),
        (
            vec![
                "--mavlink".into(),
                "udpin::14550".into(),
                "--mavlink-sysid".into(),
                "0".into(),
            ],
            "invalid value",
        ),
        (
            vec!["--mavlink".into(), busy.clone()],
            "Address already in use",
        ),
        (
            vec![
                "monitor".into(),
                "--port".into(),
                "/dev/null".into(),
                "--mavlink".into(),
                busy.clone(),
            ],
            "Address already in use",
        ),
        (
            vec![
                "export".into(),
                not_a_recording.display().to_string(),
                dir.join("o.csv").display().to_string(),
            ],
            "not a Hexa recording",
        ),
        (
            vec!["export".into(), "/no/such.hexarec".into(), "o.csv".into()],
            "/no/such.hexarec",
        ),
        (
            vec![
                "monitor".into(),
                "--port".into(),
                "/dev/no-such-port".into(),
            ],
            "does not exist",
        ),
        (
            vec!["--port".into(), "/dev/no-such-port".into()],
            "does not exist",
        ),
        (
            vec!["--baud".into(), "7".into()],
            "7 baud is outside 1200…4000000",
        ),
        (vec!["--baud".into(), "fast".into()], "not a baud rate"),
        (
            vec!["--renderer".into(), "vulkan".into()],
            "possible values: auto, wgpu, glow",
        ),
        (vec!["--frobnicate".into()], "unexpected argument"),
    ];
    for (args, needle) in cases {
        let o = Command::new(BIN)
            .args(&args)
            .env("HEXA_GCS_DATA_DIR", &dir)
            .output()
            .expect("run hexa-gcs");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        // Each cause said once (a chain printed with {:#} must not repeat itself).
        let line = err.lines().find(|l| l.contains(needle)).unwrap_or_default();
        let words: Vec<&str> = line.split(": ").collect();
        for (i, w) in words.iter().enumerate() {
            assert!(!words[i + 1..].contains(w), "{args:?}: repeated: {line}");
        }
    }
    let o = Command::new(BIN).arg("--help").output().expect("help");
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("monitor"));
}

fn stepinfo(args: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .arg("stepinfo")
        .args(args)
        .output()
        .expect("run hexa-gcs stepinfo")
}

#[test]
fn stepinfo_gives_the_thesis_pitch_loop_as_lines_and_as_json() {
    let o = stepinfo(&["--num", "101", "--den", "1,6.848,95.52", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let obj = v.as_object().expect("an object");
    // docs/VEHICLE.md's table, to its four decimals.
    for (key, want) in [
        ("rise_time_s", 0.1422),
        ("settling_time_s", 1.1234),
        ("overshoot_pct", 30.88),
        ("peak", 1.3839),
        ("peak_time_s", 0.3432),
        ("steady_state", 1.0574),
    ] {
        let got = obj.get(key).and_then(serde_json::Value::as_f64);
        assert!(
            got.is_some_and(|g| (g - want).abs() < 6e-5 * want.max(100.0)),
            "{key}: {got:?} vs {want}"
        );
    }
    assert_eq!(obj.len(), 6, "exactly the six metrics: {v}");

    let o = stepinfo(&["--num", "101", "--den", "1,6.848,95.52"]);
    let text = String::from_utf8_lossy(&o.stdout);
    let names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(
        names,
        [
            "rise_time_s",
            "settling_time_s",
            "overshoot_pct",
            "peak",
            "peak_time_s",
            "steady_state"
        ]
    );
}

#[test]
fn stepinfo_measures_a_csv_column_and_refuses_bad_input() {
    let dir = std::env::temp_dir().join(format!("hexa-gcs-stepinfo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp");
    let csv = dir.join("step.csv");
    // A first-order step of 2 at t = 1 s on a baseline of 3: rise τ·ln 9.
    let tau = 0.2;
    let mut text = String::from("t_s,pitch_deg\n");
    for k in 0..3000 {
        let t = f64::from(k) * 0.001;
        let y = 3.0
            + if t < 1.0 {
                0.0
            } else {
                2.0 * (1.0 - (-(t - 1.0) / tau).exp())
            };
        text.push_str(&format!("{t},{y}\n"));
    }
    std::fs::write(&csv, text).expect("write");
    let path = csv.display().to_string();
    let o = stepinfo(&[
        "--csv",
        &path,
        "--column",
        "pitch_deg",
        "--t0",
        "1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let rise = v["rise_time_s"].as_f64().expect("rise");
    assert!((rise - tau * 9f64.ln()).abs() < 1e-3, "{v}");
    assert!((v["steady_state"].as_f64().expect("final") - 2.0).abs() < 1e-3);

    for (args, needle) in [
        (
            vec!["--csv", path.as_str(), "--column", "roll_deg"],
            "no column 'roll_deg'",
        ),
        (vec!["--num", "1", "--den", "1,-1"], "unstable"),
        (vec!["--num", "1"], "--den"),
        (vec![], "required"),
    ] {
        let o = stepinfo(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Built without the embedded simulator (`--no-default-features`), the bare command
/// says what it needs instead of opening a window on nothing.
#[cfg(not(feature = "simulator"))]
#[test]
fn without_the_simulator_the_bare_command_asks_for_a_port_or_a_replay() {
    let o = Command::new(BIN).arg("--no-record").output().expect("run");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("without the simulator") && err.contains("--port") && err.contains("--replay"),
        "{err}"
    );
    let mut station = hexa_gcs::station::Station::new();
    station.connect(hexa_gcs::station::LinkTarget::Simulator);
    assert!(!station.is_connected());
    assert_eq!(
        station.last_error.as_deref(),
        Some(hexa_gcs::station::NO_SIMULATOR)
    );
}

/// The station links the simulated vehicle, not hexa-sim's tools: imu-eval's peer
/// filters (`ahrs`, `vqf-rs`) stay out of the binary a user installs. (`image` is
/// eframe's own, for PNG icons, so it is in the station whatever hexa-sim does.)
#[test]
fn the_station_links_the_vehicle_not_the_simulators_tools() {
    let out = Command::new(env!("CARGO"))
        .args([
            "tree",
            "-p",
            "hexa-gcs",
            "-e",
            "normal",
            "--prefix",
            "none",
            "-f",
            "{p}",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    let tree = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "cargo tree: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let has = |name: &str| tree.lines().any(|l| l.starts_with(&format!("{name} v")));
    assert!(
        has("hexa-sim"),
        "the embedded simulator is in the station:\n{tree}"
    );
    for tool in ["ahrs", "vqf-rs"] {
        assert!(!has(tool), "the station links {tool}");
    }
}
