//! Processor in the loop (SPEC §11): the `hexa-fc` image on QEMU — `mps2-an386`, or the
//! STM32F405 on `netduinoplus2` ([`Board`]) — as the vehicle's [`FlightController`].
//! The plant stays here; every simulated millisecond the samples go to the MCU and the
//! PWM comes back before the plant moves on (`hexa_firmware::pil` has the exchange).
//! The boot and the configuration go over the board's UART; the ticks then go over
//! semihosting, a frame per trap, unless [`PilOptions::channel`] keeps them on the UART
//! ([`channel`] has the host's end). The station's bytes ride in the same exchange, so
//! `hexa-sim pil --pty` serves a station as `hexa-sim pty` does.

mod board;
mod channel;
mod costs;
mod error;

use std::collections::VecDeque;
use std::fs::File;
use std::os::fd::OwnedFd;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hexa_firmware::LinkConfig;
pub use hexa_firmware::pil::Channel;
use hexa_firmware::pil::{self, Configure, Message, Tick};
use nalgebra::{Matrix3, Rotation3};

use crate::clock::Micros;
use crate::fc::{FcReport, FlightController};
use crate::hal::{PWM_OFF, Pwm, Sample};
use crate::params::AttitudeEstimator;
use crate::vehicle::PLANT_STEP_US;
pub use board::Board;
use channel::{Fifos, Got, Pipes};
pub use costs::{Cost, LoopCosts};
pub use error::PilError;

/// How long a tick may take to answer before the emulator is declared hung.
pub const ANSWER_TIMEOUT: Duration = Duration::from_secs(20);

/// A fault injected into one exchange, to test that damage is caught: the run must
/// stop with a message, never fly on something else.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tamper {
    /// The exchange (tick, counted from 0) it strikes.
    pub tick: u64,
    pub kind: TamperKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TamperKind {
    /// A byte of the tick's frame flipped on its way to the MCU.
    CorruptToFc,
    /// Only the first half of the tick's frame sent.
    TruncateToFc,
    /// A byte of the answer flipped on its way back.
    CorruptFromFc,
    /// Only the first 8 bytes of the answer let through.
    TruncateFromFc,
}

/// How to run the image.
#[derive(Debug, Clone)]
pub struct PilOptions {
    /// The ELF of `hexa-fc` (or `hexa-fc-f405`) for thumbv7em-none-eabihf.
    pub image: PathBuf,
    /// The emulator binary.
    pub qemu: String,
    pub board: Board,
    /// Where the ticks go after the configuration: semihosting (fast, the default) or
    /// the board's UART (as on a real board; 0.6–1.3× real time on the mps2, about half
    /// on the F405: docs/PERFORMANCE.md).
    pub channel: Channel,
    pub estimator: AttitudeEstimator,
    pub link: LinkConfig,
    /// How long an answer may take before the emulator is declared hung.
    pub answer_timeout: Duration,
    /// A fault to inject (tests of the exchange's checks).
    pub tamper: Option<Tamper>,
}

impl PilOptions {
    /// `board`'s default image on the default emulator, over semihosting.
    pub fn new(board: Board, estimator: AttitudeEstimator, link: LinkConfig) -> PilOptions {
        PilOptions {
            image: board.default_image(),
            qemu: "qemu-system-arm".into(),
            board,
            channel: Channel::Semihosting,
            estimator,
            link,
            answer_timeout: ANSWER_TIMEOUT,
            tamper: None,
        }
    }
}

