//! Processor in the loop (SPEC §11): what the host and `hexa-fc` say to each other, one
//! module for both ends so they cannot disagree.
//!
//! The host (the plant, `hexa-sim pil`) and the MCU (the firmware in QEMU) run in
//! lockstep: every simulated millisecond the host sends a [`Tick`] — the samples taken
//! in it and the station's bytes that arrived — and waits for the [`Out`] it causes:
//! PWM, the bytes the ground UART sent, and what the logs read off the controller. The
//! ground link is multiplexed on this one UART (no second serial port): the station's
//! bytes ride in the tick, the downlink's in the answer.
//!
//! QEMU's CMSDK UART takes about 90 µs a byte from host to guest whatever the baud,
//! so the host → MCU direction is packed tight: a tick is one byte plus its samples,
//! sample times are offsets from the tick in a zigzag varint (0 for the IMU), values
//! `f32` as the MCU uses them (docs/PERFORMANCE.md).
//!
//! A frame is `SYNC, len, payload[len], crc8(payload)`; the receiver hunts for `SYNC`
//! again after a bad length or checksum, counting the error.
//!
//! The frames travel on a [`Channel`]: the UART always carries the boot and the
//! configuration (it is what a real board has); under QEMU the host may move the
//! exchange to ARM semihosting, where one trap carries a whole frame instead of one
//! byte per ≈90 µs (docs/PERFORMANCE.md, "PIL at the wall clock").

use hexa_protocol::gesture::GestureClass;
use hexa_protocol::{Failsafe, FlightMode};

use crate::clock::Micros;
use crate::hal::{Detection, GestureReport, GestureVerdict, Pwm, Sample};
use crate::real::Real;

/// Bumped whenever a message's layout changes; the host checks the MCU's [`Boot`].
pub const VERSION: u8 = 2;
/// First byte of every frame.
pub const SYNC: u8 = 0xA5;
/// Longest payload (one length byte).
pub const MAX_PAYLOAD: usize = 255;
/// Longest frame on the wire.
pub const MAX_FRAME: usize = MAX_PAYLOAD + 3;
/// Station bytes one tick carries at most; the host keeps the rest for the next.
/// 115 200 baud is 11.5 bytes a millisecond: 32 is well above any real link.
pub const MAX_UPLINK_PER_TICK: usize = 32;
/// Downlink bytes one answer carries at most: the UART model sends baud/10 bytes a
/// second, so a 1 ms tick at [`MAX_BAUD`] fills 150 of them.
pub const MAX_DOWNLINK_PER_TICK: usize = 160;
/// The fastest ground link PIL carries (one answer is one frame of 255 bytes at most).
pub const MAX_BAUD: u32 = 1_500_000;

/// Why the MCU refused a message (`Message::Error`'s code).
pub mod code {
    /// The payload did not decode.
    pub const DECODE: u8 = 1;
    /// A tick before any configuration.
    pub const NOT_CONFIGURED: u8 = 2;
    /// A message the MCU does not take (an `Out`, a `Boot`).
    pub const UNEXPECTED: u8 = 3;
    /// Its answer did not fit a frame.
    pub const ENCODE: u8 = 4;
    /// A frame whose checksum did not match: damaged on the way.
    pub const BAD_CRC: u8 = 5;
    /// A ground link faster than [`super::MAX_BAUD`].
    pub const BAUD: u8 = 6;
    /// The semihosting channel could not be opened, or failed.
    pub const CHANNEL: u8 = 7;
    /// A frame cut short: on semihosting one host write is one whole frame, so a read
    /// that ends inside one is a truncated frame.
    pub const TRUNCATED: u8 = 8;
}

/// Message tags.
mod tag {
    pub const BOOT: u8 = b'B';
    pub const CONFIGURE: u8 = b'C';
    pub const TICK: u8 = b'T';
    pub const OUT: u8 = b'O';
    pub const ERROR: u8 = b'E';
    pub const ECHO: u8 = b'X';
    // Samples inside a tick.
    pub const GYRO: u8 = 1; // + board (0, 1)
    pub const ACCEL: u8 = 3; // + board
    pub const MAG: u8 = 5;
    pub const ULTRASONIC: u8 = 6;
    pub const CAMERA: u8 = 7;
    pub const BATTERY: u8 = 8;
    pub const GESTURE: u8 = 9;
    pub const UPLINK: u8 = 10;
}

