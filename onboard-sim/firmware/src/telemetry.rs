//! The telemetry scheduler: rate groups sized to the link.
//!
//! Tokens are grouped by their dictionary group into priority tiers. The plan keeps
//! the cycle (every cycle starts with `tm`) as fast as it can while the worst-case
//! bytes per second, plus a reserve for acknowledgements, stay within 80 % of the
//! link's capacity (8N1: baud/10 bytes per second); lower tiers give way first.

use hexa_protocol::{DICTIONARY, Group, TokenId};

/// Share of the link's byte capacity the vehicle may use.
pub const LINK_SHARE: f64 = 0.8;

/// Bytes per second kept free for acknowledgements sent ahead of the schedule:
/// a heartbeat echo at 10 Hz and a few command answers.
pub const ACK_RESERVE_BPS: f64 = 10.0 * 15.0 + 4.0 * 12.0;

/// A tier of the schedule, highest priority first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tier {
    /// Estimated attitude (and the `tm` that starts the cycle).
    Attitude,
    /// Flight mode, motor state, failsafe flags: what an operator must always see.
    State,
    /// Reference, rates, collective.
    Fast,
    /// Motors, acceleration, position and setpoint, ultrasonic, vision.
    Slower,
    /// Field, counters, heartbeat echo, load.
    Slow,
    /// Battery, gains.
    Slowest,
}

impl Tier {
    pub const ALL: [Tier; 6] = [
        Tier::Attitude,
        Tier::State,
        Tier::Fast,
        Tier::Slower,
        Tier::Slow,
        Tier::Slowest,
    ];

    /// Tier of a downlink token, from its dictionary group.
    pub fn of(id: TokenId) -> Option<Tier> {
        // The camera's diagnostics and the position's validity were added to a plan
        // that was already full at 9600 and 19200 baud: in the Slower tier with the
        // position they would thin the mode tier at 19200 (4 → 2 Hz); in the Slow
        // tier every existing rate stays. Validity changes rarely, and the station
        // also has the target bit of `fp` in the State tier.
        if matches!(
            id,
            TokenId::PosValid | TokenId::VisionArea | TokenId::VisionDepth
        ) {
            return Some(Tier::Slow);
        }
        let e = id.entry();
        Some(match e.group {
            Group::Clock => return None, // the cycle header
            Group::Attitude => Tier::Attitude,
            Group::Mode => Tier::State,
            // The step-test state rides with the reference it changes, so a station
            // can date a step to the cycle.
            Group::Reference | Group::Rates | Group::Collective | Group::StepTest => Tier::Fast,
            Group::Motors
            | Group::Acceleration
            | Group::Position
            | Group::Setpoint
            | Group::Ultrasonic
            | Group::Vision => Tier::Slower,
            Group::Field | Group::Counters | Group::Heartbeat => Tier::Slow,
            Group::Battery | Group::Gains => Tier::Slowest,
            // Not in a tier: sent at the rate the link has left (`Plan::optional_every`).
            Group::Gestures => return None,
            Group::FlightCommand | Group::ManualReference | Group::MotorTest => {
                return None;
            }
        })
    }

    /// Nominal rate, and the lowest rate the tier may be scaled to, Hz.
    fn rates(self) -> (f64, f64) {
        match self {
            Tier::Attitude => (30.0, 2.0),
            Tier::State => (10.0, 2.0),
            Tier::Fast => (30.0, 1.0),
            Tier::Slower => (10.0, 0.2),
            Tier::Slow => (5.0, 0.5),
            Tier::Slowest => (1.0, 0.05),
        }
    }

