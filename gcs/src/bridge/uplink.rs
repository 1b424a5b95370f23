//! MAVLink requests in (SPEC §10): each one through the one command contract
//! ([`crate::commands`] on [`hexa_protocol::fsm`]) and the station's own machinery —
//! the flight buttons' commands, the kill that repeats until confirmed, the joystick's
//! safety for MANUAL_CONTROL, the Tuning tab's gain upload for PARAM_SET. Without
//! `--mavlink-commands` nothing here reaches the vehicle.

use hexa_protocol::fsm::{self, Effect, Input, Preconditions};
use hexa_protocol::{FlightMode, MotorState, TokenId};
use mavlink::dialects::common::{
    COMMAND_ACK_DATA, COMMAND_LONG_DATA, MANUAL_CONTROL_DATA, MavCmd, MavMessage, MavModeFlag,
    MavResult, MavSeverity,
};

use super::downlink::status_text;
use super::params::{PARAMS, param_index, param_value, term_slot};
use super::{modes, requests};
use crate::commands::{self, Refusal};
use crate::joystick::manual::{ManualControl, StickState, VehicleView};
use crate::joystick::mapping::AxisMapping;
use crate::joystick::{InputEvent, Mapping, Stick};
use crate::station::{ConsoleLine, LinkTarget, Station};
use crate::tuning::Tuning;

/// MANUAL_CONTROL silent this long counts as a joystick unplugged, s (SPEC §10).
pub const MANUAL_TIMEOUT_S: f64 = 0.5;
/// A PARAM_SET not confirmed by the vehicle within this is answered with the value the
/// vehicle has, s.
pub const PARAM_CONFIRM_S: f64 = 3.0;
/// The force-disarm magic of MAV_CMD_COMPONENT_ARM_DISARM (QGroundControl's emergency
/// stop): the kill.
pub const FORCE_DISARM: f32 = 21196.0;
/// The device number the MAVLink stream has in its own [`ManualControl`].
const DEVICE: usize = 0;
const AXIS_PITCH: u32 = 0;
const AXIS_ROLL: u32 = 1;
const AXIS_THROTTLE: u32 = 2;
const AXIS_YAW: u32 = 3;

/// The joystick mapping of the MAVLink stream: MANUAL_CONTROL's axes are already
/// normalised and shaped by the client, so the station adds its deadband and nothing
/// else. x forward = nose down (pitch −), y right = roll right, r clockwise = yaw right.
fn mavlink_mapping() -> Mapping {
    let stick = AxisMapping {
        expo: 0.0,
        ..AxisMapping::default()
    };
    Mapping {
        axes: vec![
            (
                Stick::Pitch,
                AXIS_PITCH,
                AxisMapping {
                    invert: true,
                    ..stick
                },
            ),
            (Stick::Roll, AXIS_ROLL, stick),
            (Stick::YawRate, AXIS_YAW, stick),
            (
                Stick::Throttle,
                AXIS_THROTTLE,
                AxisMapping {
                    deadband: 0.0,
                    ..stick
                },
            ),
        ],
        buttons: Vec::new(),
    }
}

#[derive(Debug, Clone)]
struct PendingParam {
    index: usize,
    wire: i32,
    deadline: f64,
}

/// The state of the request side.
pub struct Uplink {
    /// `--mavlink-commands`.
    pub commands_allowed: bool,
    pub sysid: u8,
    /// MANUAL_CONTROL through the joystick's own safety.
    pub manual: ManualControl,
    manual_heard: Option<f64>,
    manual_events: Vec<InputEvent>,
    pending: Vec<PendingParam>,
    /// Requests answered DENIED or TEMPORARILY_REJECTED.
    pub refused: u64,
    /// The station's own gamepad, as the core last saw it: while it is live it flies,
    /// and a MAVLink client may not put the vehicle into Manual under it (its throttle
    /// was never matched to the collective).
    pub station_stick: StickState,
}

/// Who sent a request, for the console.
#[derive(Debug, Clone, Copy)]
pub struct Sender {
    pub system: u32,
    pub component: u8,
}

impl Uplink {
    pub fn new(commands_allowed: bool, sysid: u8) -> Uplink {
        Uplink {
            commands_allowed,
            sysid,
            manual: ManualControl::new(mavlink_mapping()),
            manual_heard: None,
            manual_events: Vec::new(),
            pending: Vec::new(),
            refused: 0,
            station_stick: StickState::Absent,
        }
    }

