//! The vehicle's telemetry as MAVLink (SPEC §10, out): read from the telemetry store
//! as it arrives — no second decoder — one message when its trigger token is newer
//! than the last one translated, so each goes out at the rate the vehicle sends it.

use hexa_protocol::{Failsafe, FlightMode, MotorState, Readiness, RejectReason, TokenId};
use mavlink::dialects::common::{
    ATTITUDE_DATA, BATTERY_STATUS_DATA, DISTANCE_SENSOR_DATA, HEARTBEAT_DATA,
    LOCAL_POSITION_NED_DATA, MavAutopilot, MavBatteryFunction, MavBatteryType, MavDistanceSensor,
    MavMessage, MavModeFlag, MavSensorOrientation, MavSeverity, MavState, MavSysStatusSensor,
    MavType, SCALED_IMU_DATA, SERVO_OUTPUT_RAW_DATA, STATUSTEXT_DATA, SYS_STATUS_DATA,
};

use crate::link::quality::LinkQuality;
use crate::store::TelemetryStore;

/// The ultrasonic sensor's range as MAVLink states it, cm (the PING reads nothing below
/// 0.3 m; the dictionary's range ends at 4 m).
pub const SONAR_MIN_CM: u16 = 30;
pub const SONAR_MAX_CM: u16 = 400;

/// What the translator remembers between steps.
#[derive(Debug, Default)]
pub struct Downlink {
    /// Per trigger, the store time of the sample last translated.
    sent: [Option<f64>; TRIGGERS.len()],
    mode: Option<i32>,
    failsafe: Option<i32>,
    rejected: Option<i32>,
    /// The last measured position and its time, for the velocity.
    last_pos: Option<(f64, [f64; 3])>,
}

/// One message per trigger: it goes out when the trigger is newer. Each trigger is the
/// last of its message's tokens in a telemetry cycle (the vehicle sends a tier in
/// dictionary order), so when it has arrived the rest of the cycle's have too.
const TRIGGERS: [TokenId; 7] = [
    TokenId::EstYaw,
    TokenId::AccelZ,
    TokenId::PosZ,
    TokenId::Motor6,
    TokenId::Ultrasonic,
    TokenId::Cell6,
    TokenId::PackVoltage,
];

/// The store as of one telemetry cycle: each value the one sent in that cycle or held
/// from an earlier one, never one of the next cycle that arrived in the same step.
#[derive(Clone, Copy)]
struct AsOf<'a> {
    store: &'a TelemetryStore,
    cycle: Option<i32>,
}

impl AsOf<'_> {
    fn value(&self, id: TokenId) -> Option<i32> {
        match self.cycle {
            Some(c) if self.store.cycle_of_latest(id).is_some() => {
                self.store.value_as_of_cycle(id, c)
            }
            _ => self.store.latest_value(id),
        }
    }

    fn phys(&self, id: TokenId) -> f64 {
        self.value(id).map_or(0.0, |w| id.entry().to_physical(w))
    }

    /// The cycle's vehicle time, ms.
    fn boot_ms(&self) -> u32 {
        let ms = self
            .cycle
            .or_else(|| self.store.latest_value(TokenId::Clock));
        ms.map_or(0, |ms| ms.max(0) as u32)
    }
}

impl Downlink {
    /// The messages that telemetry taken in since the last call makes.
    pub fn collect(&mut self, store: &TelemetryStore, quality: &LinkQuality) -> Vec<MavMessage> {
        let mut out = Vec::new();
        for (i, trigger) in TRIGGERS.into_iter().enumerate() {
            let Some((t, _)) = store.latest(trigger) else {
                continue;
            };
            // `!=`, not `>`: a replay that seeks back still flows.
            if self.sent[i] == Some(t) {
                continue;
            }
            self.sent[i] = Some(t);
            let v = AsOf {
                store,
                cycle: store.cycle_of_latest(trigger),
            };
            let msg = match trigger {
                TokenId::EstYaw => Some(attitude(&v)),
                TokenId::AccelZ => Some(scaled_imu(&v)),
                TokenId::PosZ => self.local_position(&v, t),
                TokenId::Motor6 => Some(servo_outputs(&v)),
                TokenId::Ultrasonic => Some(distance(&v)),
                TokenId::Cell6 => Some(battery(&v)),
                _ => Some(sys_status(store, quality)),
            };
            out.extend(msg);
        }
        self.events(store, &mut out);
        out
    }

