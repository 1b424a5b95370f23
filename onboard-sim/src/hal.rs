//! The hardware interface: the only types that cross the line between plant and
//! firmware. Samples carry raw sensor units and the time they were taken, as the
//! drivers on the real vehicle deliver them.

use std::sync::Arc;

use crate::clock::Micros;

/// Which of the two MPU9250 boards a reading came from.
pub type Board = u8;

/// One sensor reading, stamped with the time it was taken. Not `Copy`: a camera frame
/// is shared (`Arc`), never copied, between the camera and the onboard computer.
#[derive(Debug, Clone, PartialEq)]
pub enum Sample {
    /// Angular rate, body frame, °/s (MPU9250, ±250 °/s).
    Gyro {
        t: Micros,
        board: Board,
        dps: [f64; 3],
    },
    /// Specific force, body frame, g (MPU9250, ±2 g; reads −1 on z at rest, level).
    Accel {
        t: Micros,
        board: Board,
        g: [f64; 3],
    },
    /// Magnetic field, body frame, raw HMC5883L counts (hard iron included).
    Mag { t: Micros, counts: [f64; 3] },
    /// PING ultrasonic: range along body z in metres, `None` when there is no echo.
    Ultrasonic { t: Micros, range_m: Option<f64> },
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
    /// One registered RGB-D frame from the Kinect (`--camera rendered`, the default):
    /// the onboard computer runs the vision pipeline on it. `exposed` as for `Camera`;
    /// `t` is when the frame reaches the onboard computer.
    Frame {
        t: Micros,
        exposed: Micros,
        frame: Arc<RgbdFrame>,
    },
    /// Battery cell voltages through the divider, volts.
    Battery { t: Micros, cells: [f64; 6] },
    /// One skeleton frame from the Kinect SDK's body tracker (30 Hz).
    Skeleton { t: Micros, frame: SkeletonFrame },
}

impl Sample {
    pub fn time(&self) -> Micros {
        match *self {
            Sample::Gyro { t, .. }
            | Sample::Accel { t, .. }
            | Sample::Mag { t, .. }
            | Sample::Ultrasonic { t, .. }
            | Sample::Camera { t, .. }
            | Sample::Frame { t, .. }
            | Sample::Battery { t, .. }
            | Sample::Skeleton { t, .. } => t,
        }
    }
}

/// What the vision computer reports for the tracked blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Blob centre, pixels from the left (0 … 640).
    pub px: f64,
    /// Blob centre, pixels from the top (0 … 480).
    pub py: f64,
    /// Mean depth over the blob: distance to the target, metres.
    pub depth_m: f64,
}

/// Joints of a Kinect SDK v1 skeleton, in the SDK's order (SPEC §9).
pub const JOINT_NAMES: [&str; JOINTS] = [
    "hip_center",
    "spine",
    "shoulder_center",
    "head",
    "shoulder_left",
    "elbow_left",
    "wrist_left",
    "hand_left",
    "shoulder_right",
    "elbow_right",
    "wrist_right",
    "hand_right",
    "hip_left",
    "knee_left",
    "ankle_left",
    "foot_left",
    "hip_right",
    "knee_right",
    "ankle_right",
    "foot_right",
];
pub const JOINTS: usize = 20;

/// Index of each joint in [`SkeletonFrame::joints`].
pub mod joint {
    pub const HIP_CENTER: usize = 0;
    pub const SPINE: usize = 1;
    pub const SHOULDER_CENTER: usize = 2;
    pub const HEAD: usize = 3;
    pub const SHOULDER_LEFT: usize = 4;
    pub const ELBOW_LEFT: usize = 5;
    pub const WRIST_LEFT: usize = 6;
    pub const HAND_LEFT: usize = 7;
    pub const SHOULDER_RIGHT: usize = 8;
    pub const ELBOW_RIGHT: usize = 9;
    pub const WRIST_RIGHT: usize = 10;
    pub const HAND_RIGHT: usize = 11;
    pub const HIP_LEFT: usize = 12;
    pub const KNEE_LEFT: usize = 13;
    pub const ANKLE_LEFT: usize = 14;
    pub const FOOT_LEFT: usize = 15;
    pub const HIP_RIGHT: usize = 16;
    pub const KNEE_RIGHT: usize = 17;
    pub const ANKLE_RIGHT: usize = 18;
    pub const FOOT_RIGHT: usize = 19;
}

