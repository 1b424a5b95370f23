//! What a real Kinect v1 reports of a person: the figures the synthetic operator is
//! drawn from, measured on real Kinect for Windows SDK v1 skeletons of 20 people of the
//! MSRC-12 gesture data set (S. Fothergill, H. M. Mentis, P. Kohli, S. Nowozin,
//! "Instructing people for training gestural interactive systems", CHI 2012). The
//! project keeps only these aggregate numbers, not the recordings; the same figures with
//! their definitions are `skeleton_stats.json` beside the project (`../shared/data/
//! kinect/`), and `tests/operator_figures.rs` measures the generator against that file.
//!
//! Body frame of the figures: origin the centre shoulder, x the person's right
//! (shoulder_left → shoulder_right), y up the torso (hip_center → shoulder_center),
//! z = x × y (behind the person); positions divided by the torso length.

/// A figure and its person-to-person spread (1σ), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub median: f64,
    pub across_persons_sd: f64,
}

const fn s(median: f64, across_persons_sd: f64) -> Spread {
    Spread {
        median,
        across_persons_sd,
    }
}

/// Bone lengths, m: median over all frames and the spread of the per-person medians.
/// Left and right are averaged: the two sides differ by less than their spread.
pub mod bone {
    use super::{Spread, s};
    pub const HIP_CENTER_SPINE: Spread = s(0.076, 0.007);
    pub const SPINE_SHOULDER_CENTER: Spread = s(0.351, 0.018);
    pub const SHOULDER_CENTER_HEAD: Spread = s(0.184, 0.013);
    pub const SHOULDER_CENTER_SHOULDER: Spread = s(0.1965, 0.0095);
    pub const UPPER_ARM: Spread = s(0.2425, 0.012);
    pub const FOREARM: Spread = s(0.225, 0.012);
    pub const WRIST_HAND: Spread = s(0.0785, 0.0115);
    pub const HIP_CENTER_HIP: Spread = s(0.105, 0.006);
    pub const THIGH: Spread = s(0.5035, 0.0535);
    pub const SHANK: Spread = s(0.38, 0.0245);
    pub const ANKLE_FOOT: Spread = s(0.087, 0.0085);
}

/// Shoulder centre to hip centre, m (median).
pub const TORSO_M: f64 = 0.418;

/// Where the SDK puts each joint while a person stands still, body frame over the torso
/// length: mean and SD, for the person's left side (the right is its mirror within the
/// figures' spread) and the centre line.
pub mod idle {
    pub type Figure = ([f64; 3], [f64; 3]);
    pub const SPINE: Figure = ([0.0, -0.836, 0.06], [0.001, 0.002, 0.039]);
    pub const HEAD: Figure = ([0.0, 0.421, -0.099], [0.031, 0.039, 0.039]);
    pub const SHOULDER: Figure = ([-0.3805, -0.271, 0.022], [0.026, 0.031, 0.031]);
    pub const ELBOW: Figure = ([-0.5175, -0.8265, 0.0495], [0.097, 0.176, 0.075]);
    pub const WRIST: Figure = ([-0.5125, -1.292, -0.0985], [0.197, 0.338, 0.117]);
    pub const HAND: Figure = ([-0.4985, -1.4435, -0.1375], [0.237, 0.396, 0.136]);
    pub const HIP: Figure = ([-0.171, -1.172, -0.0055], [0.011, 0.012, 0.006]);
    pub const KNEE: Figure = ([-0.236, -2.289, 0.196], [0.081, 0.115, 0.091]);
    pub const ANKLE: Figure = ([-0.2685, -3.137, 0.3355], [0.123, 0.175, 0.144]);
    pub const FOOT: Figure = ([-0.3155, -3.286, 0.2385], [0.153, 0.187, 0.164]);
}

/// Where people stood: hip centre in Kinect space, m (mean, SD).
pub const HIP_CENTER_SENSOR_MEAN_M: [f64; 3] = [0.011, 0.143, 2.844];
pub const HIP_CENTER_SENSOR_SD_M: [f64; 3] = [0.112, 0.096, 0.189];
/// The lower foot's y, m (median, 5th and 95th percentiles): the floor, so the sensor
/// stood about this far above it.
pub const LOWEST_FOOT_Y_M: [f64; 3] = [-0.839, -1.067, -0.789];

/// Lean of the torso towards the sensor, sideways lean, and the shoulder line's turn
/// away from facing the sensor, degrees: median, 5th and 95th percentiles.
pub const TORSO_PITCH_DEG: [f64; 3] = [3.25, -2.43, 7.56];
pub const TORSO_ROLL_DEG: [f64; 3] = [0.47, -1.85, 3.27];
pub const SHOULDER_YAW_DEG: [f64; 3] = [-0.4, -12.16, 8.3];

/// The tracker's jitter on a person standing still: SD of each joint's second
/// difference frame to frame, x y z, m; in the SDK's joint order (`hal::JOINT_NAMES`).
pub const IDLE_JITTER_SECOND_DIFFERENCE_SD_M: [[f64; 3]; 20] = [
    [0.0002, 0.0003, 0.0005],
    [0.0002, 0.0003, 0.0005],
    [0.0005, 0.0005, 0.0008],
    [0.0008, 0.0009, 0.0012],
    [0.0004, 0.0005, 0.0006],
    [0.0004, 0.0011, 0.0008],
    [0.0012, 0.0026, 0.0018],
    [0.0015, 0.0063, 0.0026],
    [0.0005, 0.0004, 0.0007],
    [0.0004, 0.0010, 0.0008],
    [0.0019, 0.0042, 0.0028],
    [0.0020, 0.0108, 0.0042],
    [0.0003, 0.0004, 0.0006],
    [0.0004, 0.0017, 0.0009],
    [0.0011, 0.0025, 0.0022],
    [0.0043, 0.0049, 0.0090],
    [0.0003, 0.0004, 0.0006],
    [0.0004, 0.0013, 0.0008],
    [0.0012, 0.0024, 0.0017],
    [0.0045, 0.0052, 0.0086],
];

/// A normal SD from a 5th–95th percentile range (±1.645σ).
pub fn sd_of_p5_p95(p: [f64; 3]) -> f64 {
    (p[2] - p[1]) / (2.0 * 1.645)
}
