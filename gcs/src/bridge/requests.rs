//! What the field's clients ask a vehicle for when it appears (SPEC §10):
//! QGroundControl's connect sequence, MAVSDK and MAVProxy. Requests for messages
//! (MAV_CMD_REQUEST_MESSAGE and its older single-purpose commands) and the mission
//! list, which a vehicle without missions answers with a count of 0.

#[allow(deprecated)]
use mavlink::dialects::common::PROTOCOL_VERSION_DATA;
use mavlink::dialects::common::{
    AUTOPILOT_VERSION_DATA, FILE_TRANSFER_PROTOCOL_DATA, MISSION_ACK_DATA, MISSION_COUNT_DATA,
    MavMessage, MavMissionResult, MavMissionType, MavProtocolCapability, MavResult,
};

use super::{downlink, modes};
use crate::store::TelemetryStore;

/// Message ids a client may ask for by MAV_CMD_REQUEST_MESSAGE.
pub const HEARTBEAT_ID: u32 = 0;
pub const EXTENDED_SYS_STATE_ID: u32 = 245;
pub const AUTOPILOT_VERSION_ID: u32 = 148;
pub const PROTOCOL_VERSION_ID: u32 = 300;
pub const AVAILABLE_MODES_ID: u32 = 435;
pub const CURRENT_MODE_ID: u32 = 436;

/// The station's own version as MAVLink packs one: major, minor, patch and the release
/// type (255: official), a byte each.
pub fn station_version() -> u32 {
    let mut parts = env!("CARGO_PKG_VERSION")
        .split(['.', '-'])
        .map(|p| p.parse::<u32>().unwrap_or(0));
    let mut next = || parts.next().unwrap_or(0).min(255);
    let (major, minor, patch) = (next(), next(), next());
    (major << 24) | (minor << 16) | (patch << 8) | 255
}

/// A 64-bit id for the vehicle behind this link: the vehicle reports no serial number,
/// so it is the station's, from what identifies the vehicle to it (its link and MAVLink
/// system id). The same vehicle on the same port keeps it across sessions.
pub fn uid(link_name: &str, sysid: u8) -> u64 {
    // FNV-1a: stable across builds and platforms, unlike std's hasher.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in link_name.bytes().chain([sysid]) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// AUTOPILOT_VERSION: what this vehicle speaks. Parameters are REAL32 (byte-wise and
/// C-cast encodings agree on them); COMMAND_INT takes the same path as COMMAND_LONG.
pub fn autopilot_version(uid: u64) -> MavMessage {
    use MavProtocolCapability as C;
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: C::MAV_PROTOCOL_CAPABILITY_MAVLINK2
            | C::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
            | C::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | C::MAV_PROTOCOL_CAPABILITY_FLIGHT_TERMINATION,
        uid,
        flight_sw_version: station_version(),
        middleware_sw_version: station_version(),
        ..AUTOPILOT_VERSION_DATA::DEFAULT
    })
}

/// PROTOCOL_VERSION: MAVLink 2 out, 1 and 2 read. Deprecated since 2025-11, and still
/// asked for by QGroundControl at connect (SPEC §10).
#[allow(deprecated)]
pub fn protocol_version() -> MavMessage {
    MavMessage::PROTOCOL_VERSION(PROTOCOL_VERSION_DATA {
        version: 200,
        min_version: 100,
        max_version: 200,
        ..PROTOCOL_VERSION_DATA::DEFAULT
    })
}

/// MAV_CMD_REQUEST_MESSAGE: the message `id` (with `param2`, the index for
/// AVAILABLE_MODES: 0 all), or the result that says why not.
pub fn request_message(
    id: f32,
    param2: f32,
    store: &TelemetryStore,
    uid: u64,
) -> Result<Vec<MavMessage>, MavResult> {
    if id.fract() != 0.0 || !(0.0..=f32::from(u16::MAX)).contains(&id) {
        return Err(MavResult::MAV_RESULT_DENIED);
    }
    let mode = crate::commands::mode(store);
    match id as u32 {
        HEARTBEAT_ID => Ok(vec![downlink::heartbeat(store)]),
        AUTOPILOT_VERSION_ID => Ok(vec![autopilot_version(uid)]),
        PROTOCOL_VERSION_ID => Ok(vec![protocol_version()]),
        AVAILABLE_MODES_ID => {
            if param2 == 0.0 {
                return Ok((1..=modes::MODES.len())
                    .filter_map(modes::available_mode)
                    .collect());
            }
            let index = if param2.fract() == 0.0 && param2 >= 1.0 {
                param2 as usize
            } else {
                0
            };
            modes::available_mode(index)
                .map(|m| vec![m])
                .ok_or(MavResult::MAV_RESULT_DENIED)
        }
        CURRENT_MODE_ID => modes::current_mode(mode)
            .map(|m| vec![m])
            .ok_or(MavResult::MAV_RESULT_TEMPORARILY_REJECTED),
        EXTENDED_SYS_STATE_ID => modes::extended_sys_state(mode)
            .map(|m| vec![m])
            .ok_or(MavResult::MAV_RESULT_TEMPORARILY_REJECTED),
        // Everything else (COMPONENT_METADATA, COMPONENT_INFORMATION, …) this vehicle
        // does not have: QGroundControl then falls back to what it knows.
        _ => Err(MavResult::MAV_RESULT_UNSUPPORTED),
    }
}

/// MISSION_COUNT 0 for a MISSION_REQUEST_LIST: no missions, fences or rally points.
pub fn mission_count(to: (u8, u8), mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count: 0,
        target_system: to.0,
        target_component: to.1,
        mission_type,
        ..MISSION_COUNT_DATA::DEFAULT
    })
}