/// Why bytes could not be read as a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    #[error("message ends early")]
    Truncated,
    #[error("unknown tag {0}")]
    UnknownTag(u8),
    #[error("message too long for a frame")]
    TooLong,
    #[error("bad value in field {0}")]
    BadValue(&'static str),
    #[error("protocol version {0}, expected {VERSION}")]
    Version(u8),
}

/// The MCU is up (sent once after reset).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Boot {
    pub version: u8,
    /// Bits of the firmware's `Real`: 32 on the MCU.
    pub real_bits: u8,
    /// Which board support the image was built with ([`board`]).
    pub board: u8,
    /// What SysTick counts per second there: the loop costs' unit.
    pub core_hz: u32,
}

/// Board codes of [`Boot::board`].
pub mod board {
    /// QEMU's `mps2-an386` (`hexa-fc`).
    pub const MPS2_AN386: u8 = 1;
    /// An STM32F405, or QEMU's `netduinoplus2` (`hexa-fc-f405`).
    pub const STM32F405: u8 = 2;
}

/// What carries the frames after the configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Channel {
    /// The board's UART, byte by byte: what a real board has.
    #[default]
    Uart,
    /// ARM semihosting on two host files ([`SEMIHOSTING_TO_FC`], [`SEMIHOSTING_FROM_FC`]),
    /// a whole frame per trap. Only under an emulator (or a debugger): on a board on its
    /// own the trap faults, so the host asks for it only when it started QEMU with it.
    Semihosting,
}

impl Channel {
    fn code(self) -> u8 {
        match self {
            Channel::Uart => 0,
            Channel::Semihosting => 1,
        }
    }
    fn from_code(code: u8) -> Result<Channel, WireError> {
        match code {
            0 => Ok(Channel::Uart),
            1 => Ok(Channel::Semihosting),
            _ => Err(WireError::BadValue("channel")),
        }
    }
}

/// The host file the MCU reads frames from on [`Channel::Semihosting`], relative to the
/// emulator's working directory (NUL-terminated, as the trap wants it).
pub const SEMIHOSTING_TO_FC: &[u8] = b"pil-to-fc\0";
/// The host file the MCU writes its frames to.
pub const SEMIHOSTING_FROM_FC: &[u8] = b"pil-from-fc\0";

/// Host → MCU, once: build the firmware with these settings (the flight parameters are
/// the firmware's defaults; gains change over the uplink, as on a real vehicle).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Configure {
    pub baud: u32,
    pub strict: bool,
    pub checksum: bool,
    /// 0: inertial filter, 1: DCM (`params::AttitudeEstimator`).
    pub estimator: u8,
    /// Simulated time each tick advances, µs. 0: no ticks — the MCU runs on its own
    /// 1 kHz timer and its ground UART carries the ground link's bytes raw from then on.
    pub tick_us: u32,
    /// Where the frames go after this one; the MCU answers the configuration there.
    pub channel: Channel,
}

/// Host → MCU: one step. The MCU's clock advances `tick_us` first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tick {
    pub samples: heapless::Vec<Sample, 16>,
    pub uplink: heapless::Vec<u8, MAX_UPLINK_PER_TICK>,
}

/// MCU → host: what one tick produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Out {
    /// The MCU's clock after the tick: the host checks it is its own.
    pub now: Micros,
    pub pwm: Pwm,
    pub state: FlightMode,
    pub failsafe: Failsafe,
    /// Attitude estimate, roll, pitch, yaw, degrees.
    pub attitude_deg: [f32; 3],
    pub distance_setpoint_m: f32,
    pub dropped_frames: u32,
    /// Timer counts (SysTick, the core clock) spent taking in the samples, and on the
    /// whole tick (supervision, loops, telemetry schedule).
    pub samples_cost: u32,
    pub tick_cost: u32,
    /// The attitude and position steps this tick ran, and their counts.
    pub attitude_cost: Option<u32>,
    pub position_cost: Option<u32>,
    /// Deepest stack seen so far, bytes (measured now and then, not every tick).
    pub stack_peak: u32,
    pub downlink: heapless::Vec<u8, MAX_DOWNLINK_PER_TICK>,
}

