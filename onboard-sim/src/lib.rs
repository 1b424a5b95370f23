//! The simulated Hexa hexacopter.
//!
//! - [`firmware`] is what runs on the vehicle's microcontrollers: it receives sensor
//!   samples ([`hal::Sample`]) stamped with the time, and writes six PWM values. It never
//!   reads plant state.
//! - [`plant`] is the world: rigid body, motors, battery, floor, target, and the sensors
//!   that turn the world into samples.
//! - [`vehicle::Vehicle`] joins the two at 1 kHz off a [`clock::SimClock`]; the seeded
//!   RNG makes a run bit-for-bit repeatable.
//!
//! The only types that cross the line are in [`hal`].

pub mod clock;
pub mod faults;
pub mod firmware;
pub mod fixed;
pub mod frames_io;
pub mod gesture_stream;
pub mod hal;
pub mod imu_eval;
pub mod link_config;
pub mod params;
pub mod plant;
pub mod script;
pub mod skeleton_csv;
pub mod skeleton_recording;
pub mod transport;
pub mod uart;
pub mod vehicle;

pub use link_config::LinkConfig;
pub use params::{ParamError, VehicleConfig};
pub use vehicle::Vehicle;
