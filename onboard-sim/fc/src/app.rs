//! The PIL server: boot, wait for the host's configuration, then one firmware step per
//! tick, answering each with the outputs it caused (`hexa_firmware::pil`).
//!
//! In lockstep (PIL) the time and the samples come from the host, and SysTick runs free
//! as the cycle counter the loop-time figures are read from. A configuration with a
//! tick of 0 puts the board on its own time instead ([`bench`]): a 1 kHz SysTick
//! interrupt drives the loops, as on a flight controller, and UART0 carries the ground
//! link's bytes raw — the firmware on a bench with a station on its serial port, and no
//! sensor drivers (so it reports its sensors not ready and refuses take-off).

use hexa_firmware::clock::Micros;
use hexa_firmware::params::{AttitudeEstimator, FirmwareParams};
use hexa_firmware::pil::{self, Boot, Configure, Deframed, Deframer, Message, Out};
use hexa_firmware::real::Real;
use hexa_firmware::{Firmware, LinkConfig};

use crate::bsp::stack;
use crate::bsp::systick::{self, CORE_HZ, FreeRunning, Millis};
use crate::bsp::uart::Uart;

/// The PIL link's nominal rate (QEMU's UART ignores it; a bench adapter would not).
const PIL_BAUD: u32 = 115_200;

/// Error codes of `Message::Error`.
mod code {
    pub const DECODE: u8 = 1;
    pub const NOT_CONFIGURED: u8 = 2;
    pub const UNEXPECTED: u8 = 3;
    pub const ENCODE: u8 = 4;
    pub const BAD_CRC: u8 = 5;
    pub const BAUD: u8 = 6;
}

pub fn run() -> ! {
    stack::paint();
    let Some(cp) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice");
    };
    let Some(mut uart) = Uart::take_uart0() else {
        panic!("UART0 taken twice");
    };
    uart.init(CORE_HZ, PIL_BAUD);
    let clock = FreeRunning::start(cp.SYST);
    // The firmware lives in .bss, so the image's RAM figure counts it.
    let Some(slot) = cortex_m::singleton!(: Option<Firmware> = None) else {
        panic!("firmware slot taken twice");
    };
    let mut server = Server {
        fw: slot,
        now: Micros::ZERO,
        tick_us: 1000,
        free_run: false,
        ticks: 0,
        stack_peak: 0,
    };
    send(&mut uart, &server.boot(), Micros::ZERO);
    let mut deframer = Deframer::default();
    loop {
        let Some(b) = uart.read_byte() else { continue };
        match deframer.push(b) {
            Deframed::Pending => continue,
            // Answered, so the host need not wait for a reply that will not come.
            Deframed::BadCrc => {
                send(&mut uart, &error(None, code::BAD_CRC), server.now);
                continue;
            }
            Deframed::Frame => {}
        }
        let next = Micros(server.now.0 + u64::from(server.tick_us));
        let (reply, configured) = match Message::decode(deframer.payload(), next) {
            Ok(m @ Message::Configure(_)) => (server.handle(m, &clock), true),
            Ok(m) => (server.handle(m, &clock), false),
            Err(_) => (
                error(deframer.payload().first().copied(), code::DECODE),
                false,
            ),
        };
        if configured {
            // Building the firmware took stack the loop never needs: measure afresh.
            stack::paint();
        }
        send(&mut uart, &reply, server.now);
        if configured && server.free_run {
            break;
        }
    }
    match server.fw.as_mut() {
        Some(fw) => bench(&mut uart, clock.release(), fw),
        None => panic!("free-running without a firmware"),
    }
}

/// The board on its own time: every millisecond of SysTick the firmware's loops run
/// (attitude and position when due, off the same `Rate`s as in the simulator), the
/// ground UART sends its millisecond's worth, and what arrived on UART0 is uplink.
fn bench(uart: &mut Uart, syst: cortex_m::peripheral::SYST, fw: &mut Firmware) -> ! {
    let millis = Millis::start(syst, CORE_HZ);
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

fn send(uart: &mut Uart, m: &Message, now: Micros) {
    let mut frame = [0u8; pil::MAX_FRAME];
    match pil::encode_frame(m, now, &mut frame) {
        Ok(n) => uart.write_all(&frame[..n]),
        Err(_) => send(uart, &error(None, code::ENCODE), now),
    }
}

struct Server {
    fw: &'static mut Option<Firmware>,
    now: Micros,
    tick_us: u32,
    /// Configured with a tick of 0: run on the board's own timer from now on.
    free_run: bool,
    ticks: u32,
    stack_peak: u32,
}

/// Ticks between two stack measurements (a scan of the painted window).
const STACK_SCAN_EVERY: u32 = 1024;

impl Server {
    fn boot(&self) -> Message {
        Message::Boot(Boot {
            version: pil::VERSION,
            real_bits: (core::mem::size_of::<hexa_firmware::real::Real>() * 8) as u8,
        })
    }

    fn handle(&mut self, m: Message, clock: &FreeRunning) -> Message {
        match m {
            Message::Configure(c) => self.configure(&c),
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
                Message::Out(Out {
                    now,
                    pwm,
                    state: fw.state(),
                    failsafe: fw.failsafe(),
                    // The wire carries f32 whatever the build (`double`: f64 inside).
                    attitude_deg: s.attitude_deg.map(|v| v as f32),
                    distance_setpoint_m: fw.distance_setpoint_m() as f32,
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
        self.free_run = c.tick_us == 0;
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
    }
}
