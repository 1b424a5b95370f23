//! The Kinect as the onboard computer sees it: registered RGB-D frames and the SDK's
//! skeletons. Its image geometry and pinhole intrinsics are the flight controller's
//! (`hexa_firmware::hal`), because a detection's pixels mean nothing without them.
//!
//! A crate of its own because two sides meet here: in the simulator the plant
//! (`hexa-plant`) produces these frames and skeletons, and the onboard computer
//! (`hexa-onboard`) reads them, as a real Kinect and its SDK would hand them over.
//! Neither side depends on the other; the frames hold heap buffers, so they cannot
//! live in the flight controller's heap-free HAL.

pub use hexa_firmware::hal::{
    CAMERA_CX, CAMERA_CY, FOV_H_DEG, FOV_V_DEG, IMAGE_HEIGHT, IMAGE_WIDTH, camera_fx, camera_fy,
};

/// The registered grid in pixels (`IMAGE_WIDTH` × `IMAGE_HEIGHT`).
pub const FRAME_WIDTH: usize = 640;
pub const FRAME_HEIGHT: usize = 480;
/// Depth the Kinect reports, mm (outside it: 0, no reading).
pub const DEPTH_MIN_MM: u16 = 800;
pub const DEPTH_MAX_MM: u16 = 4000;

/// The skeleton's joints, their names and order: the protocol's, one table for both ends.
pub use hexa_protocol::gesture::{BONES, JOINT_NAMES, JOINTS, joint};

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
