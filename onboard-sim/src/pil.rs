//! Processor in the loop (SPEC §11): the `hexa-fc` image on QEMU's `mps2-an386` as the
//! vehicle's [`FlightController`]. The plant stays here; every simulated millisecond
//! the samples go down the emulated UART and the PWM comes back before the plant moves
//! on (`hexa_firmware::pil` has the exchange). The station's bytes ride in the same
//! exchange, so `hexa-sim pil --pty` serves a station as `hexa-sim pty` does.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError};
use hexa_firmware::LinkConfig;
use hexa_firmware::pil::{self, Configure, Deframed, Deframer, Message, Tick};
use nalgebra::{Matrix3, Rotation3};

use crate::clock::Micros;
use crate::fc::{FcReport, FlightController};
use crate::hal::{PWM_OFF, Pwm, Sample};
use crate::params::AttitudeEstimator;
use crate::vehicle::PLANT_STEP_US;

/// Guest instructions per SysTick count under `-icount shift=0`: one instruction is a
/// nanosecond of virtual time and SysTick runs at the board's 25 MHz (measured: a loop
/// of 2 000 000 instructions read 50 000 counts).
pub const INSTRUCTIONS_PER_COUNT: u64 = 40;

/// How long a tick may take to answer before the emulator is declared hung.
const ANSWER_TIMEOUT: Duration = Duration::from_secs(20);

/// Why the flight controller in QEMU could not be started or stopped answering.
#[derive(Debug, thiserror::Error)]
pub enum PilError {
    #[error(
        "no flight-controller image at {0}: build it with `cargo build -p hexa-fc --target \
         thumbv7em-none-eabihf --profile fc` (and `rustup target add thumbv7em-none-eabihf`), \
         or name one with --image"
    )]
    NoImage(PathBuf),
    #[error("cannot start {qemu}: {source} (install it: `sudo apt-get install qemu-system-arm`)")]
    Spawn {
        qemu: String,
        source: std::io::Error,
    },
    #[error("the emulator's pipes: {0}")]
    Io(#[from] std::io::Error),
    #[error("no answer from the flight controller within {after:?}{}", mcu_said(.said))]
    Timeout { after: Duration, said: String },
    #[error("the emulator exited{}", mcu_said(.said))]
    Exited { said: String },
    #[error("the flight controller is at {mcu:?}, the plant at {host:?}: the two clocks parted")]
    Desync { mcu: Micros, host: Micros },
    #[error("PIL carries a ground link up to {max} baud, not {0}", max = pil::MAX_BAUD)]
    Baud(u32),
    #[error("the flight controller speaks protocol {got}, this host {expected}")]
    Version { got: u8, expected: u8 },
    #[error("the flight controller refused message {tag:?} (code {code})")]
    Refused { tag: char, code: u8 },
    #[error("unexpected answer from the flight controller: {0}")]
    Unexpected(String),
    #[error("a message did not fit the protocol: {0}")]
    Wire(#[from] pil::WireError),
}

/// What the MCU printed outside frames (a panic or fault message), for an error.
fn mcu_said(text: &str) -> String {
    let text = text.trim();
    if text.is_empty() {
        String::new()
    } else {
        format!("; it said: {text}")
    }
}

/// Most of the MCU's text outside frames kept for an error message.
const MAX_NOISE: usize = 512;

/// How to run the image.
#[derive(Debug, Clone)]
pub struct PilOptions {
    /// The ELF of `hexa-fc` for thumbv7em-none-eabihf.
    pub image: PathBuf,
    /// The emulator binary.
    pub qemu: String,
    pub estimator: AttitudeEstimator,
    pub link: LinkConfig,
}

impl PilOptions {
    /// Where `cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc` puts
    /// the image in this workspace (`CARGO_TARGET_DIR` honoured, a relative one taken
    /// from the workspace root, where the build runs).
    pub fn default_image() -> PathBuf {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map_or_else(|| root.join("target"), |t| root.join(t));
        target.join("thumbv7em-none-eabihf/fc/hexa-fc")
    }
}

/// Counts of one kind of work on the MCU: how often, in all, and the dearest.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cost {
    pub n: u64,
    pub counts: u64,
    pub max: u32,
}

impl Cost {
    fn add(&mut self, counts: u32) {
        self.n += 1;
        self.counts += u64::from(counts);
        self.max = self.max.max(counts);
    }

    /// Mean instructions per occurrence (`None` if it never ran).
    pub fn mean_instructions(&self) -> Option<f64> {
        (self.n > 0).then(|| self.counts as f64 * INSTRUCTIONS_PER_COUNT as f64 / self.n as f64)
    }

    /// The dearest occurrence, instructions.
    pub fn max_instructions(&self) -> u64 {
        u64::from(self.max) * INSTRUCTIONS_PER_COUNT
    }
}