/// Every message, either way.
// No heap to box the tick in: one message at a time lives on the stack (about 1 KiB).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    Boot(Boot),
    Configure(Configure),
    Tick(Tick),
    Out(Out),
    /// The MCU refused a message (its tag, and why as a short code).
    Error {
        tag: u8,
        code: u8,
    },
    /// Either way: answered with the same bytes (the channel's round trip, measured).
    Echo(heapless::Vec<u8, MAX_ECHO>),
}

/// Bytes an [`Message::Echo`] carries at most (the payload less its tag).
pub const MAX_ECHO: usize = MAX_PAYLOAD - 1;

/// Bytes written into a fixed buffer.
struct Writer<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) -> Result<(), WireError> {
        let end = self.len + bytes.len();
        let dst = self.buf.get_mut(self.len..end).ok_or(WireError::TooLong)?;
        dst.copy_from_slice(bytes);
        self.len = end;
        Ok(())
    }
    fn u8(&mut self, v: u8) -> Result<(), WireError> {
        self.put(&[v])
    }
    fn u16(&mut self, v: u16) -> Result<(), WireError> {
        self.put(&v.to_le_bytes())
    }
    fn u32(&mut self, v: u32) -> Result<(), WireError> {
        self.put(&v.to_le_bytes())
    }
    fn f32(&mut self, v: f32) -> Result<(), WireError> {
        self.put(&v.to_le_bytes())
    }
    // `Real` is `f32` on the MCU and `f64` on the host: the cast is real on one of them.
    #[allow(clippy::unnecessary_cast)]
    fn real(&mut self, v: Real) -> Result<(), WireError> {
        self.f32(v as f32)
    }
    /// Zigzag varint: small offsets of either sign take one byte.
    fn offset(&mut self, v: i64) -> Result<(), WireError> {
        let mut z = ((v << 1) ^ (v >> 63)) as u64;
        loop {
            let byte = (z & 0x7F) as u8;
            z >>= 7;
            if z == 0 {
                return self.u8(byte);
            }
            self.u8(byte | 0x80)?;
        }
    }
}

