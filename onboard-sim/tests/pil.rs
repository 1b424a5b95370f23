//! Processor in the loop (SPEC §11): the firmware built for the Cortex-M4F (`f32`) on
//! both boards — `hexa-fc` in QEMU's mps2-an386, `hexa-fc-f405` on its netduinoplus2
//! (the STM32F405) — beside the same firmware built for the host (`f64`).
//!
//! The images are built here if missing or stale (`cargo build -p hexa-fc --target
//! thumbv7em-none-eabihf --profile fc`). Without the target or `qemu-system-arm` each of
//! these tests says SKIPPED with its name (past the harness's capture, which would show
//! it as ok) and passes, except under `CI=true`, where they fail: CI installs both.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod support;

use support::fc_image::built;
use support::pty::{Reaper, open_raw, read_ready};

use hexa_protocol::{Decoder, FlightMode, Link, TokenId, push_token};
use hexa_sim::clock::Micros;
use hexa_sim::fc::FlightController;
use hexa_sim::firmware::Firmware;
use hexa_sim::hal::{Detection, Pwm, Sample};
use hexa_sim::params::{AttitudeEstimator, CameraMode};
use hexa_sim::pil::{Board, Channel, PilError, PilOptions, QemuFc, Tamper, TamperKind};
use hexa_sim::{Vehicle, VehicleConfig, script};

/// Both boards.
const BOARDS: [Board; 2] = [Board::Mps2, Board::F405];

/// Whether the images are built (once per test binary) and `test` runs; if not
/// (outside CI: under `CI=true` a missing image or emulator fails), the test says it was
/// SKIPPED, by name, past the harness's capture — the harness itself would list it as ok.
fn runs(test: &str) -> bool {
    let built = built();
    if !built {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: no processor-in-the-loop images (why: above)"
        );
    }
    built
}

/// `board`'s image for `test`, both built once per test binary; `None`: SKIPPED.
fn image(board: Board, test: &str) -> Option<PathBuf> {
    runs(test).then(|| board.default_image())
}

fn options(config: &VehicleConfig, board: Board) -> PilOptions {
    PilOptions::new(board, config.firmware.attitude_estimator, config.link)
}

fn qemu(config: &VehicleConfig, board: Board) -> QemuFc {
    // The tests run in parallel threads: the emulator must not die with the thread that
    // started it before the test is over, which it does not (it lives in the test's
    // own thread) — and it dies with the process if a test is killed.
    QemuFc::start(&options(config, board)).expect("the image boots in QEMU")
}

/// The host firmware, recording every tick's inputs.
struct Recorder {
    fw: Firmware,
    uplink: Vec<u8>,
    ticks: Vec<(Micros, Vec<Sample>, Vec<u8>)>,
}

impl FlightController for Recorder {
    fn receive(&mut self, bytes: &[u8], now: Micros) {
        self.uplink.extend_from_slice(bytes);
        self.fw.receive(bytes, now);
    }
    fn step(&mut self, now: Micros, dt: f64, samples: &[Sample], tx: &mut Vec<u8>) -> Pwm {
        let uplink = std::mem::take(&mut self.uplink);
        self.ticks.push((now, samples.to_vec(), uplink));
        self.fw.step(now, dt, samples, tx)
    }
    fn report(&self) -> hexa_sim::fc::FcReport {
        self.fw.report()
    }
    fn dropped_frames(&self) -> u64 {
        self.fw.dropped_frames()
    }
}

/// A sample as the wire carries it: every value rounded to `f32`, so both builds see
/// exactly the same inputs and only their arithmetic differs.
fn as_f32(s: &Sample) -> Sample {
    let r = |v: f64| f64::from(v as f32);
    let r3 = |a: [f64; 3]| a.map(r);
    match *s {
        Sample::Gyro { t, board, dps } => Sample::Gyro {
            t,
            board,
            dps: r3(dps),
        },
        Sample::Accel { t, board, g } => Sample::Accel { t, board, g: r3(g) },
        Sample::Mag { t, counts } => Sample::Mag {
            t,
            counts: r3(counts),
        },
        Sample::Ultrasonic { t, range_m } => Sample::Ultrasonic {
            t,
            range_m: range_m.map(r),
        },
        Sample::Camera {
            t,
            exposed,
            detection,
            area_px,
        } => Sample::Camera {
            t,
            exposed,
            detection: detection.map(|d| Detection {
                px: r(d.px),
                py: r(d.py),
                depth_m: r(d.depth_m),
            }),
            area_px,
        },
        Sample::Battery { t, cells } => Sample::Battery {
            t,
            cells: cells.map(r),
        },
        Sample::Gesture { .. } => *s,
    }
}

