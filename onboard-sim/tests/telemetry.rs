//! The telemetry schedule on the wire: within 80 % of the link, every token present,
//! the rates the issue promises.

use std::collections::HashMap;

use hexa_protocol::{Decoder, Link, TokenId, push_token};
use hexa_sim::LinkConfig;
use hexa_sim::firmware::telemetry::{self, Tier};
use hexa_sim::{Vehicle, VehicleConfig};

struct Measured {
    bytes_per_s: f64,
    first_seen: HashMap<TokenId, f64>,
    count: HashMap<TokenId, u32>,
    dropped: u64,
}

/// Fly (take off, track) for `seconds` at `baud` with a heartbeat at 10 Hz, measuring
/// the downlink over the last `seconds - 10`.
fn measure(baud: u32, seconds: f64) -> Measured {
    let config = VehicleConfig {
        link: LinkConfig {
            baud,
            ..LinkConfig::default()
        },
        seed: 4,
        ..VehicleConfig::default()
    };
    let mut v = Vehicle::new(&config).expect("valid");
    let mut dec = Decoder::downlink();
    let mut buf = Vec::new();
    let mut m = Measured {
        bytes_per_s: 0.0,
        first_seen: HashMap::new(),
        count: HashMap::new(),
        dropped: 0,
    };
    let mut bytes = 0usize;
    let window_start = 10.0;
    for step in 0..(seconds * 1000.0) as u64 {
        if step.is_multiple_of(100) {
            let mut hb = Vec::new();
            push_token(
                &mut hb,
                Link::Uplink,
                TokenId::Heartbeat,
                (step / 100) as i32,
                true,
            )
            .expect("hb");
            if step == 2000 {
                push_token(&mut hb, Link::Uplink, TokenId::TakeOff, 1, true).expect("ct");
            }
            v.receive(&hb);
        }
        v.step();
        v.take_transmitted(&mut buf);
        let t = v.now().as_secs_f64();
        if t > window_start {
            bytes += buf.len();
        }
        dec.feed(&buf, |r| {
            if let Ok(tok) = r {
                m.first_seen.entry(tok.id).or_insert(t);
                if t > window_start {
                    *m.count.entry(tok.id).or_insert(0) += 1;
                }
            }
        });
        buf.clear();
    }
    m.bytes_per_s = bytes as f64 / (seconds - window_start);
    m.dropped = v.dropped_frames() + dec.counters().dropped();
    m
}

#[test]
fn load_stays_within_80_percent_at_every_baud() {
    for baud in [9600u32, 57_600, 115_200] {
        let m = measure(baud, 30.0);
        let capacity = f64::from(baud) / 10.0;
        let pct = m.bytes_per_s / capacity * 100.0;
        let plan = hexa_sim::firmware::telemetry::plan(baud, true);
        let rates: Vec<String> = hexa_sim::firmware::telemetry::Tier::ALL
            .iter()
            .map(|t| format!("{t:?} {:.2} Hz", plan.rate(*t)))
            .collect();
        println!(
            "{baud} baud: measured {:.0} B/s = {pct:.1} % of capacity (plan: worst case {:.1} %; {})",
            m.bytes_per_s,
            plan.load_pct(),
            rates.join(", ")
        );
        assert!(pct <= 80.0, "{baud}: {pct:.1} %");
        assert_eq!(m.dropped, 0, "{baud}: nothing dropped or corrupted");
        let window = 20.0;
        let rate = |id| f64::from(m.count.get(&id).copied().unwrap_or(0)) / window;
        if baud == 9600 {
            assert!(
                rate(TokenId::EstRoll) >= 2.0,
                "attitude at {} Hz",
                rate(TokenId::EstRoll)
            );
            assert!(
                rate(TokenId::FlightMode) >= 2.0,
                "mode at {} Hz",
                rate(TokenId::FlightMode)
            );
        }
        if baud == 115_200 {
            for id in [
                TokenId::EstRoll,
                TokenId::RefPitch,
                TokenId::GyroZ,
                TokenId::Collective,
            ] {
                assert!(rate(id) >= 25.0, "{id:?} at {} Hz", rate(id));
            }
        }
    }
}

#[test]
fn every_downlink_token_appears_within_5_s_at_115200() {
    let m = measure(115_200, 12.0);
    for id in TokenId::on(Link::Downlink) {
        let t = m.first_seen.get(&id).copied();
        assert!(t.is_some_and(|t| t <= 5.0), "{id:?} first seen at {t:?}");
    }
}

#[test]
fn every_cycle_starts_with_the_clock() {
    let config = VehicleConfig::default();
    let mut v = Vehicle::new(&config).expect("valid");
    let mut buf = Vec::new();
    for _ in 0..2000 {
        v.step();
        v.take_transmitted(&mut buf);
    }
    assert_eq!(v.dropped_frames(), 0, "the link kept up");
    let mut dec = Decoder::downlink();
    let mut tokens = Vec::new();
    dec.feed(&buf, |r| {
        tokens.push(r.expect("the vehicle sends valid tokens"))
    });
    // Cut the stream at every `tm`: nothing may come before the first one.
    let mut cycles: Vec<Vec<TokenId>> = Vec::new();
    let mut clocks = Vec::new();
    for tok in &tokens {
        if tok.id == TokenId::Clock {
            cycles.push(Vec::new());
            clocks.push(tok.value);
        }
        let Some(cycle) = cycles.last_mut() else {
            panic!("{:?} before any clock", tok.id);
        };
        cycle.push(tok.id);
    }
    // Attitude is the top tier: each cycle carries it once, right after its `tm` (the
    // last cycle may still be on the line, so it is checked as far as it got).
    let attitude: Vec<TokenId> = telemetry::tokens(Tier::Attitude).collect();
    for (k, cycle) in cycles.iter().enumerate() {
        let last = k + 1 == cycles.len();
        let n = if last {
            (cycle.len() - 1).min(attitude.len())
        } else {
            attitude.len()
        };
        assert_eq!(
            cycle.get(1..=n),
            Some(&attitude[..n]),
            "cycle {k} (tm {}): {cycle:?}",
            clocks[k]
        );
        let mut seen = std::collections::HashSet::new();
        assert!(
            cycle.iter().all(|id| seen.insert(*id)),
            "cycle {k} repeats a token: {cycle:?}"
        );
    }
    assert!(
        clocks.windows(2).all(|w| w[0] < w[1]),
        "the clock advances every cycle: {clocks:?}"
    );
    // Two seconds at the plan's rate (the last cycle may still be on the line).
    let cycle_hz = telemetry::plan(config.link.baud, config.link.checksum).cycle_hz;
    let expected = (2.0 * cycle_hz).round() as usize;
    assert!(
        (expected - 1..=expected).contains(&cycles.len()),
        "{} cycles in 2 s at {cycle_hz} Hz",
        cycles.len()
    );
}
