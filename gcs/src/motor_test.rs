//! The motor test panel's logic: behind a "propellers removed" consent, per-motor and
//! master outputs sent as `Xm1` + `M1`…`M6`; everything back to 1000 µs and `Xm0` on
//! leaving the panel, on window focus loss, when the window stops drawing the panel,
//! and on disconnect. The station core (`station_core.rs`) runs the stream, not the window.

use hexa_protocol::TokenId;

use crate::station::Station;

/// Outputs are re-sent this often, s (the vehicle drops them 0.5 s after the last).
pub const RESEND_S: f64 = 0.1;
/// Highest output the panel offers, µs (a bench test, not a flight).
pub const MAX_TEST_US: u16 = 1600;

#[derive(Debug, Clone, PartialEq)]
pub struct MotorTest {
    /// The operator confirmed the propellers are off.
    pub consent: bool,
    pub outputs: [u16; 6],
    pub master: u16,
    /// `Xm1` has been sent for this consent.
    enabled: bool,
    next_send: f64,
}

impl Default for MotorTest {
    fn default() -> MotorTest {
        MotorTest {
            consent: false,
            outputs: [1000; 6],
            master: 1000,
            enabled: false,
            next_send: 0.0,
        }
    }
}

/// Why the panel was reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reset {
    LeftPanel,
    FocusLost,
    Disconnected,
    ConsentWithdrawn,
    /// The window stopped drawing the panel (frozen, hidden, minimised).
    WindowStopped,
}

impl MotorTest {
    /// Consent given, `Xm1` sent, or an output above 1000 µs.
    pub fn is_active(&self) -> bool {
        self.consent || self.enabled || self.outputs.iter().any(|&o| o != 1000)
    }

    /// Zero everything, withdraw consent, and tell the vehicle (`Xm0`) when the link can.
    pub fn reset(&mut self, station: &mut Station, why: Reset) {
        let was_active = self.is_active();
        *self = MotorTest::default();
        // `Xm0` whenever a link exists, even a lost one: if it comes back, the vehicle
        // hears it (and on link loss the vehicle turns motor test off by itself).
        if was_active
            && station.is_connected()
            && let Err(e) = station.send(TokenId::MotorTest, 0)
        {
            station.last_error = Some(format!("motor test off: {e}"));
        }
        log::info!("motor test reset: {why:?}");
    }

    /// The master slider moves every motor.
    pub fn set_master(&mut self, v: u16) {
        self.master = v.clamp(1000, MAX_TEST_US);
        self.outputs = [self.master; 6];
    }

    /// Called by the station core each step while the panel is shown and focused.
    pub fn tick(&mut self, now: f64, station: &mut Station) {
        if !self.consent || !station.is_connected() {
            return;
        }
        if !self.enabled {
            if station.send(TokenId::MotorTest, 1).is_ok() {
                self.enabled = true;
                self.next_send = now;
            }
            return;
        }
        if now >= self.next_send {
            self.next_send = now + RESEND_S;
            for (k, id) in (0..6).filter_map(TokenId::motor).enumerate() {
                let v = self.outputs[k].clamp(1000, MAX_TEST_US);
                if station.send(id, i32::from(v)).is_err() {
                    break;
                }
            }
        }
    }

    /// The vehicle's motor outputs as telemetry reports them.
    pub fn reported(station: &Station) -> [Option<i32>; 6] {
        std::array::from_fn(|k| TokenId::motor(k).and_then(|id| station.store.latest_value(id)))
    }
}
