//! Kill until the vehicle confirms it.
//!
//! One `Kk1` lost to a corrupted byte must not leave motors running: the station sends
//! the kill several times in one write, then again every 0.1 s until the vehicle reports
//! Ground with motors off in telemetry sampled after the kill, for up to two seconds.
//! Kill is idempotent on the vehicle (accepted in every state, SPEC §4), so a repeat
//! that arrives late does nothing, and the only thing that may stop the repeats early is
//! the operator asking for motion again (take off, manual, motor test): a repeat must
//! never kill what the operator started after the kill.

use hexa_protocol::{FlightMode, Group, MotorState, TokenId};

use crate::store::TelemetryStore;

/// Copies of `Kk1` in the first write (at 1 % byte corruption one is lost ~8 % of the
/// time; three together ~0.05 %).
pub const KILL_COPIES: usize = 3;
/// How often the kill is repeated until confirmed, s.
pub const KILL_REPEAT_S: f64 = 0.1;
/// How long the kill is repeated at most, s.
pub const KILL_REPEAT_FOR_S: f64 = 2.0;

/// What the station should do about a pending kill.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KillStep {
    /// Nothing yet.
    Wait,
    /// Send `Kk1` again now.
    Repeat,
    /// The vehicle reported Ground, motors off, after the kill.
    Confirmed,
    /// No confirmation within [`KILL_REPEAT_FOR_S`].
    Unconfirmed,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendingKill {
    /// Station time of the first send, s.
    pub since: f64,
    next: f64,
}

impl PendingKill {
    pub fn new(now: f64) -> PendingKill {
        PendingKill {
            since: now,
            next: now + KILL_REPEAT_S,
        }
    }

    /// Decide at `now` from what the store has heard.
    pub fn step(&mut self, now: f64, store: &TelemetryStore) -> KillStep {
        let after = |id: TokenId, want: i32| {
            store
                .latest(id)
                .is_some_and(|(t, v)| t > self.since && v == want)
        };
        if after(TokenId::FlightMode, FlightMode::Ground as i32)
            && after(TokenId::MotorsArmed, MotorState::Off as i32)
        {
            return KillStep::Confirmed;
        }
        if now - self.since > KILL_REPEAT_FOR_S {
            return KillStep::Unconfirmed;
        }
        if now >= self.next {
            // On a fixed grid from the first send, without catching up: a station that
            // stalled sends one repeat, not a burst.
            let periods = ((now - self.since) / KILL_REPEAT_S).floor() + 1.0;
            self.next = self.since + periods * KILL_REPEAT_S;
            return KillStep::Repeat;
        }
        KillStep::Wait
    }
}

/// Does sending `id` mean the operator wants motion again (which ends the repeats)?
pub fn asks_for_motion(id: TokenId) -> bool {
    id != TokenId::Kill
        && matches!(
            id.entry().group,
            Group::FlightCommand | Group::MotorTest | Group::Motors
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeats_until_a_report_after_the_kill_confirms_it() {
        let mut store = TelemetryStore::default();
        // Reports from before the kill do not count, even if they say Ground.
        store.record(0.9, TokenId::FlightMode, FlightMode::Ground as i32);
        store.record(0.9, TokenId::MotorsArmed, MotorState::Off as i32);
        let mut k = PendingKill::new(1.0);
        assert_eq!(k.step(1.05, &store), KillStep::Wait);
        assert_eq!(k.step(1.1, &store), KillStep::Repeat);
        assert_eq!(k.step(1.15, &store), KillStep::Wait);
        // Still flying after the kill (sampled before it arrived): keep going.
        store.record(1.2, TokenId::FlightMode, FlightMode::Tracking as i32);
        store.record(1.2, TokenId::MotorsArmed, MotorState::Flying as i32);
        assert_eq!(k.step(1.21, &store), KillStep::Repeat);
        store.record(1.25, TokenId::FlightMode, FlightMode::Ground as i32);
        assert_eq!(
            k.step(1.25, &store),
            KillStep::Wait,
            "motors not yet reported off"
        );
        store.record(1.26, TokenId::MotorsArmed, MotorState::Off as i32);
        assert_eq!(k.step(1.27, &store), KillStep::Confirmed);
    }

    #[test]
    fn gives_up_after_two_seconds_of_silence() {
        let store = TelemetryStore::default();
        let mut k = PendingKill::new(0.0);
        let repeats = (1..=250)
            .map(|i| k.step(f64::from(i) * 0.01, &store))
            .take_while(|s| *s != KillStep::Unconfirmed)
            .filter(|s| *s == KillStep::Repeat)
            .count();
        // 20 at 10 Hz (19 when rounding puts the last one past the deadline).
        assert!((19..=20).contains(&repeats), "{repeats}");
        assert_eq!(k.step(2.5, &store), KillStep::Unconfirmed);
        // A stall is one repeat, not a burst.
        let mut k = PendingKill::new(0.0);
        assert_eq!(k.step(0.95, &store), KillStep::Repeat);
        assert_eq!(k.step(0.96, &store), KillStep::Wait);
        assert_eq!(k.step(1.0, &store), KillStep::Repeat);
    }

    #[test]
    fn only_requests_for_motion_end_the_repeats() {
        for id in [
            TokenId::TakeOff,
            TokenId::Manual,
            TokenId::MotorTest,
            TokenId::Motor1,
        ] {
            assert!(asks_for_motion(id), "{id:?}");
        }
        for id in [
            TokenId::Kill,
            TokenId::Heartbeat,
            TokenId::ManualRoll,
            TokenId::ManualThrottle,
        ] {
            assert!(!asks_for_motion(id), "{id:?}");
        }
    }
}