fn config() -> VehicleConfig {
    let mut c = VehicleConfig {
        seed: 7,
        ..VehicleConfig::default()
    };
    c.sensors.camera = CameraMode::Model;
    c
}

/// The host build (`f64`) and the MCU build (`f32`), fed one recorded sample sequence
/// (a take-off, tracking, a proceed, a gain upload) open loop, with the same `f32`
/// inputs: the same mode and failsafes every tick, the same downlink tokens in the same
/// order, every integer-valued one (modes, flags, counters, echoes) equal. The tolerances
/// on the continuous outputs are set by what they feed, not by this run: motor outputs
/// within 5 µs (0.5 % of the 1000 µs range; the thrust curve turns 5 µs into 1 % of
/// hover thrust), the attitude estimate within 0.25° (a quarter of what the filter errs
/// by on real recordings, docs/IMU.md). Both estimators.
#[test]
fn the_mcu_build_computes_what_the_host_build_does() {
    if !runs("the_mcu_build_computes_what_the_host_build_does") {
        return;
    }
    for board in BOARDS {
        for estimator in [AttitudeEstimator::Inertial, AttitudeEstimator::Dcm] {
            let mut c = config();
            c.firmware.attitude_estimator = estimator;
            compare_builds(&c, board);
        }
    }
}

/// Downlink tokens decoded from a byte stream, in order.
fn tokens(bytes: &[u8]) -> Vec<(TokenId, i32)> {
    let mut out = Vec::new();
    Decoder::downlink().feed(bytes, |r| {
        if let Ok(t) = r {
            out.push((t.id, t.value));
        }
    });
    out
}

/// Tokens whose value is a count, a code, a flag set or a gain (no physical unit in the
/// dictionary), or the clock: no rounding may touch them.
fn exact(id: TokenId) -> bool {
    matches!(id.entry().unit, hexa_protocol::Unit::None) || id == TokenId::Clock
}