    /// STATUSTEXT for a new mode, a changed failsafe flag and a vehicle refusal.
    fn events(&mut self, store: &TelemetryStore, out: &mut Vec<MavMessage>) {
        let mode = store.latest_value(TokenId::FlightMode);
        if mode != self.mode {
            if let Some(m) = mode.and_then(FlightMode::from_wire) {
                out.extend(status_text(
                    MavSeverity::MAV_SEVERITY_INFO,
                    &format!("mode {}", m.name()),
                ));
                // A client waiting for "in air" or "landed" hears it at once, not at
                // the next 1 Hz round.
                out.extend(super::modes::extended_sys_state(Some(m)));
                out.extend(super::modes::current_mode(Some(m)));
            }
            self.mode = mode;
        }
        let ff = store.latest_value(TokenId::FailsafeFlags);
        if ff != self.failsafe {
            let was = Failsafe(self.failsafe.unwrap_or(0) as u8);
            let now = Failsafe(ff.unwrap_or(0) as u8);
            for (flag, name) in Failsafe::NAMED {
                if now.contains(flag) && !was.contains(flag) {
                    out.extend(status_text(
                        MavSeverity::MAV_SEVERITY_CRITICAL,
                        &format!("failsafe: {name}"),
                    ));
                } else if was.contains(flag) && !now.contains(flag) && self.failsafe.is_some() {
                    out.extend(status_text(
                        MavSeverity::MAV_SEVERITY_NOTICE,
                        &format!("failsafe cleared: {name}"),
                    ));
                }
            }
            self.failsafe = ff;
        }
        let rejected = store.latest_value(TokenId::Rejected);
        if rejected != self.rejected {
            // The first report is the count since boot, not a new refusal.
            if self.rejected.is_some()
                && let Some(r) = store
                    .latest_value(TokenId::RejectCode)
                    .and_then(RejectReason::from_wire)
            {
                out.extend(status_text(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &format!("vehicle refused a command: {}", r.describe()),
                ));
            }
            self.rejected = rejected;
        }
    }

    fn local_position(&mut self, v: &AsOf, t: f64) -> Option<MavMessage> {
        // Only while the position is measured (`pv` = 1): a held last value is no position.
        if v.value(TokenId::PosValid) != Some(1) {
            self.last_pos = None;
            return None;
        }
        let boot_ms = v.boot_ms();
        let p = [TokenId::PosX, TokenId::PosY, TokenId::PosZ].map(|id| v.phys(id));
        // The vehicle sends no velocity: the difference of two measured positions.
        let vel = match self.last_pos {
            Some((t0, p0)) if t - t0 > 1e-3 && t - t0 < 0.5 => {
                [0, 1, 2].map(|i| (p[i] - p0[i]) / (t - t0))
            }
            _ => [0.0; 3],
        };
        self.last_pos = Some((t, p));
        Some(MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms: boot_ms,
            x: p[0] as f32,
            y: p[1] as f32,
            z: p[2] as f32,
            vx: vel[0] as f32,
            vy: vel[1] as f32,
            vz: vel[2] as f32,
        }))
    }
}