    fn for_us(&self, target: u8) -> bool {
        target == 0 || target == self.sysid
    }

    /// Handle one message; replies go to `out`.
    // SET_MODE is deprecated for COMMAND_LONG DO_SET_MODE, but ground stations still send
    // it to a generic autopilot: it takes the same path.
    #[allow(deprecated)]
    pub fn handle(
        &mut self,
        now: f64,
        from: Sender,
        msg: &MavMessage,
        station: &mut Station,
        tuning: &mut Tuning,
        out: &mut Vec<MavMessage>,
    ) {
        let mut replies = Vec::new();
        let command = match msg {
            MavMessage::COMMAND_LONG(c) if self.for_us(c.target_system) => Some(c.clone()),
            // COMMAND_INT carries the same commands with x, y as integers.
            MavMessage::COMMAND_INT(c) if self.for_us(c.target_system) => Some(COMMAND_LONG_DATA {
                param1: c.param1,
                param2: c.param2,
                param3: c.param3,
                param4: c.param4,
                param5: c.x as f32,
                param6: c.y as f32,
                param7: c.z,
                command: c.command,
                ..COMMAND_LONG_DATA::DEFAULT
            }),
            MavMessage::SET_MODE(m) if self.for_us(m.target_system) => Some(COMMAND_LONG_DATA {
                command: MavCmd::MAV_CMD_DO_SET_MODE,
                param1: m.base_mode.bits() as f32,
                param2: m.custom_mode as f32,
                ..COMMAND_LONG_DATA::DEFAULT
            }),
            _ => None,
        };
        if let Some(c) = command {
            // The answer first, then what was asked for (PX4's and ArduPilot's order).
            let result = self.command(now, from, &c, station, out, &mut replies);
            out.push(ack(from, c.command, result));
            out.append(&mut replies);
            return;
        }
        let to = (from.system.min(255) as u8, from.component);
        match msg {
            // No file server: MAVProxy's parameter download over FTP is refused at
            // once, and it falls back to PARAM_REQUEST_LIST (without an answer, ~12 s).
            MavMessage::FILE_TRANSFER_PROTOCOL(f) if self.for_us(f.target_system) => {
                out.extend(requests::ftp_refusal(to, f));
            }
            MavMessage::MISSION_REQUEST_LIST(r) if self.for_us(r.target_system) => {
                out.push(requests::mission_count(to, r.mission_type));
            }
            MavMessage::MISSION_CLEAR_ALL(r) if self.for_us(r.target_system) => {
                out.push(requests::mission_ack(to, r.mission_type, true));
            }
            // An upload: an empty plan is the plan this vehicle has; any other is refused.
            MavMessage::MISSION_COUNT(r) if self.for_us(r.target_system) => {
                out.push(requests::mission_ack(to, r.mission_type, r.count == 0));
            }
            MavMessage::MANUAL_CONTROL(m) if self.for_us(m.target) => {
                self.manual_control(now, from, m, station)
            }
            MavMessage::PARAM_REQUEST_LIST(p) if self.for_us(p.target_system) => {
                let known: Vec<MavMessage> = (0..PARAMS.len())
                    .filter_map(|i| param_value(station, i))
                    .collect();
                if known.is_empty() {
                    out.extend(status_text(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        "the vehicle has not reported its gains yet",
                    ));
                }
                out.extend(known);
            }
            MavMessage::PARAM_REQUEST_READ(p) if self.for_us(p.target_system) => {
                let index = usize::try_from(p.param_index)
                    .ok()
                    .filter(|i| *i < PARAMS.len())
                    .or_else(|| param_index(p.param_id.to_str().unwrap_or("")));
                out.extend(index.and_then(|i| param_value(station, i)));
            }
            MavMessage::PARAM_SET(p) if self.for_us(p.target_system) => {
                let name = p.param_id.to_str().unwrap_or("").to_owned();
                self.param_set(now, from, &name, p.param_value, station, tuning, out);
            }
            _ => {}
        }
    }

