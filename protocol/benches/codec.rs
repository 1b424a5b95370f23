//! Decode and encode throughput on a realistic one-minute telemetry stream.
//!
//! Compared in the same run with a plain byte-at-a-time state machine (the baseline a
//! straightforward decoder would be) and a memchr scan of the same bytes (the
//! memory-bandwidth limit: touching every byte once, doing nothing else).
//!
//! `cargo bench -p hexa-protocol --bench codec`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hexa_protocol::{Decoder, Link, TokenId, encode};

/// One minute of telemetry at the vehicle's group rates (fast 30 Hz, slower 10 Hz,
/// slow 2 Hz, slowest 0.5 Hz), values moving as they do in flight. Checksums on.
fn telemetry_minute() -> (Vec<(TokenId, i32)>, Vec<u8>) {
    use TokenId::*;
    let fast = [
        Clock, EstRoll, EstPitch, EstYaw, RefRoll, RefPitch, RefYaw, GyroX, GyroY, GyroZ,
        Collective,
    ];
    let slower = [
        Motor1,
        Motor2,
        Motor3,
        Motor4,
        Motor5,
        Motor6,
        AccelX,
        AccelY,
        AccelZ,
        PosX,
        PosY,
        PosZ,
        SetX,
        SetY,
        SetZ,
        Ultrasonic,
        VisionDetected,
    ];
    let slow = [
        FieldX,
        FieldY,
        FieldZ,
        FlightMode,
        MotorsArmed,
        FailsafeFlags,
        Accepted,
        Rejected,
        RejectCode,
        HeartbeatEcho,
        TelemetryLoad,
    ];
    let slowest: Vec<TokenId> = [PackVoltage, Cell1, Cell2, Cell3, Cell4, Cell5, Cell6]
        .into_iter()
        .chain(
            TokenId::ALL
                .iter()
                .copied()
                .filter(|t| t.entry().group == hexa_protocol::Group::Gains),
        )
        .collect();
    let mut rng: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let mut tokens = Vec::new();
    for tick in 0..(60 * 30) {
        let t = tick as f64 / 30.0;
        let mut group: Vec<TokenId> = fast.to_vec();
        if tick % 3 == 0 {
            group.extend_from_slice(&slower);
        }
        if tick % 15 == 0 {
            group.extend_from_slice(&slow);
        }
        if tick % 60 == 0 {
            group.extend_from_slice(&slowest);
        }
        for id in group {
            let e = id.entry();
            let noise = (next() % 200) as f64 - 100.0;
            let v = match id {
                Clock => (t * 1000.0) as i32,
                Collective | Motor1 | Motor2 | Motor3 | Motor4 | Motor5 | Motor6 => {
                    1555 + (noise * 0.5) as i32
                }
                PackVoltage => 24_400,
                Cell1 | Cell2 | Cell3 | Cell4 | Cell5 | Cell6 => 4_070,
                AccelZ => -1000 + noise as i32,
                _ if e.group == hexa_protocol::Group::Gains => 1500 + (next() % 3000) as i32,
                _ => ((t * 1.3).sin() * 0.1 * e.max.min(20_000) as f64 + noise) as i32,
            };
            tokens.push((id, v.clamp(e.min, e.max)));
        }
    }
    let mut bytes = Vec::new();
    for &(id, v) in &tokens {
        hexa_protocol::push_token(&mut bytes, Link::Downlink, id, v, true).expect("in range");
    }
    (tokens, bytes)
}

/// The baseline: a byte-at-a-time state machine as one would first write it.
mod baseline {
    use hexa_protocol::TokenId;

    #[derive(Clone, Copy)]
    enum S {
        Idle,
        Kind,
        Chan,
        Sign,
        Digits,
        Hex1,
        Hex2,
        End,
    }

    pub struct Simple {
        s: S,
        kind: u8,
        chan: u8,
        neg: bool,
        v: i64,
        n: u8,
        sum: u8,
        hx: u8,
        got: u8,
        pub ok: u64,
        pub bad: u64,
    }

    impl Simple {
        pub fn new() -> Self {
            Simple {
                s: S::Idle,
                kind: 0,
                chan: 0,
                neg: false,
                v: 0,
                n: 0,
                sum: 0,
                hx: 0,
                got: 0,
                ok: 0,
                bad: 0,
            }
        }

