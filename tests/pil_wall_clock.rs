//! The station flies the emulated MCU at the wall clock (SPEC §11, "PIL in real time"),
//! on both boards: the station's core — what `hexa-gcs monitor` and the window run, on
//! its own thread — on `hexa-sim pil --pty`, Take off pressed once the contract enables
//! it, then over 30 s of the station's clock in Tracking. The vehicle's own clock (`tm`)
//! keeps pace with the station's (ratio ≥ 0.98), the heartbeats never break (no
//! link-loss failsafe, the link up throughout), and the vehicle holds in Tracking.

mod support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hexa_gcs::link::LinkState;
use hexa_gcs::station::{LinkTarget, Station};
use hexa_gcs::station_core::{CoreThread, Pacing, SharedCore, StationCore};
use hexa_protocol::fsm::Input;
use hexa_protocol::{FlightMode, TokenId};
use hexa_sim::pil::Board;
use support::{Proc, SIM_CAMERA, bin, fc_image};

#[test]
fn the_station_flies_the_mps2_at_the_wall_clock() {
    at_the_wall_clock(Board::Mps2);
}

#[test]
fn the_station_flies_the_f405_at_the_wall_clock() {
    at_the_wall_clock(Board::F405);
}

/// The two run side by side (the harness's threads): two emulators, two vehicles and
/// two stations on the machine's cores at once.
fn at_the_wall_clock(board: Board) {
    let Some(image) = fc_image(board) else {
        return;
    };
    let sim = Command::new(bin("hexa-sim"))
        .args(["pil", "--pty", "--board", &board.to_string()])
        .args(SIM_CAMERA)
        .arg("--image")
        .arg(&image)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("hexa-sim pil --pty");
    let mut sim = Proc(sim);
    let mut first = String::new();
    BufReader::new(sim.0.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the PTY line");
    let pty = first
        .trim()
        .strip_prefix("PTY ")
        .expect("PTY <path>")
        .to_owned();
    let mut station = Station::new();
    station.connect(LinkTarget::Serial {
        path: pty,
        baud: hexa_protocol::serial::DEFAULT_BAUD,
    });
    let core = CoreThread::spawn_paced(
        SharedCore::new(StationCore::new(station)),
        None,
        Pacing::GridAndEvents,
    )
    .expect("the station core");
    let started = Instant::now();
    let (mut took_off, mut tracking_from) = (false, None::<(f64, f64)>);
    let mut last = (0.0, 0.0);
    let mut lines = Vec::new();
    while started.elapsed() < Duration::from_secs(90) {
        std::thread::sleep(Duration::from_millis(250));
        let mut c = core.shared().lock();
        let s = &mut c.station;
        let now = s.clock.now();
        let line = hexa_gcs::monitor::status_line(s, now);
        if lines.last() != Some(&line) {
            lines.push(line.clone());
        }
        let Some(vehicle) = s.vehicle_clock() else {
            continue;
        };
        let failsafe = s.failsafe().unwrap_or(hexa_protocol::Failsafe::empty());
        assert!(
            !failsafe.contains(hexa_protocol::Failsafe::LINK_LOST),
            "{board}: the link-loss failsafe fired: {line}"
        );
        if took_off {
            assert_eq!(s.link_state(), LinkState::Connected, "{board}: {line}");
        }
        if !took_off && hexa_gcs::commands::enabled(&s.store, s.link_state(), Input::TakeOff) {
            s.send(TokenId::TakeOff, 1).expect("take off");
            took_off = true;
        }
        match (s.mode(), tracking_from) {
            (Some(FlightMode::Tracking), None) => tracking_from = Some((now, vehicle)),
            (mode, Some(_)) => assert_eq!(
                mode,
                Some(FlightMode::Tracking),
                "{board}: left Tracking: {line}"
            ),
            _ => {}
        }
        last = (now, vehicle);
        if tracking_from.is_some_and(|(t0, _)| now - t0 >= 30.5) {
            break;
        }
    }
    drop(core);
    let (s0, v0) = tracking_from
        .unwrap_or_else(|| panic!("{board}: never in Tracking:\n{}", lines.join("\n")));
    let (s1, v1) = last;
    let ratio = (v1 - v0) / (s1 - s0);
    println!(
        "{board}: {:.1} s of the station's clock in Tracking, {:.3} s of the vehicle's: \
         ratio {ratio:.4}",
        s1 - s0,
        v1 - v0
    );
    assert!(
        s1 - s0 >= 30.0,
        "{board}: 30 s in Tracking: {:.1} s",
        s1 - s0
    );
    assert!(
        ratio >= 0.98,
        "{board}: the vehicle ran at {ratio:.3}× the wall clock:\n{}",
        lines.join("\n")
    );
}
