//! The simulated Hexa hexacopter.
//!
//! - [`firmware`] (the `hexa-firmware` crate) is what runs on the flight controller: it
//!   receives sensor samples ([`hal::Sample`]) stamped with the time, and writes six PWM
//!   values. It cannot read plant state: it does not depend on this crate.
//! - [`onboard`] (the `hexa-onboard` crate) is the onboard computer: vision and gestures,
//!   talking to the flight controller in the same samples.
//! - [`plant`] (the `hexa-plant` crate) is the world: rigid body, motors, battery,
//!   floor, target, camera, operator, and the sensors that turn the world into
//!   [`hal::Reading`]s. It knows the two computers only through their hardware
//!   interfaces ([`hal`]) and nothing of this crate: its parameters are its own
//!   ([`params`] re-exports them), the file formats convert its types.
//! - [`vehicle::Vehicle`] joins them at 1 kHz off a [`clock::SimClock`]; the seeded
//!   RNG makes a run bit-for-bit repeatable. Its flight controller is the firmware in
//!   this process, or the `hexa-fc` image in QEMU ([`pil`]).
//! - [`seen`] is what the onboard computer saw and made of it, one public view for a
//!   station's panels (camera frame and mask, skeleton, verdict, the operator's cue).

pub mod clock;
pub mod faults;
pub mod fc;
pub mod fixed;
pub mod frames_io;
pub mod gesture_stream;
pub mod imu_eval;
pub mod params;
pub mod pil;
pub mod script;
pub mod seen;
pub mod skeleton_csv;
pub mod skeleton_recording;
pub mod transport;
pub mod vehicle;

pub use hexa_firmware as firmware;
pub use hexa_firmware::LinkConfig;
pub use hexa_onboard as onboard;
pub use hexa_plant as plant;
/// The vehicle's hardware interfaces as the plant drives them: the flight controller's
/// HAL, the Kinect's frames and skeletons, and the plant's [`hal::Reading`].
pub use hexa_plant::hal;
pub use params::{ParamError, ParamErrors, VehicleConfig};
pub use vehicle::Vehicle;
