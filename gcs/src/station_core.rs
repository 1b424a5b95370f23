//! The station core: every duty that keeps a vehicle safe — link events into the
//! store, heartbeats, kill repeats, the joystick's Manual stream, the motor-test
//! stream, step-test capture — in one plain type, [`StationCore`], stepped by its own
//! thread ([`CoreThread`]) at a fixed rate whether or not a window draws.
//!
//! The window (and `hexa-gcs monitor`) share the core through [`SharedCore`]: a short
//! lock per frame to draw it and to hand it the operator's intents. A window that stops
//! drawing (minimised on Wayland, a Windows resize loop, software rendering at 5 fps)
//! changes nothing on the wire. If the core thread itself stalls, heartbeats stop and
//! the vehicle's own link-loss failsafe acts, as designed.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use hexa_protocol::TokenId;

use crate::bridge::Bridge;
use crate::joystick::manual::{ManualControl, VehicleView};
use crate::joystick::{InputEvent, InputSource, Mapping};
use crate::link::LinkState;
use crate::motor_test::{MotorTest, Reset};
use crate::station::Station;
use crate::tuning::Tuning;

/// How often the core thread steps, s. Heartbeats (10 Hz) and the Manual stream
/// (25 Hz) run on fixed grids; this is the jitter they see.
pub const CORE_PERIOD_S: f64 = 0.005;
/// Motor-test outputs stop when the window has not drawn the motor-test panel for this
/// long, s: a frozen or hidden window must not leave motors spinning on the bench.
pub const MOTOR_TEST_PANEL_TIMEOUT_S: f64 = 0.5;

/// The station's duties and the state they need.
pub struct StationCore {
    pub station: Station,
    pub joystick: ManualControl,
    pub motor_test: MotorTest,
    pub tuning: Tuning,
    /// Why there is no gamepad support, if there is none.
    pub gamepad_error: Option<String>,
    /// When the window last drew the motor-test panel with the focus.
    motor_test_panel_at: Option<f64>,
    /// The MAVLink bridge (`--mavlink`), stepped with the rest: its heartbeat and its
    /// requests do not wait for the window either.
    pub bridge: Option<Bridge>,
}

impl StationCore {
    pub fn new(station: Station) -> StationCore {
        StationCore {
            station,
            joystick: ManualControl::new(Mapping::default()),
            motor_test: MotorTest::default(),
            tuning: Tuning::default(),
            gamepad_error: None,
            motor_test_panel_at: None,
            bridge: None,
        }
    }

    /// One step at `now` (station clock) with the input events read since the last.
    pub fn step(&mut self, now: f64, input: &[InputEvent]) {
        self.station.tick_at(now);
        self.fly_joystick(now, input);
        self.motor_test_duty(now);
        self.tuning.update(&mut self.station, now);
        if let Some(b) = self.bridge.as_mut() {
            b.wake_with(&self.station.wake);
            b.step(
                now,
                &mut self.station,
                &mut self.tuning,
                self.joystick.state(),
            );
        }
    }

    /// Sticks and buttons → `Rx Ry Rz Tc` (Manual only) and flight commands.
    fn fly_joystick(&mut self, now: f64, input: &[InputEvent]) {
        let view = VehicleView {
            mode: self.station.mode(),
            collective_us: self.station.store.latest_physical(TokenId::Collective),
        };
        for (id, v) in self.joystick.update(now, input, &view) {
            if let Err(e) = self.station.send(id, v) {
                log::debug!("joystick {}: {e}", id.entry().name);
            }
        }
    }

    /// Motor-test outputs never outlive the panel, the window's focus or the link.
    fn motor_test_duty(&mut self, now: f64) {
        if !self.motor_test.consent {
            return;
        }
        let panel_gone = self
            .motor_test_panel_at
            .is_none_or(|t| now - t > MOTOR_TEST_PANEL_TIMEOUT_S);
        if panel_gone {
            self.motor_test
                .reset(&mut self.station, Reset::WindowStopped);
            return;
        }
        if self.station.link_state_at(now) != LinkState::Connected {
            self.motor_test
                .reset(&mut self.station, Reset::Disconnected);
            return;
        }
        self.motor_test.tick(now, &mut self.station);
    }

    /// The window drew the motor-test panel at `now`; without the focus the test stops.
    pub fn motor_test_panel_drawn(&mut self, now: f64, focused: bool) {
        if focused {
            self.motor_test_panel_at = Some(now);
        } else {
            self.motor_test_panel_at = None;
            if self.motor_test.is_active() {
                self.motor_test.reset(&mut self.station, Reset::FocusLost);
            }
        }
    }

    /// The operator left the motor-test panel.
    pub fn motor_test_panel_left(&mut self) {
        self.motor_test_panel_at = None;
        self.motor_test.reset(&mut self.station, Reset::LeftPanel);
    }

    /// Close the link safely: motor test off first.
    pub fn disconnect(&mut self) {
        self.motor_test
            .reset(&mut self.station, Reset::Disconnected);
        self.station.disconnect();
    }
}

