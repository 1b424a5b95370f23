//! Failsafes (SPEC §4): the vehicle decides them itself; the station only shows them.

use crate::real::Real;
use hexa_protocol::{Failsafe, FlightMode};

use crate::clock::Micros;

/// No valid uplink token for this long: link lost, s.
pub const LINK_TIMEOUT_S: Real = 1.0;
/// Manual without fresh references: level after this, s…
pub const MANUAL_STALE_S: Real = 0.5;
/// …and land after this, s.
pub const MANUAL_LAND_S: Real = 2.0;
/// Cell voltage limits, V, and how long a cell must stay below them, s.
pub const CELL_LOW_V: Real = 3.5;
pub const CELL_CRITICAL_V: Real = 3.3;
pub const BATTERY_DEBOUNCE_S: Real = 2.0;
/// Once raised, the battery flags latch, as ArduPilot's and PX4's battery failsafes do: a
/// pack that recovers at rest (a 6S landed at 3.5 V reads 3.57 V a cell minutes later) is
/// still a flat pack. They clear only on a pack the vehicle can tell is fresh — on the
/// ground, every cell at least this, V, for this long, s — or on a reboot. The gap from
/// 3.5 V up to 4.0 V is the flag's hysteresis: no sag or recovery can toggle it.
pub const FRESH_PACK_CELL_V: Real = 4.0;
pub const FRESH_PACK_S: Real = 3.0;
/// Vision lost in Tracking: hold level after this (the flag), s…
pub const VISION_HOLD_S: Real = 1.0;
/// …and land after this, s.
pub const VISION_LAND_S: Real = 3.0;
/// No gyro or accelerometer sample for this long: sensor fault, s.
pub const SENSOR_TIMEOUT_S: Real = 0.1;

/// What the monitor sees each tick.
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    pub now: Micros,
    pub state: FlightMode,
    pub last_uplink: Option<Micros>,
    pub last_manual_ref: Option<Micros>,
    pub min_cell_v: Option<Real>,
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
    /// Motors on: go to Landing now (from Preflight or Armed: stop on the floor).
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
    /// The battery flags raised since boot or the last fresh pack.
    battery_latched: Failsafe,
    fresh_since: Option<Micros>,
    vision_lost_since: Option<Micros>,
}

fn older_than(now: Micros, t: Option<Micros>, s: Real) -> bool {
    t.is_none_or(|t| now.secs_since(t) > s)
}

impl Monitor {
    pub fn evaluate(&mut self, i: &Inputs) -> Verdict {
        let mut v = Verdict::default();
        // Armed counts: motors at idle are motors on, and every rule that lands a
        // flying vehicle disarms an armed one (the firmware stops it on the floor).
        let airborne = i.state.motors_on();

        if older_than(i.now, i.last_uplink, LINK_TIMEOUT_S) {
            v.flags.set(Failsafe::LINK_LOST, true);
            v.motor_test_off = true;
            v.land |= airborne;
        }

        let cell = i.min_cell_v.unwrap_or(Real::INFINITY);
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
            self.battery_latched.set(Failsafe::BATTERY_LOW, true);
        }
        if self
            .critical_since
            .is_some_and(|t| i.now.secs_since(t) >= BATTERY_DEBOUNCE_S / 2.0)
        {
            self.battery_latched.set(Failsafe::BATTERY_CRITICAL, true);
        }
        // A fresh pack, at rest: measured, every cell well above the low threshold.
        let fresh =
            i.state == FlightMode::Ground && i.min_cell_v.is_some_and(|c| c >= FRESH_PACK_CELL_V);
        if !self.battery_latched.is_empty() && fresh {
            let since = *self.fresh_since.get_or_insert(i.now);
            if i.now.secs_since(since) >= FRESH_PACK_S {
                log::info!("battery failsafe cleared: a fresh pack at rest");
                self.battery_latched = Failsafe::empty();
            }
        } else {
            self.fresh_since = None;
        }
        for flag in [Failsafe::BATTERY_LOW, Failsafe::BATTERY_CRITICAL] {
            if self.battery_latched.contains(flag) {
                v.flags.set(flag, true);
                v.land |= airborne;
            }
        }

        if i.state == FlightMode::Manual {
            let stale_for = i
                .last_manual_ref
                .map_or(Real::INFINITY, |t| i.now.secs_since(t));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(t_s: Real, state: FlightMode, cell: Real) -> Inputs {
        let now = Micros((t_s * 1e6) as u64);
        Inputs {
            now,
            state,
            last_uplink: Some(now),
            last_manual_ref: None,
            min_cell_v: Some(cell),
            vision_valid: true,
            vision_expected: false,
            last_imu: Some(now),
        }
    }

    /// Raised after 2 s below 3.5 V; then neither a pack that recovers at rest (3.57 V)
    /// nor one near the threshold clears it — only a fresh pack held 3 s on the ground.
    #[test]
    fn the_battery_flag_latches_until_a_fresh_pack() {
        let mut m = Monitor::default();
        let mut t = 0.0;
        let mut run = |m: &mut Monitor, secs: Real, state, cell| {
            let mut last = Verdict::default();
            let end = t + secs;
            while t < end {
                last = m.evaluate(&inputs(t, state, cell));
                t += 0.01;
            }
            last
        };
        use FlightMode::*;
        assert!(
            !run(&mut m, 1.0, Tracking, 3.9)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        let v = run(&mut m, 2.1, Tracking, 3.45);
        assert!(v.flags.contains(Failsafe::BATTERY_LOW) && v.land);
        // Landing: the sag eases, the flag holds.
        assert!(
            run(&mut m, 5.0, Landing, 3.52)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        // On the floor the pack recovers: still latched, for minutes.
        let v = run(&mut m, 120.0, Ground, 3.57);
        assert!(v.flags.contains(Failsafe::BATTERY_LOW) && !v.land);
        // A fresh pack for less than 3 s, or a charged one in the air: not enough.
        assert!(
            run(&mut m, 2.5, Ground, 4.1)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        assert!(
            run(&mut m, 0.5, Ground, 3.9)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        assert!(
            run(&mut m, 3.5, Preflight, 4.1)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        // 3 s of it on the ground clear the flag.
        assert!(
            !run(&mut m, 3.1, Ground, 4.1)
                .flags
                .contains(Failsafe::BATTERY_LOW)
        );
        // An unknown pack (no reading) is no fresh pack.
        let mut m = Monitor::default();
        run(&mut m, 2.1, Ground, 3.4);
        let mut i = inputs(10.0, Ground, 4.2);
        i.min_cell_v = None;
        for k in 0..400 {
            i.now = Micros(10_000_000 + k * 10_000);
            assert!(m.evaluate(&i).flags.contains(Failsafe::BATTERY_LOW));
        }
    }
}
