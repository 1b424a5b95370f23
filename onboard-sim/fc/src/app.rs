//! The PIL server: boot, wait for the host's configuration, then one firmware step per
//! tick, answering each with the outputs it caused (`hexa_firmware::pil`).
//!
//! On a flight controller with real sensors this loop would take its time from the
//! 1 kHz SysTick ([`crate::bsp::systick::Millis`]) and its samples from the drivers;
//! here both come from the host, in lockstep with the simulated plant, and SysTick
//! runs free as the cycle counter the loop-time figures are read from.

use hexa_firmware::clock::Micros;
use hexa_firmware::params::{AttitudeEstimator, FirmwareParams};
use hexa_firmware::pil::{self, Boot, Configure, Deframed, Deframer, Message, Out};
use hexa_firmware::{Firmware, LinkConfig};

use crate::bsp::stack;
use crate::bsp::systick::{self, CORE_HZ, FreeRunning};
use crate::bsp::uart::Uart;

/// The PIL link's nominal rate (QEMU's UART ignores it; a bench adapter would not).
const PIL_BAUD: u32 = 115_200;

/// Error codes of `Message::Error`.
mod code {
    pub const DECODE: u8 = 1;
    pub const NOT_CONFIGURED: u8 = 2;
    pub const UNEXPECTED: u8 = 3;
    pub const ENCODE: u8 = 4;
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
        ticks: 0,
        stack_peak: 0,
    };
    send(&mut uart, &server.boot(), Micros::ZERO);
    let mut deframer = Deframer::default();
    loop {
        let Some(b) = uart.read_byte() else { continue };
        if deframer.push(b) != Deframed::Frame {
            continue;
        }
        let next = Micros(server.now.0 + u64::from(server.tick_us));
        let reply = match Message::decode(deframer.payload(), next) {
            Ok(m) => server.handle(m, &clock),
            Err(_) => error(deframer.payload().first().copied(), code::DECODE),
        };
        send(&mut uart, &reply, server.now);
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
                let pwm = fw.tick(now);
                let t2 = clock.now();
                let mut downlink = heapless::Vec::new();
                fw.transmit(self.tick_us as f32 * 1e-6, &mut |bytes: &[u8]| {
                    // The UART model sends at most baud/10 bytes a tick: they fit.
                    let _ = downlink.extend_from_slice(bytes);
                });
                let loops = fw.controller().loops_run();
                let s = fw.status();
                Message::Out(Out {
                    pwm,
                    state: fw.state(),
                    failsafe: fw.failsafe(),
                    attitude_deg: s.attitude_deg,
                    distance_setpoint_m: fw.distance_setpoint_m(),
                    dropped_frames: fw.dropped_frames().min(u64::from(u32::MAX)) as u32,
                    samples_cost: systick::elapsed(t0, t1),
                    tick_cost: systick::elapsed(t1, t2),
                    loops: u8::from(loops.attitude) | (u8::from(loops.position) << 1),
                    stack_peak: self.stack_peak,
                    downlink,
                })
            }
            other => error(Some(tag_of(&other)), code::UNEXPECTED),
        }
    }

    /// A fresh firmware: the defaults, the estimator and link the host asks for.
    fn configure(&mut self, c: &Configure) -> Message {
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
    }
}