fn compare_builds(c: &VehicleConfig, board: Board) {
    let recorder = Recorder {
        fw: Firmware::new(&c.firmware, c.link),
        uplink: Vec::new(),
        ticks: Vec::new(),
    };
    let mut v = Vehicle::with_fc(c, recorder).expect("valid");
    let lines = script::parse(
        "take-off",
        "1 send Ct1;\n9 send Cp1;\n11 send Pr5200;\n16 end\n",
    )
    .expect("script");
    script::run(&mut v, &lines, std::io::sink()).expect("runs");
    let ticks = std::mem::take(&mut v.fc_mut().ticks);
    assert!(ticks.len() >= 16_000);

    let mut host = Firmware::new(&c.firmware, c.link);
    let mut mcu = qemu(c, board);
    let (mut worst_pwm, mut worst_att, mut tracking) = (0i32, 0f64, 0);
    let (mut down_host, mut down_mcu) = (Vec::new(), Vec::new());
    for (k, (now, samples, uplink)) in ticks.iter().enumerate() {
        let samples: Vec<Sample> = samples.iter().map(as_f32).collect();
        FlightController::receive(&mut host, uplink, *now);
        mcu.receive(uplink, *now);
        let a = host.step(*now, 1e-3, &samples, &mut down_host);
        let b = mcu.step(*now, 1e-3, &samples, &mut down_mcu);
        assert_eq!(mcu.failure(), None);
        let (ra, rb) = (host.report(), mcu.report());
        assert_eq!(
            ra.state, rb.state,
            "tick {k}: the two builds disagree on the mode"
        );
        assert_eq!(ra.failsafe, rb.failsafe, "tick {k}");
        for (x, y) in a.iter().zip(&b) {
            worst_pwm = worst_pwm.max((i32::from(*x) - i32::from(*y)).abs());
        }
        for (x, y) in ra.attitude_deg.iter().zip(&rb.attitude_deg) {
            worst_att = worst_att.max((x - y).abs());
        }
        tracking += usize::from(ra.state == FlightMode::Tracking);
        assert_eq!(ra.distance_setpoint_m, rb.distance_setpoint_m, "tick {k}");
    }
    let (th, tm) = (tokens(&down_host), tokens(&down_mcu));
    assert_eq!(th.len(), tm.len(), "as many downlink tokens");
    let mut inexact = 0;
    for (k, ((ih, vh), (im, vm))) in th.iter().zip(&tm).enumerate() {
        assert_eq!(
            ih, im,
            "downlink token {k}: the same token in the same place"
        );
        if exact(*ih) {
            assert_eq!(vh, vm, "downlink token {k} ({ih:?}) is exact");
        } else {
            inexact += usize::from(vh != vm);
        }
    }
    let costs = mcu.costs();
    println!(
        "{board}, {:?}: native vs MCU over {} ticks: worst PWM difference {worst_pwm} µs, \
         worst attitude difference {worst_att:.4}°, {} downlink tokens of which {inexact} \
         differ in the last digits; MCU attitude step {:?} instructions, position step {:?}",
        c.firmware.attitude_estimator,
        ticks.len(),
        th.len(),
        costs.mean_instructions(&costs.attitude),
        costs.mean_instructions(&costs.position)
    );
    assert!(
        tracking > 8000,
        "the recording reached Tracking: {tracking} ticks"
    );
    assert!(
        th.len() > 10_000,
        "the downlink was compared: {} tokens",
        th.len()
    );
    assert!(worst_pwm <= 5, "PWM differs by {worst_pwm} µs");
    assert!(worst_att <= 0.25, "attitude differs by {worst_att}°");
}

/// Hold error in Tracking (m): RMS and worst of the distance from the setpoint (the
/// distance setpoint behind the target, 1 m up), from `from_s` on, out of a run's CSV.
fn hold_error(csv: &[u8], from_s: f64) -> (f64, f64, usize) {
    let text = String::from_utf8_lossy(csv);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (t, mode, x, y, z, tx, ty, d) = (
        col("t_s"),
        col("mode"),
        col("x_m"),
        col("y_m"),
        col("z_m"),
        col("target_x_m"),
        col("target_y_m"),
        col("distance_setpoint_m"),
    );
    let mut sum = 0.0;
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for line in lines {
        let f: Vec<f64> = line
            .split(',')
            .map(|v| v.parse().expect("number"))
            .collect();
        if f[t] < from_s || f[mode] != f64::from(FlightMode::Tracking as u8) {
            continue;
        }
        let dx = f[x] - (f[tx] - f[d]);
        let dy = f[y] - f[ty];
        let dz = -f[z] - 1.0;
        let e2 = dx * dx + dy * dy + dz * dz;
        sum += e2;
        worst = worst.max(e2.sqrt());
        n += 1;
    }
    ((sum / n.max(1) as f64).sqrt(), worst, n)
}

fn fly<F: FlightController>(v: &mut Vehicle<F>, text: &str) -> Vec<u8> {
    let lines = script::parse("scenario", text).expect("script");
    let mut csv = Vec::new();
    script::run(v, &lines, &mut csv).expect("runs");
    csv
}