/// Skeleton frames arrive at this rate, Hz.
pub const SKELETON_RATE_HZ: f64 = 30.0;

/// One skeleton as the SDK reports it: joint positions in Kinect skeleton space,
/// metres (y up, z away from the sensor, x to the sensor's left). A joint the
/// tracker lost reads (0, 0, 0), as the SDK reports `NotTracked`. `f32` as the SDK
/// delivers them (and it keeps [`Sample`] small).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkeletonFrame {
    pub joints: [[f32; 3]; JOINTS],
}

/// A point in Kinect skeleton space as body axes (x along the optical axis, y to the
/// image's right, z down; SPEC §8): the camera sits on the body's axes.
pub fn kinect_to_body(p: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(p.z, -p.x, -p.y)
}

/// The inverse of [`kinect_to_body`].
pub fn body_to_kinect(b: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(-b.y, -b.z, b.x)
}

impl SkeletonFrame {
    /// Whether joint `j` was tracked (a lost joint reads exactly zero).
    pub fn tracked(&self, j: usize) -> bool {
        self.joints
            .get(j)
            .is_some_and(|p| p.iter().any(|&c| c != 0.0))
    }
}

/// Kinect image geometry (SPEC §5, §8).
pub const IMAGE_WIDTH: f64 = 640.0;
pub const IMAGE_HEIGHT: f64 = 480.0;
pub const FOV_H_DEG: f64 = 62.0;
pub const FOV_V_DEG: f64 = 49.0;
/// The same grid in pixels.
pub const FRAME_WIDTH: usize = 640;
pub const FRAME_HEIGHT: usize = 480;
/// Depth the Kinect reports, mm (outside it: 0, no reading).
pub const DEPTH_MIN_MM: u16 = 800;
pub const DEPTH_MAX_MM: u16 = 4000;

/// Pinhole intrinsics of the Kinect's registered grid (SPEC §8): a point (x forward,
/// y right, z down, camera = body frame) lands at u = CX + FX·y/x, v = CY + FY·z/x,
/// pixel (col, row) covering [col, col+1) × [row, row+1).
pub fn camera_fx() -> f64 {
    (IMAGE_WIDTH / 2.0) / (FOV_H_DEG / 2.0).to_radians().tan()
}
pub fn camera_fy() -> f64 {
    (IMAGE_HEIGHT / 2.0) / (FOV_V_DEG / 2.0).to_radians().tan()
}
pub const CAMERA_CX: f64 = IMAGE_WIDTH / 2.0;
pub const CAMERA_CY: f64 = IMAGE_HEIGHT / 2.0;

/// One registered RGB-D frame as the Kinect delivers it: 8-bit RGB, row-major from the
/// top-left, 3 bytes a pixel; depth in mm on the same grid, 0 = no reading.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbdFrame {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
    pub depth_mm: Vec<u16>,
}

impl RgbdFrame {
    /// A black frame with no depth, `width` × `height`.
    pub fn blank(width: usize, height: usize) -> RgbdFrame {
        RgbdFrame {
            width,
            height,
            rgb: vec![0; width * height * 3],
            depth_mm: vec![0; width * height],
        }
    }

    /// A black 640×480 frame.
    pub fn kinect() -> RgbdFrame {
        RgbdFrame::blank(FRAME_WIDTH, FRAME_HEIGHT)
    }
}

/// HMC5883L at its default gain: 1090 LSB per gauss, i.e. µT per count.
pub const MAG_UT_PER_COUNT: f64 = 100.0 / 1090.0;

/// The sensor's measuring range, per axis: readings beyond it are clipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRange {
    pub gyro_dps: f64,
    pub accel_g: f64,
}

impl SensorRange {
    /// No known limit (recordings whose sensor is not known).
    pub const UNLIMITED: SensorRange = SensorRange {
        gyro_dps: f64::INFINITY,
        accel_g: f64::INFINITY,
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
