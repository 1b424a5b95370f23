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

/// Longest encoding of a token with checksum, assuming counters and the clock stay
/// below 10⁷ (115 days of `tm` in ms; ten million commands).
pub fn worst_len(id: TokenId, checksum: bool) -> usize {
    let e = id.entry();
    let mag = i64::from(e.min).abs().max(i64::from(e.max)).min(9_999_999);
    let digits = mag.to_string().len();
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
}

impl Plan {
    /// Rate of a tier, Hz.
    pub fn rate(&self, tier: Tier) -> f64 {
        self.cycle_hz / f64::from(self.every[tier.index()])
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
/// (2 Hz, every tier at its floor, then thinner) is returned.
pub fn plan(baud: u32, checksum: bool) -> Plan {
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
                every[tier.index()] = (cycle / nominal).round().max(1.0) as u32;
            }
            loop {
                let bps = load(cycle, &every);
                if bps <= budget {
                    return Some(Plan {
                        baud,
                        cycle_hz: cycle,
                        every,
                        worst_bps: bps,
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
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_downlink_token_has_a_tier_or_is_the_clock() {
        for id in TokenId::on(hexa_protocol::Link::Downlink) {
            assert!(Tier::of(id).is_some() || id == TokenId::Clock, "{id:?}");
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
