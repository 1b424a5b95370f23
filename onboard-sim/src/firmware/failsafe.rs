//! Failsafes (SPEC §4): the vehicle decides them itself; the station only shows them.

use hexa_protocol::{Failsafe, FlightMode};

use crate::clock::Micros;

/// No valid uplink token for this long: link lost, s.
pub const LINK_TIMEOUT_S: f64 = 1.0;
/// Manual without fresh references: level after this, s…
pub const MANUAL_STALE_S: f64 = 0.5;
/// …and land after this, s.
pub const MANUAL_LAND_S: f64 = 2.0;
/// Cell voltage limits, V, and how long a cell must stay below them, s.
pub const CELL_LOW_V: f64 = 3.5;
pub const CELL_CRITICAL_V: f64 = 3.3;
pub const BATTERY_DEBOUNCE_S: f64 = 2.0;
/// Vision lost in Tracking: hold level after this (the flag), s…
pub const VISION_HOLD_S: f64 = 1.0;
/// …and land after this, s.
pub const VISION_LAND_S: f64 = 3.0;
/// No gyro or accelerometer sample for this long: sensor fault, s.
pub const SENSOR_TIMEOUT_S: f64 = 0.1;

/// What the monitor sees each tick.
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    pub now: Micros,
    pub state: FlightMode,
    pub last_uplink: Option<Micros>,
    pub last_manual_ref: Option<Micros>,
    pub min_cell_v: Option<f64>,
    pub vision_valid: bool,
    /// Tracking should see the target by now: it has seen it since entering Tracking,
    /// or the climb to the tracking height is over (from the floor the camera cannot
    /// see a target at flight height).
    pub vision_expected: bool,
    pub last_imu: Option<Micros>,
}

/// What the failsafes demand.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Verdict {
    /// Flags for `ff` (without `KILLED`, which the command handler owns).
    pub flags: Failsafe,
    /// Airborne: go to Landing now.
    pub land: bool,
    /// Manual references are stale: fly level on the held collective.
    pub manual_level: bool,
    /// Turn motor test off.
    pub motor_test_off: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Monitor {
    low_since: Option<Micros>,
    critical_since: Option<Micros>,
    vision_lost_since: Option<Micros>,
}

fn older_than(now: Micros, t: Option<Micros>, s: f64) -> bool {
    t.is_none_or(|t| now.secs_since(t) > s)
}

impl Monitor {
    pub fn evaluate(&mut self, i: &Inputs) -> Verdict {
        let mut v = Verdict::default();
        let airborne = i.state.is_airborne();

        if older_than(i.now, i.last_uplink, LINK_TIMEOUT_S) {
            v.flags.set(Failsafe::LINK_LOST, true);
            v.motor_test_off = true;
            v.land |= airborne;
        }

        let cell = i.min_cell_v.unwrap_or(f64::INFINITY);
        self.low_since = if cell < CELL_LOW_V {
            self.low_since.or(Some(i.now))
        } else {
            None
        };
        self.critical_since = if cell < CELL_CRITICAL_V {
            self.critical_since.or(Some(i.now))
        } else {
            None
        };
        if self
            .low_since
            .is_some_and(|t| i.now.secs_since(t) >= BATTERY_DEBOUNCE_S)
        {
            v.flags.set(Failsafe::BATTERY_LOW, true);
            v.land |= airborne;
        }
        if self
            .critical_since
            .is_some_and(|t| i.now.secs_since(t) >= BATTERY_DEBOUNCE_S / 2.0)
        {
            v.flags.set(Failsafe::BATTERY_CRITICAL, true);
            v.land |= airborne;
        }

        if i.state == FlightMode::Manual {
            let stale_for = i
                .last_manual_ref
                .map_or(f64::INFINITY, |t| i.now.secs_since(t));
            v.manual_level = stale_for > MANUAL_STALE_S;
            v.land |= stale_for > MANUAL_LAND_S;
        }

        if i.state == FlightMode::Tracking && i.vision_expected && !i.vision_valid {
            let since = *self.vision_lost_since.get_or_insert(i.now);
            let lost = i.now.secs_since(since);
            // The controller already holds level without vision; the flag says so.
            v.flags.set(Failsafe::VISION_LOST, lost >= VISION_HOLD_S);
            v.land |= lost >= VISION_LAND_S;
        } else {
            self.vision_lost_since = None;
        }

        if older_than(i.now, i.last_imu, SENSOR_TIMEOUT_S) {
            v.flags.set(Failsafe::SENSOR_FAULT, true);
            v.land |= airborne;
        }
        v
    }
}