/// Loop costs measured on the emulated MCU, in SysTick counts (× [`INSTRUCTIONS_PER_COUNT`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopCosts {
    /// The 150 Hz attitude step: estimator, position prediction, attitude PID, mixer.
    pub attitude: Cost,
    /// The 30 Hz position step: the position PID.
    pub position: Cost,
    /// Whole ticks: supervision, the loops due, the telemetry schedule.
    pub tick: Cost,
    /// Samples handed over, and the counts spent taking them in (per tick).
    pub samples: u64,
    pub sample_counts: u64,
    /// Deepest stack the MCU reported, bytes.
    pub stack_peak: u32,
    /// Ticks exchanged, and the wall time they took.
    pub exchanged: u64,
    pub wall: Duration,
}

impl LoopCosts {
    /// Instructions to take in one sample.
    pub fn sample_instructions(&self) -> Option<f64> {
        (self.samples > 0).then(|| {
            self.sample_counts as f64 * INSTRUCTIONS_PER_COUNT as f64 / self.samples as f64
        })
    }

    /// Simulated seconds per wall second.
    pub fn real_time_factor(&self) -> f64 {
        let sim = self.exchanged as f64 * PLANT_STEP_US as f64 * 1e-6;
        sim / self.wall.as_secs_f64().max(1e-9)
    }
}

/// The `hexa-fc` image running in `qemu-system-arm -M mps2-an386`.
pub struct QemuFc {
    child: Child,
    stdin: ChildStdin,
    from_fc: Receiver<Vec<u8>>,
    inbox: VecDeque<u8>,
    deframer: Deframer,
    /// Bytes outside frames (the fault handler's text), the last few hundred.
    noise: Vec<u8>,
    uplink: VecDeque<u8>,
    report: FcReport,
    dropped: u64,
    failure: Option<String>,
    costs: LoopCosts,
}

impl std::fmt::Debug for QemuFc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QemuFc")
            .field("pid", &self.child.id())
            .field("failure", &self.failure)
            .finish_non_exhaustive()
    }
}