/// MISSION_ACK for a mission upload or a clear: an empty plan is accepted, anything
/// else is not supported.
pub fn mission_ack(to: (u8, u8), mission_type: MavMissionType, ok: bool) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: to.0,
        target_component: to.1,
        mavtype: if ok {
            MavMissionResult::MAV_MISSION_ACCEPTED
        } else {
            MavMissionResult::MAV_MISSION_UNSUPPORTED
        },
        mission_type,
        ..MISSION_ACK_DATA::DEFAULT
    })
}

/// MAVLink FTP's NAK opcode and its "unknown command" error.
const FTP_NAK: u8 = 129;
const FTP_ERR_UNKNOWN_COMMAND: u8 = 7;

/// The NAK to any MAVLink FTP request (this vehicle has no file server; AUTOPILOT_VERSION
/// does not claim one): the request's sequence number + 1, its session and opcode,
/// one byte of error. `None` for a NAK or ACK itself (never answer an answer).
pub fn ftp_refusal(to: (u8, u8), request: &FILE_TRANSFER_PROTOCOL_DATA) -> Option<MavMessage> {
    let p = &request.payload;
    let opcode = p[3];
    if opcode >= 128 {
        return None;
    }
    let seq = u16::from_le_bytes([p[0], p[1]]).wrapping_add(1);
    let mut payload = [0u8; 251];
    payload[..2].copy_from_slice(&seq.to_le_bytes());
    payload[2] = p[2]; // session
    payload[3] = FTP_NAK;
    payload[4] = 1; // size of the data: the error code
    payload[5] = opcode;
    payload[12] = FTP_ERR_UNKNOWN_COMMAND;
    Some(MavMessage::FILE_TRANSFER_PROTOCOL(
        FILE_TRANSFER_PROTOCOL_DATA {
            target_network: 0,
            target_system: to.0,
            target_component: to.1,
            payload,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ftp_requests_are_refused_and_answers_are_not_answered() {
        let mut payload = [0u8; 251];
        payload[..2].copy_from_slice(&41u16.to_le_bytes());
        payload[2] = 3; // session
        payload[3] = 4; // OpenFileRO
        let req = FILE_TRANSFER_PROTOCOL_DATA {
            target_network: 0,
            target_system: 1,
            target_component: 1,
            payload,
        };
        let Some(MavMessage::FILE_TRANSFER_PROTOCOL(nak)) = ftp_refusal((255, 230), &req) else {
            panic!("no NAK");
        };
        let n = &nak.payload;
        assert_eq!(u16::from_le_bytes([n[0], n[1]]), 42);
        assert_eq!((n[2], n[3], n[4], n[5], n[12]), (3, 129, 1, 4, 7));
        assert_eq!((nak.target_system, nak.target_component), (255, 230));
        let mut answer = req;
        answer.payload[3] = 128; // an ACK
        assert!(ftp_refusal((255, 230), &answer).is_none());
    }

    #[test]
    fn versions_pack_and_the_uid_is_stable() {
        let v = station_version();
        assert_eq!(v & 0xff, 255);
        let (major, minor) = (v >> 24, (v >> 16) & 0xff);
        let pkg: Vec<u32> = env!("CARGO_PKG_VERSION")
            .split('.')
            .filter_map(|p| p.parse().ok())
            .collect();
        assert_eq!((major, minor), (pkg[0], pkg[1]));
        assert_eq!(uid("/dev/ttyUSB0", 1), uid("/dev/ttyUSB0", 1));
        assert_ne!(uid("/dev/ttyUSB0", 1), uid("/dev/ttyUSB1", 1));
        assert_ne!(uid("/dev/ttyUSB0", 1), uid("/dev/ttyUSB0", 2));
    }

    #[test]
    #[allow(deprecated)] // PROTOCOL_VERSION
    fn requested_messages_and_refusals() {
        let mut store = TelemetryStore::with_cap(16);
        let av = request_message(148.0, 0.0, &store, 7).expect("AUTOPILOT_VERSION");
        let MavMessage::AUTOPILOT_VERSION(a) = &av[0] else {
            panic!("{av:?}");
        };
        assert!(
            a.capabilities
                .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2)
                && a.capabilities
                    .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE)
                && a.uid == 7
        );
        assert!(matches!(
            request_message(300.0, 0.0, &store, 7).as_deref(),
            Ok([MavMessage::PROTOCOL_VERSION(p)]) if p.version == 200
        ));
        assert_eq!(
            request_message(435.0, 0.0, &store, 7).map(|m| m.len()),
            Ok(6)
        );
        assert_eq!(
            request_message(435.0, 7.0, &store, 7),
            Err(MavResult::MAV_RESULT_DENIED)
        );
        // No mode reported yet: nothing is guessed.
        assert_eq!(
            request_message(245.0, 0.0, &store, 7),
            Err(MavResult::MAV_RESULT_TEMPORARILY_REJECTED)
        );
        store.record(0.0, hexa_protocol::TokenId::FlightMode, 5);
        assert!(matches!(
            request_message(436.0, 0.0, &store, 7).as_deref(),
            Ok([MavMessage::CURRENT_MODE(c)]) if c.custom_mode == 105
        ));
        assert_eq!(
            request_message(397.0, 0.0, &store, 7),
            Err(MavResult::MAV_RESULT_UNSUPPORTED),
            "COMPONENT_METADATA"
        );
        assert_eq!(
            request_message(-1.0, 0.0, &store, 7),
            Err(MavResult::MAV_RESULT_DENIED)
        );
        assert_eq!(
            request_message(148.5, 0.0, &store, 7),
            Err(MavResult::MAV_RESULT_DENIED)
        );
    }
}
