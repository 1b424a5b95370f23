//! The PIL server: boot, wait for the host's configuration, then one firmware step per
//! tick, answering each with the outputs it caused (`hexa_firmware::pil`).
//!
//! In lockstep (PIL) the time and the samples come from the host, and SysTick runs free
//! as the cycle counter the loop-time figures are read from. The frames arrive on the
//! board's UART, or — when the host's configuration asks for it, under QEMU — on
//! semihosting ([`crate::cpu::semihosting`]), a frame per trap. A configuration with a
//! tick of 0 puts the board on its own time instead ([`bench`]): a 1 kHz SysTick
//! interrupt drives the loops, as on a flight controller, and the board's ground UART
//! (UART0 on the mps2, USART1 on the F405) carries the ground link's bytes raw — the
//! firmware on a bench with a station on its serial port, and no sensor drivers (so it
//! reports its sensors not ready and refuses take-off).

use hexa_firmware::clock::Micros;
use hexa_firmware::params::{AttitudeEstimator, FirmwareParams};
use hexa_firmware::pil::{self, Boot, Channel, Configure, Deframed, Deframer, Message, Out, code};
use hexa_firmware::real::Real;
use hexa_firmware::{Firmware, LinkConfig};

use crate::board::{Board, FrameLink, GROUND_BAUD, Serial, UartLink};
use crate::cpu::semihosting::HostFiles;
use crate::cpu::stack;
use crate::cpu::systick::{self, FreeRunning, Millis};

/// Ground-link bytes that came in the same read as the configuration that started the
/// board on its own time: the first uplink there.
type Leftover = heapless::Vec<u8, { pil::MAX_FRAME }>;

/// Why [`serve`] returned. One at a time, on the stack of `run`, which never returns:
/// no heap to box the answer in, and no need.
#[allow(clippy::large_enum_variant)]
enum Outcome {
    /// A configuration moved the exchange to `Channel`; its answer goes out there.
    Switch(Channel, Message),
    /// A configuration with a tick of 0: the board on its own time.
    FreeRun(Leftover),
    /// The link failed or the other end left.
    Gone,
}

pub fn run<B: Board>() -> ! {
    stack::paint();
    let Some(cp) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice");
    };
    let mut board = B::init(GROUND_BAUD);
    let clock = FreeRunning::start(cp.SYST);
    // The firmware lives in .bss, so the image's RAM figure counts it.
    let Some(slot) = cortex_m::singleton!(: Option<Firmware> = None) else {
        panic!("firmware slot taken twice");
    };
    let mut server = Server {
        fw: slot,
        now: Micros::ZERO,
        tick_us: 1000,
        ticks: 0,
        stack_peak: 0,
        board: B::CODE,
        core_hz: board.core_hz(),
    };
    let mut files: Option<HostFiles> = None;
    let mut channel = Channel::Uart;
    let mut first = server.boot();
    let leftover = loop {
        let outcome = match channel {
            Channel::Uart => serve(&mut server, &mut UartLink(board.serial()), &clock, &first),
            Channel::Semihosting => match files.as_mut() {
                Some(f) => serve(&mut server, f, &clock, &first),
                None => Outcome::Gone,
            },
        };
        match outcome {
            Outcome::FreeRun(leftover) => break leftover,
            Outcome::Switch(Channel::Semihosting, answer) => {
                if files.is_none() {
                    files = HostFiles::open();
                }
                if files.is_some() {
                    channel = Channel::Semihosting;
                    first = answer;
                } else {
                    // Said on the UART, where the host still listens; stay there.
                    channel = Channel::Uart;
                    first = error(Some(b'C'), code::CHANNEL);
                }
            }
            Outcome::Switch(Channel::Uart, answer) => {
                channel = Channel::Uart;
                first = answer;
            }
            Outcome::Gone => {
                // The semihosting channel failed (the UART cannot): say so on the
                // UART, which the host reads throughout, and wait to be stopped.
                send(
                    &mut UartLink(board.serial()),
                    &error(None, code::CHANNEL),
                    server.now,
                );
                loop {
                    cortex_m::asm::wfi();
                }
            }
        }
    };
    let core_hz = board.core_hz();
    match server.fw.as_mut() {
        Some(fw) => bench(board.serial(), clock.release(), core_hz, fw, &leftover),
        None => panic!("free-running without a firmware"),
    }
}

