//! What the vehicle's onboard computer saw and made of it, as one public view: the
//! newest camera frame with its mask and detection, and the newest skeleton with the
//! recogniser's verdict and the operator's cue. A ground station's panels (the embedded
//! simulator's Camera and Gestures panels) read only this, never the recogniser's, the
//! vision pipeline's or the plant's insides, so those can change without the station.

use std::time::Duration;

use hexa_protocol::gesture::{JOINTS, WINDOW_FRAMES};

use crate::clock::Micros;
use crate::fc::FlightController;
use crate::firmware::real::wide;
use crate::onboard::gestures::model::HUMAN_STRIDE;
use crate::onboard::vision::OnboardVision;
use crate::vehicle::Vehicle;

/// The newest frame the onboard computer processed.
#[derive(Debug, Clone, Copy)]
pub struct SeenFrame<'a> {
    /// Frames processed so far, this one included (a view redraws when it changes).
    pub seq: u64,
    pub exposed: Micros,
    pub width: usize,
    pub height: usize,
    /// RGB, 3 bytes a pixel, row-major.
    pub rgb: &'a [u8],
    /// Whether the pipeline ran on it ([`mask`](Self::mask) and the figures below hold
    /// only then); a refused frame (wrong size) did not.
    pub processed: bool,
    /// The target-colour blob's area and bounding box (x0, y0, x1, y1), px.
    pub area_px: u32,
    pub bbox: Option<(u16, u16, u16, u16)>,
    /// The detection: blob centre (px from the left, px from the top) and mean depth, m.
    pub centre_px: Option<(f64, f64)>,
    pub depth_m: Option<f64>,
    /// Wall-clock time of the pipeline on this machine (a diagnostic, never an input of
    /// the simulation).
    pub pipeline: Duration,
    /// Where the mask is made, on demand.
    vision: &'a OnboardVision,
}

impl SeenFrame<'_> {
    /// The frame's colour mask after opening and closing, a byte a pixel (255 = target
    /// colour); all zero for a frame the pipeline refused. Made on demand: a panel that is
    /// not shown costs nothing.
    pub fn mask(&self) -> Vec<u8> {
        if self.processed {
            self.vision.mask()
        } else {
            vec![0; self.width * self.height]
        }
    }
}

/// The recogniser's verdict on the newest window.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenVerdict {
    /// The model's class labels and their probabilities, in the model's order.
    pub classes: Vec<String>,
    pub probabilities: Vec<f64>,
    /// Enough of the window's sampled frames scored human, how many did, and how many
    /// were sampled.
    pub human: bool,
    pub human_frames: usize,
    pub sampled_frames: usize,
}

/// The newest skeleton the tracker reported, and what was made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenSkeleton {
    /// Vehicle time of the frame.
    pub t: Micros,
    /// Each joint in Kinect skeleton space, m; `None` where the tracker lost it.
    pub joints: [Option<[f32; 3]>; JOINTS],
    /// The skeleton-noise fault holds.
    pub noisy: bool,
    /// What the simulated operator is doing now (their cue: "idle", "proceed"…).
    pub operator_cue: &'static str,
    /// `None` before the recogniser's first window, or with no recogniser.
    pub verdict: Option<SeenVerdict>,
}

impl<F: FlightController> Vehicle<F> {
    /// The newest camera frame the onboard computer processed, if any.
    pub fn seen_frame(&self) -> Option<SeenFrame<'_>> {
        let vision = self.onboard().vision();
        let last = vision.last()?;
        let result = last.result.as_ref();
        let detection = result.and_then(|r| r.detection);
        Some(SeenFrame {
            seq: last.seq,
            exposed: last.exposed,
            width: last.frame.width,
            height: last.frame.height,
            rgb: &last.frame.rgb,
            processed: result.is_some(),
            area_px: result.map_or(0, |r| r.area_px),
            bbox: result.and_then(|r| r.blob_bbox),
            centre_px: detection.map(|d| (wide(d.px), wide(d.py))),
            depth_m: detection.map(|d| wide(d.depth_m)),
            pipeline: last.pipeline,
            vision,
        })
    }

    /// The newest skeleton frame the tracker reported, with the recogniser's verdict.
    pub fn seen_skeleton(&self) -> Option<SeenSkeleton> {
        let (t, frame) = self.last_skeleton()?;
        let joints = std::array::from_fn(|j| frame.tracked(j).then_some(frame.joints[j]));
        let verdict = self.onboard().gestures().and_then(|r| {
            let last = r.last.as_ref()?;
            Some(SeenVerdict {
                classes: r.model().network.classes.clone(),
                probabilities: last.probabilities.clone(),
                human: last.human,
                human_frames: last.human_frames,
                sampled_frames: WINDOW_FRAMES.div_ceil(HUMAN_STRIDE),
            })
        });
        let now = self.now().as_secs_f64();
        Some(SeenSkeleton {
            t,
            joints,
            noisy: self.skeleton_noise(),
            operator_cue: self
                .operator()
                .map_or("idle", |o| o.gesture_at(now).label()),
            verdict,
        })
    }
}