/// The 1 Hz round: HEARTBEAT, what the vehicle's last telemetry says (SPEC §10), with
/// EXTENDED_SYS_STATE and CURRENT_MODE once a mode is known.
pub fn heartbeat_round(store: &TelemetryStore) -> Vec<MavMessage> {
    let mode = store
        .latest_value(TokenId::FlightMode)
        .and_then(FlightMode::from_wire);
    let mut out = vec![heartbeat(store)];
    out.extend(super::modes::extended_sys_state(mode));
    out.extend(super::modes::current_mode(mode));
    out
}

/// The HEARTBEAT: what the vehicle's last telemetry says (SPEC §10).
pub fn heartbeat(store: &TelemetryStore) -> MavMessage {
    let mode = store
        .latest_value(TokenId::FlightMode)
        .and_then(FlightMode::from_wire);
    let motors = store
        .latest_value(TokenId::MotorsArmed)
        .and_then(MotorState::from_wire);
    let ff = Failsafe(store.latest_value(TokenId::FailsafeFlags).unwrap_or(0) as u8);
    let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    if motors.is_some_and(|m| m != MotorState::Off) {
        base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    let system_status = match mode {
        None => MavState::MAV_STATE_UNINIT,
        Some(_) if ff.contains(Failsafe::KILLED) => MavState::MAV_STATE_EMERGENCY,
        Some(_) if !ff.is_empty() => MavState::MAV_STATE_CRITICAL,
        Some(m) if m.is_airborne() || motors.is_some_and(|m| m != MotorState::Off) => {
            MavState::MAV_STATE_ACTIVE
        }
        Some(_) => MavState::MAV_STATE_STANDBY,
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        // Before the first `fm` the number is Ground's; system_status UNINIT says that
        // nothing is known yet.
        custom_mode: super::modes::of(mode.unwrap_or_default()).custom_mode,
        mavtype: MavType::MAV_TYPE_HEXAROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_GENERIC,
        base_mode,
        system_status,
        ..HEARTBEAT_DATA::DEFAULT
    })
}

/// STATUSTEXT carries 50 characters: a longer text goes as chunks of exactly 50 bytes
/// sharing one non-zero `id`, `chunk_seq` counting, as MAVLink chunks them (MAVProxy
/// and QGroundControl join them back; a shorter chunk ends the text).
pub const STATUSTEXT_CHARS: usize = 50;

/// The next id of a chunked STATUSTEXT (never 0: 0 means "not chunked").
fn next_text_id() -> u16 {
    use std::sync::atomic::{AtomicU16, Ordering};
    static NEXT: AtomicU16 = AtomicU16::new(1);
    loop {
        let id = NEXT.fetch_add(1, Ordering::Relaxed);
        if id != 0 {
            return id;
        }
    }
}

/// The text as STATUSTEXT messages of at most [`STATUSTEXT_CHARS`] bytes each.
pub fn status_text(severity: MavSeverity, text: &str) -> Vec<MavMessage> {
    let text = text.trim();
    let id = if text.len() > STATUSTEXT_CHARS {
        next_text_id()
    } else {
        0
    };
    let mut out = Vec::new();
    let mut rest = text;
    while !rest.is_empty() {
        let mut cut = rest.len().min(STATUSTEXT_CHARS);
        while !rest.is_char_boundary(cut) {
            cut -= 1;
        }
        out.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: rest[..cut].into(),
            id,
            chunk_seq: out.len().min(255) as u8,
        }));
        rest = &rest[cut..];
    }
    // A chunked text that fills its last chunk exactly ends with an empty one: a client
    // knows the end by a chunk shorter than 50.
    if id != 0 && text.len().is_multiple_of(STATUSTEXT_CHARS) {
        out.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: "".into(),
            id,
            chunk_seq: out.len().min(255) as u8,
        }));
    }
    out
}

