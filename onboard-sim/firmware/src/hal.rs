//! The flight controller's hardware interface: what its drivers deliver and what it
//! writes. Samples carry raw sensor units and the time they were taken, as the drivers
//! on the real vehicle deliver them; the onboard computer's results (a detection, a
//! gesture) arrive the same way, as typed samples. Nothing else crosses into the
//! firmware: on hardware this is where the sensor drivers and the serial link to the
//! onboard computer end (docs/VEHICLE.md, "The HAL boundary").

use hexa_protocol::gesture::GestureClass;

use crate::clock::Micros;
use crate::real::{self as math, Real};

/// Which of the two MPU9250 boards a reading came from.
pub type Board = u8;

/// One sensor reading, stamped with the time it was taken. Small and `Copy`: the
/// camera's pixels stay on the onboard computer, which sends only what it found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// Angular rate, body frame, °/s (MPU9250, ±250 °/s).
    Gyro {
        t: Micros,
        board: Board,
        dps: [Real; 3],
    },
    /// Specific force, body frame, g (MPU9250, ±2 g; reads −1 on z at rest, level).
    Accel {
        t: Micros,
        board: Board,
        g: [Real; 3],
    },
    /// Magnetic field, body frame, raw HMC5883L counts (hard iron included).
    Mag { t: Micros, counts: [Real; 3] },
    /// PING ultrasonic: range along body z in metres, `None` when there is no echo.
    Ultrasonic { t: Micros, range_m: Option<Real> },
    /// Kinect target detection from the detection model (`--camera model`): what the
    /// vision pipeline would have reported, without the pixels. `exposed` is when the
    /// frame was taken; the sample arrives later (latency). `None`: no target in the
    /// frame. `area_px` is the chosen blob's area (0: no blob), reported to the station
    /// whether or not a detection came of it (a blob without valid depth is not one).
    Camera {
        t: Micros,
        exposed: Micros,
        detection: Option<Detection>,
        area_px: u32,
    },
    /// Battery cell voltages through the divider, volts.
    Battery { t: Micros, cells: [Real; 6] },
    /// What the onboard computer's gesture recogniser made of the last skeleton
    /// window (SPEC §9): it sends one per evaluated window, and the firmware turns a
    /// recognised gesture into a state-machine input itself.
    Gesture { t: Micros, report: GestureReport },
}

impl Sample {
    pub fn time(&self) -> Micros {
        match *self {
            Sample::Gyro { t, .. }
            | Sample::Accel { t, .. }
            | Sample::Mag { t, .. }
            | Sample::Ultrasonic { t, .. }
            | Sample::Camera { t, .. }
            | Sample::Battery { t, .. }
            | Sample::Gesture { t, .. } => t,
        }
    }
}

/// What the vision computer reports for the tracked blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Blob centre, pixels from the left (0 … 640).
    pub px: Real,
    /// Blob centre, pixels from the top (0 … 480).
    pub py: Real,
    /// Mean depth over the blob: distance to the target, metres.
    pub depth_m: Real,
}

/// The gesture recogniser's verdict on one window of skeleton frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GestureVerdict {
    /// The human/noise filter took the window for a person.
    pub human: bool,
    /// The network's class, if it is one of the dictionary's (`None`: another label).
    pub class: Option<GestureClass>,
    /// Its softmax probability, 0 … 1.
    pub confidence: Real,
}

/// What the onboard computer reports after a skeleton window.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GestureReport {
    /// The last window's verdict (`None`: none since the person was lost or the window
    /// started afresh).
    pub verdict: Option<GestureVerdict>,
    /// A gesture held long enough to count (the recogniser's debounce): the firmware
    /// maps it to an input for the state it is in.
    pub recognised: Option<GestureClass>,
}

/// Kinect image geometry (SPEC §5, §8).
pub const IMAGE_WIDTH: Real = 640.0;
pub const IMAGE_HEIGHT: Real = 480.0;
pub const FOV_H_DEG: Real = 62.0;
pub const FOV_V_DEG: Real = 49.0;
/// Pinhole intrinsics of the Kinect's registered grid (SPEC §8): a point (x forward,
/// y right, z down, camera = body frame) lands at u = CX + FX·y/x, v = CY + FY·z/x,
/// pixel (col, row) covering [col, col+1) × [row, row+1).
pub fn camera_fx() -> Real {
    (IMAGE_WIDTH / 2.0) / math::tan((FOV_H_DEG / 2.0).to_radians())
}
pub fn camera_fy() -> Real {
    (IMAGE_HEIGHT / 2.0) / math::tan((FOV_V_DEG / 2.0).to_radians())
}
pub const CAMERA_CX: Real = IMAGE_WIDTH / 2.0;
pub const CAMERA_CY: Real = IMAGE_HEIGHT / 2.0;

/// HMC5883L at its default gain: 1090 LSB per gauss, i.e. µT per count.
pub const MAG_UT_PER_COUNT: Real = 100.0 / 1090.0;

/// The sensor's measuring range, per axis: readings beyond it are clipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRange {
    pub gyro_dps: Real,
    pub accel_g: Real,
}

impl SensorRange {
    /// No known limit (recordings whose sensor is not known).
    pub const UNLIMITED: SensorRange = SensorRange {
        gyro_dps: Real::INFINITY,
        accel_g: Real::INFINITY,
    };
}

/// The MPU9250s' measuring range as the thesis sets them up: ±250 °/s, ±2 g.
pub const IMU_RANGE: SensorRange = SensorRange {
    gyro_dps: 250.0,
    accel_g: 2.0,
};

/// Motor outputs the firmware writes, µs (1000 = stop).
pub type Pwm = [u16; 6];

pub const PWM_OFF: Pwm = [1000; 6];

/// One encoded token waiting for the UART (never split, never interleaved).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame {
    bytes: [u8; hexa_protocol::MAX_TOKEN_LEN],
    len: u8,
}

impl Frame {
    /// Encode a downlink token; `None` if the dictionary refuses it.
    pub fn downlink(id: hexa_protocol::TokenId, value: i32, checksum: bool) -> Option<Frame> {
        let mut bytes = [0u8; hexa_protocol::MAX_TOKEN_LEN];
        let n = hexa_protocol::encode(
            hexa_protocol::Link::Downlink,
            id,
            value,
            checksum,
            &mut bytes,
        )
        .ok()?;
        Some(Frame {
            bytes,
            len: n as u8,
        })
    }

    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }

    /// Whether this frame carries `id` (downlink frames start `[KC`).
    pub fn carries(&self, id: hexa_protocol::TokenId) -> bool {
        let e = id.entry();
        self.bytes[1] == e.kind && self.bytes[2] == e.channel
    }
}
