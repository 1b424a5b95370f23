//! `hexa-sim` as a person uses it: over a real pty, `run` twice, wrong input.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hexa_protocol::{Decoder, FlightMode, Link, RejectReason, TokenId, push_token};

mod support;

use support::pty::{Reaper, open_raw, read_ready};

const BIN: &str = env!("CARGO_BIN_EXE_hexa-sim");

/// Read and decode the downlink for `secs`, returning the last value of each token.
fn listen(
    port: &mut File,
    dec: &mut Decoder,
    secs: f64,
    last: &mut std::collections::HashMap<TokenId, i32>,
) {
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    let mut buf = [0u8; 1024];
    while Instant::now() < deadline {
        let n = read_ready(port, &mut buf, 20);
        if n == 0 {
            continue;
        }
        dec.feed(&buf[..n], |r| {
            if let Ok(t) = r {
                last.insert(t.id, t.value);
            }
        });
    }
}

#[test]
fn a_client_on_a_real_pty_sees_answers_counters_and_modes() {
    let mut child = Reaper(
        Command::new(BIN)
            .arg("pty")
            .arg("--seed")
            .arg("3")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn hexa-sim pty"),
    );
    let stdout = child.0.stdout.take().expect("stdout");
    let mut first = String::new();
    BufReader::new(stdout)
        .read_line(&mut first)
        .expect("first line");
    let path = first
        .trim()
        .strip_prefix("PTY ")
        .expect("first line is `PTY <path>`")
        .to_owned();
    let mut port = open_raw(&path);
    let mut dec = Decoder::downlink();
    let mut last = std::collections::HashMap::new();
    let send = |port: &mut File, id, v| {
        let mut b = Vec::new();
        push_token(&mut b, Link::Uplink, id, v, true).expect("encode");
        port.write_all(&b).expect("write");
    };
    // Heartbeat: echoed.
    send(&mut port, TokenId::Heartbeat, 41);
    listen(&mut port, &mut dec, 0.5, &mut last);
    assert_eq!(last.get(&TokenId::HeartbeatEcho), Some(&41));
    assert_eq!(
        last.get(&TokenId::FlightMode),
        Some(&(FlightMode::Ground as i32))
    );
    // Garbage and an out-of-range value: rejected with the right reasons.
    port.write_all(b"garbage!;").expect("write");
    listen(&mut port, &mut dec, 0.2, &mut last);
    assert_eq!(
        last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Syntax as i32))
    );
    port.write_all(b"Tc2500;").expect("write");
    listen(&mut port, &mut dec, 0.2, &mut last);
    assert_eq!(
        last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Range as i32))
    );
    assert_eq!(last.get(&TokenId::Rejected), Some(&2));
    // Take off with heartbeats going: Preflight, then Tracking in the telemetry.
    let start = Instant::now();
    send(&mut port, TokenId::TakeOff, 1);
    let mut seen_preflight = false;
    let mut hb = 42;
    while start.elapsed() < Duration::from_secs(8) {
        send(&mut port, TokenId::Heartbeat, hb);
        hb += 1;
        listen(&mut port, &mut dec, 0.1, &mut last);
        seen_preflight |= last.get(&TokenId::FlightMode) == Some(&(FlightMode::Preflight as i32));
        if last.get(&TokenId::FlightMode) == Some(&(FlightMode::Tracking as i32)) {
            break;
        }
    }
    assert!(seen_preflight, "Preflight seen in telemetry");
    assert_eq!(
        last.get(&TokenId::FlightMode),
        Some(&(FlightMode::Tracking as i32))
    );
    assert_eq!(last.get(&TokenId::Accepted), Some(&1));
    send(&mut port, TokenId::Kill, 1);
    listen(&mut port, &mut dec, 0.3, &mut last);
    assert_eq!(
        last.get(&TokenId::FlightMode),
        Some(&(FlightMode::Ground as i32))
    );
    assert_eq!(
        dec.counters().checksum + dec.counters().syntax,
        0,
        "a clean link"
    );
}

fn run_script(script: &str, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let dir = tempdir();
    let path = dir.join("script.txt");
    std::fs::write(&path, script).expect("write script");
    Command::new(BIN)
        .args(["run", "--script"])
        .arg(&path)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("run hexa-sim")
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "hexa-sim-test-{}-{}",
        std::process::id(),
        rand_suffix()
    ));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn rand_suffix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