fn saturate_i16(v: f64) -> i16 {
    v.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

fn millivolts(v: &AsOf, id: TokenId) -> u16 {
    // UINT16_MAX: "not known", as MAVLink spells it.
    v.value(id)
        .map_or(u16::MAX, |mv| mv.clamp(0, i32::from(u16::MAX - 1)) as u16)
}

fn attitude(v: &AsOf) -> MavMessage {
    let rad = |id| v.phys(id).to_radians() as f32;
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: v.boot_ms(),
        roll: rad(TokenId::EstRoll),
        pitch: rad(TokenId::EstPitch),
        yaw: rad(TokenId::EstYaw),
        rollspeed: rad(TokenId::GyroX),
        pitchspeed: rad(TokenId::GyroY),
        yawspeed: rad(TokenId::GyroZ),
    })
}

fn scaled_imu(v: &AsOf) -> MavMessage {
    let mg = |id| saturate_i16(v.phys(id) * 1000.0);
    let mrad_s = |id| saturate_i16(v.phys(id).to_radians() * 1000.0);
    // 1 µT = 10 mgauss.
    let mgauss = |id| saturate_i16(v.phys(id) * 10.0);
    MavMessage::SCALED_IMU(SCALED_IMU_DATA {
        time_boot_ms: v.boot_ms(),
        xacc: mg(TokenId::AccelX),
        yacc: mg(TokenId::AccelY),
        zacc: mg(TokenId::AccelZ),
        xgyro: mrad_s(TokenId::GyroX),
        ygyro: mrad_s(TokenId::GyroY),
        zgyro: mrad_s(TokenId::GyroZ),
        xmag: mgauss(TokenId::FieldX),
        ymag: mgauss(TokenId::FieldY),
        zmag: mgauss(TokenId::FieldZ),
        ..SCALED_IMU_DATA::DEFAULT
    })
}

fn servo_outputs(v: &AsOf) -> MavMessage {
    let us = |i| {
        TokenId::motor(i)
            .and_then(|id| v.value(id))
            .map_or(0, |w| w.clamp(0, i32::from(u16::MAX)) as u16)
    };
    MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
        time_usec: v.boot_ms().wrapping_mul(1000),
        servo1_raw: us(0),
        servo2_raw: us(1),
        servo3_raw: us(2),
        servo4_raw: us(3),
        servo5_raw: us(4),
        servo6_raw: us(5),
        ..SERVO_OUTPUT_RAW_DATA::DEFAULT
    })
}

fn distance(v: &AsOf) -> MavMessage {
    // 0 on the wire = no echo: UINT16_MAX, "unknown".
    let current = match v.value(TokenId::Ultrasonic) {
        Some(mm) if mm > 0 => (mm / 10).clamp(0, i32::from(u16::MAX - 1)) as u16,
        _ => u16::MAX,
    };
    MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
        time_boot_ms: v.boot_ms(),
        min_distance: SONAR_MIN_CM,
        max_distance: SONAR_MAX_CM,
        current_distance: current,
        mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_ULTRASOUND,
        id: 0,
        orientation: MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
        covariance: u8::MAX,
        ..DISTANCE_SENSOR_DATA::DEFAULT
    })
}

fn battery(v: &AsOf) -> MavMessage {
    let mut voltages = [u16::MAX; 10];
    for (i, mv) in voltages.iter_mut().enumerate().take(6) {
        if let Some(id) = TokenId::cell(i) {
            *mv = millivolts(v, id);
        }
    }
    MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
        current_consumed: -1,
        energy_consumed: -1,
        temperature: i16::MAX,
        voltages,
        current_battery: -1,
        id: 0,
        battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
        mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
        battery_remaining: -1,
        ..BATTERY_STATUS_DATA::DEFAULT
    })
}