/// Send `first`, then answer frames on `link` until a configuration moves the exchange
/// elsewhere or the link goes.
fn serve(
    server: &mut Server,
    link: &mut impl FrameLink,
    clock: &FreeRunning,
    first: &Message,
) -> Outcome {
    send(link, first, server.now);
    let here = if link.whole_frames() {
        Channel::Semihosting
    } else {
        Channel::Uart
    };
    let mut deframer = Deframer::default();
    let mut bytes = [0u8; pil::MAX_FRAME];
    loop {
        let n = link.read(&mut bytes);
        if n == 0 {
            return Outcome::Gone;
        }
        for (i, &b) in bytes[..n].iter().enumerate() {
            match deframer.push(b) {
                Deframed::Pending => continue,
                // Answered, so the host need not wait for a reply that will not come.
                Deframed::BadCrc => {
                    send(link, &error(None, code::BAD_CRC), server.now);
                    continue;
                }
                Deframed::Frame => {}
            }
            let next = Micros(server.now.0 + u64::from(server.tick_us));
            let reply = match Message::decode(deframer.payload(), next) {
                Ok(Message::Configure(c)) => {
                    let reply = server.configure(&c);
                    // Building the firmware took stack the loop never needs: measure afresh.
                    stack::paint();
                    if matches!(reply, Message::Boot(_)) {
                        if c.tick_us == 0 {
                            send(link, &reply, server.now);
                            let rest = &bytes[i + 1..n];
                            return Outcome::FreeRun(
                                Leftover::from_slice(rest).unwrap_or_default(),
                            );
                        }
                        if c.channel != here {
                            return Outcome::Switch(c.channel, reply);
                        }
                    }
                    reply
                }
                Ok(m) => server.handle(m, clock),
                Err(_) => error(deframer.payload().first().copied(), code::DECODE),
            };
            send(link, &reply, server.now);
        }
        if link.whole_frames() && deframer.in_frame() {
            // A read is a whole host write: a frame still open here was cut short.
            deframer.reset();
            send(link, &error(None, code::TRUNCATED), server.now);
        }
    }
}

/// The board on its own time: every millisecond of SysTick the firmware's loops run
/// (attitude and position when due, off the same `Rate`s as in the simulator), the
/// ground UART sends its millisecond's worth, and what arrived on it is uplink.
fn bench(
    uart: &mut impl Serial,
    syst: cortex_m::peripheral::SYST,
    core_hz: u32,
    fw: &mut Firmware,
    first_uplink: &[u8],
) -> ! {
    let millis = Millis::start(syst, core_hz);
    if !first_uplink.is_empty() {
        fw.on_uplink(first_uplink, Micros::ZERO);
    }
    let mut done = 0u32;
    loop {
        let mut uplink = [0u8; 16];
        let mut n = 0;
        while n < uplink.len() {
            let Some(b) = uart.read_byte() else { break };
            uplink[n] = b;
            n += 1;
        }
        let ms = millis.now_ms();
        if n > 0 {
            fw.on_uplink(&uplink[..n], Micros(u64::from(ms) * 1000));
        }
        // Catch up tick by tick if a burst of uplink held the loop (never skip one).
        while done < ms {
            done += 1;
            let now = Micros(u64::from(done) * 1000);
            fw.tick(now);
            fw.transmit(1e-3, &mut |bytes: &[u8]| uart.write_all(bytes));
        }
    }
}

fn error(tag: Option<u8>, code: u8) -> Message {
    Message::Error {
        tag: tag.unwrap_or(0),
        code,
    }
}

fn send(link: &mut impl FrameLink, m: &Message, now: Micros) {
    let mut frame = [0u8; pil::MAX_FRAME];
    match pil::encode_frame(m, now, &mut frame) {
        Ok(n) => link.write_all(&frame[..n]),
        Err(_) => send(link, &error(None, code::ENCODE), now),
    }
}