/// The hover (`assets/scenarios/hover.txt`) on the MCU in closed loop holds within the
/// bounds the host firmware's own hold test sets (RMS ≤ 0.07 m, worst ≤ 0.16 m), and
/// both figures are printed beside the host run's with the same seed.
#[test]
fn a_pil_hover_holds_as_the_native_one_does() {
    if !runs("a_pil_hover_holds_as_the_native_one_does") {
        return;
    }
    let text = include_str!("../../assets/scenarios/hover.txt");
    let c = config();
    let mut native = Vehicle::new(&c).expect("valid");
    let (n_rms, n_max, n_rows) = hold_error(&fly(&mut native, text), 10.0);
    assert!(n_rows >= 1400, "native held in Tracking");
    assert!(n_rms <= 0.07 && n_max <= 0.16, "native: {n_rms} {n_max}");
    for board in BOARDS {
        let mut pil = Vehicle::with_fc(&c, qemu(&c, board)).expect("valid");
        let (p_rms, p_max, p_rows) = hold_error(&fly(&mut pil, text), 10.0);
        let costs = pil.fc().costs();
        println!(
            "hover hold error, t ≥ 10 s: native RMS {n_rms:.4} m, worst {n_max:.4} m \
             ({n_rows} rows); PIL on {board} RMS {p_rms:.4} m, worst {p_max:.4} m ({p_rows} \
             rows); real-time factor {:.2}",
            costs.real_time_factor()
        );
        assert!(p_rows >= 1400, "{board}: held in Tracking");
        assert!(
            p_rms <= 0.07 && p_max <= 0.16,
            "PIL on {board}: {p_rms} {p_max}"
        );
    }
}

/// Take off, proceed, land on the MCU: the modes the host run goes through, the
/// distance setpoint one step (0.25 m) closer, on the ground at the end.
#[test]
fn a_pil_mission_takes_off_proceeds_and_lands() {
    if !runs("a_pil_mission_takes_off_proceeds_and_lands") {
        return;
    }
    let text = "2 send Ct1;\n14 send Cp1;\n20 send Cl1;\n34 end\n";
    let mut c = config();
    c.firmware.attitude_estimator = AttitudeEstimator::Inertial;
    let modes = |csv: &[u8]| -> (Vec<String>, f64) {
        let text = String::from_utf8_lossy(csv);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
        let (mode, distance) = (col("mode"), col("distance_setpoint_m"));
        let mut out: Vec<String> = Vec::new();
        let mut closest: f64 = f64::INFINITY;
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            if out.last().map(String::as_str) != Some(f[mode]) {
                out.push(f[mode].to_owned());
            }
            closest = closest.min(f[distance].parse().expect("distance"));
        }
        (out, closest)
    };
    let mut native = Vehicle::new(&c).expect("valid");
    let native_csv = fly(&mut native, text);
    let (n_modes, n_dist) = modes(&native_csv);
    let (n_rms, n_max, _) = hold_error(&native_csv, 10.0);
    for board in BOARDS {
        let mut pil = Vehicle::with_fc(&c, qemu(&c, board)).expect("valid");
        let csv = fly(&mut pil, text);
        let (p_modes, p_dist) = modes(&csv);
        let (p_rms, p_max, _) = hold_error(&csv, 10.0);
        println!(
            "mission modes native {n_modes:?}, PIL on {board} {p_modes:?}; hold error in \
             Tracking from 10 s: native RMS {n_rms:.4} m, worst {n_max:.4} m; PIL RMS \
             {p_rms:.4} m, worst {p_max:.4} m"
        );
        assert_eq!(
            p_modes,
            ["0", "1", "2", "3", "0"],
            "{board}: Ground, Preflight, Tracking, Landing, Ground"
        );
        assert_eq!(p_modes, n_modes);
        assert_eq!((p_dist, n_dist), (1.25, 1.25), "one proceed step closer");
        // The native run's own figures are the bound (the proceed's step in the
        // setpoint is in both), with 2 cm and 5 cm of margin: under a third of the
        // hold test's bounds.
        assert!(
            p_rms <= n_rms + 0.02,
            "{board}: PIL RMS {p_rms} against native {n_rms}"
        );
        assert!(
            p_max <= n_max + 0.05,
            "{board}: PIL worst {p_max} against native {n_max}"
        );
        assert_eq!(pil.report().state, FlightMode::Ground);
        assert!(
            pil.plant().max_impact_mps < 1.0,
            "{board}: a soft touchdown"
        );
    }
}

/// A missing image and a missing emulator are errors that say what to do.
#[test]
fn a_missing_image_or_emulator_is_a_clear_error() {
    let c = config();
    let mut o = options(&c, Board::Mps2);
    o.image = "/nonexistent/hexa-fc".into();
    let e = QemuFc::start(&o).expect_err("no image");
    assert!(e.to_string().contains("cargo build -p hexa-fc"), "{e}");
    o.image = std::env::current_exe().expect("this test binary");
    o.qemu = "/nonexistent/qemu-system-arm".into();
    let e = QemuFc::start(&o).expect_err("no emulator");
    assert!(
        e.to_string().contains("apt-get install qemu-system-arm"),
        "{e}"
    );
}

