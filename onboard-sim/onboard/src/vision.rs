//! The onboard computer's half of the camera (SPEC §8, thesis ch. 4.1): each RGB-D
//! frame through the vision pipeline, and what it found handed to the controller as a
//! detection, the same input the detection model gives (`--camera model`). The last
//! frame and its result stay here for the station's Camera panel (embedded simulator
//! only: a real vehicle keeps its pixels on board).

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::vision_pipeline::{Pipeline, VisionConfig, VisionResult};
use hexa_firmware::clock::Micros;
use hexa_firmware::hal::Detection;

use crate::kinect::RgbdFrame;

/// One frame as the onboard computer processed it.
#[derive(Debug, Clone)]
pub struct ProcessedFrame {
    /// Frames processed so far, this one included (a view redraws when it changes).
    pub seq: u64,
    pub exposed: Micros,
    pub frame: Arc<RgbdFrame>,
    /// `None` if the frame was refused (wrong size or buffers).
    pub result: Option<VisionResult>,
    /// Wall-clock time of the pipeline on this machine: a diagnostic for the station,
    /// never an input of the simulation (a seeded run stays repeatable).
    pub pipeline: Duration,
}

#[derive(Debug, Clone)]
pub struct OnboardVision {
    pipeline: Pipeline,
    last: Option<ProcessedFrame>,
    frames: u64,
    refused: u64,
}

impl OnboardVision {
    pub fn new(cfg: VisionConfig) -> OnboardVision {
        OnboardVision {
            pipeline: Pipeline::new(cfg),
            last: None,
            frames: 0,
            refused: 0,
        }
    }

    /// Run the pipeline on `frame`: the detection and the largest blob's area, as the
    /// controller takes them. A frame the pipeline refuses gives no detection (the
    /// vision-lost path), and is counted.
    pub fn on_frame(
        &mut self,
        exposed: Micros,
        frame: &Arc<RgbdFrame>,
    ) -> (Option<Detection>, u32) {
        let start = Instant::now();
        let result = match self.pipeline.process(frame) {
            Ok(r) => Some(r),
            Err(e) => {
                if self.refused == 0 {
                    log::warn!("vision: frame refused: {e}");
                }
                self.refused += 1;
                None
            }
        };
        self.frames += 1;
        self.last = Some(ProcessedFrame {
            seq: self.frames,
            exposed,
            frame: Arc::clone(frame),
            result,
            pipeline: start.elapsed(),
        });
        result.map_or((None, 0), |r| (r.detection, r.area_px))
    }

    /// The newest frame processed, with its result.
    pub fn last(&self) -> Option<&ProcessedFrame> {
        self.last.as_ref()
    }

    /// The newest frame's mask after opening and closing (255 = target colour).
    pub fn mask(&self) -> Vec<u8> {
        self.pipeline.mask()
    }

    /// Frames refused so far (wrong size or buffers).
    pub fn refused(&self) -> u64 {
        self.refused
    }
}