    /// Per core step: the MANUAL_CONTROL stream's safety and outputs, and the answers to
    /// PARAM_SETs the vehicle has confirmed (or not, in time).
    pub fn step(
        &mut self,
        now: f64,
        station: &mut Station,
        station_stick: StickState,
        out: &mut Vec<MavMessage>,
    ) {
        if self
            .manual_heard
            .is_some_and(|t| now - t > MANUAL_TIMEOUT_S)
        {
            self.manual_heard = None;
            self.manual_events
                .push(InputEvent::Disconnected { device: DEVICE });
        }
        let events = std::mem::take(&mut self.manual_events);
        let view = VehicleView {
            mode: station.mode(),
            collective_us: station.store.latest_physical(TokenId::Collective),
        };
        for (id, v) in self.manual.update(now, &events, &view) {
            // The station's own sticks, when live, fly the vehicle: one pilot at a time.
            if station_stick == StickState::Live && id != TokenId::Land {
                continue;
            }
            if let Err(e) = station.send(id, v) {
                log::debug!("MAVLink manual {}: {e}", id.entry().name);
            }
        }
        self.pending.retain(|p| {
            let Some((name, axis, term)) = PARAMS.get(p.index) else {
                return false;
            };
            let id = TokenId::gain(*term, *axis);
            let now_wire = station.store.latest_value(id);
            if now_wire == Some(p.wire) {
                out.extend(param_value(station, p.index));
                return false;
            }
            if now > p.deadline {
                out.extend(status_text(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &format!("{name} not confirmed by the vehicle"),
                ));
                out.extend(param_value(station, p.index));
                return false;
            }
            true
        });
    }

    #[allow(clippy::too_many_arguments)]
    fn refuse(
        &mut self,
        now: f64,
        from: Sender,
        what: &str,
        reason: &str,
        temporary: bool,
        station: &mut Station,
        out: &mut Vec<MavMessage>,
    ) -> MavResult {
        self.refused += 1;
        out.extend(status_text(
            MavSeverity::MAV_SEVERITY_WARNING,
            &format!("{what} refused: {reason}"),
        ));
        console(
            station,
            now,
            from,
            &format!("{what}: refused, {reason}"),
            true,
        );
        if temporary {
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED
        } else {
            MavResult::MAV_RESULT_DENIED
        }
    }