struct Server {
    fw: &'static mut Option<Firmware>,
    now: Micros,
    tick_us: u32,
    ticks: u32,
    stack_peak: u32,
    /// What the boot message says of the board.
    board: u8,
    core_hz: u32,
}

/// Ticks between two stack measurements (a scan of the painted window).
const STACK_SCAN_EVERY: u32 = 1024;

impl Server {
    fn boot(&self) -> Message {
        Message::Boot(Boot {
            version: pil::VERSION,
            real_bits: (core::mem::size_of::<hexa_firmware::real::Real>() * 8) as u8,
            board: self.board,
            core_hz: self.core_hz,
        })
    }

    /// Everything but a configuration (which [`serve`] takes, as it may move the link).
    fn handle(&mut self, m: Message, clock: &FreeRunning) -> Message {
        match m {
            Message::Echo(bytes) => Message::Echo(bytes),
            Message::Tick(t) => {
                let Some(fw) = self.fw.as_mut() else {
                    return error(Some(b'T'), code::NOT_CONFIGURED);
                };
                self.now = Micros(self.now.0 + u64::from(self.tick_us));
                let now = self.now;
                if self.ticks.is_multiple_of(STACK_SCAN_EVERY) {
                    self.stack_peak = stack::peak_bytes();
                }
                self.ticks = self.ticks.wrapping_add(1);
                if !t.uplink.is_empty() {
                    fw.on_uplink(&t.uplink, now);
                }
                let t0 = clock.now();
                for s in &t.samples {
                    fw.on_sample(s);
                }
                let t1 = clock.now();
                let mut last = t1;
                let pwm = fw.tick_timed(now, &mut || {
                    let t = clock.now();
                    let lap = systick::elapsed(last, t);
                    last = t;
                    lap
                });
                let t2 = clock.now();
                let mut downlink = heapless::Vec::new();
                fw.transmit(self.tick_us as Real * 1e-6, &mut |bytes: &[u8]| {
                    // The UART model sends at most baud/10 bytes a tick: they fit.
                    let _ = downlink.extend_from_slice(bytes);
                });
                let loops = fw.controller().loops_run();
                let s = fw.status();
                // The wire carries f32 whatever the build (`double`: f64 inside), so
                // the casts are real in one build and no-ops in the other.
                #[allow(clippy::unnecessary_cast)]
                let (attitude_deg, distance_setpoint_m) = (
                    s.attitude_deg.map(|v| v as f32),
                    fw.distance_setpoint_m() as f32,
                );
                Message::Out(Out {
                    now,
                    pwm,
                    state: fw.state(),
                    failsafe: fw.failsafe(),
                    attitude_deg,
                    distance_setpoint_m,
                    dropped_frames: fw.dropped_frames().min(u64::from(u32::MAX)) as u32,
                    samples_cost: systick::elapsed(t0, t1),
                    tick_cost: systick::elapsed(t1, t2),
                    attitude_cost: loops.attitude,
                    position_cost: loops.position,
                    stack_peak: self.stack_peak,
                    downlink,
                })
            }
            other => error(Some(tag_of(&other)), code::UNEXPECTED),
        }
    }

    /// A fresh firmware: the defaults, the estimator and link the host asks for.
    fn configure(&mut self, c: &Configure) -> Message {
        if c.baud > pil::MAX_BAUD {
            return error(Some(b'C'), code::BAUD);
        }
        let params = FirmwareParams {
            attitude_estimator: if c.estimator == 1 {
                AttitudeEstimator::Dcm
            } else {
                AttitudeEstimator::Inertial
            },
            ..FirmwareParams::default()
        };
        let link = LinkConfig {
            baud: c.baud,
            strict: c.strict,
            checksum: c.checksum,
        };
        *self.fw = None;
        *self.fw = Some(Firmware::new(&params, link));
        self.now = Micros::ZERO;
        self.ticks = 0;
        self.tick_us = c.tick_us.max(1);
        self.boot()
    }
}

fn tag_of(m: &Message) -> u8 {
    match m {
        Message::Boot(_) => b'B',
        Message::Configure(_) => b'C',
        Message::Tick(_) => b'T',
        Message::Out(_) => b'O',
        Message::Error { .. } => b'E',
        Message::Echo(_) => b'X',
    }
}