impl QemuFc {
    /// Boot the image and configure its firmware.
    pub fn start(o: &PilOptions) -> Result<QemuFc, PilError> {
        if !o.image.is_file() {
            return Err(PilError::NoImage(o.image.clone()));
        }
        if o.link.baud > pil::MAX_BAUD {
            return Err(PilError::Baud(o.link.baud));
        }
        let mut command = Command::new(&o.qemu);
        // Its own process group: a Ctrl-C in the terminal reaches hexa-sim, which stops
        // the emulator itself (and the run ends with a reason, not "emulator exited").
        command.process_group(0);
        // SAFETY: the closure runs in the child between fork and exec and makes one
        // system call (prctl), which is async-signal-safe; it touches no memory of ours.
        unsafe {
            command.pre_exec(|| {
                // If hexa-sim dies without dropping us (SIGKILL), so does the emulator.
                nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGKILL)
                    .map_err(std::io::Error::from)
            });
        }
        let mut child = command
            .args(["-M", "mps2-an386", "-display", "none", "-monitor", "none"])
            // UART0 on stdio, raw: no mux (0x01 is data, not an escape), no signals.
            .args(["-chardev", "stdio,id=uart0,mux=off,signal=off"])
            .args(["-serial", "chardev:uart0"])
            // One instruction = 1 ns of virtual time: SysTick counts instructions.
            .args(["-icount", "shift=0"])
            .arg("-kernel")
            .arg(&o.image)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|source| PilError::Spawn {
                qemu: o.qemu.clone(),
                source,
            })?;
        let (Some(stdin), Some(mut stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            return Err(PilError::Unexpected("no pipes to the emulator".into()));
        };
        let (tx, from_fc) = crossbeam_channel::unbounded();
        std::thread::Builder::new()
            .name("qemu-uart".into())
            .spawn(move || {
                let mut buf = [0u8; 4096];
                while let Ok(n) = stdout.read(&mut buf) {
                    if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                        break;
                    }
                }
            })?;
        let mut fc = QemuFc {
            child,
            stdin,
            from_fc,
            inbox: VecDeque::new(),
            deframer: Deframer::default(),
            noise: Vec::new(),
            uplink: VecDeque::new(),
            report: FcReport::default(),
            dropped: 0,
            failure: None,
            costs: LoopCosts::default(),
        };
        // What the firmware reports before its first step, as in this process.
        fc.report.distance_setpoint_m =
            hexa_firmware::params::FirmwareParams::default().tracking_distance_m;
        fc.expect_boot()?;
        fc.send(
            &Message::Configure(Configure {
                baud: o.link.baud,
                strict: o.link.strict,
                checksum: o.link.checksum,
                estimator: match o.estimator {
                    AttitudeEstimator::Inertial => 0,
                    AttitudeEstimator::Dcm => 1,
                },
                tick_us: PLANT_STEP_US as u32,
            }),
            Micros::ZERO,
        )?;
        fc.expect_boot()?;
        Ok(fc)
    }

    /// The loop costs measured so far.
    pub fn costs(&self) -> &LoopCosts {
        &self.costs
    }

    fn expect_boot(&mut self) -> Result<(), PilError> {
        match self.receive(Micros::ZERO)? {
            Message::Boot(b) if b.version == pil::VERSION => Ok(()),
            Message::Boot(b) => Err(PilError::Version {
                got: b.version,
                expected: pil::VERSION,
            }),
            other => Err(unexpected(other)),
        }
    }

    fn send(&mut self, m: &Message, now: Micros) -> Result<(), PilError> {
        let mut frame = [0u8; pil::MAX_FRAME];
        let n = pil::encode_frame(m, now, &mut frame)?;
        self.stdin.write_all(&frame[..n])?;
        self.stdin.flush()?;
        Ok(())
    }

    fn receive(&mut self, now: Micros) -> Result<Message, PilError> {
        let deadline = Instant::now() + ANSWER_TIMEOUT;
        loop {
            while let Some(b) = self.inbox.pop_front() {
                let skipped = self.deframer.skipped;
                if self.deframer.push(b) == Deframed::Frame {
                    return Ok(Message::decode(self.deframer.payload(), now)?);
                }
                if self.deframer.skipped != skipped {
                    if self.noise.len() >= MAX_NOISE {
                        self.noise.remove(0);
                    }
                    self.noise.push(b);
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            let text = || String::from_utf8_lossy(&self.noise).into_owned();
            match self.from_fc.recv_timeout(left) {
                Ok(bytes) => self.inbox.extend(bytes),
                Err(RecvTimeoutError::Timeout) => {
                    return Err(PilError::Timeout {
                        after: ANSWER_TIMEOUT,
                        said: text(),
                    });
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(PilError::Exited { said: text() });
                }
            }
        }
    }

    fn exchange(
        &mut self,
        now: Micros,
        samples: &[Sample],
        tx: &mut Vec<u8>,
    ) -> Result<Pwm, PilError> {
        let started = Instant::now();
        let mut tick = Tick::default();
        for s in samples {
            if tick.samples.push(*s).is_err() {
                return Err(PilError::Unexpected(format!(
                    "{} samples in one millisecond: more than a tick carries",
                    samples.len()
                )));
            }
        }
        while tick.uplink.len() < pil::MAX_UPLINK_PER_TICK {
            let Some(b) = self.uplink.pop_front() else {
                break;
            };
            let _ = tick.uplink.push(b);
        }
        self.send(&Message::Tick(tick), now)?;
        let out = match self.receive(now)? {
            Message::Out(o) => o,
            other => return Err(unexpected(other)),
        };
        if out.now != now {
            return Err(PilError::Desync {
                mcu: out.now,
                host: now,
            });
        }
        let [r, p, y] = out.attitude_deg.map(f64::from);
        self.report = FcReport {
            state: out.state,
            failsafe: out.failsafe,
            attitude_deg: [r, p, y],
            attitude: rotation_zyx(r.to_radians(), p.to_radians(), y.to_radians()),
            distance_setpoint_m: f64::from(out.distance_setpoint_m),
        };
        self.dropped = u64::from(out.dropped_frames);
        let c = &mut self.costs;
        if let Some(counts) = out.attitude_cost {
            c.attitude.add(counts);
        }
        if let Some(counts) = out.position_cost {
            c.position.add(counts);
        }
        c.tick.add(out.tick_cost);
        c.samples += samples.len() as u64;
        c.sample_counts += u64::from(out.samples_cost);
        c.stack_peak = c.stack_peak.max(out.stack_peak);
        c.exchanged += 1;
        c.wall += started.elapsed();
        tx.extend_from_slice(&out.downlink);
        Ok(out.pwm)
    }
}

fn unexpected(m: Message) -> PilError {
    match m {
        Message::Error { tag, code } => PilError::Refused {
            tag: char::from(tag),
            code,
        },
        other => PilError::Unexpected(format!("{other:?}")),
    }
}

/// Body → NED from roll, pitch, yaw (ZYX), radians.
fn rotation_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(roll, pitch, yaw).matrix()
}

impl FlightController for QemuFc {
    fn receive(&mut self, bytes: &[u8], _now: Micros) {
        // Delivered with the next tick, at most MAX_UPLINK_PER_TICK a millisecond.
        self.uplink.extend(bytes);
    }

    fn step(&mut self, now: Micros, _dt: f64, samples: &[Sample], tx: &mut Vec<u8>) -> Pwm {
        if self.failure.is_some() {
            return PWM_OFF;
        }
        match self.exchange(now, samples, tx) {
            Ok(pwm) => pwm,
            Err(e) => {
                log::error!("flight controller: {e}");
                self.failure = Some(e.to_string());
                PWM_OFF
            }
        }
    }

    fn report(&self) -> FcReport {
        self.report
    }

    fn dropped_frames(&self) -> u64 {
        self.dropped
    }

    fn failure(&self) -> Option<String> {
        self.failure.clone()
    }
}

impl Drop for QemuFc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
