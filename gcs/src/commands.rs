//! The flight commands the station offers: the protocol's command contract
//! ([`hexa_protocol::fsm`]) applied to what telemetry says. No drawing here
//! ([`crate::ui::commands`] draws it), so tests check it without a window.
//!
//! A button is enabled exactly where the vehicle would accept its command: both sides
//! call [`Preconditions::judge`] on the same facts — the vehicle on its own readiness,
//! the station on the `fp` the vehicle reported — and then the same table.

use hexa_protocol::fsm::{self, Input, Preconditions};
use hexa_protocol::{FlightMode, Readiness, TokenId};

use crate::link::LinkState;
use crate::store::TelemetryStore;

/// A flight command button.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlightButton {
    pub label: &'static str,
    pub input: Input,
}

impl FlightButton {
    /// The uplink command the button sends.
    pub const fn command(&self) -> (TokenId, i32) {
        self.input.token()
    }
}

pub const BUTTONS: [FlightButton; 8] = [
    // Arm is the MAVLink world's first step (SPEC §4); at the station it spins the
    // motors up at idle before a take-off, and Disarm stops them without a kill.
    FlightButton {
        label: "Arm",
        input: Input::Arm,
    },
    FlightButton {
        label: "Disarm",
        input: Input::Disarm,
    },
    FlightButton {
        label: "Take off",
        input: Input::TakeOff,
    },
    FlightButton {
        label: "Land",
        input: Input::Land,
    },
    FlightButton {
        label: "Proceed",
        input: Input::Proceed,
    },
    FlightButton {
        label: "Retreat",
        input: Input::Retreat,
    },
    FlightButton {
        label: "Manual",
        input: Input::ManualOn,
    },
    FlightButton {
        label: "Leave manual",
        input: Input::ManualOff,
    },
];

/// The vehicle's flight mode, as last reported in `fm`.
pub fn mode(store: &TelemetryStore) -> Option<FlightMode> {
    store
        .latest_value(TokenId::FlightMode)
        .and_then(FlightMode::from_wire)
}

/// The vehicle's readiness, as last reported in `fp` (`None` before the first).
pub fn readiness(store: &TelemetryStore) -> Option<Readiness> {
    store
        .latest_value(TokenId::Readiness)
        .and_then(|v| u8::try_from(v).ok())
        .map(Readiness)
}

/// The preconditions as the vehicle judges them, from telemetry. Before any `fp`, and
/// while the link is not connected, the motors may not start.
pub fn preconditions(store: &TelemetryStore, link: LinkState) -> Preconditions {
    Preconditions::judge(readiness(store), link == LinkState::Connected)
}

/// Whether the vehicle accepts `input` now, per telemetry: no mode reported, no
/// command offered.
pub fn enabled(store: &TelemetryStore, link: LinkState, input: Input) -> bool {
    mode(store).is_some_and(|m| fsm::transition(m, input, &preconditions(store, link)).is_ok())
}

/// Why the vehicle would not accept a command now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    NoMode,
    WrongMode,
    NoReadiness,
    NotHeard,
    Battery,
    Sensors,
    NoHeartbeat,
    MotorTest,
    /// Refused on a fact the station cannot name (it was not refused on a flag it knows).
    NotNow,
}

impl Refusal {
    pub const fn describe(self) -> &'static str {
        match self {
            Refusal::NoMode => "no flight mode reported yet",
            Refusal::WrongMode => "not accepted in this flight mode",
            Refusal::NoReadiness => "the vehicle has not reported its preconditions (fp) yet",
            Refusal::NotHeard => "the vehicle is not heard",
            Refusal::Battery => "battery not measured or low",
            Refusal::Sensors => "sensors not ready",
            Refusal::NoHeartbeat => "the vehicle has no heartbeat",
            Refusal::MotorTest => "motor test is on",
            Refusal::NotNow => "not accepted now",
        }
    }

    /// Whether the same command may be accepted soon without anyone acting (the vehicle
    /// still starting, a link hiccup), as against a refusal that needs a change (a flat
    /// battery, another flight mode, the motor test off).
    pub const fn is_temporary(self) -> bool {
        matches!(
            self,
            Refusal::NoMode
                | Refusal::NoReadiness
                | Refusal::NotHeard
                | Refusal::Sensors
                | Refusal::NoHeartbeat
        )
    }
}