/// The core, shared by its thread and the window.
#[derive(Clone)]
pub struct SharedCore(Arc<Mutex<StationCore>>);

impl SharedCore {
    pub fn new(core: StationCore) -> SharedCore {
        SharedCore(Arc::new(Mutex::new(core)))
    }

    /// Lock the core. A panic while it was held (a drawing bug) must not take the kill
    /// and the heartbeats with it: the state is used as it is.
    pub fn lock(&self) -> MutexGuard<'_, StationCore> {
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// Makes the gamepad source on the core thread (gilrs is created where it is polled).
pub type GamepadFactory = Box<dyn FnOnce() -> Result<Box<dyn InputSource>, String> + Send>;

/// The thread that steps the core every [`CORE_PERIOD_S`].
pub struct CoreThread {
    shared: SharedCore,
    stop: Arc<AtomicBool>,
    stalled: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// When the core thread steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// Every [`CORE_PERIOD_S`], and, while a MAVLink bridge is attached, at once
    /// whenever the link or a MAVLink client rings the station's
    /// [`Wake`](crate::wake::Wake): the station's way.
    GridAndEvents,
    /// Every [`CORE_PERIOD_S`] only (the station before issue 31): the baseline the
    /// bridge latency benchmark measures against.
    GridOnly,
}

impl CoreThread {
    /// Start stepping `shared`; `gamepads` (if given) is called once on the thread.
    pub fn spawn(shared: SharedCore, gamepads: Option<GamepadFactory>) -> io::Result<CoreThread> {
        CoreThread::spawn_paced(shared, gamepads, Pacing::GridAndEvents)
    }

    /// [`spawn`](Self::spawn) with the pacing given.
    pub fn spawn_paced(
        shared: SharedCore,
        gamepads: Option<GamepadFactory>,
        pacing: Pacing,
    ) -> io::Result<CoreThread> {
        let stop = Arc::new(AtomicBool::new(false));
        let stalled = Arc::new(AtomicBool::new(false));
        let (sh, st, sl) = (shared.clone(), stop.clone(), stalled.clone());
        let thread = std::thread::Builder::new()
            .name("hexa-core".into())
            .spawn(move || core_thread(sh, gamepads, st, sl, pacing))?;
        Ok(CoreThread {
            shared,
            stop,
            stalled,
            thread: Some(thread),
        })
    }

    pub fn shared(&self) -> &SharedCore {
        &self.shared
    }

    /// Test hook: a stalled core takes no steps (no heartbeats, nothing drained), as if
    /// its thread hung.
    pub fn set_stalled(&self, stalled: bool) {
        self.stalled.store(stalled, Ordering::Release);
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take()
            && t.join().is_err()
        {
            log::error!("the station core thread panicked");
        }
    }
}

impl Drop for CoreThread {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn core_thread(
    shared: SharedCore,
    gamepads: Option<GamepadFactory>,
    stop: Arc<AtomicBool>,
    stalled: Arc<AtomicBool>,
    pacing: Pacing,
) {
    let mut source = gamepads.and_then(|make| match make() {
        Ok(s) => Some(s),
        Err(e) => {
            log::warn!("no gamepad support: {e}");
            shared.lock().gamepad_error = Some(e);
            None
        }
    });
    let period = Duration::from_secs_f64(CORE_PERIOD_S);
    let mut events = Vec::new();
    // The thread's own pacing is wall time; what it stamps is the station clock.
    let mut due = Instant::now();
    while !stop.load(Ordering::Acquire) {
        // Only a MAVLink client needs telemetry sooner than the next grid step (a window
        // draws at most every 16 ms): without a bridge the core keeps to its grid, and
        // costs what it did.
        let mut wake = None;
        if !stalled.load(Ordering::Acquire) {
            events.clear();
            if let Some(s) = source.as_mut() {
                s.poll(&mut events);
            }
            let mut core = shared.lock();
            let now = core.station.clock.now();
            core.step(now, &events);
            // Taken each step: the window replaces the station (a recording opened,
            // back to live), and its doorbell with it.
            if pacing == Pacing::GridAndEvents && core.bridge.is_some() {
                wake = Some(core.station.wake.clone());
            }
        }
        due += period;
        let now = Instant::now();
        if due <= now {
            // Behind (a busy machine): keep the grid, skip what was missed.
            while due <= now {
                due += period;
            }
        }
        // Until the next grid step, the link's telemetry and the MAVLink clients'
        // requests are taken in as they come: a bridge client gets a token within a
        // fraction of a millisecond, not up to a whole period later. What runs on a
        // grid (heartbeats, kill repeats, the Manual stream) fires on its own due
        // times, however many steps come between.
        let Some(wake) = wake else {
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            continue;
        };
        // A flood of rings (a busy link, a client sending as fast as it can) never
        // holds off the grid step: its gamepad poll, its kill chord, its stop check.
        while Instant::now() < due && wake.wait_until(due) {
            if stop.load(Ordering::Acquire) || stalled.load(Ordering::Acquire) {
                break;
            }
            let mut core = shared.lock();
            let now = core.station.clock.now();
            core.step(now, &[]);
        }
    }
}