/// The `hexa-fc` image running in `qemu-system-arm`.
pub struct QemuFc {
    child: Child,
    pipes: Pipes,
    uplink: VecDeque<u8>,
    report: FcReport,
    dropped: u64,
    failure: Option<String>,
    costs: LoopCosts,
    answer_timeout: Duration,
    tamper: Option<Tamper>,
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
        // QEMU runs in the FIFOs' directory (the image opens them by relative name), so
        // the image's path must not depend on ours.
        let image = std::fs::canonicalize(&o.image)?;
        let fifos = match o.channel {
            Channel::Semihosting => Some(Fifos::create()?),
            Channel::Uart => None,
        };
        // A program named by a path is found from our directory, not from QEMU's.
        let qemu = if o.qemu.contains('/') {
            std::fs::canonicalize(&o.qemu).unwrap_or_else(|_| PathBuf::from(&o.qemu))
        } else {
            PathBuf::from(&o.qemu)
        };
        let mut command = Command::new(&qemu);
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
        if let Some(f) = &fifos {
            command
                .current_dir(&f.dir)
                // target=native: the traps are served by QEMU on this host's files.
                .args(["-semihosting-config", "enable=on,target=native"]);
        }
        let mut child = command
            .args([
                "-M",
                o.board.machine(),
                "-display",
                "none",
                "-monitor",
                "none",
            ])
            // The board's first serial port on stdio, raw: no mux (0x01 is data, not an
            // escape), no signals.
            .args(["-chardev", "stdio,id=uart0,mux=off,signal=off"])
            .args(["-serial", "chardev:uart0"])
            // One instruction = 1 ns of virtual time: SysTick counts instructions.
            .args(["-icount", "shift=0"])
            .arg("-kernel")
            .arg(&image)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|source| PilError::Spawn {
                qemu: o.qemu.clone(),
                source,
            })?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            return Err(PilError::Unexpected("no pipes to the emulator".into()));
        };
        let mut fc = QemuFc {
            child,
            pipes: Pipes::new(
                File::from(OwnedFd::from(stdin)),
                File::from(OwnedFd::from(stdout)),
                fifos,
            ),
            uplink: VecDeque::new(),
            report: FcReport::default(),
            dropped: 0,
            failure: None,
            costs: LoopCosts::default(),
            answer_timeout: o.answer_timeout,
            tamper: o.tamper,
        };
        // What the firmware reports before its first step, as in this process.
        fc.report.distance_setpoint_m =
            hexa_firmware::params::FirmwareParams::default().tracking_distance_m;
        let no_boot = |how: String, said: String| PilError::NoBoot {
            image: image.clone(),
            board: o.board,
            machine: o.board.machine(),
            how,
            said,
        };
        let boot = match fc.expect_boot(o.board) {
            Err(PilError::Timeout { after, said, .. }) => {
                return Err(no_boot(format!("no boot message within {after:?}"), said));
            }
            Err(PilError::Exited { said }) => {
                return Err(no_boot("the emulator exited".into(), said));
            }
            other => other?,
        };
        fc.costs.instructions_per_count = 1e9 / f64::from(boot.core_hz.max(1));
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
                channel: o.channel,
            }),
            Micros::ZERO,
            None,
        )?;
        // The answer comes on the channel asked for.
        fc.pipes.active = o.channel;
        fc.expect_boot(o.board)?;
        Ok(fc)
    }

    /// The loop costs measured so far, with the bytes the channel moved.
    pub fn costs(&self) -> LoopCosts {
        LoopCosts {
            bytes_to_fc: self.pipes.bytes_to_fc,
            bytes_from_fc: self.pipes.bytes_from_fc,
            ..self.costs.clone()
        }
    }

    /// One round trip of `payload` through the MCU (the channel's cost, measured).
    pub fn echo(&mut self, payload: &[u8]) -> Result<(), PilError> {
        let m = Message::echo(payload)?;
        self.send(&m, Micros::ZERO, None)?;
        match self.receive(Micros::ZERO, None)? {
            back if back == m => Ok(()),
            other => Err(unexpected(other)),
        }
    }

    fn expect_boot(&mut self, board: Board) -> Result<pil::Boot, PilError> {
        match self.receive(Micros::ZERO, None)? {
            Message::Boot(b) if b.version != pil::VERSION => Err(PilError::Version {
                got: b.version,
                expected: pil::VERSION,
            }),
            Message::Boot(b) if Board::of_code(b.board) != Some(board) => {
                Err(PilError::WrongBoard {
                    got: b.board,
                    expected: board,
                })
            }
            Message::Boot(b) => Ok(b),
            other => Err(unexpected(other)),
        }
    }

    /// This tick's tamper, if a test set one for it (never the boot or the
    /// configuration: only the ticks are counted).
    fn tamper_now(&self) -> Option<TamperKind> {
        self.tamper
            .filter(|t| t.tick == self.costs.exchanged)
            .map(|t| t.kind)
    }

    fn send(
        &mut self,
        m: &Message,
        now: Micros,
        tamper: Option<TamperKind>,
    ) -> Result<(), PilError> {
        let mut frame = [0u8; pil::MAX_FRAME];
        let n = pil::encode_frame(m, now, &mut frame)?;
        self.pipes.send(&frame[..n], tamper)
    }

    fn receive(&mut self, now: Micros, tamper: Option<TamperKind>) -> Result<Message, PilError> {
        // The ticks exchanged so far: the one awaited is the next.
        let tick = self.costs.exchanged;
        // The channel cannot know the tick: this is where it is named.
        let got = self
            .pipes
            .receive(self.answer_timeout, tamper)
            .map_err(|e| match e {
                PilError::Damaged { what, .. } => PilError::Damaged { tick, what },
                PilError::Crashed { said, .. } => PilError::Crashed { tick, said },
                PilError::Timeout {
                    after,
                    said,
                    partial,
                    ..
                } => PilError::Timeout {
                    tick,
                    after,
                    said,
                    partial,
                },
                other => other,
            })?;
        let (payload, on_uart) = match got {
            Got::Frame(p) => (p, false),
            Got::UartFrame(p) => (p, true),
        };
        let m = Message::decode(&payload, now)?;
        if let Message::Error { tag, code } = m {
            let what = match code {
                pil::code::BAD_CRC => {
                    "the flight controller received a damaged frame (its checksum did not match)"
                }
                pil::code::TRUNCATED => "the flight controller received a truncated frame",
                pil::code::CHANNEL if on_uart => {
                    return Err(PilError::Unexpected(
                        "the image could not use the semihosting channel: is this QEMU \
                         started with -semihosting-config? (--pil-channel uart works \
                         without it)"
                            .into(),
                    ));
                }
                _ => {
                    return Err(PilError::Refused {
                        tag: char::from(tag),
                        code,
                    });
                }
            };
            return Err(PilError::Damaged {
                tick,
                what: what.into(),
            });
        }
        if on_uart {
            return Err(unexpected(m));
        }
        Ok(m)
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
        let tamper = self.tamper_now();
        self.send(&Message::Tick(tick), now, tamper)?;
        let out = match self.receive(now, tamper)? {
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

/// An error and its causes, as one line (`anyhow`'s `{:#}` for a library error).
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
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
                let why = with_causes(&e);
                log::error!("flight controller: {why}");
                self.failure = Some(why);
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
        // The FIFOs' directory goes with `pipes`.
    }
}
