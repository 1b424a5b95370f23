//! Uplink commands: decoder verdict → direction and range (the decoder) → allowed in
//! this state (the state machine) → effect, each one answered with `ka` or `kr`+`ke`
//! ahead of the telemetry schedule. Heartbeats are answered with `kh` only.

use crate::real::{Real, narrow, wide};
use hexa_protocol::fsm::{self, Effect, Input};
use hexa_protocol::{
    DecodeError, FlightMode, GainTerm, Group, LoopAxis, RejectReason, Token, TokenId,
};

use super::Firmware;
use crate::clock::Micros;

/// Command counters and link timing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Commands {
    pub accepted: u32,
    pub rejected: u32,
    pub last_reason: u8,
    pub last_heartbeat_seq: u32,
    pub last_uplink: Option<Micros>,
    pub last_heartbeat: Option<Micros>,
}

/// The `ke` reason for a token the decoder dropped.
pub fn reason_of(e: &DecodeError) -> RejectReason {
    match e {
        DecodeError::Syntax | DecodeError::Overflow => RejectReason::Syntax,
        DecodeError::Checksum => RejectReason::Checksum,
        DecodeError::MissingChecksum => RejectReason::ChecksumRequired,
        DecodeError::Unknown { .. } => RejectReason::Unknown,
        DecodeError::Range { .. } => RejectReason::Range,
    }
}

pub(crate) fn handle(fw: &mut Firmware, item: Result<Token, DecodeError>, now: Micros) {
    let token = match item {
        Ok(t) => t,
        Err(e) => return reject(fw, reason_of(&e)),
    };
    fw.commands.last_uplink = Some(now);
    if fw.link.strict && !token.checksummed {
        return reject(fw, RejectReason::ChecksumRequired);
    }
    if token.id == TokenId::Heartbeat {
        return heartbeat(fw, token.value, now);
    }
    let result = match token.id.entry().group {
        Group::FlightCommand => flight_command(fw, token, now),
        Group::ManualReference => manual_reference(fw, token, now),
        Group::MotorTest | Group::Motors => motor_test(fw, token, now),
        Group::StepTest => step_test(fw, token, now),
        Group::Gains => gain(fw, token),
        _ => Err(RejectReason::Unknown),
    };
    match result {
        Ok(()) => accept(fw),
        Err(r) => reject(fw, r),
    }
}

/// `Hb`: answered with `kh` only (no `ka`: the counters count operator commands).
fn heartbeat(fw: &mut Firmware, seq: i32, now: Micros) {
    fw.commands.last_heartbeat_seq = seq as u32;
    fw.commands.last_heartbeat = Some(now);
    fw.ack(TokenId::HeartbeatEcho, seq);
}

/// `Ct Cl Cp Cr Cm Kk`: inputs of the state machine.
fn flight_command(fw: &mut Firmware, token: Token, now: Micros) -> Result<(), RejectReason> {
    let input = Input::from_token(token.id, token.value).ok_or(RejectReason::Unknown)?;
    flight_input(fw, input, now)
}

/// `Rx Ry Rz Tc`: references, in Manual only.
fn manual_reference(fw: &mut Firmware, token: Token, now: Micros) -> Result<(), RejectReason> {
    if fw.fsm().state() != FlightMode::Manual {
        return Err(RejectReason::WrongState);
    }
    let physical = narrow(token.id.entry().to_physical(token.value));
    let m = fw.manual_mut();
    match token.id {
        TokenId::ManualRoll => m.roll_deg = physical,
        TokenId::ManualPitch => m.pitch_deg = physical,
        TokenId::ManualYawRate => m.yaw_rate_dps = physical,
        TokenId::ManualThrottle => m.throttle_us = Some(physical),
        _ => return Err(RejectReason::Unknown),
    }
    m.last = Some(now);
    Ok(())
}

/// `Xm` on the ground, and `M1`…`M6` while it is on.
fn motor_test(fw: &mut Firmware, token: Token, now: Micros) -> Result<(), RejectReason> {
    let state = fw.fsm().state();
    if token.id == TokenId::MotorTest {
        if state != FlightMode::Ground || fw.override_mode.is_some() {
            return Err(RejectReason::WrongState);
        }
        if token.value == 1 {
            let mt = fw.motor_test_mut();
            mt.enabled = true;
            mt.outputs = [1000; 6];
        } else {
            fw.stop_motor_test();
        }
        return Ok(());
    }
    let idx = (token.id as usize)
        .checked_sub(TokenId::Motor1 as usize)
        .filter(|i| *i < 6)
        .ok_or(RejectReason::Unknown)?;
    if state != FlightMode::Ground || !fw.motor_test().enabled {
        return Err(RejectReason::WrongState);
    }
    let mt = fw.motor_test_mut();
    if let Some(o) = mt.outputs.get_mut(idx) {
        *o = token.value as u16;
    }
    mt.last_command = Some(now);
    Ok(())
}