    /// A command's result; what it asked to be sent goes to `replies` (after the ACK).
    fn command(
        &mut self,
        now: f64,
        from: Sender,
        c: &COMMAND_LONG_DATA,
        station: &mut Station,
        out: &mut Vec<MavMessage>,
        replies: &mut Vec<MavMessage>,
    ) -> MavResult {
        let name = command_name(c.command);
        // Requests read; they are answered with or without --mavlink-commands. The two
        // single-purpose requests are deprecated, and older clients still send them.
        #[allow(deprecated)]
        let request = match c.command {
            MavCmd::MAV_CMD_REQUEST_MESSAGE => Some((c.param1, c.param2)),
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
                Some((requests::AUTOPILOT_VERSION_ID as f32, 0.0))
            }
            MavCmd::MAV_CMD_REQUEST_PROTOCOL_VERSION => {
                Some((requests::PROTOCOL_VERSION_ID as f32, 0.0))
            }
            _ => None,
        };
        if let Some((id, param2)) = request {
            let link = match station.target() {
                Some(LinkTarget::Serial { path, .. }) => path.clone(),
                Some(LinkTarget::Simulator) => "simulator".to_owned(),
                None => String::new(),
            };
            let uid = requests::uid(&link, self.sysid);
            return match requests::request_message(id, param2, &station.store, uid) {
                Ok(msgs) => {
                    replies.extend(msgs);
                    MavResult::MAV_RESULT_ACCEPTED
                }
                Err(r) => r,
            };
        }
        let known = matches!(
            c.command,
            MavCmd::MAV_CMD_NAV_TAKEOFF
                | MavCmd::MAV_CMD_NAV_LAND
                | MavCmd::MAV_CMD_DO_LAND_START
                | MavCmd::MAV_CMD_DO_SET_MODE
                | MavCmd::MAV_CMD_DO_SET_STANDARD_MODE
                | MavCmd::MAV_CMD_DO_FLIGHTTERMINATION
                | MavCmd::MAV_CMD_COMPONENT_ARM_DISARM
        );
        if !known {
            return MavResult::MAV_RESULT_UNSUPPORTED;
        }
        if !self.commands_allowed {
            return self.refuse(
                now,
                from,
                &name,
                "MAVLink commands are off (--mavlink-commands)",
                false,
                station,
                out,
            );
        }
        if !station.is_connected() {
            // A replay, or no link open: nothing could reach a vehicle, and waiting
            // will not change that.
            return self.refuse(
                now,
                from,
                &name,
                "no vehicle link (a recording cannot be commanded)",
                false,
                station,
                out,
            );
        }
        let input = match c.command {
            MavCmd::MAV_CMD_NAV_TAKEOFF => Input::TakeOff,
            // MAVProxy's `land` asks for the landing sequence: this vehicle's is Landing.
            MavCmd::MAV_CMD_NAV_LAND | MavCmd::MAV_CMD_DO_LAND_START => Input::Land,
            MavCmd::MAV_CMD_DO_FLIGHTTERMINATION if c.param1 >= 0.5 => Input::Kill,
            MavCmd::MAV_CMD_DO_FLIGHTTERMINATION => {
                console(
                    station,
                    now,
                    from,
                    &format!("{name} with param1 < 0.5: nothing to do"),
                    false,
                );
                return MavResult::MAV_RESULT_FAILED;
            }
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM if c.param1 < 0.5 && c.param2 == FORCE_DISARM => {
                Input::Kill
            }
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                let arm = c.param1 >= 0.5;
                let mode = station.mode();
                // Asked for what already holds: answered, nothing sent (MAVSDK and
                // QGroundControl disarm after a landing the vehicle ended itself).
                let motor_test = station.motor_state() == Some(MotorState::Test);
                if !arm && motor_test {
                    // The HEARTBEAT says armed while the bench test spins them; that
                    // test is the station's, and stops there (or by KILL).
                    return self.refuse(
                        now,
                        from,
                        &name,
                        "the motor test is on: stop it at the station, or force the disarm (KILL)",
                        false,
                        station,
                        out,
                    );
                }
                let already = match (arm, mode) {
                    (true, Some(m)) => m.motors_on(),
                    (false, Some(m)) => m == FlightMode::Ground,
                    (_, None) => false,
                };
                if already {
                    console(
                        station,
                        now,
                        from,
                        &format!("{name}: already {}", if arm { "armed" } else { "disarmed" }),
                        false,
                    );
                    return MavResult::MAV_RESULT_ACCEPTED;
                }
                if !arm && mode.is_some_and(FlightMode::is_airborne) {
                    return self.refuse(
                        now,
                        from,
                        &name,
                        "disarm in the air: land, or force it (param2 21196), which kills",
                        false,
                        station,
                        out,
                    );
                }
                if arm { Input::Arm } else { Input::Disarm }
            }
            MavCmd::MAV_CMD_DO_SET_STANDARD_MODE => {
                let standard = Some(c.param1)
                    .filter(|p| p.fract() == 0.0 && *p >= 0.0 && *p <= 255.0)
                    .map(|p| p as u32);
                let Some(want) = standard.and_then(modes::from_standard) else {
                    return MavResult::MAV_RESULT_UNSUPPORTED;
                };
                let to = self.input_to(want, station);
                match self.mode_request(now, from, &name, to, station, out) {
                    Ok(i) => i,
                    Err(result) => return result,
                }
            }
            _ => {
                let to = self.input_for_mode(c, station);
                match self.mode_request(now, from, &name, to, station, out) {
                    Ok(i) => i,
                    Err(result) => return result,
                }
            }
        };
        if input == Input::Kill {
            // Kill from every state, whatever the station believes, repeated until the
            // vehicle confirms (the KILL button's path).
            return match station.kill() {
                Ok(()) => {
                    console(station, now, from, &format!("{name}: KILL sent"), false);
                    MavResult::MAV_RESULT_ACCEPTED
                }
                Err(e) => self.refuse(now, from, &name, &e.to_string(), true, station, out),
            };
        }
        let link = station.link_state_at(now);
        if let Some(r) = commands::refusal_of(&station.store, link, input) {
            return self.refuse(
                now,
                from,
                &name,
                r.describe(),
                r.is_temporary(),
                station,
                out,
            );
        }
        if input == Input::ManualOn && self.station_stick == StickState::Live {
            return self.refuse(
                now,
                from,
                &name,
                "the station's joystick is live: enter Manual at the station",
                false,
                station,
                out,
            );
        }
        if input == Input::ManualOn {
            let view = VehicleView {
                mode: station.mode(),
                collective_us: station.store.latest_physical(TokenId::Collective),
            };
            if !self.manual.can_enter_manual(&view) {
                let why = if self.manual.state() == StickState::Live {
                    "MANUAL_CONTROL throttle not at the vehicle's collective"
                } else {
                    "send MANUAL_CONTROL centred with low throttle first"
                };
                return self.refuse(now, from, &name, why, true, station, out);
            }
        }
        let (id, v) = input.token();
        match station.send(id, v) {
            Ok(()) => {
                console(
                    station,
                    now,
                    from,
                    &format!("{name}: accepted, sent {}", id.entry().name),
                    false,
                );
                MavResult::MAV_RESULT_ACCEPTED
            }
            Err(e) => self.refuse(now, from, &name, &e.to_string(), true, station, out),
        }
    }

    /// A mode request's input, or its answer: already there (ACCEPTED, nothing sent),
    /// or refused with the reason.
    fn mode_request(
        &mut self,
        now: f64,
        from: Sender,
        name: &str,
        to: Result<Option<Input>, String>,
        station: &mut Station,
        out: &mut Vec<MavMessage>,
    ) -> Result<Input, MavResult> {
        match to {
            Ok(Some(i)) => Ok(i),
            Ok(None) => {
                console(
                    station,
                    now,
                    from,
                    &format!("{name}: already in that mode"),
                    false,
                );
                Err(MavResult::MAV_RESULT_ACCEPTED)
            }
            Err(reason) => Err(self.refuse(now, from, name, &reason, false, station, out)),
        }
    }

    /// The §4 input that leads from the vehicle's mode to the one asked for (`None`: it
    /// is there already).
    fn input_for_mode(
        &self,
        c: &COMMAND_LONG_DATA,
        station: &Station,
    ) -> Result<Option<Input>, String> {
        let base = MavModeFlag::from_bits_truncate(c.param1 as u8);
        if !base.contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) {
            return Err(
                "only custom modes (base mode 1): 23 Tracking, 9 Landing, 0 Manual…".into(),
            );
        }
        let want = Some(c.param2)
            .filter(|p| p.fract() == 0.0 && *p >= 0.0 && *p <= u32::MAX as f32)
            .and_then(|p| modes::from_custom(p as u32))
            .ok_or_else(|| format!("no custom mode {}", c.param2))?;
        self.input_to(want, station)
    }

    /// The §4 input that leads from the vehicle's mode to `want` (`None`: it is there).
    fn input_to(&self, want: FlightMode, station: &Station) -> Result<Option<Input>, String> {
        let now = station
            .mode()
            .ok_or_else(|| Refusal::NoMode.describe().to_owned())?;
        if now == want {
            return Ok(None);
        }
        [
            Input::TakeOff,
            Input::Land,
            Input::ManualOn,
            Input::ManualOff,
            Input::Arm,
            Input::Disarm,
        ]
        .into_iter()
        .find(|i| fsm::transition(now, *i, &Preconditions::MET) == Ok(Effect::Goto(want)))
        .map(Some)
        .ok_or_else(|| format!("no command leads from {} to {}", now.name(), want.name()))
    }

    fn manual_control(
        &mut self,
        now: f64,
        from: Sender,
        m: &MANUAL_CONTROL_DATA,
        station: &mut Station,
    ) {
        if !self.commands_allowed {
            return;
        }
        if self.manual_heard.is_none() {
            self.manual_events.push(InputEvent::Connected {
                device: DEVICE,
                name: format!("MAVLink {}/{}", from.system, from.component),
            });
            console(
                station,
                now,
                from,
                "MANUAL_CONTROL stream: wait for centred sticks and low throttle",
                false,
            );
        }
        self.manual_heard = Some(now);
        // INT16_MAX marks an axis the client does not send: it stays unread, so nothing
        // is sent on a guess.
        let axes = [
            (AXIS_PITCH, m.x, f32::from(m.x) / 1000.0),
            (AXIS_ROLL, m.y, f32::from(m.y) / 1000.0),
            (AXIS_YAW, m.r, f32::from(m.r) / 1000.0),
            // z: 0 … 1000 → the stick's −1 … 1.
            (AXIS_THROTTLE, m.z, f32::from(m.z) / 500.0 - 1.0),
        ];
        for (axis, wire, value) in axes {
            if wire != i16::MAX {
                self.manual_events.push(InputEvent::Axis {
                    device: DEVICE,
                    axis,
                    value: value.clamp(-1.0, 1.0),
                });
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn param_set(
        &mut self,
        now: f64,
        from: Sender,
        name: &str,
        value: f32,
        station: &mut Station,
        tuning: &mut Tuning,
        out: &mut Vec<MavMessage>,
    ) {
        let Some(index) = param_index(name) else {
            out.extend(status_text(
                MavSeverity::MAV_SEVERITY_WARNING,
                &format!("no parameter {name}"),
            ));
            return;
        };
        let Some((_, axis, term)) = PARAMS.get(index).copied() else {
            return;
        };
        // A client resends a set it has not seen confirmed (MAVProxy every 1 s, MAVSDK
        // every 0.5 s): while the same value is on its way, it is not uploaded again.
        let wire = TokenId::gain(term, axis)
            .entry()
            .from_physical(f64::from(value))
            .unwrap_or(i32::MIN);
        if self
            .pending
            .iter()
            .any(|p| p.index == index && p.wire == wire)
        {
            return;
        }
        let what = format!("PARAM_SET {name}");
        let result = if !self.commands_allowed {
            Err("MAVLink commands are off (--mavlink-commands)".to_owned())
        } else {
            // The Tuning tab's upload: the loop's three gains as the vehicle reports
            // them, this one changed; the gains before are kept for Revert.
            tuning.axis = axis;
            if tuning.load_reported(station) {
                tuning.edit[term_slot(term)] = f64::from(value);
                tuning.upload(station)
            } else {
                Err("the vehicle has not reported that loop's gains yet".to_owned())
            }
        };
        match result {
            Ok(()) => {
                self.pending.push(PendingParam {
                    index,
                    wire,
                    deadline: now + PARAM_CONFIRM_S,
                });
                console(
                    station,
                    now,
                    from,
                    &format!("{what} = {value}: uploaded"),
                    false,
                );
            }
            Err(reason) => {
                self.refuse(now, from, &what, &reason, false, station, out);
                // MAVLink's answer to a refused set: the value in effect.
                out.extend(param_value(station, index));
            }
        }
    }
}

fn ack(to: Sender, command: MavCmd, result: MavResult) -> MavMessage {
    MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
        command,
        result,
        target_system: to.system.min(255) as u8,
        target_component: to.component,
        ..COMMAND_ACK_DATA::DEFAULT
    })
}