    /// Rate floor while the cycle is still being kept fast: lower tiers are thinned
    /// to this before the attitude rate itself is reduced.
    fn soft_floor(self) -> f64 {
        match self {
            Tier::Attitude | Tier::State => 2.0,
            Tier::Fast => 10.0,
            Tier::Slower => 2.0,
            Tier::Slow => 1.0,
            Tier::Slowest => 0.2,
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Every downlink token of a tier, in dictionary order.
pub fn tokens(tier: Tier) -> impl Iterator<Item = TokenId> {
    DICTIONARY
        .iter()
        .filter(move |e| {
            e.direction.allows(hexa_protocol::Link::Downlink) && Tier::of(e.id) == Some(tier)
        })
        .map(|e| e.id)
}

/// Tokens the schedule carries only at the rate the link has left once every tier is
/// planned, so that no existing rate changes: the gesture tokens, added to a plan that
/// was already full at 9600 and 19200 baud. Where nothing is left the verdict
/// (`oh oc op`) is not sent on the schedule; a gesture's input (`oi`, `on`) is always
/// sent when it happens, as a command's answer is (it is the operator's command),
/// from [`ACK_RESERVE_BPS`].
pub fn optional() -> impl Iterator<Item = TokenId> {
    DICTIONARY
        .iter()
        .filter(|e| e.group == Group::Gestures && e.direction.allows(hexa_protocol::Link::Downlink))
        .map(|e| e.id)
}

/// Nominal rate of the optional tokens, and the lowest rate worth sending them at, Hz.
pub const OPTIONAL_RATES: (f64, f64) = (5.0, 0.2);

/// Digits of `n` ≥ 0 in decimal.
fn decimal_digits(mut n: i64) -> usize {
    let mut digits = 1;
    while n >= 10 {
        n /= 10;
        digits += 1;
    }
    digits
}

/// Longest encoding of a token with checksum, assuming counters and the clock stay
/// below 10⁷ (115 days of `tm` in ms; ten million commands).
pub fn worst_len(id: TokenId, checksum: bool) -> usize {
    let e = id.entry();
    let mag = i64::from(e.min).abs().max(i64::from(e.max)).min(9_999_999);
    let digits = decimal_digits(mag);
    let sign = usize::from(e.min < 0);
    1 + 2 + sign + digits + if checksum { 3 } else { 0 } + 1
}

/// The schedule for one link.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub baud: u32,
    /// Telemetry cycles per second; each starts with `tm` and carries the Attitude tier.
    pub cycle_hz: f64,
    /// Cycles between two sends of each tier (index = `Tier as usize`).
    pub every: [u32; 6],
    /// Worst-case bytes per second of telemetry plus the acknowledgement reserve.
    pub worst_bps: f64,
    /// Cycles between two sends of the [`optional`] tokens; `None`: not scheduled.
    pub optional_every: Option<u32>,
}

impl Plan {
    /// Rate of a tier, Hz.
    pub fn rate(&self, tier: Tier) -> f64 {
        self.cycle_hz / f64::from(self.every[tier.index()])
    }

    /// Rate of the [`optional`] tokens, Hz (0: not scheduled).
    pub fn optional_rate(&self) -> f64 {
        self.optional_every
            .map_or(0.0, |e| self.cycle_hz / f64::from(e))
    }

    /// Worst-case share of the link's capacity, percent.
    pub fn load_pct(&self) -> f64 {
        self.worst_bps / capacity_bps(self.baud) * 100.0
    }
}

/// 8N1: ten bits per byte.
pub fn capacity_bps(baud: u32) -> f64 {
    f64::from(baud) / 10.0
}

const CYCLE_RATES: [f64; 12] = [
    30.0, 25.0, 20.0, 15.0, 12.0, 10.0, 8.0, 6.0, 5.0, 4.0, 3.0, 2.0,
];

/// Plan the schedule for `baud`. The result always respects the 80 % rule; at very
/// low baud (below about 9600) the floors cannot all be kept, and the slowest plan
/// (2 Hz, every tier at its floor, then thinner) is returned. The [`optional`] tokens
/// then get the fastest rate up to [`OPTIONAL_RATES`]'s nominal that still fits, or
/// none below its floor.
pub fn plan(baud: u32, checksum: bool) -> Plan {
    let mut p = plan_tiers(baud, checksum);
    let budget = capacity_bps(baud) * LINK_SHARE;
    let bytes: f64 = optional().map(|t| worst_len(t, checksum) as f64).sum();
    let (nominal, floor) = OPTIONAL_RATES;
    let first = libm::round(p.cycle_hz / nominal).max(1.0) as u32;
    let last = libm::floor(p.cycle_hz / floor) as u32;
    p.optional_every =
        (first..=last).find(|e| p.worst_bps + bytes * p.cycle_hz / f64::from(*e) <= budget);
    p.worst_bps += bytes * p.optional_rate();
    p
}

fn plan_tiers(baud: u32, checksum: bool) -> Plan {
    let budget = capacity_bps(baud) * LINK_SHARE;
    let mut bytes = [0.0f64; 6];
    for tier in Tier::ALL {
        bytes[tier.index()] = tokens(tier).map(|t| worst_len(t, checksum) as f64).sum();
    }
    bytes[Tier::Attitude.index()] += worst_len(TokenId::Clock, checksum) as f64;
    let load = |cycle: f64, every: &[u32; 6]| -> f64 {
        let mut bps = ACK_RESERVE_BPS;
        for t in 0..6 {
            bps += bytes[t] * cycle / f64::from(every[t]);
        }
        bps
    };
    let fit = |floor: &dyn Fn(Tier) -> f64| -> Option<Plan> {
        for cycle in CYCLE_RATES {
            let mut every = [1u32; 6];
            for tier in Tier::ALL {
                let nominal = tier.rates().0.min(cycle);
                every[tier.index()] = libm::round(cycle / nominal).max(1.0) as u32;
            }
            loop {
                let bps = load(cycle, &every);
                if bps <= budget {
                    return Some(Plan {
                        baud,
                        cycle_hz: cycle,
                        every,
                        worst_bps: bps,
                        optional_every: None,
                    });
                }
                // Thin the lowest-priority tier that is still above its floor.
                let Some(tier) = Tier::ALL
                    .iter()
                    .rev()
                    .copied()
                    .filter(|t| *t != Tier::Attitude)
                    .find(|t| cycle / f64::from(every[t.index()] + 1) >= floor(*t).min(cycle))
                else {
                    break;
                };
                every[tier.index()] += 1;
            }
        }
        None
    };
    fit(&|t| t.soft_floor())
        .or_else(|| fit(&|t| t.rates().1))
        .unwrap_or_else(|| {
            let cycle = 2.0;
            let every = [1, 1, 2, 10, 4, 40];
            Plan {
                baud,
                cycle_hz: cycle,
                every,
                worst_bps: load(cycle, &every),
                optional_every: None,
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::{println, vec::Vec};

    #[test]
    fn every_downlink_token_has_a_tier_or_is_the_clock() {
        for id in TokenId::on(hexa_protocol::Link::Downlink) {
            assert!(
                Tier::of(id).is_some() || id == TokenId::Clock || optional().any(|t| t == id),
                "{id:?}"
            );
        }
    }

    #[test]
    fn plans_respect_the_link_and_the_floors() {
        for baud in [9600, 19200, 38400, 57600, 115_200] {
            let p = plan(baud, true);
            assert!(p.load_pct() <= 80.0, "{baud}: {p:?}");
            assert!(
                p.rate(Tier::Attitude) >= 2.0 && p.rate(Tier::State) >= 2.0,
                "{baud}: {p:?}"
            );
        }
        assert!(plan(115_200, true).cycle_hz >= 25.0);
    }

    /// The gesture tokens ride on what the link has left and nowhere else: every rate
    /// is the tiers' own, the load stays within 80 %, and they are sent from 38400
    /// baud up, at 5 Hz at 115200 (9600 and 19200 were full before them).
    #[test]
    fn the_gesture_tokens_take_only_what_the_link_has_left() {
        for baud in [9600, 19200, 38400, 57_600, 115_200] {
            let p = plan(baud, true);
            let tiers = plan_tiers(baud, true);
            assert_eq!(
                (p.cycle_hz, p.every),
                (tiers.cycle_hz, tiers.every),
                "{baud}"
            );
            assert!(p.load_pct() <= 80.0, "{baud}: {p:?}");
            let r = p.optional_rate();
            assert!(r == 0.0 || (0.2..=5.0 + 1e-9).contains(&r), "{baud}: {p:?}");
            if baud >= 38400 {
                assert!(r >= 0.2, "{baud}: {p:?}");
            }
            println!(
                "{baud}: gesture tokens at {r:.2} Hz, load {:.1} %",
                p.load_pct()
            );
        }
        assert!((plan(115_200, true).optional_rate() - 5.0).abs() < 1e-9);
        let ids: Vec<TokenId> = optional().collect();
        assert_eq!(ids.len(), 5);
        for id in ids {
            assert_eq!(Tier::of(id), None);
        }
    }

    /// The rates before the camera tokens (`pv`, `va`, `vr`) were added, measured with
    /// this function on that tree: adding tokens must not thin anything else.
    #[test]
    fn the_camera_tokens_leave_every_existing_rate_alone() {
        let before: [(u32, f64, [u32; 6]); 4] = [
            (9600, 5.0, [1, 2, 5, 25, 10, 100]),
            (19200, 4.0, [1, 1, 1, 2, 4, 20]),
            (57_600, 30.0, [1, 3, 2, 15, 30, 150]),
            (115_200, 30.0, [1, 3, 1, 3, 6, 30]),
        ];
        for (baud, cycle_hz, every) in before {
            let p = plan(baud, true);
            assert_eq!((p.cycle_hz, p.every), (cycle_hz, every), "{baud}: {p:?}");
        }
    }
}