fn sys_status(store: &TelemetryStore, quality: &LinkQuality) -> MavMessage {
    use MavSysStatusSensor as S;
    let present = S::MAV_SYS_STATUS_SENSOR_3D_GYRO
        | S::MAV_SYS_STATUS_SENSOR_3D_ACCEL
        | S::MAV_SYS_STATUS_SENSOR_3D_MAG
        | S::MAV_SYS_STATUS_SENSOR_VISION_POSITION
        | S::MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
        | S::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        | S::MAV_SYS_STATUS_SENSOR_BATTERY;
    let ff = Failsafe(store.latest_value(TokenId::FailsafeFlags).unwrap_or(0) as u8);
    let ready = Readiness(store.latest_value(TokenId::Readiness).unwrap_or(0) as u8);
    // No geofence, so never breached: MAVProxy's fence module reads a breach from a
    // health bit it expects set.
    let mut health = present | S::MAV_SYS_STATUS_GEOFENCE;
    if !ready.contains(Readiness::SENSORS_OK) || ff.contains(Failsafe::SENSOR_FAULT) {
        health -= S::MAV_SYS_STATUS_SENSOR_3D_GYRO
            | S::MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | S::MAV_SYS_STATUS_SENSOR_3D_MAG
            | S::MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION;
    }
    if ff.contains(Failsafe::VISION_LOST) {
        health -= S::MAV_SYS_STATUS_SENSOR_VISION_POSITION;
    }
    if ff.contains(Failsafe::BATTERY_LOW) || ff.contains(Failsafe::BATTERY_CRITICAL) {
        health -= S::MAV_SYS_STATUS_SENSOR_BATTERY;
    }
    // The link's own counters: dropped tokens over all tokens, in 0.01 %.
    let c = quality.counters;
    let total = c.ok + c.dropped();
    let drop_rate = (c.dropped() * 10_000)
        .checked_div(total)
        .map_or(0, |r| r.min(10_000) as u16);
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: present,
        onboard_control_sensors_enabled: present,
        onboard_control_sensors_health: health,
        voltage_battery: millivolts(
            &AsOf {
                store,
                cycle: store.cycle_of_latest(TokenId::PackVoltage),
            },
            TokenId::PackVoltage,
        ),
        current_battery: -1,
        battery_remaining: -1,
        drop_rate_comm: drop_rate,
        errors_comm: c.dropped().min(u64::from(u16::MAX)) as u16,
        ..SYS_STATUS_DATA::DEFAULT
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One station step that takes in a whole cycle and the start of the next: the
    /// ATTITUDE is the first cycle's, at its time, with none of the next one's values.
    #[test]
    fn a_message_never_mixes_two_cycles_taken_in_at_once() {
        let mut store = TelemetryStore::with_cap(64);
        let wire = [
            (TokenId::Clock, 1),
            (TokenId::EstRoll, 100),
            (TokenId::EstPitch, 200),
            (TokenId::EstYaw, 300),
            (TokenId::Clock, 34),
            (TokenId::EstRoll, 111),
            (TokenId::EstPitch, 222),
        ];
        for (id, v) in wire {
            store.record(0.5, id, v);
        }
        let mut d = Downlink::default();
        let got = d.collect(&store, &LinkQuality::default());
        let att: Vec<&ATTITUDE_DATA> = got
            .iter()
            .filter_map(|m| match m {
                MavMessage::ATTITUDE(a) => Some(a),
                _ => None,
            })
            .collect();
        assert_eq!(att.len(), 1, "{got:?}");
        assert_eq!(att[0].time_boot_ms, 1);
        assert!((att[0].roll - 1f32.to_radians()).abs() < 1e-6);
        assert!((att[0].pitch - 2f32.to_radians()).abs() < 1e-6);
        assert!((att[0].yaw - 3f32.to_radians()).abs() < 1e-6);
        // The second cycle's yaw completes it: its own values, its own time.
        store.record(0.51, TokenId::EstYaw, 333);
        let got = d.collect(&store, &LinkQuality::default());
        let Some(MavMessage::ATTITUDE(a)) = got.first() else {
            panic!("{got:?}");
        };
        assert_eq!(a.time_boot_ms, 34);
        assert!((a.roll - 1.11f32.to_radians()).abs() < 1e-6);
        assert!((a.yaw - 3.33f32.to_radians()).abs() < 1e-6);
    }
}