/// `Sd` sets the next step's duration; `Sr Sp Sh Sx Sy Sz` start one.
fn step_test(fw: &mut Firmware, token: Token, now: Micros) -> Result<(), RejectReason> {
    let e = token.id.entry();
    if token.id == TokenId::StepDuration {
        fw.step_test
            .set_duration(narrow(e.to_physical(token.value)));
        return Ok(());
    }
    let axis = match token.id {
        TokenId::StepRoll => LoopAxis::Roll,
        TokenId::StepPitch => LoopAxis::Pitch,
        TokenId::StepYaw => LoopAxis::Yaw,
        TokenId::StepX => LoopAxis::X,
        TokenId::StepY => LoopAxis::Y,
        TokenId::StepZ => LoopAxis::Z,
        _ => return Err(RejectReason::Unknown),
    };
    // Attitude steps in Tracking or Manual hover; position steps need the position
    // loop, so Tracking only.
    let state = fw.fsm().state();
    let attitude = matches!(axis, LoopAxis::Roll | LoopAxis::Pitch | LoopAxis::Yaw);
    let allowed = state == FlightMode::Tracking || (attitude && state == FlightMode::Manual);
    if !allowed || fw.override_mode.is_some() {
        return Err(RejectReason::WrongState);
    }
    fw.controller_mut()
        .set_step(Some((axis, narrow(e.to_physical(token.value)))));
    fw.step_test.start(now);
    Ok(())
}

/// `P I D` × loop: set, and echo the value now in use ahead of the `ka`.
fn gain(fw: &mut Firmware, token: Token) -> Result<(), RejectReason> {
    set_gain(fw, token.id, token.value);
    let echo = gain_wire(fw, token.id);
    fw.ack(token.id, echo);
    Ok(())
}

/// A recognised gesture's input: the same path as an uplink flight command, except
/// that kill is never taken from a gesture (it stays with the station).
pub(crate) fn gesture_input(
    fw: &mut Firmware,
    input: Input,
    now: Micros,
) -> Result<(), RejectReason> {
    if input == Input::Kill {
        return Err(RejectReason::WrongState);
    }
    flight_input(fw, input, now)
}

fn flight_input(fw: &mut Firmware, input: Input, now: Micros) -> Result<(), RejectReason> {
    if input == Input::Kill {
        fw.kill(now);
        return Ok(());
    }
    if fw.override_mode.is_some() {
        return Err(RejectReason::WrongState);
    }
    let state = fw.fsm().state();
    match fsm::transition(state, input, &fw.preconditions())? {
        Effect::Goto(to) => {
            if to == FlightMode::Manual {
                let m = fw.manual_mut();
                *m = super::ManualRefs {
                    last: Some(now),
                    ..Default::default()
                };
            }
            fw.enter(to, now);
        }
        Effect::Distance(k) => {
            let d = fw.distance_setpoint_m() + Real::from(k) * fw.params_ref().distance_step_m;
            fw.set_distance(d);
        }
        Effect::Stay => {}
    }
    Ok(())
}

fn accept(fw: &mut Firmware) {
    fw.commands.accepted = fw.commands.accepted.saturating_add(1);
    let n = fw.commands.accepted.min(i32::MAX as u32) as i32;
    fw.ack(TokenId::Accepted, n);
}

fn reject(fw: &mut Firmware, reason: RejectReason) {
    fw.commands.rejected = fw.commands.rejected.saturating_add(1);
    fw.commands.last_reason = reason as u8;
    let n = fw.commands.rejected.min(i32::MAX as u32) as i32;
    fw.ack(TokenId::Rejected, n);
    fw.ack(TokenId::RejectCode, reason as i32);
}

fn gain_of(id: TokenId) -> Option<(GainTerm, LoopAxis)> {
    let e = id.entry();
    let term = match e.kind {
        b'P' => GainTerm::P,
        b'I' => GainTerm::I,
        b'D' => GainTerm::D,
        _ => return None,
    };
    let axis = LoopAxis::ALL
        .into_iter()
        .find(|a| a.letter() == e.channel)?;
    Some((term, axis))
}

fn pid_for(fw: &mut Firmware, axis: LoopAxis) -> &mut super::pid::Pid {
    let c = fw.controller_mut();
    match axis {
        LoopAxis::Roll => &mut c.attitude_pid_mut().roll,
        LoopAxis::Pitch => &mut c.attitude_pid_mut().pitch,
        LoopAxis::Yaw => &mut c.attitude_pid_mut().yaw,
        LoopAxis::X => &mut c.position_pid_mut().x,
        LoopAxis::Y => &mut c.position_pid_mut().y,
        LoopAxis::Z => &mut c.position_pid_mut().z,
    }
}

fn set_gain(fw: &mut Firmware, id: TokenId, wire: i32) {
    let Some((term, axis)) = gain_of(id) else {
        return;
    };
    let value = narrow(id.entry().to_physical(wire));
    let pid = pid_for(fw, axis);
    match term {
        GainTerm::P => pid.gains.p = value,
        GainTerm::I => pid.gains.i = value,
        GainTerm::D => pid.gains.d = value,
    }
}

/// The wire value of a gain token: the gain in use now (the `P I D` echo and telemetry).
pub(crate) fn gain_wire(fw: &mut Firmware, id: TokenId) -> i32 {
    let Some((term, axis)) = gain_of(id) else {
        return 0;
    };
    let g = pid_for(fw, axis).gains;
    let v = match term {
        GainTerm::P => g.p,
        GainTerm::I => g.i,
        GainTerm::D => g.d,
    };
    id.entry().from_physical_clamped(wide(v))
}