/// One board's image on the other board's machine does not boot there: an error that
/// names the image the board wants, within the answer timeout, not a hang.
#[test]
fn an_image_on_the_wrong_board_is_a_clear_error() {
    if !runs("an_image_on_the_wrong_board_is_a_clear_error") {
        return;
    }
    let c = config();
    for (board, other) in [(Board::Mps2, Board::F405), (Board::F405, Board::Mps2)] {
        let mut o = options(&c, board);
        o.image = other.default_image();
        o.answer_timeout = Duration::from_secs(3);
        let started = Instant::now();
        let e = QemuFc::start(&o).expect_err("the wrong image");
        println!("{} on --board {board}: {e}", other.image_name());
        assert!(started.elapsed() < Duration::from_secs(15));
        assert!(matches!(e, PilError::NoBoot { .. }), "{e}");
        assert!(e.to_string().contains(board.image_name()), "{e}");
    }
}

/// Lockstep is repeatable byte for byte, whatever carries it: the same seeded take-off
/// on both boards, over semihosting and over the UART, writes the same CSV.
#[test]
fn every_board_and_channel_fly_the_same_bytes() {
    if !runs("every_board_and_channel_fly_the_same_bytes") {
        return;
    }
    let text = "1 send Ct1;\n5 end\n";
    let c = config();
    let mut first: Option<(String, Vec<u8>)> = None;
    for board in BOARDS {
        for channel in [Channel::Semihosting, Channel::Uart] {
            let mut o = options(&c, board);
            o.channel = channel;
            let fc = QemuFc::start(&o).expect("boots");
            let mut v = Vehicle::with_fc(&c, fc).expect("valid");
            let csv = fly(&mut v, text);
            let costs = v.fc().costs();
            let name = format!("{board} over {channel:?}");
            println!(
                "{name}: {} rows, real-time factor {:.2}, {:.1} B to the MCU and {:.1} B from it a tick",
                csv.iter().filter(|b| **b == b'\n').count(),
                costs.real_time_factor(),
                costs.bytes_to_fc as f64 / costs.exchanged as f64,
                costs.bytes_from_fc as f64 / costs.exchanged as f64,
            );
            assert_eq!(v.fc().failure(), None, "{name}");
            assert_eq!(v.report().state, FlightMode::Tracking, "{name}: took off");
            match &first {
                None => first = Some((name, csv)),
                Some((n0, c0)) => assert!(*c0 == csv, "{name} flew other bytes than {n0}"),
            }
        }
    }
}

/// A frame damaged or cut short between the plant and the image, either way, on either
/// channel and either board, stops the run with a message that names the tick — the
/// vehicle never flies on from a tick it did not get. On semihosting the MCU sees a
/// truncated frame at once (a host write is one read); on the UART the host's answer
/// timeout is what catches it.
#[test]
fn a_damaged_or_truncated_frame_stops_the_run_with_a_message() {
    if !runs("a_damaged_or_truncated_frame_stops_the_run_with_a_message") {
        return;
    }
    let c = config();
    for board in BOARDS {
        for channel in [Channel::Semihosting, Channel::Uart] {
            let truncated_to_fc = match channel {
                Channel::Semihosting => "received a truncated frame",
                Channel::Uart => "no answer",
            };
            let cases = [
                // Tick 0 too: the boot and the configuration before it are not ticks.
                (0, TamperKind::CorruptToFc, "received a damaged frame"),
                (300, TamperKind::CorruptToFc, "received a damaged frame"),
                (300, TamperKind::CorruptFromFc, "arrived damaged"),
                (300, TamperKind::TruncateToFc, truncated_to_fc),
                (0, TamperKind::TruncateFromFc, "truncated"),
            ];
            for (tick, kind, says) in cases {
                let mut o = options(&c, board);
                o.channel = channel;
                o.answer_timeout = Duration::from_secs(2);
                o.tamper = Some(Tamper { tick, kind });
                let fc = QemuFc::start(&o).expect("boots");
                let mut v = Vehicle::with_fc(&c, fc).expect("valid");
                v.run_for(0.5);
                let name = format!("{board} {channel:?} {kind:?} at tick {tick}");
                let failure = v.fc().failure();
                println!("{name}: {failure:?}");
                let failure = failure.unwrap_or_else(|| panic!("{name}: not caught"));
                assert!(failure.contains(says), "{name}: {failure}");
                assert!(
                    failure.contains(&format!("tick {tick}")),
                    "{name}: {failure}"
                );
                // Stopped where it broke: motors off from there on, no more exchanges.
                assert_eq!(v.fc().costs().exchanged, tick, "{name}");
            }
        }
    }
}

