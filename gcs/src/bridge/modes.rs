//! The §4 flight modes in the MAVLink world (SPEC §10): the bridge's `custom_mode`
//! numbers, the standard-modes microservice (AVAILABLE_MODES, CURRENT_MODE) and the
//! landed state of EXTENDED_SYS_STATE.
//!
//! pymavlink, and so MAVProxy, names every multirotor's `custom_mode` from ArduCopter's
//! table whatever the autopilot. So a mode that means what an ArduCopter mode means
//! takes its number — Manual is STABILIZE (0: the pilot's attitude and throttle,
//! self-levelling), Landing is LAND (9, and MAVProxy's `mode LAND` lands), Tracking is
//! FOLLOW (23: hold station on a moving target) — and the modes ArduCopter has no name
//! for (it counts them as arming states, not modes) take numbers its table leaves
//! free, 100 + the `fm` code, which MAVProxy shows as `Mode(100)`.

use hexa_protocol::FlightMode;
use mavlink::dialects::common::{
    AVAILABLE_MODES_DATA, CURRENT_MODE_DATA, EXTENDED_SYS_STATE_DATA, MavLandedState, MavMessage,
    MavModeProperty, MavStandardMode, MavVtolState,
};

/// One mode as MAVLink sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MavMode {
    pub mode: FlightMode,
    pub custom_mode: u32,
    /// The name AVAILABLE_MODES gives it (QGroundControl's mode menu).
    pub name: &'static str,
    pub standard: MavStandardMode,
    /// A client may ask for it by DO_SET_MODE (the others are reached by the vehicle).
    pub selectable: bool,
}

/// Every §4 mode, in `fm` order.
pub const MODES: [MavMode; 6] = {
    use MavStandardMode::*;
    [
        MavMode {
            mode: FlightMode::Ground,
            custom_mode: 100,
            name: "Ground",
            standard: MAV_STANDARD_MODE_NON_STANDARD,
            selectable: false,
        },
        MavMode {
            mode: FlightMode::Preflight,
            custom_mode: 101,
            name: "Preflight",
            standard: MAV_STANDARD_MODE_TAKEOFF,
            selectable: false,
        },
        MavMode {
            mode: FlightMode::Tracking,
            custom_mode: 23,
            name: "Tracking",
            standard: MAV_STANDARD_MODE_NON_STANDARD,
            selectable: true,
        },
        MavMode {
            mode: FlightMode::Landing,
            custom_mode: 9,
            name: "Landing",
            standard: MAV_STANDARD_MODE_LAND,
            selectable: true,
        },
        MavMode {
            mode: FlightMode::Manual,
            custom_mode: 0,
            name: "Manual",
            standard: MAV_STANDARD_MODE_NON_STANDARD,
            selectable: true,
        },
        MavMode {
            mode: FlightMode::Armed,
            custom_mode: 105,
            name: "Armed",
            standard: MAV_STANDARD_MODE_NON_STANDARD,
            selectable: false,
        },
    ]
};

/// The entry of a mode.
pub fn of(mode: FlightMode) -> MavMode {
    MODES[mode as usize]
}

/// The mode a `custom_mode` number stands for.
pub fn from_custom(custom_mode: u32) -> Option<FlightMode> {
    MODES
        .iter()
        .find(|m| m.custom_mode == custom_mode)
        .map(|m| m.mode)
}

/// The mode a standard mode's number stands for (DO_SET_STANDARD_MODE's param1).
pub fn from_standard(standard: u32) -> Option<FlightMode> {
    MODES
        .iter()
        .filter(|m| m.standard != MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD)
        .find(|m| m.standard as u32 == standard)
        .map(|m| m.mode)
}

/// Where the vehicle is, from its §4 mode alone: Preflight is the climb, Landing the
/// descent, Tracking and Manual are flight (Manual may sit on the floor at low
/// throttle; the mode cannot tell, and a client that waits for "landed" after Manual
/// waits for Ground).
pub fn landed_state(mode: FlightMode) -> MavLandedState {
    match mode {
        FlightMode::Ground | FlightMode::Armed => MavLandedState::MAV_LANDED_STATE_ON_GROUND,
        FlightMode::Preflight => MavLandedState::MAV_LANDED_STATE_TAKEOFF,
        FlightMode::Tracking | FlightMode::Manual => MavLandedState::MAV_LANDED_STATE_IN_AIR,
        FlightMode::Landing => MavLandedState::MAV_LANDED_STATE_LANDING,
    }
}

/// EXTENDED_SYS_STATE (`None` before the vehicle has reported a mode: nothing is guessed).
pub fn extended_sys_state(mode: Option<FlightMode>) -> Option<MavMessage> {
    let mode = mode?;
    Some(MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state: landed_state(mode),
    }))
}