fn command_name(c: MavCmd) -> String {
    let s = format!("{c:?}");
    s.strip_prefix("MAV_CMD_").map_or(s.clone(), str::to_owned)
}

fn console(station: &mut Station, now: f64, from: Sender, text: &str, error: bool) {
    station.log(ConsoleLine {
        t: now,
        outgoing: false,
        raw: format!("MAVLink {}/{}", from.system, from.component),
        decoded: text.to_owned(),
        error,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_text_chunks_as_mavlink_joins_them() {
        use super::super::downlink::status_text;
        let long = "the vehicle has not reported its preconditions (fp) yet, so take-off waits";
        let parts: Vec<(String, u16, u8)> = status_text(MavSeverity::MAV_SEVERITY_INFO, long)
            .iter()
            .filter_map(|m| match m {
                MavMessage::STATUSTEXT(s) => {
                    Some((s.text.to_str().unwrap_or("").to_owned(), s.id, s.chunk_seq))
                }
                _ => None,
            })
            .collect();
        assert_eq!(parts.len(), 2);
        // Every chunk but the last exactly full; one non-zero id; counted chunks.
        assert_eq!(parts[0].0.len(), 50);
        assert!(parts[1].0.len() < 50);
        assert!(parts[0].1 != 0 && parts[0].1 == parts[1].1);
        assert_eq!((parts[0].2, parts[1].2), (0, 1));
        let joined: String = parts.iter().map(|p| p.0.as_str()).collect();
        assert_eq!(joined, long);
        let one = status_text(MavSeverity::MAV_SEVERITY_INFO, "mode Tracking");
        assert!(matches!(&one[..], [MavMessage::STATUSTEXT(s)] if s.id == 0));
        // Exactly two chunks' worth: an empty third ends it.
        let full = "x".repeat(100);
        let parts = status_text(MavSeverity::MAV_SEVERITY_INFO, &full);
        assert_eq!(parts.len(), 3);
        assert!(matches!(&parts[2], MavMessage::STATUSTEXT(s)
            if s.text.to_str().unwrap_or("?").is_empty() && s.chunk_seq == 2));
        // Exactly one chunk: not chunked, no end marker needed.
        let fifty = "y".repeat(50);
        assert!(
            matches!(&status_text(MavSeverity::MAV_SEVERITY_INFO, &fifty)[..],
            [MavMessage::STATUSTEXT(s)] if s.id == 0)
        );
    }
}