/// Why `input` is not accepted now (`None`: it is).
pub fn refusal_of(store: &TelemetryStore, link: LinkState, input: Input) -> Option<Refusal> {
    if enabled(store, link, input) {
        return None;
    }
    let Some(m) = mode(store) else {
        return Some(Refusal::NoMode);
    };
    if fsm::transition(m, input, &Preconditions::MET).is_err() {
        return Some(Refusal::WrongMode);
    }
    let Some(r) = readiness(store) else {
        return Some(Refusal::NoReadiness);
    };
    if link != LinkState::Connected {
        return Some(Refusal::NotHeard);
    }
    Some(
        Readiness::NAMED
            .into_iter()
            .find(|(flag, _)| *flag != Readiness::TARGET && !r.contains(*flag))
            .map_or(Refusal::NotNow, |(flag, _)| match flag {
                Readiness::BATTERY_OK => Refusal::Battery,
                Readiness::SENSORS_OK => Refusal::Sensors,
                Readiness::HEARTBEAT => Refusal::NoHeartbeat,
                _ => Refusal::MotorTest,
            }),
    )
}

/// Why a start command is not offered, for the button's hover text (`None`: it is).
pub fn refusal(store: &TelemetryStore, link: LinkState, input: Input) -> Option<&'static str> {
    refusal_of(store, link, input).map(Refusal::describe)
}

/// Whether telemetry shows the state the button asks for.
pub fn confirmed(mode: Option<FlightMode>, input: Input) -> bool {
    matches!(
        (input, mode),
        (
            Input::TakeOff,
            Some(FlightMode::Preflight | FlightMode::Tracking)
        ) | (Input::Land, Some(FlightMode::Landing))
            | (Input::ManualOn, Some(FlightMode::Manual))
            | (Input::Arm, Some(FlightMode::Armed))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store_with(mode: FlightMode, fp: Option<Readiness>) -> TelemetryStore {
        let mut s = TelemetryStore::with_cap(16);
        s.record(0.0, TokenId::FlightMode, mode as i32);
        if let Some(r) = fp {
            s.record(0.0, TokenId::Readiness, i32::from(r.0));
        }
        s
    }

    #[test]
    fn without_fp_nothing_starts_the_motors_but_landing_is_offered() {
        let s = store_with(FlightMode::Ground, None);
        assert!(!enabled(&s, LinkState::Connected, Input::TakeOff));
        assert!(!enabled(&s, LinkState::Connected, Input::ManualOn));
        assert_eq!(
            refusal(&s, LinkState::Connected, Input::TakeOff),
            Some("the vehicle has not reported its preconditions (fp) yet")
        );
        let s = store_with(FlightMode::Tracking, None);
        assert!(enabled(&s, LinkState::Connected, Input::Land));
    }

    #[test]
    fn a_stale_fp_from_a_silent_vehicle_does_not_start_the_motors() {
        let s = store_with(FlightMode::Ground, Some(Readiness::all()));
        assert!(enabled(&s, LinkState::Connected, Input::TakeOff));
        for link in [
            LinkState::Lost,
            LinkState::Disconnected,
            LinkState::Connecting,
            LinkState::Reconnecting,
        ] {
            assert!(!enabled(&s, link, Input::TakeOff), "{link:?}");
        }
    }

    #[test]
    fn the_refusal_names_the_missing_fact() {
        let r = Readiness::all().with(Readiness::BATTERY_OK, false);
        let s = store_with(FlightMode::Ground, Some(r));
        assert_eq!(
            refusal(&s, LinkState::Connected, Input::TakeOff),
            Some("battery not measured or low")
        );
        let s = store_with(FlightMode::Landing, Some(Readiness::all()));
        assert_eq!(
            refusal(&s, LinkState::Connected, Input::TakeOff),
            Some("not accepted in this flight mode")
        );
    }
}
