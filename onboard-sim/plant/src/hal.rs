//! The vehicle's hardware interfaces, the whole of what the plant knows of the two
//! computers: the flight controller's ([`hexa_firmware::hal`]: samples in, PWM and
//! downlink frames out) and the onboard computer's Kinect ([`hexa_kinect`]: RGB-D
//! frames and skeletons). The plant is the board side of both, as SITL is a backend of
//! AP_HAL. Its sensors produce [`Reading`]s; the vehicle (`hexa-sim`) hands each to
//! whichever computer it is wired to.

use std::sync::Arc;

pub use hexa_firmware::hal::*;
pub use hexa_kinect::*;

use hexa_firmware::clock::Micros;

/// One reading of the plant's sensors.
#[derive(Debug, Clone, PartialEq)]
pub enum Reading {
    /// For the flight controller: an IMU, magnetometer, ultrasonic or battery sample,
    /// or the detection model's camera result ([`crate::params::CameraMode::Model`]).
    Fc(Sample),
    /// One registered RGB-D frame from the Kinect (`CameraMode::Rendered`, the
    /// default), for the onboard computer's vision pipeline. `exposed` is when it was
    /// taken; `t` when it reaches the onboard computer.
    Frame {
        t: Micros,
        exposed: Micros,
        frame: Arc<RgbdFrame>,
    },
    /// One skeleton frame from the Kinect SDK's body tracker (30 Hz), for the gesture
    /// recogniser.
    Skeleton { t: Micros, frame: SkeletonFrame },
}

impl Reading {
    /// When it was taken (a frame: when it arrives).
    pub fn time(&self) -> Micros {
        match self {
            Reading::Fc(s) => s.time(),
            Reading::Frame { t, .. } | Reading::Skeleton { t, .. } => *t,
        }
    }
}

impl From<Sample> for Reading {
    fn from(s: Sample) -> Reading {
        Reading::Fc(s)
    }
}
