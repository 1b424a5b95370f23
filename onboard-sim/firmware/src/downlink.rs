//! The downlink's queues: acknowledgements ahead of telemetry, the schedule's cycle, the
//! measured load (`tl`), and [`wire_value`]: what each token carries, one exhaustive
//! match, so a token added to the dictionary does not compile until it has a value.

use hexa_protocol::TokenId;
use hexa_protocol::gesture::{GestureClass, GestureInput};

use super::Firmware;
use super::commands::gain_wire;
use super::telemetry::{self, Plan};
use crate::clock::{Micros, Rate};
use crate::hal::Frame;
use crate::link_config::LinkConfig;
use crate::real::{Real, wide};
use crate::uart::{TelemetryQueue, UrgentQueue};

/// Slots of the load window (100 ms each: one second).
const LOAD_SLOTS: usize = 10;
const LOAD_SLOT_US: u64 = 100_000;

#[derive(Debug, Clone)]
pub struct Downlink {
    plan: Plan,
    cycle_rate: Rate,
    cycle: u64,
    baud: u32,
    checksum: bool,
    /// Frames for the UART: acknowledgements first, then telemetry.
    pub urgent: UrgentQueue,
    pub telemetry: TelemetryQueue,
    /// Frames that found their queue full (the oldest was dropped to make room).
    pub overflowed: u64,
    /// Bytes queued per 100 ms slot over the last second, for `tl`.
    load_window: [usize; LOAD_SLOTS],
    load_slot: u64,
}