#[test]
fn run_twice_with_the_same_seed_gives_identical_csv() {
    let dir = tempdir();
    let script = "1 send Ct1;\n12 send Cp1;\n15 send Cl1;\n20 end\n";
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    for (out, seed) in [(&a, "7"), (&b, "7"), (&c, "8")] {
        let o = run_script(script, out, &["--seed", seed]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (a, b, c) = (
        std::fs::read(a).expect("a"),
        std::fs::read(b).expect("b"),
        std::fs::read(c).expect("c"),
    );
    assert_eq!(a, b, "same seed, same bytes");
    assert_ne!(a, c, "another seed, other noise");
    // The model camera is another sensor: same seed, other bytes, and repeatable too.
    let (m1, m2) = (dir.join("m1.csv"), dir.join("m2.csv"));
    for out in [&m1, &m2] {
        let o = run_script(script, out, &["--seed", "7", "--camera", "model"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (m1, m2) = (
        std::fs::read(m1).expect("m1"),
        std::fs::read(m2).expect("m2"),
    );
    assert_eq!(m1, m2, "model camera: same seed, same bytes");
    assert_ne!(m1, a, "the camera changes the flight");
    let header = String::from_utf8_lossy(&a)
        .lines()
        .next()
        .unwrap_or_default()
        .to_owned();
    for col in [
        "t_s",
        "mode",
        "x_m",
        "target_x_m",
        "est_yaw_deg",
        "m6",
        "bat_v",
        "failsafe",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "column {col} in {header}"
        );
    }
    assert_eq!(
        String::from_utf8_lossy(&a).lines().count(),
        1 + 2000,
        "one row per 10 ms"
    );
}

#[test]
fn wrong_input_gives_a_clear_error_and_exit_code_2() {
    let dir = tempdir();
    let out = dir.join("x.csv");
    let o = run_script("0 send Ct1;\n1 hover please\n", &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("script.txt:2:") && err.contains("unknown action"),
        "{err}"
    );

    let o = run_script("1 end\n", &out, &["--fault", "wind=3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown fault 'wind'"));

    let o = run_script("1 end\n", &out, &["--baud", "12"]);
    assert_eq!(o.status.code(), Some(2));

    let o = run_script("1 end\n", &out, &["--camera", "pinhole"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rendered") && err.contains("model"), "{err}");

    let o = Command::new(BIN)
        .args(["serve", "--port", "/dev/does-not-exist"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/dev/does-not-exist"));

    let o = Command::new(BIN)
        .args(["run", "--script", "/nonexistent.txt", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent.txt"));

    for sub in ["serve", "pty", "run", "pil"] {
        let o = Command::new(BIN)
            .args([sub, "--help"])
            .output()
            .expect("help");
        assert!(o.status.success());
        let help = String::from_utf8_lossy(&o.stdout);
        assert!(
            help.contains("--seed") && help.contains("--camera"),
            "{help}"
        );
    }
}

/// Each subcommand lists only the options it takes: the link's, the faults' and the
/// pace's flags belong to the subcommands that fly a vehicle, not to `gestures stream`
/// (which reads a recording), and a flag given to a subcommand that does not take it
/// is clap's usage error, exit 2, not silently ignored.
#[test]
fn each_subcommand_offers_only_the_options_it_takes() {
    let help = |args: &[&str]| {
        let o = Command::new(BIN)
            .args(args)
            .arg("--help")
            .output()
            .expect("help");
        assert!(o.status.success(), "{args:?}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let flying = ["--strict", "--no-checksum", "--fault", "--seed", "--baud"];
    let stream = help(&["gestures", "stream"]);
    for flag in flying.iter().chain(&["--speed", "--camera", "--gestures"]) {
        assert!(
            !stream.contains(flag),
            "`gestures stream` offers {flag}:\n{stream}"
        );
    }
    assert!(stream.contains("--sensor-pitch-deg"), "{stream}");
    for sub in ["serve", "pty", "run", "pil"] {
        let text = help(&[sub]);
        for flag in flying {
            assert!(text.contains(flag), "`{sub}` lacks {flag}:\n{text}");
        }
        // `run` plays its script as fast as the CPU allows: no pace to set.
        assert_eq!(text.contains("--speed"), sub != "run", "`{sub}`:\n{text}");
    }
    let imu_eval = help(&["imu-eval"]);
    assert!(imu_eval.contains("--estimator") && !imu_eval.contains("--seed"));

    let o = Command::new(BIN)
        .args(["gestures", "stream", "--speed", "2"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("unexpected argument '--speed'"), "{stderr}");
}

/// `pil` as a new user meets it: neither a script nor a pty, half a script, no image,
/// no emulator, a bad script — each a message that says what to do, and exit 2.
#[test]
fn pil_without_what_it_needs_says_so() {
    let dir = tempdir();
    let script = dir.join("s.txt");
    std::fs::write(&script, "1 end\n").expect("write");
    let out = dir.join("o.csv");
    let pil = |args: &[&str]| {
        Command::new(BIN)
            .arg("pil")
            .args(args)
            .output()
            .expect("run")
    };

    let o = pil(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--script"),
        "{o:?}"
    );

    let o = pil(&["--script", script.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--out"),
        "{o:?}"
    );

    let o = pil(&["--pty", "--script", script.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(2), "--pty and --script together");

    let (s, o_path) = (
        script.to_str().expect("utf-8"),
        out.to_str().expect("utf-8"),
    );
    let o = pil(&[
        "--script",
        s,
        "--out",
        o_path,
        "--image",
        "/nonexistent/hexa-fc",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/nonexistent/hexa-fc") && err.contains("cargo build -p hexa-fc"),
        "{err}"
    );

    let o = pil(&[
        "--script", s, "--out", o_path, "--image", BIN, "--qemu", "/no/qemu",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/no/qemu") && err.contains("qemu-system-arm"),
        "{err}"
    );
    assert!(!out.exists(), "no CSV from a run that never started");
}

#[test]
fn sigterm_stops_the_pty_server_cleanly() {
    let mut child = Reaper(
        Command::new(BIN)
            .arg("pty")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn"),
    );
    let stdout = child.0.stdout.take().expect("stdout");
    let mut first = String::new();
    BufReader::new(stdout)
        .read_line(&mut first)
        .expect("first line");
    assert!(first.starts_with("PTY /dev/"));
    let pid = nix::unistd::Pid::from_raw(child.0.id() as i32);
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGTERM).expect("signal");
    let deadline = Instant::now() + Duration::from_secs(3);
    loop {
        if let Some(status) = child.0.try_wait().expect("wait") {
            assert!(status.success(), "exit {status:?}");
            break;
        }
        assert!(Instant::now() < deadline, "did not stop on SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The step metrics are the station's (`hexa-gcs stepinfo`); the vehicle's old hidden
/// `stepinfo` pointer is gone, and the subcommand is refused as any unknown one is.
#[test]
fn stepinfo_is_the_station_s_not_the_vehicle_s() {
    let o = Command::new(BIN)
        .args(["stepinfo", "--num", "101", "--den", "1,6.848,95.52"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unrecognized subcommand 'stepinfo'"), "{err}");
}

/// Issue 24, item 3: a scripted target walked to x = 6.5 m leaves the default room
/// (x −3…5 m) through its wall, where the rendered camera cannot see it. `run` refuses
/// the script at load, saying when and where, and how to make the room bigger; with
/// `--room` big enough, or the model camera, the same script runs. Bad `--room` values
/// are refused by name.
#[test]
fn a_target_path_through_the_wall_is_refused_at_load() {
    let dir = tempdir();
    let out = dir.join("wall.csv");
    let script = "0 send Ct1;\n3 target 1.5 0 -1.0 0.5 0 0\n16 end\n";
    let o = run_script(script, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    // 1.5 m + 0.5 m/s · t reaches 4.9 m (the wall less the target's radius) at t = 9.8 s.
    assert!(
        err.contains("the target leaves the room at t = 9.85 s")
            && err.contains("x -3…5 m")
            && err.contains("--room XMIN,YMIN,XMAX,YMAX"),
        "{err}"
    );
    assert!(!out.exists() || std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0) == 0);
    let o = run_script(script, &out, &["--room", "-3,-3,9,3"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run_script(script, &out, &["--camera", "model"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for bad in ["-3,-3,9", "5,-3,-3,3", "a,b,c,d"] {
        let o = run_script(script, &out, &["--room", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--room"),
            "{bad}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