/// CURRENT_MODE (`None` before the vehicle has reported a mode).
pub fn current_mode(mode: Option<FlightMode>) -> Option<MavMessage> {
    let m = of(mode?);
    Some(MavMessage::CURRENT_MODE(CURRENT_MODE_DATA {
        custom_mode: m.custom_mode,
        intended_custom_mode: m.custom_mode,
        standard_mode: m.standard,
    }))
}

/// AVAILABLE_MODES for mode `index` (1-based, as the microservice counts).
pub fn available_mode(index: usize) -> Option<MavMessage> {
    let m = MODES.get(index.checked_sub(1)?)?;
    let mut properties = MavModeProperty::empty();
    if !m.selectable {
        properties |= MavModeProperty::MAV_MODE_PROPERTY_NOT_USER_SELECTABLE;
    }
    Some(MavMessage::AVAILABLE_MODES(AVAILABLE_MODES_DATA {
        custom_mode: m.custom_mode,
        properties,
        number_modes: MODES.len() as u8,
        mode_index: index as u8,
        standard_mode: m.standard,
        mode_name: m.name.into(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ArduCopter's mode table as pymavlink has it (`mode_mapping_acm`), 0 … 28.
    const ARDUCOPTER: [(u32, &str); 26] = [
        (0, "STABILIZE"),
        (1, "ACRO"),
        (2, "ALT_HOLD"),
        (3, "AUTO"),
        (4, "GUIDED"),
        (5, "LOITER"),
        (6, "RTL"),
        (7, "CIRCLE"),
        (8, "POSITION"),
        (9, "LAND"),
        (10, "OF_LOITER"),
        (11, "DRIFT"),
        (13, "SPORT"),
        (14, "FLIP"),
        (15, "AUTOTUNE"),
        (16, "POSHOLD"),
        (17, "BRAKE"),
        (18, "THROW"),
        (19, "AVOID_ADSB"),
        (20, "GUIDED_NOGPS"),
        (21, "SMART_RTL"),
        (22, "FLOWHOLD"),
        (23, "FOLLOW"),
        (24, "ZIGZAG"),
        (25, "SYSTEMID"),
        (26, "AUTOROTATE"),
    ];

    #[test]
    fn numbers_are_unique_in_fm_order_and_never_name_another_arducopter_mode() {
        for (i, m) in MODES.iter().enumerate() {
            assert_eq!(m.mode as usize, i);
            assert_eq!(from_custom(m.custom_mode), Some(m.mode));
            let arducopter = ARDUCOPTER.iter().find(|(n, _)| *n == m.custom_mode);
            let same_meaning = matches!(
                (m.mode, arducopter.map(|(_, name)| *name)),
                (FlightMode::Manual, Some("STABILIZE"))
                    | (FlightMode::Landing, Some("LAND"))
                    | (FlightMode::Tracking, Some("FOLLOW"))
            );
            assert!(
                arducopter.is_none() || same_meaning,
                "{:?} would read as {:?}",
                m.mode,
                arducopter
            );
            // ArduCopter's table ends below 100 (pymavlink: up to TURTLE, 28).
            assert!(arducopter.is_some() || m.custom_mode >= 100);
        }
        assert_eq!(from_custom(2), None, "2 is ALT_HOLD: nothing of ours");
        assert_eq!(
            of(FlightMode::Landing).custom_mode,
            9,
            "MAVProxy's mode LAND"
        );
    }

    #[test]
    fn landed_state_follows_the_mode_and_modes_are_listed_one_by_one() {
        use MavLandedState::*;
        let want = [
            (FlightMode::Ground, MAV_LANDED_STATE_ON_GROUND),
            (FlightMode::Armed, MAV_LANDED_STATE_ON_GROUND),
            (FlightMode::Preflight, MAV_LANDED_STATE_TAKEOFF),
            (FlightMode::Tracking, MAV_LANDED_STATE_IN_AIR),
            (FlightMode::Manual, MAV_LANDED_STATE_IN_AIR),
            (FlightMode::Landing, MAV_LANDED_STATE_LANDING),
        ];
        for (m, s) in want {
            assert_eq!(landed_state(m), s, "{m:?}");
        }
        assert!(available_mode(0).is_none() && available_mode(7).is_none());
        for i in 1..=6 {
            let Some(MavMessage::AVAILABLE_MODES(a)) = available_mode(i) else {
                panic!("mode {i}");
            };
            assert_eq!((a.mode_index as usize, a.number_modes), (i, 6));
            assert_eq!(from_custom(a.custom_mode), Some(FlightMode::ALL[i - 1]));
        }
        assert_eq!(
            from_standard(MavStandardMode::MAV_STANDARD_MODE_LAND as u32),
            Some(FlightMode::Landing)
        );
        assert_eq!(
            from_standard(MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD as u32),
            None
        );
    }
}