impl Downlink {
    pub fn new(link: LinkConfig) -> Downlink {
        let plan = telemetry::plan(link.baud, link.checksum);
        Downlink {
            cycle_rate: Rate::with_offset(plan.cycle_hz, Micros(250)),
            plan,
            cycle: 0,
            baud: link.baud,
            checksum: link.checksum,
            urgent: UrgentQueue::new(),
            telemetry: TelemetryQueue::new(),
            overflowed: 0,
            load_window: [0; LOAD_SLOTS],
            load_slot: 0,
        }
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The index of the telemetry cycle due at `now`, if one is.
    pub fn cycle_due(&mut self, now: Micros) -> Option<u64> {
        if !self.cycle_rate.due(now) {
            return None;
        }
        let cycle = self.cycle;
        self.cycle += 1;
        Some(cycle)
    }

    /// Queue an acknowledgement ahead of the telemetry. Queued telemetry of the same
    /// token carries an older value and would arrive after it: it is dropped.
    pub fn ack(&mut self, id: TokenId, value: i32, now: Micros) {
        for _ in 0..self.telemetry.len() {
            if let Some(f) = self.telemetry.pop_front()
                && !f.carries(id)
            {
                // Popped one, so there is room for it again.
                let _ = self.telemetry.push_back(f);
            }
        }
        if let Some(f) = Frame::downlink(id, value, self.checksum) {
            self.count_load(f.as_bytes().len(), now);
            if self.urgent.is_full() {
                self.urgent.pop_front();
                self.overflowed += 1;
            }
            let _ = self.urgent.push_back(f);
        }
    }

    /// Queue a telemetry value, clamped into the dictionary's range.
    pub fn push_telemetry(&mut self, id: TokenId, value: i32, now: Micros) {
        let e = id.entry();
        if let Some(f) = Frame::downlink(id, value.clamp(e.min, e.max), self.checksum) {
            self.count_load(f.as_bytes().len(), now);
            if self.telemetry.is_full() {
                self.telemetry.pop_front();
                self.overflowed += 1;
            }
            let _ = self.telemetry.push_back(f);
        }
    }

    fn count_load(&mut self, bytes: usize, now: Micros) {
        let slot = now.0 / LOAD_SLOT_US;
        while self.load_slot < slot {
            self.load_slot += 1;
            self.load_window[(self.load_slot % LOAD_SLOTS as u64) as usize] = 0;
        }
        self.load_window[(slot % LOAD_SLOTS as u64) as usize] += bytes;
    }

    /// Measured downlink load over the last second, percent of capacity.
    pub fn load_pct(&self) -> f64 {
        let bytes: usize = self.load_window.iter().sum();
        bytes as f64 / telemetry::capacity_bps(self.baud) * 100.0
    }
}

/// The wire value of a downlink token, from the firmware's state. Every token has an
/// arm: a new one is a compile error here until it says what it sends.
pub(crate) fn wire_value(fw: &mut Firmware, id: TokenId) -> i32 {
    let e = id.entry();
    let s = fw.status();
    let phys = |v: Real| e.from_physical_clamped(wide(v));
    // Every gesture token reads 0 until the onboard computer has reported once.
    let gestures = Some(fw.gestures()).filter(|g| g.on);
    let verdict = gestures.and_then(|g| g.verdict.as_ref());
    match id {
        TokenId::Clock => (fw.now.as_millis() % (i32::MAX as u64)) as i32,
        TokenId::GyroX => phys(s.gyro_dps[0]),
        TokenId::GyroY => phys(s.gyro_dps[1]),
        TokenId::GyroZ => phys(s.gyro_dps[2]),
        TokenId::AccelX => phys(s.accel_g[0]),
        TokenId::AccelY => phys(s.accel_g[1]),
        TokenId::AccelZ => phys(s.accel_g[2]),
        TokenId::FieldX => phys(s.field_ut[0]),
        TokenId::FieldY => phys(s.field_ut[1]),
        TokenId::FieldZ => phys(s.field_ut[2]),
        TokenId::EstRoll => phys(s.attitude_deg[0]),
        TokenId::EstPitch => phys(s.attitude_deg[1]),
        TokenId::EstYaw => phys(s.attitude_deg[2]),
        TokenId::RefRoll => phys(s.reference_deg[0]),
        TokenId::RefPitch => phys(s.reference_deg[1]),
        TokenId::RefYaw => phys(s.reference_deg[2]),
        TokenId::PosX => phys(s.relative_m[0]),
        TokenId::PosY => phys(s.relative_m[1]),
        TokenId::PosZ => phys(s.relative_m[2]),
        TokenId::SetX => phys(if fw.fsm().state().is_airborne() {
            s.setpoint_m[0]
        } else {
            -fw.distance_setpoint_m()
        }),
        TokenId::SetY => phys(s.setpoint_m[1]),
        TokenId::SetZ => phys(s.setpoint_m[2]),
        TokenId::PosValid => i32::from(s.vision_valid),
        TokenId::VisionDetected => i32::from(s.vision_detected),
        TokenId::VisionArea => i32::try_from(s.vision_area_px).unwrap_or(i32::MAX),
        TokenId::VisionDepth => s.vision_depth_m.map_or(0, phys),
        TokenId::GestureHuman => i32::from(verdict.is_some_and(|v| v.human)),
        TokenId::GestureClass => verdict.and_then(|v| v.class).map_or(0, GestureClass::code),
        TokenId::GestureConfidence => {
            verdict.map_or(0, |v| e.from_physical_clamped(wide(v.confidence) * 100.0))
        }
        TokenId::GestureInput => gestures
            .and_then(|g| g.last_input)
            .map_or(0, GestureInput::to_wire),
        TokenId::GestureCount => gestures.map_or(0, |g| g.inputs.min(i32::MAX as u32) as i32),
        TokenId::Ultrasonic => s.ultrasonic_m.map_or(0, phys),
        TokenId::Collective => phys(s.collective_us.max(1000.0)),
        TokenId::PackVoltage => phys(s.cells_v.iter().sum()),
        TokenId::Cell1
        | TokenId::Cell2
        | TokenId::Cell3
        | TokenId::Cell4
        | TokenId::Cell5
        | TokenId::Cell6 => {
            let i = id as usize - TokenId::Cell1 as usize;
            phys(s.cells_v.get(i).copied().unwrap_or(0.0))
        }
        TokenId::FlightMode => fw.fsm().state() as i32,
        TokenId::MotorsArmed => fw.motor_state() as i32,
        TokenId::FailsafeFlags => i32::from(fw.failsafe().0),
        TokenId::Readiness => i32::from(fw.readiness().0),
        TokenId::Accepted => fw.commands.accepted.min(i32::MAX as u32) as i32,
        TokenId::Rejected => fw.commands.rejected.min(i32::MAX as u32) as i32,
        TokenId::RejectCode => i32::from(fw.commands.last_reason),
        TokenId::HeartbeatEcho => fw.commands.last_heartbeat_seq.min(i32::MAX as u32) as i32,
        TokenId::TelemetryLoad => e.from_physical_clamped(fw.load_pct().min(100.0)),
        TokenId::StepRunning => fw.controller().step().map_or(0, |(axis, _)| axis.code()),
        // Both ways: the outputs in use, the gains in use.
        TokenId::Motor1
        | TokenId::Motor2
        | TokenId::Motor3
        | TokenId::Motor4
        | TokenId::Motor5
        | TokenId::Motor6 => {
            let i = id as usize - TokenId::Motor1 as usize;
            i32::from(s.pwm.get(i).copied().unwrap_or(1000))
        }
        TokenId::GainPRoll
        | TokenId::GainPPitch
        | TokenId::GainPYaw
        | TokenId::GainPX
        | TokenId::GainPY
        | TokenId::GainPZ
        | TokenId::GainIRoll
        | TokenId::GainIPitch
        | TokenId::GainIYaw
        | TokenId::GainIX
        | TokenId::GainIY
        | TokenId::GainIZ
        | TokenId::GainDRoll
        | TokenId::GainDPitch
        | TokenId::GainDYaw
        | TokenId::GainDX
        | TokenId::GainDY
        | TokenId::GainDZ => gain_wire(fw, id),
        // Uplink only: the station's commands. The schedule takes downlink tokens only
        // (`telemetry::tokens`, `telemetry::optional`), so these are never asked for; a
        // command's answer is `ka`/`kr`/`ke`, or the echo of a gain.
        TokenId::Heartbeat
        | TokenId::TakeOff
        | TokenId::Land
        | TokenId::Proceed
        | TokenId::Retreat
        | TokenId::Manual
        | TokenId::Arm
        | TokenId::Kill
        | TokenId::ManualRoll
        | TokenId::ManualPitch
        | TokenId::ManualYawRate
        | TokenId::ManualThrottle
        | TokenId::MotorTest
        | TokenId::StepRoll
        | TokenId::StepPitch
        | TokenId::StepYaw
        | TokenId::StepX
        | TokenId::StepY
        | TokenId::StepZ
        | TokenId::StepDuration => 0,
    }
}
