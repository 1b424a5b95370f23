//! The station flies the emulated MCU at the wall clock (SPEC §11, "PIL in real time"):
//! `hexa-gcs monitor` on `hexa-sim pil --pty` for over 30 s of the station's clock, the
//! vehicle's own clock (`tm`, in the monitor's `vehicle_clock=`) keeps pace with it
//! (ratio ≥ 0.98), and the heartbeats never break: no link-loss failsafe, the link
//! never anything but up.

mod support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hexa_sim::pil::Board;
use support::{Proc, SIM_CAMERA, bin, fc_image, temp_dir};

/// `t=<station s>` and `vehicle_clock=<vehicle s> s` of a monitor line.
fn clocks(line: &str) -> Option<(f64, Option<f64>)> {
    let field = |key: &str| {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(key))
            .map(str::to_owned)
    };
    let station: f64 = field("t=")?.parse().ok()?;
    let vehicle = field("vehicle_clock=").and_then(|v| v.parse().ok());
    Some((station, vehicle))
}

#[test]
fn the_station_flies_the_mcu_at_the_wall_clock() {
    let Some(image) = fc_image(Board::Mps2) else {
        return;
    };
    let mut sim = Command::new(bin("hexa-sim"))
        .args(["pil", "--pty"])
        .args(SIM_CAMERA)
        .arg("--image")
        .arg(&image)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("hexa-sim pil --pty");
    let mut first = String::new();
    BufReader::new(sim.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the PTY line");
    let _sim = Proc(sim);
    let pty = first
        .trim()
        .strip_prefix("PTY ")
        .expect("PTY <path>")
        .to_owned();
    let dir = temp_dir("pil-wall-clock");
    let mut gcs = Command::new(bin("hexa-gcs"))
        .args(["monitor", "--port", &pty, "--no-record"])
        .env("HEXA_GCS_DATA_DIR", &dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("hexa-gcs monitor");
    let lines = BufReader::new(gcs.stdout.take().expect("stdout"));
    let _gcs = Proc(gcs);
    let started = Instant::now();
    let mut first_heard: Option<(f64, f64)> = None;
    let mut last = None;
    let mut seen = Vec::new();
    for line in lines.lines() {
        let line = line.expect("a monitor line");
        seen.push(line.clone());
        let Some((station, vehicle)) = clocks(&line) else {
            continue;
        };
        if let Some(vehicle) = vehicle {
            assert!(
                !line.contains("link lost"),
                "the link-loss failsafe fired: {line}"
            );
            match first_heard {
                None => first_heard = Some((station, vehicle)),
                Some(_) => {
                    assert!(line.contains("link=connected"), "the link dropped: {line}");
                }
            }
            last = Some((station, vehicle));
        }
        if first_heard.is_some_and(|(s0, _)| station - s0 >= 31.0)
            || started.elapsed() > Duration::from_secs(90)
        {
            break;
        }
    }
    let ((s0, v0), (s1, v1)) = (
        first_heard.unwrap_or_else(|| panic!("no vehicle clock heard:\n{}", seen.join("\n"))),
        last.expect("heard"),
    );
    let ratio = (v1 - v0) / (s1 - s0);
    println!(
        "station {:.1} s, vehicle {:.3} s: vehicle clock / station clock {ratio:.4}",
        s1 - s0,
        v1 - v0
    );
    assert!(
        s1 - s0 >= 30.0,
        "30 s of the station's clock: {:.1} s",
        s1 - s0
    );
    assert!(
        ratio >= 0.98,
        "the vehicle ran at {ratio:.3}× the wall clock:\n{}",
        seen.join("\n")
    );
    assert!(
        ratio <= 1.02,
        "the vehicle ran ahead of the wall clock: {ratio:.3}"
    );
}