/// Bytes read from a slice.
struct Reader<'a> {
    buf: &'a [u8],
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], WireError> {
        if self.buf.len() < n {
            return Err(WireError::Truncated);
        }
        let (head, rest) = self.buf.split_at(n);
        self.buf = rest;
        Ok(head)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], WireError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, WireError> {
        Ok(self.array::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, WireError> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, WireError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn f32(&mut self) -> Result<f32, WireError> {
        Ok(f32::from_le_bytes(self.array()?))
    }
    fn real(&mut self) -> Result<Real, WireError> {
        Ok(self.f32()? as Real)
    }
    fn reals<const N: usize>(&mut self) -> Result<[Real; N], WireError> {
        let mut a = [0.0; N];
        for v in a.iter_mut() {
            *v = self.real()?;
        }
        Ok(a)
    }
    fn offset(&mut self) -> Result<i64, WireError> {
        let mut z: u64 = 0;
        for shift in (0..64).step_by(7) {
            let b = self.u8()?;
            z |= u64::from(b & 0x7F) << shift;
            if b & 0x80 == 0 {
                return Ok(((z >> 1) as i64) ^ -((z & 1) as i64));
            }
        }
        Err(WireError::BadValue("offset"))
    }
    fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
}

fn class_code(c: Option<GestureClass>) -> u8 {
    c.map_or(0, |c| c.code() as u8)
}

fn class_of(code: u8) -> Option<GestureClass> {
    GestureClass::from_code(i32::from(code))
}

fn time_at(now: Micros, offset: i64) -> Micros {
    Micros(now.0.saturating_add_signed(offset))
}

fn offset_of(now: Micros, t: Micros) -> i64 {
    t.0 as i64 - now.0 as i64
}

fn write_sample(w: &mut Writer<'_>, now: Micros, s: &Sample) -> Result<(), WireError> {
    match *s {
        Sample::Gyro { t, board, dps } => {
            w.u8(tag::GYRO + (board & 1))?;
            w.offset(offset_of(now, t))?;
            dps.iter().try_for_each(|v| w.real(*v))
        }
        Sample::Accel { t, board, g } => {
            w.u8(tag::ACCEL + (board & 1))?;
            w.offset(offset_of(now, t))?;
            g.iter().try_for_each(|v| w.real(*v))
        }
        Sample::Mag { t, counts } => {
            w.u8(tag::MAG)?;
            w.offset(offset_of(now, t))?;
            counts.iter().try_for_each(|v| w.real(*v))
        }
        Sample::Ultrasonic { t, range_m } => {
            w.u8(tag::ULTRASONIC)?;
            w.offset(offset_of(now, t))?;
            w.real(range_m.unwrap_or(Real::NAN))
        }
        Sample::Camera {
            t,
            exposed,
            detection,
            area_px,
        } => {
            w.u8(tag::CAMERA)?;
            w.offset(offset_of(now, t))?;
            w.offset(offset_of(now, exposed))?;
            w.u32(area_px)?;
            match detection {
                Some(d) => {
                    w.u8(1)?;
                    w.real(d.px)?;
                    w.real(d.py)?;
                    w.real(d.depth_m)
                }
                None => w.u8(0),
            }
        }
        Sample::Battery { t, cells } => {
            w.u8(tag::BATTERY)?;
            w.offset(offset_of(now, t))?;
            cells.iter().try_for_each(|v| w.real(*v))
        }
        Sample::Gesture { t, report } => {
            w.u8(tag::GESTURE)?;
            w.offset(offset_of(now, t))?;
            let v = report.verdict;
            let flags = u8::from(v.is_some()) | (u8::from(v.is_some_and(|v| v.human)) << 1);
            w.u8(flags)?;
            w.u8(class_code(v.and_then(|v| v.class)))?;
            w.real(v.map_or(0.0, |v| v.confidence))?;
            w.u8(class_code(report.recognised))
        }
    }
}

fn read_sample(r: &mut Reader<'_>, tag: u8, now: Micros) -> Result<Sample, WireError> {
    let t = time_at(now, r.offset()?);
    Ok(match tag {
        tag::GYRO | 2 => Sample::Gyro {
            t,
            board: tag - tag::GYRO,
            dps: r.reals()?,
        },
        tag::ACCEL | 4 => Sample::Accel {
            t,
            board: tag - tag::ACCEL,
            g: r.reals()?,
        },
        tag::MAG => Sample::Mag {
            t,
            counts: r.reals()?,
        },
        tag::ULTRASONIC => {
            let v = r.real()?;
            Sample::Ultrasonic {
                t,
                range_m: (!v.is_nan()).then_some(v),
            }
        }
        tag::CAMERA => {
            let exposed = time_at(now, r.offset()?);
            let area_px = r.u32()?;
            let detection = match r.u8()? {
                0 => None,
                1 => Some(Detection {
                    px: r.real()?,
                    py: r.real()?,
                    depth_m: r.real()?,
                }),
                _ => return Err(WireError::BadValue("detection")),
            };
            Sample::Camera {
                t,
                exposed,
                detection,
                area_px,
            }
        }
        tag::BATTERY => Sample::Battery {
            t,
            cells: r.reals()?,
        },
        tag::GESTURE => {
            let flags = r.u8()?;
            let class = class_of(r.u8()?);
            let confidence = r.real()?;
            let recognised = class_of(r.u8()?);
            let verdict = (flags & 1 != 0).then_some(GestureVerdict {
                human: flags & 2 != 0,
                class,
                confidence,
            });
            Sample::Gesture {
                t,
                report: GestureReport {
                    verdict,
                    recognised,
                },
            }
        }
        other => return Err(WireError::UnknownTag(other)),
    })
}

impl Message {
    /// An echo of `bytes` (at most [`MAX_ECHO`]).
    pub fn echo(bytes: &[u8]) -> Result<Message, WireError> {
        Ok(Message::Echo(
            heapless::Vec::from_slice(bytes).map_err(|_| WireError::TooLong)?,
        ))
    }

    /// The payload of this message into `buf`; its length. Sample times are written
    /// relative to `now`, the tick's time (the receiver's clock after the tick).
    pub fn encode(&self, now: Micros, buf: &mut [u8]) -> Result<usize, WireError> {
        let mut w = Writer { buf, len: 0 };
        match self {
            Message::Boot(b) => {
                w.u8(tag::BOOT)?;
                w.u8(b.version)?;
                w.u8(b.real_bits)?;
                w.u8(b.board)?;
                w.u32(b.core_hz)?;
            }
            Message::Configure(c) => {
                w.u8(tag::CONFIGURE)?;
                w.u8(VERSION)?;
                w.u32(c.baud)?;
                w.u8(u8::from(c.strict) | (u8::from(c.checksum) << 1))?;
                w.u8(c.estimator)?;
                w.u32(c.tick_us)?;
                w.u8(c.channel.code())?;
            }
            Message::Tick(t) => {
                w.u8(tag::TICK)?;
                for s in &t.samples {
                    write_sample(&mut w, now, s)?;
                }
                if !t.uplink.is_empty() {
                    w.u8(tag::UPLINK)?;
                    w.u8(t.uplink.len() as u8)?;
                    w.put(&t.uplink)?;
                }
            }
            Message::Out(o) => {
                w.u8(tag::OUT)?;
                w.put(&o.now.0.to_le_bytes())?;
                o.pwm.iter().try_for_each(|p| w.u16(*p))?;
                w.u8(o.state as u8)?;
                w.u8(o.failsafe.0)?;
                o.attitude_deg.iter().try_for_each(|v| w.f32(*v))?;
                w.f32(o.distance_setpoint_m)?;
                w.u32(o.dropped_frames)?;
                w.u32(o.samples_cost)?;
                w.u32(o.tick_cost)?;
                let loops = u8::from(o.attitude_cost.is_some())
                    | (u8::from(o.position_cost.is_some()) << 1);
                w.u8(loops)?;
                w.u32(o.attitude_cost.unwrap_or(0))?;
                w.u32(o.position_cost.unwrap_or(0))?;
                w.u32(o.stack_peak)?;
                w.u8(o.downlink.len() as u8)?;
                w.put(&o.downlink)?;
            }
            Message::Error { tag: t, code } => {
                w.u8(tag::ERROR)?;
                w.u8(*t)?;
                w.u8(*code)?;
            }
            Message::Echo(bytes) => {
                w.u8(tag::ECHO)?;
                w.put(bytes)?;
            }
        }
        Ok(w.len)
    }

    /// Read a payload; `now` is the tick's time for a [`Tick`]'s samples.
    pub fn decode(payload: &[u8], now: Micros) -> Result<Message, WireError> {
        let mut r = Reader { buf: payload };
        let m = match r.u8()? {
            tag::BOOT => Message::Boot(Boot {
                version: r.u8()?,
                real_bits: r.u8()?,
                board: r.u8()?,
                core_hz: r.u32()?,
            }),
            tag::CONFIGURE => {
                let version = r.u8()?;
                if version != VERSION {
                    return Err(WireError::Version(version));
                }
                let baud = r.u32()?;
                let flags = r.u8()?;
                Message::Configure(Configure {
                    baud,
                    strict: flags & 1 != 0,
                    checksum: flags & 2 != 0,
                    estimator: r.u8()?,
                    tick_us: r.u32()?,
                    channel: Channel::from_code(r.u8()?)?,
                })
            }
            tag::TICK => {
                let mut t = Tick::default();
                while !r.is_empty() {
                    let tg = r.u8()?;
                    if tg == tag::UPLINK {
                        if !t.uplink.is_empty() {
                            return Err(WireError::BadValue("a second uplink"));
                        }
                        let n = usize::from(r.u8()?);
                        t.uplink = heapless::Vec::from_slice(r.take(n)?)
                            .map_err(|_| WireError::TooLong)?;
                    } else {
                        let s = read_sample(&mut r, tg, now)?;
                        t.samples.push(s).map_err(|_| WireError::TooLong)?;
                    }
                }
                Message::Tick(t)
            }
            tag::OUT => {
                let at = Micros(u64::from_le_bytes(r.array()?));
                let mut pwm = [0u16; 6];
                for p in pwm.iter_mut() {
                    *p = r.u16()?;
                }
                let state = FlightMode::from_wire(i32::from(r.u8()?))
                    .ok_or(WireError::BadValue("state"))?;
                let failsafe = Failsafe(r.u8()?);
                let attitude_deg = [r.f32()?, r.f32()?, r.f32()?];
                let distance_setpoint_m = r.f32()?;
                let dropped_frames = r.u32()?;
                let samples_cost = r.u32()?;
                let tick_cost = r.u32()?;
                let loops = r.u8()?;
                let attitude = r.u32()?;
                let position = r.u32()?;
                let attitude_cost = (loops & 1 != 0).then_some(attitude);
                let position_cost = (loops & 2 != 0).then_some(position);
                let stack_peak = r.u32()?;
                let n = usize::from(r.u8()?);
                let downlink =
                    heapless::Vec::from_slice(r.take(n)?).map_err(|_| WireError::TooLong)?;
                Message::Out(Out {
                    now: at,
                    pwm,
                    state,
                    failsafe,
                    attitude_deg,
                    distance_setpoint_m,
                    dropped_frames,
                    samples_cost,
                    tick_cost,
                    attitude_cost,
                    position_cost,
                    stack_peak,
                    downlink,
                })
            }
            tag::ERROR => Message::Error {
                tag: r.u8()?,
                code: r.u8()?,
            },
            tag::ECHO => {
                let rest = r.take(r.buf.len())?;
                Message::Echo(heapless::Vec::from_slice(rest).map_err(|_| WireError::TooLong)?)
            }
            other => return Err(WireError::UnknownTag(other)),
        };
        if !r.is_empty() {
            return Err(WireError::BadValue("trailing bytes"));
        }
        Ok(m)
    }
}

/// CRC-8 (polynomial 0x07, as SMBus): catches a desynchronised or damaged frame.
pub fn crc8(bytes: &[u8]) -> u8 {
    let mut crc = 0u8;
    for &b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x07
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// Frame `payload` into `out`; the frame's length.
pub fn frame(payload: &[u8], out: &mut [u8; MAX_FRAME]) -> Result<usize, WireError> {
    let n = payload.len();
    if n > MAX_PAYLOAD {
        return Err(WireError::TooLong);
    }
    out[0] = SYNC;
    out[1] = n as u8;
    out[2..2 + n].copy_from_slice(payload);
    out[2 + n] = crc8(payload);
    Ok(n + 3)
}

/// Encode and frame a message in one step; the frame's length.
pub fn encode_frame(
    m: &Message,
    now: Micros,
    out: &mut [u8; MAX_FRAME],
) -> Result<usize, WireError> {
    let mut payload = [0u8; MAX_PAYLOAD];
    let n = m.encode(now, &mut payload)?;
    frame(&payload[..n], out)
}

/// What one byte did to the [`Deframer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Deframed {
    /// Nothing complete yet.
    Pending,
    /// A whole frame: its payload is [`Deframer::payload`].
    Frame,
    /// The checksum did not match: the frame was dropped.
    BadCrc,
}

/// Finds frames in a byte stream, resynchronising on `SYNC` after an error.
#[derive(Debug, Clone)]
pub struct Deframer {
    buf: [u8; MAX_PAYLOAD],
    state: DeframeState,
    /// Bytes skipped while hunting for `SYNC`, and frames dropped on their checksum.
    pub skipped: u32,
    pub bad_crc: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DeframeState {
    Hunt,
    Len,
    Payload { len: usize, got: usize },
    Crc { len: usize },
}

impl Default for Deframer {
    fn default() -> Deframer {
        Deframer {
            buf: [0; MAX_PAYLOAD],
            state: DeframeState::Hunt,
            skipped: 0,
            bad_crc: 0,
        }
    }
}

impl Deframer {
    /// Inside a frame: its start seen, its checksum not yet.
    pub fn in_frame(&self) -> bool {
        matches!(self.state, DeframeState::Len | DeframeState::Payload { .. })
    }

    /// Drop a partial frame and hunt for `SYNC` again.
    pub fn reset(&mut self) {
        self.state = DeframeState::Hunt;
    }

    /// The payload of the frame just completed (valid after [`Deframed::Frame`]).
    pub fn payload(&self) -> &[u8] {
        match self.state {
            DeframeState::Crc { len } => &self.buf[..len],
            _ => &[],
        }
    }

    pub fn push(&mut self, b: u8) -> Deframed {
        match self.state {
            DeframeState::Hunt | DeframeState::Crc { .. } => {
                if b == SYNC {
                    self.state = DeframeState::Len;
                } else {
                    self.skipped += 1;
                    self.state = DeframeState::Hunt;
                }
                Deframed::Pending
            }
            DeframeState::Len => {
                // An empty payload is legal: its checksum comes next.
                self.state = DeframeState::Payload {
                    len: usize::from(b),
                    got: 0,
                };
                Deframed::Pending
            }
            DeframeState::Payload { len, got } if got < len => {
                self.buf[got] = b;
                self.state = DeframeState::Payload { len, got: got + 1 };
                Deframed::Pending
            }
            DeframeState::Payload { len, .. } => {
                if crc8(&self.buf[..len]) == b {
                    self.state = DeframeState::Crc { len };
                    Deframed::Frame
                } else {
                    self.bad_crc += 1;
                    self.state = DeframeState::Hunt;
                    Deframed::BadCrc
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    fn roundtrip(m: &Message, now: Micros) -> Message {
        let mut f = [0u8; MAX_FRAME];
        let n = encode_frame(m, now, &mut f).unwrap();
        let mut d = Deframer::default();
        let mut got = None;
        for &b in &f[..n] {
            if d.push(b) == Deframed::Frame {
                got = Some(Message::decode(d.payload(), now).unwrap());
            }
        }
        got.unwrap()
    }

    fn tick() -> Tick {
        let now = Micros(5_000_000);
        let mut t = Tick::default();
        for s in [
            Sample::Gyro {
                t: now,
                board: 1,
                dps: [0.5, -1.25, 3.0],
            },
            Sample::Accel {
                t: now,
                board: 0,
                g: [0.0, 0.0, -1.0],
            },
            Sample::Ultrasonic {
                t: now,
                range_m: None,
            },
            Sample::Camera {
                t: now,
                exposed: Micros(now.0 - 66_000),
                detection: Some(Detection {
                    px: 320.5,
                    py: 200.0,
                    depth_m: 1.5,
                }),
                area_px: 812,
            },
            Sample::Gesture {
                t: Micros(now.0 - 3),
                report: GestureReport {
                    verdict: Some(GestureVerdict {
                        human: true,
                        class: Some(GestureClass::ALL[1]),
                        confidence: 0.875,
                    }),
                    recognised: Some(GestureClass::ALL[1]),
                },
            },
        ] {
            t.samples.push(s).unwrap();
        }
        t.uplink = heapless::Vec::from_slice(b"[ph1]M11200;").unwrap();
        t
    }

    #[test]
    fn a_tick_survives_the_wire_exactly() {
        let now = Micros(5_000_000);
        let m = Message::Tick(tick());
        assert_eq!(roundtrip(&m, now), m);
    }

    #[test]
    fn the_control_messages_survive_the_wire_exactly() {
        let now = Micros(0);
        for m in [
            Message::Boot(Boot {
                version: VERSION,
                real_bits: 32,
                board: board::STM32F405,
                core_hz: 168_000_000,
            }),
            Message::Configure(Configure {
                baud: 115_200,
                strict: true,
                checksum: false,
                estimator: 1,
                tick_us: 1000,
                channel: Channel::Semihosting,
            }),
            Message::Echo(heapless::Vec::from_slice(&[SYNC; MAX_ECHO]).unwrap()),
            Message::Echo(heapless::Vec::new()),
            Message::Error { tag: b'T', code: 5 },
        ] {
            assert_eq!(roundtrip(&m, now), m);
        }
        // A channel this side does not know is refused, not guessed.
        let mut buf = [0u8; MAX_PAYLOAD];
        let c = Message::Configure(Configure {
            baud: 115_200,
            strict: false,
            checksum: false,
            estimator: 0,
            tick_us: 1000,
            channel: Channel::Uart,
        });
        let n = c.encode(now, &mut buf).unwrap();
        buf[n - 1] = 7;
        assert_eq!(
            Message::decode(&buf[..n], now),
            Err(WireError::BadValue("channel"))
        );
    }

    #[test]
    fn an_imu_sample_costs_fourteen_bytes() {
        let now = Micros(1000);
        let mut t = Tick::default();
        t.samples
            .push(Sample::Gyro {
                t: now,
                board: 0,
                dps: [0.0; 3],
            })
            .unwrap();
        let mut buf = [0u8; MAX_PAYLOAD];
        // Tag, offset, three f32; plus the tick's own tag.
        assert_eq!(Message::Tick(t).encode(now, &mut buf).unwrap(), 1 + 14);
    }

    #[test]
    fn the_deframer_skips_garbage_and_drops_a_damaged_frame() {
        let now = Micros(0);
        let m = Message::Tick(tick());
        let mut f = [0u8; MAX_FRAME];
        let n = encode_frame(&m, now, &mut f).unwrap();
        let mut stream: Vec<u8> = b"junk".to_vec();
        let mut bad = f[..n].to_vec();
        bad[5] ^= 0x40;
        stream.extend_from_slice(&bad);
        stream.extend_from_slice(&f[..n]);
        let mut d = Deframer::default();
        let mut frames = 0;
        for b in stream {
            if d.push(b) == Deframed::Frame {
                assert_eq!(Message::decode(d.payload(), now).unwrap(), m);
                frames += 1;
            }
        }
        assert_eq!(frames, 1);
        assert_eq!(d.bad_crc, 1);
        assert!(d.skipped >= 4);
    }

    #[test]
    fn truncated_and_unknown_payloads_are_errors_not_panics() {
        let now = Micros(0);
        let mut buf = [0u8; MAX_PAYLOAD];
        let n = Message::Tick(tick()).encode(now, &mut buf).unwrap();
        for cut in 0..n {
            // A cut at a sample's end is a shorter tick; anywhere else an error.
            match Message::decode(&buf[..cut], now) {
                Ok(Message::Tick(t)) => assert!(t.samples.len() <= 5 && t.uplink.is_empty()),
                Ok(other) => panic!("{other:?}"),
                Err(_) => assert!(cut != 1),
            }
        }
        assert_eq!(Message::decode(b"Z", now), Err(WireError::UnknownTag(b'Z')));
    }

    proptest::proptest! {
        #[test]
        fn any_bytes_decode_or_fail_cleanly(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..300)) {
            let mut d = Deframer::default();
            for b in bytes {
                if d.push(b) == Deframed::Frame {
                    let _ = Message::decode(d.payload(), Micros(1_000_000));
                }
            }
        }

        #[test]
        fn any_payload_after_a_real_tag_decodes_or_fails_cleanly(
            tag in proptest::sample::select(&b"BCTOEX"[..]),
            rest in proptest::collection::vec(proptest::num::u8::ANY, 0..254),
        ) {
            let mut payload = std::vec![tag];
            payload.extend_from_slice(&rest);
            if let Ok(m) = Message::decode(&payload, Micros(1_000_000)) {
                // What decodes encodes again, to no more bytes than it came in.
                let mut buf = [0u8; MAX_PAYLOAD];
                let n = m.encode(Micros(1_000_000), &mut buf);
                proptest::prop_assert!(n.is_ok_and(|n| n <= payload.len()));
            }
        }

        #[test]
        fn offsets_round_trip(v in -10_000_000i64..10_000_000) {
            let mut buf = [0u8; 16];
            let mut w = Writer { buf: &mut buf, len: 0 };
            w.offset(v).unwrap();
            let n = w.len;
            let mut r = Reader { buf: &buf[..n] };
            proptest::prop_assert_eq!(r.offset().unwrap(), v);
        }
    }
}
