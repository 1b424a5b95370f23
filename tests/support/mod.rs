//! Shared by the loopback tests: the binaries, child processes that clean up after
//! themselves, pseudo-terminals, and a relay that can cut the "radio".
#![allow(dead_code)]

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsFd;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Once};
use std::time::{Duration, Instant};

/// The workspace's target directory for this profile (tests run from target/<p>/deps).
fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .expect("target/<profile>")
}

static BUILD: Once = Once::new();

/// Path of a workspace binary, building both when `cargo test` was asked for this
/// package alone.
pub fn bin(name: &str) -> PathBuf {
    let path = bin_dir().join(name);
    BUILD.call_once(|| {
        if !bin_dir().join("hexa-sim").exists() || !bin_dir().join("hexa-gcs").exists() {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = Command::new(cargo)
                .args(["build", "-p", "hexa-sim", "-p", "hexa-gcs", "--bins"])
                .status()
                .expect("cargo build");
            assert!(status.success(), "building the binaries failed");
        }
    });
    assert!(path.exists(), "{} missing", path.display());
    path
}

/// A child process killed and reaped when dropped, also when a test fails.
pub struct Proc(pub Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// What every vehicle in these tests runs with: the detection-model camera. These tests
/// measure the link, the station and the state machine in wall-clock time, several at
/// once; the rendered camera's 30 frames a second cost a dev-profile build (overflow
/// checks on, no vectorised loops) about a third of a core per vehicle, and seven
/// vehicles on a two-core CI machine then fall behind real time. The rendered camera
/// is tested in `onboard-sim/tests` (vision_flight, flight, mission), in simulated time.
pub const SIM_CAMERA: [&str; 2] = ["--camera", "model"];

/// `hexa-sim pty` with `args`: the process and the pty path it printed.
pub fn sim_pty(args: &[&str]) -> (Proc, String) {
    let mut child = Command::new(bin("hexa-sim"))
        .arg("pty")
        .args(SIM_CAMERA)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn hexa-sim pty");
    let stdout = child.stdout.take().expect("stdout");
    let mut line = String::new();
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("PTY line");
    let path = line
        .trim()
        .strip_prefix("PTY ")
        .expect("`PTY <path>` first")
        .to_owned();
    (Proc(child), path)
}

pub fn make_raw(f: &impl AsFd) {
    let mut t = nix::sys::termios::tcgetattr(f.as_fd()).expect("tcgetattr");
    nix::sys::termios::cfmakeraw(&mut t);
    nix::sys::termios::tcsetattr(f.as_fd(), nix::sys::termios::SetArg::TCSANOW, &t).expect("raw");
}

pub fn set_nonblocking(f: &impl AsFd) {
    use nix::fcntl::{FcntlArg, OFlag, fcntl};
    let flags = fcntl(f.as_fd(), FcntlArg::F_GETFL).expect("getfl");
    fcntl(
        f.as_fd(),
        FcntlArg::F_SETFL(OFlag::from_bits_truncate(flags) | OFlag::O_NONBLOCK),
    )
    .expect("setfl");
}

/// A pty pair owned by the test: the master end and the slave's path.
pub struct Pty {
    pub master: File,
    slave: Option<File>,
    pub path: String,
}

impl Pty {
    pub fn open() -> Pty {
        let p = nix::pty::openpty(None, None).expect("openpty");
        make_raw(&p.master);
        make_raw(&p.slave);
        set_nonblocking(&p.master);
        let path = nix::unistd::ttyname(p.slave.as_fd())
            .expect("ttyname")
            .display()
            .to_string();
        Pty {
            master: File::from(p.master),
            slave: Some(File::from(p.slave)),
            path,
        }
    }
}

/// Copies bytes between the vehicle's pty and a pty the station opens (through a
/// symlink, so it can be replaced), and can cut the link or unplug the port.
pub struct Relay {
    pub link_up: Arc<AtomicBool>,
    /// Set to replace the station-side pty (unplug, then replug) — the path stays.
    pub replug: Arc<AtomicBool>,
    pub unplugged: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// The path the station connects to.
    pub station_path: PathBuf,
}

impl Relay {
    /// Relay to a vehicle on the pty at `path` (`hexa-sim pty`).
    pub fn to_path(path: &str, dir: &Path) -> Relay {
        let vehicle = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .expect("open vehicle pty");
        make_raw(&vehicle);
        set_nonblocking(&vehicle);
        Relay::start(vehicle, dir)
    }

    /// Relay to a vehicle reached through `vehicle` (e.g. the master of a pty whose
    /// slave `hexa-sim serve` opened).
    pub fn start(vehicle: File, dir: &Path) -> Relay {
        let station_path = dir.join("ttyHEXA");
        let link_up = Arc::new(AtomicBool::new(true));
        let replug = Arc::new(AtomicBool::new(false));
        let unplugged = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        let (l, r, u, s, sp) = (
            link_up.clone(),
            replug.clone(),
            unplugged.clone(),
            stop.clone(),
            station_path.clone(),
        );
        let mut pty = Some(Pty::open());
        let _ = std::fs::remove_file(&sp);
        std::os::unix::fs::symlink(&pty.as_ref().expect("pty").path, &sp).expect("symlink");
        let thread = std::thread::spawn(move || {
            let mut vehicle = vehicle;
            let mut buf = [0u8; 4096];
            while !s.load(Ordering::Relaxed) {
                if r.swap(false, Ordering::Relaxed) {
                    // Unplug: close both ends; after a while plug a new one in at the same path.
                    let _ = std::fs::remove_file(&sp);
                    drop(pty.take()); // both ends closed: the station sees the port go
                    u.store(true, Ordering::Relaxed);
                    std::thread::sleep(Duration::from_millis(800));
                    let fresh = Pty::open();
                    std::os::unix::fs::symlink(&fresh.path, &sp).expect("symlink");
                    pty = Some(fresh);
                    u.store(false, Ordering::Relaxed);
                }
                let up = l.load(Ordering::Relaxed);
                if let Ok(n) = vehicle.read(&mut buf)
                    && n > 0
                    && up
                    && let Some(p) = pty.as_mut()
                {
                    let _ = p.master.write_all(&buf[..n]);
                }
                if let Some(p) = pty.as_mut()
                    && let Ok(n) = p.master.read(&mut buf)
                    && n > 0
                    && up
                {
                    let _ = vehicle.write_all(&buf[..n]);
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        });
        Relay {
            link_up,
            replug,
            unplugged,
            stop,
            thread: Some(thread),
            station_path,
        }
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

pub fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let d = std::env::temp_dir().join(format!("hexa-e2e-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Tick `station` until `pred` holds; the seconds it took, or `None` on timeout.
pub fn wait_for(
    station: &mut hexa_gcs::station::Station,
    timeout_s: f64,
    mut pred: impl FnMut(&hexa_gcs::station::Station) -> bool,
) -> Option<f64> {
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < timeout_s {
        station.tick();
        if pred(station) {
            return Some(start.elapsed().as_secs_f64());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

/// Percentile of a sorted slice.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// `python3`, if it can import `module`. Without it the caller's test is SKIPPED (said
/// past the harness's capture) and passes, except under `CI=true`, where CI installs
/// the client (`pip install …`, `hint`) and its absence is a failure.
pub fn python_with(module: &str, hint: &str) -> Option<&'static str> {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some("python3");
    }
    let msg = format!("SKIPPED: python3 with {module} not found ({hint})");
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{msg}: CI installs it"
    );
    let _ = writeln!(std::io::stderr(), "{msg}");
    None
}

/// A free local UDP port: bound, let go, handed on.
pub fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("free port")
        .port()
}

/// `hexa-gcs monitor` on `pty` with a MAVLink endpoint and commands allowed, its data
/// in a temporary directory.
pub fn station_with_mavlink(pty: &str, endpoint: &str, tag: &str) -> Proc {
    let dir = temp_dir(tag);
    Proc(
        Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port", pty, "--no-record"])
            .args(["--mavlink", endpoint, "--mavlink-commands"])
            .env("HEXA_GCS_DATA_DIR", &dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-gcs monitor"),
    )
}

/// Run `tests/clients/<script> <args…>`; its stdout, the test failing with everything
/// it printed unless it exited 0 with a last line starting `ok:`.
pub fn run_client<A: AsRef<std::ffi::OsStr>>(python: &str, script: &str, args: &[A]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/clients")
        .join(script);
    let out = Command::new(python)
        .arg(&path)
        .args(args)
        .output()
        .expect("python3");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let last = stdout.lines().last().unwrap_or("");
    assert!(
        out.status.success() && last.starts_with("ok:"),
        "{script} failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The image build and its skip policy, shared with `onboard-sim/tests/pil.rs`.
#[path = "../../onboard-sim/tests/support/fc_image.rs"]
mod fc_images;

/// The flight controller's image for `board` (`hexa_sim::pil::Board`), both built once
/// per test binary; `None`: SKIPPED (outside CI).
pub fn fc_image(board: hexa_sim::pil::Board) -> Option<PathBuf> {
    fc_images::built().then(|| board.default_image())
}
