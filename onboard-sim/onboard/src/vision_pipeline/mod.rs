//! The Kinect colour-target pipeline on the flight computer (SPEC §8, thesis ch. 4.1):
//! one RGB-D frame in, the target's pixel centre and distance out.
//!
//! 1. RGB → HSV and the three thresholds, ANDed, in one pass ([`hsv`]) straight into a
//!    mask packed 64 pixels a word;
//! 2. opening then closing, 3×3 square ([`morphology`]);
//! 3. connected components, 8-connectivity; the largest, if above the least area
//!    ([`blobs`]);
//! 4. the mean of the valid depth readings inside it, and its centroid;
//! 5. planar depth of the blob → distance to the sphere's centre along the pixel ray
//!    ([`planar_to_range`]), which is what [`Detection::depth_m`] means.
//!
//! [`Pipeline`] owns every buffer: after the first frame it allocates nothing.

pub mod blobs;
pub mod hsv;
pub mod morphology;
#[cfg(target_arch = "x86_64")]
pub mod threshold_avx2;

pub use hsv::ColourThresholds;

use crate::kinect::{
    CAMERA_CX, CAMERA_CY, DEPTH_MAX_MM, DEPTH_MIN_MM, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame,
    camera_fx, camera_fy,
};
use blobs::Labeller;
use hexa_firmware::hal::Detection;
use morphology::{BitMask, Morphology};

/// The pipeline's settings (defaults: SPEC §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisionConfig {
    pub thresholds: ColourThresholds,
    /// The largest blob counts only if its area is above this, px.
    pub min_area_px: u32,
    /// Radius of the target sphere, m: its visible surface is on average 2r/3 nearer
    /// than its centre.
    pub target_radius_m: f64,
}

impl Default for VisionConfig {
    fn default() -> VisionConfig {
        VisionConfig {
            thresholds: ColourThresholds::default(),
            min_area_px: 500,
            target_radius_m: 0.10,
        }
    }
}

/// What one frame gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisionResult {
    /// The target, or `None`: no blob above the least area, or no valid depth in it.
    pub detection: Option<Detection>,
    /// Area of the largest blob, px (0 when there is none), whether or not it counted.
    pub area_px: u32,
    /// Mean planar depth of the valid readings inside the largest blob, m.
    pub depth_m: Option<f64>,
    /// Largest blob's box: min col, min row, max col, max row (inclusive).
    pub blob_bbox: Option<(u16, u16, u16, u16)>,
    /// Connected components after the morphology.
    pub blobs: u32,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VisionError {
    #[error("frame is {width}×{height}, the pipeline takes {FRAME_WIDTH}×{FRAME_HEIGHT}")]
    WrongSize { width: usize, height: usize },
    #[error("frame buffers hold {rgb} RGB bytes and {depth} depth readings for {width}×{height}")]
    BufferMismatch {
        width: usize,
        height: usize,
        rgb: usize,
        depth: usize,
    },
}

/// The pipeline with its scratch buffers.
#[derive(Debug, Clone)]
pub struct Pipeline {
    cfg: VisionConfig,
    /// The threshold mask, then (in place) the cleaned one the blobs are found in.
    packed: BitMask,
    morphology: Morphology,
    labeller: Labeller,
}

impl Pipeline {
    pub fn new(cfg: VisionConfig) -> Pipeline {
        Pipeline {
            cfg,
            packed: BitMask::default(),
            morphology: Morphology::default(),
            labeller: Labeller::default(),
        }
    }

    pub fn config(&self) -> &VisionConfig {
        &self.cfg
    }

    /// Run the pipeline on one 640×480 frame.
    pub fn process(&mut self, frame: &RgbdFrame) -> Result<VisionResult, VisionError> {
        let (w, h) = (frame.width, frame.height);
        if (w, h) != (FRAME_WIDTH, FRAME_HEIGHT) {
            return Err(VisionError::WrongSize {
                width: w,
                height: h,
            });
        }
        if frame.rgb.len() != w * h * 3 || frame.depth_mm.len() != w * h {
            return Err(VisionError::BufferMismatch {
                width: w,
                height: h,
                rgb: frame.rgb.len(),
                depth: frame.depth_mm.len(),
            });
        }
        hsv::threshold_packed(&frame.rgb, w, h, &self.cfg.thresholds, &mut self.packed);
        self.morphology.open_close(&mut self.packed);
        let blobs = self.labeller.label(&self.packed);
        let count = blobs.len() as u32;
        // The largest; on a tie the first in raster order (deterministic).
        let Some(best) = blobs
            .iter()
            .copied()
            .reduce(|a, b| if b.area > a.area { b } else { a })
        else {
            return Ok(VisionResult {
                detection: None,
                area_px: 0,
                depth_m: None,
                blob_bbox: None,
                blobs: 0,
            });
        };
        let depth_m = self.mean_depth_m(best.root, &frame.depth_mm, w);
        let (px, py) = best.centroid();
        let detection = match depth_m {
            Some(planar) if best.area > self.cfg.min_area_px => Some(Detection {
                px,
                py,
                depth_m: planar_to_range(px, py, planar, self.cfg.target_radius_m),
            }),
            _ => None,
        };
        Ok(VisionResult {
            detection,
            area_px: best.area,
            depth_m,
            blob_bbox: Some(best.bbox),
            blobs: count,
        })
    }

    /// Mean of the readings in DEPTH_MIN ..= DEPTH_MAX over the component's pixels, m.
    fn mean_depth_m(&self, root: u32, depth_mm: &[u16], width: usize) -> Option<f64> {
        let (mut sum, mut n) = (0u64, 0u64);
        for run in self.labeller.runs().iter().filter(|r| r.label == root) {
            let start = usize::from(run.row) * width;
            let row = &depth_mm[start + usize::from(run.start)..=start + usize::from(run.end)];
            for &d in row {
                let valid = (DEPTH_MIN_MM..=DEPTH_MAX_MM).contains(&d);
                sum += u64::from(d) * u64::from(valid);
                n += u64::from(valid);
            }
        }
        (n > 0).then(|| sum as f64 / n as f64 / 1000.0)
    }

    /// The last frame's mask after opening and closing, 255 = set, row-major: what the
    /// blobs were found in (the station's Camera panel). Unpacked only when asked: the
    /// vehicle itself never needs the bytes.
    pub fn mask(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        self.packed.unpack_into(&mut bytes);
        bytes
    }
}

/// Distance from the camera to the sphere's centre, m, from the mean planar depth of
/// its visible surface (a Kinect reports depth along the optical axis, not along the
/// ray). Seen from a distance, the visible cap of a sphere of radius r averaged over
/// its image lies 2r/3 in front of the centre, so the centre's planar depth is
/// `planar_m + 2r/3`; along the pixel ray through (px, py) that is
/// `x·√(1 + ((px − cx)/fx)² + ((py − cy)/fy)²)`.
pub fn planar_to_range(px: f64, py: f64, planar_m: f64, radius_m: f64) -> f64 {
    let x = planar_m + 2.0 * radius_m / 3.0;
    let (a, b) = (
        (px - CAMERA_CX) / camera_fx(),
        (py - CAMERA_CY) / camera_fy(),
    );
    x * (1.0 + a * a + b * b).sqrt()
}