/// A station flies the MCU over `hexa-sim pil --pty`: the ground link multiplexed on
/// the PIL UART. Heartbeats and a take-off go in; telemetry comes back, and the mode
/// the MCU reports (`fm`) reaches Tracking.
#[test]
fn a_station_flies_the_mcu_over_a_pty() {
    let Some(image) = image(Board::Mps2, "a_station_flies_the_mcu_over_a_pty") else {
        return;
    };
    let child = Command::new(env!("CARGO_BIN_EXE_hexa-sim"))
        .args(["pil", "--pty", "--camera", "model", "--image"])
        .arg(image)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start hexa-sim pil --pty");
    let mut child = Reaper(child);
    let mut first = String::new();
    BufReader::new(child.0.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("the PTY line");
    let path = first
        .trim()
        .strip_prefix("PTY ")
        .expect("PTY <path>")
        .to_owned();
    let mut port = open_raw(&path);
    let mut dec = Decoder::downlink();
    let (mut mode, mut heard, mut seq) = (None, 0usize, 0);
    let (mut readiness, mut took_off) = (0i32, false);
    // What a station waits for before it offers Take off (`fp`): battery, sensors,
    // heartbeat. The MCU may run far slower than the wall clock on a busy machine.
    let ready = i32::from(
        hexa_protocol::Readiness::BATTERY_OK.0
            | hexa_protocol::Readiness::SENSORS_OK.0
            | hexa_protocol::Readiness::HEARTBEAT.0,
    );
    let start = Instant::now();
    let mut next_hb = start;
    let mut buf = [0u8; 1024];
    while start.elapsed() < Duration::from_secs(120) && mode != Some(FlightMode::Tracking) {
        if Instant::now() >= next_hb {
            let mut up = Vec::new();
            push_token(&mut up, Link::Uplink, TokenId::Heartbeat, seq, true).expect("hb");
            if !took_off && readiness & ready == ready {
                push_token(&mut up, Link::Uplink, TokenId::TakeOff, 1, true).expect("take off");
                took_off = true;
            }
            port.write_all(&up).expect("write pty");
            seq += 1;
            next_hb += Duration::from_millis(100);
        }
        let n = read_ready(&mut port, &mut buf, 20);
        if n == 0 {
            continue;
        }
        heard += n;
        dec.feed(&buf[..n], |r| match r {
            Ok(t) if t.id == TokenId::FlightMode => mode = FlightMode::from_wire(t.value),
            Ok(t) if t.id == TokenId::Readiness => readiness = t.value,
            _ => {}
        });
    }
    println!(
        "{heard} bytes of telemetry, mode {mode:?} after {:?}",
        start.elapsed()
    );
    let c = dec.counters();
    assert_eq!(
        (c.dropped(), c.noise),
        (0, 0),
        "clean bytes through the MCU: {c:?}"
    );
    assert!(took_off, "the MCU reported itself ready: fp {readiness}");
    assert_eq!(
        mode,
        Some(FlightMode::Tracking),
        "the station's take-off flew the MCU"
    );
}

/// The board on its own time: configured with a tick of 0, `hexa-fc` runs its loops off
/// the 1 kHz SysTick interrupt and speaks the ground link raw on its ground UART (UART0, USART1). Its telemetry
/// cycles come at the plan's rate by its own clock (`tm`), and a heartbeat typed at it
/// is echoed (`kh`); without sensor drivers it reports its sensors not ready.
#[test]
fn on_its_own_timer_the_image_keeps_the_telemetry_schedule() {
    if !runs("on_its_own_timer_the_image_keeps_the_telemetry_schedule") {
        return;
    }
    for board in BOARDS {
        on_its_own_timer(board);
    }
}

fn on_its_own_timer(board: Board) {
    use hexa_sim::firmware::pil::{self, Configure, Deframed, Deframer, Message};
    let image = board.default_image();
    let child = Command::new("qemu-system-arm")
        .args([
            "-M",
            board.machine(),
            "-display",
            "none",
            "-monitor",
            "none",
        ])
        .args([
            "-chardev",
            "stdio,id=uart0,mux=off,signal=off",
            "-serial",
            "chardev:uart0",
        ])
        .arg("-kernel")
        .arg(image)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("qemu-system-arm");
    let mut qemu = Reaper(child);
    let mut to_mcu = qemu.0.stdin.take().expect("stdin");
    let mut from_mcu = qemu.0.stdout.take().expect("stdout");
    let configure = Message::Configure(Configure {
        baud: 115_200,
        strict: false,
        checksum: true,
        estimator: 0,
        tick_us: 0,
        channel: Channel::Uart,
    });
    let mut frame = [0u8; pil::MAX_FRAME];
    let n = pil::encode_frame(&configure, Micros::ZERO, &mut frame).expect("frame");
    // Boot, then the answer to the configuration: two frames, then raw telemetry.
    let mut deframer = Deframer::default();
    let mut frames = 0;
    let mut buf = [0u8; 4096];
    let mut raw = Vec::new();
    let mut sent_config = false;
    let start = Instant::now();
    let mut dec = Decoder::downlink();
    let mut clock = Vec::new();
    let (mut echo, mut readiness) = (None, None);
    let mut sent_hb = false;
    while start.elapsed() < Duration::from_secs(30) && clock.last().is_none_or(|t| *t < 3000) {
        let got = from_mcu.read(&mut buf).expect("read");
        assert!(got > 0, "the emulator exited");
        for &b in &buf[..got] {
            if frames < 2 {
                if deframer.push(b) == Deframed::Frame {
                    assert!(matches!(
                        Message::decode(deframer.payload(), Micros::ZERO),
                        Ok(Message::Boot(_))
                    ));
                    frames += 1;
                }
            } else {
                raw.push(b);
            }
        }
        if frames == 1 && !sent_config {
            to_mcu.write_all(&frame[..n]).expect("configure");
            to_mcu.flush().expect("flush");
            sent_config = true;
        }
        dec.feed(&raw, |r| {
            if let Ok(t) = r {
                match t.id {
                    TokenId::Clock => clock.push(t.value),
                    TokenId::HeartbeatEcho => echo = Some(t.value),
                    TokenId::Readiness => readiness = Some(t.value),
                    _ => {}
                }
            }
        });
        raw.clear();
        if !sent_hb && clock.last().is_some_and(|t| *t > 500) {
            let mut up = Vec::new();
            push_token(&mut up, Link::Uplink, TokenId::Heartbeat, 7, true).expect("hb");
            to_mcu.write_all(&up).expect("heartbeat");
            to_mcu.flush().expect("flush");
            sent_hb = true;
        }
    }
    let (first, last) = (clock[1], *clock.last().expect("telemetry"));
    let cycles = (clock.len() - 2) as f64;
    let rate = cycles / (f64::from(last - first) * 1e-3);
    let plan = hexa_sim::firmware::telemetry::plan(115_200, true);
    println!(
        "{board}: {} cycles in {} ms of the board's time: {rate:.2} Hz (plan {:.2} Hz); kh {echo:?}, fp {readiness:?}",
        clock.len(),
        last - first,
        plan.cycle_hz
    );
    assert!(
        last >= 3000,
        "{board}: three seconds of the board's clock: {last} ms"
    );
    assert!(
        (rate / plan.cycle_hz - 1.0).abs() < 0.02,
        "{board}: {rate} Hz"
    );
    assert_eq!(echo, Some(7), "the heartbeat came through raw");
    let sensors_ok = hexa_protocol::Readiness::SENSORS_OK.0;
    assert!(readiness.is_some_and(|r| r & i32::from(sensors_ok) == 0));
}
