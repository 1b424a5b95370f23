//! The vehicle's hardware interfaces, as the simulator wires them: the flight
//! controller's ([`hexa_firmware::hal`]: samples in, PWM and downlink frames out) and the
//! onboard computer's Kinect ([`hexa_onboard::kinect`]). The plant's sensors produce
//! [`Reading`]s; the vehicle hands each to whichever computer it is wired to.

use std::sync::Arc;

pub use hexa_firmware::hal::*;
pub use hexa_onboard::kinect::*;

use crate::clock::Micros;

/// One reading of the plant's sensors.
#[derive(Debug, Clone, PartialEq)]
pub enum Reading {
    /// For the flight controller: an IMU, magnetometer, ultrasonic or battery sample,
    /// or the detection model's camera result (`--camera model`).
    Fc(Sample),
    /// One registered RGB-D frame from the Kinect (`--camera rendered`, the default),
    /// for the onboard computer's vision pipeline. `exposed` is when it was taken; `t`
    /// when it reaches the onboard computer.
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