        fn finish(&mut self, out: &mut impl FnMut(TokenId, i32)) {
            let v = if self.neg { -self.v } else { self.v };
            match TokenId::from_letters(self.kind, self.chan) {
                Some(id)
                    if v >= i32::MIN as i64
                        && v <= i32::MAX as i64
                        && id.entry().in_range(v as i32) =>
                {
                    self.ok += 1;
                    out(id, v as i32)
                }
                _ => self.bad += 1,
            }
            self.s = S::Idle;
        }

        pub fn feed(&mut self, bytes: &[u8], out: &mut impl FnMut(TokenId, i32)) {
            for &b in bytes {
                if b == b'[' {
                    self.s = S::Kind;
                    continue;
                }
                match self.s {
                    S::Idle => {}
                    S::Kind => {
                        if b.is_ascii_alphabetic() {
                            self.kind = b;
                            self.sum = b;
                            self.s = S::Chan
                        } else {
                            self.bad += 1;
                            self.s = S::Idle
                        }
                    }
                    S::Chan => {
                        if b.is_ascii_alphanumeric() {
                            self.chan = b;
                            self.sum ^= b;
                            self.neg = false;
                            self.v = 0;
                            self.n = 0;
                            self.s = S::Sign
                        } else {
                            self.bad += 1;
                            self.s = S::Idle
                        }
                    }
                    S::Sign => {
                        if b == b'-' {
                            self.neg = true;
                            self.sum ^= b;
                            self.s = S::Digits
                        } else if b.is_ascii_digit() {
                            self.v = i64::from(b - b'0');
                            self.n = 1;
                            self.sum ^= b;
                            self.s = S::Digits
                        } else {
                            self.bad += 1;
                            self.s = S::Idle
                        }
                    }
                    S::Digits => {
                        if b.is_ascii_digit() && self.n < 10 {
                            self.v = self.v * 10 + i64::from(b - b'0');
                            self.n += 1;
                            self.sum ^= b
                        } else if b == b'*' && self.n > 0 {
                            self.s = S::Hex1
                        } else if b == b']' && self.n > 0 {
                            self.finish(out)
                        } else {
                            self.bad += 1;
                            self.s = S::Idle
                        }
                    }
                    S::Hex1 | S::Hex2 => {
                        let Some(h) = (b as char).to_digit(16) else {
                            self.bad += 1;
                            self.s = S::Idle;
                            continue;
                        };
                        if let S::Hex1 = self.s {
                            self.hx = h as u8;
                            self.s = S::Hex2
                        } else {
                            self.got = self.hx << 4 | h as u8;
                            self.s = S::End
                        }
                    }
                    S::End => {
                        if b == b']' && self.got == self.sum {
                            self.finish(out)
                        } else {
                            self.bad += 1;
                            self.s = S::Idle
                        }
                    }
                }
            }
        }
    }
}

/// Serial reads arrive in chunks; 4 KiB is a typical driver buffer.
const CHUNK: usize = 4096;

fn bench(c: &mut Criterion) {
    let (tokens, bytes) = telemetry_minute();
    eprintln!(
        "stream: {} tokens, {} bytes, {:.2} bytes/token",
        tokens.len(),
        bytes.len(),
        bytes.len() as f64 / tokens.len() as f64
    );

    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Elements(tokens.len() as u64));
    g.bench_function("hexa_decoder", |b| {
        b.iter(|| {
            let mut dec = Decoder::downlink();
            let mut sum = 0i64;
            for chunk in bytes.chunks(CHUNK) {
                dec.feed(black_box(chunk), |t| {
                    if let Ok(t) = t {
                        sum += i64::from(t.value);
                    }
                });
            }
            assert_eq!(dec.counters().ok as usize, tokens.len());
            sum
        })
    });
    g.bench_function("baseline_state_machine", |b| {
        b.iter(|| {
            let mut dec = baseline::Simple::new();
            let mut sum = 0i64;
            for chunk in bytes.chunks(CHUNK) {
                dec.feed(black_box(chunk), &mut |_, v| sum += i64::from(v));
            }
            assert_eq!(dec.ok as usize, tokens.len());
            sum
        })
    });
    g.bench_function("memchr_scan_limit", |b| {
        b.iter(|| memchr::memchr_iter(b']', black_box(&bytes)).count())
    });
    g.finish();

    let mut g = c.benchmark_group("encode");
    g.throughput(Throughput::Elements(tokens.len() as u64));
    let mut out = vec![0u8; bytes.len()];
    g.bench_function("hexa_encoder", |b| {
        b.iter(|| {
            let mut n = 0;
            for &(id, v) in black_box(&tokens) {
                n += encode(Link::Downlink, id, v, true, &mut out[n..]).unwrap_or(0);
            }
            assert_eq!(n, bytes.len());
            n
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
