//! Processor in the loop (SPEC §11): the `hexa-fc` image on QEMU's `mps2-an386` as the
//! vehicle's [`FlightController`]. The plant stays here; every simulated millisecond
//! the samples go down the emulated UART and the PWM comes back before the plant moves
//! on (`hexa_firmware::pil` has the exchange). The station's bytes ride in the same
//! exchange, so `hexa-sim pil --pty` serves a station as `hexa-sim pty` does.

use std::collections::VecDeque;
use std::io::{Read, Write};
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
    #[error("no answer from the flight controller within {0:?}")]
    Timeout(Duration),
    #[error("the emulator exited")]
    Exited,
    #[error("the flight controller speaks protocol {got}, this host {expected}")]
    Version { got: u8, expected: u8 },
    #[error("the flight controller refused message {tag:?} (code {code})")]
    Refused { tag: char, code: u8 },
    #[error("unexpected answer from the flight controller: {0}")]
    Unexpected(String),
    #[error("a message did not fit the protocol: {0}")]
    Wire(#[from] pil::WireError),
}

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
    /// the image in this workspace.
    pub fn default_image() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../target/thumbv7em-none-eabihf/fc/hexa-fc")
    }
}

/// Loop costs measured on the emulated MCU, in SysTick counts (× [`INSTRUCTIONS_PER_COUNT`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopCosts {
    /// Ticks by the loops they ran: none, attitude only, attitude and position, position
    /// only; and the tick costs summed over each.
    pub ticks: [u64; 4],
    pub tick_counts: [u64; 4],
    /// The dearest tick.
    pub tick_max: u64,
    /// Samples handed over, and the counts spent taking them in.
    pub samples: u64,
    pub sample_counts: u64,
    /// Deepest stack the MCU reported, bytes.
    pub stack_peak: u32,
    /// Ticks exchanged, and the wall time they took.
    pub exchanged: u64,
    pub wall: Duration,
}

impl LoopCosts {
    fn mean(&self, class: usize) -> Option<f64> {
        (self.ticks[class] > 0).then(|| self.tick_counts[class] as f64 / self.ticks[class] as f64)
    }

    /// Instructions of one 150 Hz attitude step (estimator, position prediction,
    /// attitude PID, mixer): ticks that ran it, less ticks that ran nothing.
    pub fn attitude_step_instructions(&self) -> Option<f64> {
        Some((self.mean(1)? - self.mean(0)?) * INSTRUCTIONS_PER_COUNT as f64)
    }

    /// Instructions of one 30 Hz position step: ticks that ran both loops, less ticks
    /// that ran the attitude loop alone.
    pub fn position_step_instructions(&self) -> Option<f64> {
        Some((self.mean(2)? - self.mean(1)?) * INSTRUCTIONS_PER_COUNT as f64)
    }

    /// Instructions of a tick that ran no loop (supervision, telemetry schedule).
    pub fn idle_tick_instructions(&self) -> Option<f64> {
        Some(self.mean(0)? * INSTRUCTIONS_PER_COUNT as f64)
    }

    /// Instructions to take in one sample.
    pub fn sample_instructions(&self) -> Option<f64> {
        (self.samples > 0).then(|| {
            self.sample_counts as f64 * INSTRUCTIONS_PER_COUNT as f64 / self.samples as f64
        })
    }

    /// The dearest tick, instructions.
    pub fn worst_tick_instructions(&self) -> u64 {
        self.tick_max * INSTRUCTIONS_PER_COUNT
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
        let mut child = Command::new(&o.qemu)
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
            uplink: VecDeque::new(),
            report: FcReport::default(),
            dropped: 0,
            failure: None,
            costs: LoopCosts::default(),
        };
        // What the firmware reports before its first step, as in this process.
        fc.report.distance_setpoint_m = hexa_firmware::params::FirmwareParams::default()
            .tracking_distance_m;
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
                if self.deframer.push(b) == Deframed::Frame {
                    return Ok(Message::decode(self.deframer.payload(), now)?);
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match self.from_fc.recv_timeout(left) {
                Ok(bytes) => self.inbox.extend(bytes),
                Err(RecvTimeoutError::Timeout) => return Err(PilError::Timeout(ANSWER_TIMEOUT)),
                Err(RecvTimeoutError::Disconnected) => return Err(PilError::Exited),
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
        let class = match (out.loops & 1 != 0, out.loops & 2 != 0) {
            (false, false) => 0,
            (true, false) => 1,
            (true, true) => 2,
            (false, true) => 3,
        };
        c.ticks[class] += 1;
        c.tick_counts[class] += u64::from(out.tick_cost);
        c.tick_max = c.tick_max.max(u64::from(out.tick_cost));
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
