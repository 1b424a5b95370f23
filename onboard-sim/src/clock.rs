//! Simulated time. Everything that happens in the vehicle is scheduled off a clock that
//! is passed in, never off the wall clock, so a seeded run is repeatable. [`Micros`] and
//! [`Rate`] are the firmware's (`hexa_firmware::clock`): the simulator keeps time in the
//! same units as the flight controller.

pub use hexa_firmware::clock::{Micros, Rate};

/// The simulation clock: advanced only by its owner.
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    now: Micros,
}

impl SimClock {
    pub fn new() -> SimClock {
        SimClock::default()
    }

    pub fn now(&self) -> Micros {
        self.now
    }

    pub fn advance(&mut self, us: u64) {
        self.now = Micros(self.now.0 + us);
    }
}
