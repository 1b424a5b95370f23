//! Camera frames from the embedded simulator, for the Camera panel. Data flow one way:
//! the simulator's renderer and vision pipeline publish a [`CameraSnapshot`] into the
//! [`CameraFeed`]'s slot, and the window draws whatever is newest (a slow window skips
//! frames, it never queues them). Scene-fault requests go the other way as a short
//! queue the producer drains: a [`crate::feed::Feed`], as the operator's skeletons. A
//! real vehicle keeps its pixels on board: the station then has no feed and the panel
//! shows only the vision tokens.

use std::sync::Arc;

use crate::feed::Feed;

/// One camera frame and what the vision pipeline made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraSnapshot {
    pub width: u32,
    pub height: u32,
    /// Row-major RGB, 8 bit, `width × height × 3` bytes.
    pub rgb: Arc<[u8]>,
    /// The threshold mask after the morphology, `width × height` bytes, 0 = not target.
    pub mask: Arc<[u8]>,
    /// The chosen blob's bounding box: min x, min y, max x, max y (pixels, inclusive).
    pub bbox: Option<[u16; 4]>,
    /// The blob's centre, pixels from the top-left corner.
    pub centre_px: Option<[f32; 2]>,
    /// The distance the pipeline took from the depth image, m.
    pub depth_m: Option<f32>,
    /// The chosen blob's area, px (0: no blob).
    pub area_px: u32,
    /// Pipeline time for this frame, ms.
    pub pipeline_ms: f32,
    /// Vehicle time of the exposure, s.
    pub t: f64,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SnapshotError {
    #[error("RGB has {got} bytes, a {width}×{height} frame needs {want}")]
    Rgb {
        width: u32,
        height: u32,
        got: usize,
        want: usize,
    },
    #[error("mask has {got} bytes, a {width}×{height} frame needs {want}")]
    Mask {
        width: u32,
        height: u32,
        got: usize,
        want: usize,
    },
}

impl CameraSnapshot {
    /// A frame of `width × height` with no blob found yet; the sizes are checked.
    pub fn new(
        width: u32,
        height: u32,
        rgb: Arc<[u8]>,
        mask: Arc<[u8]>,
        t: f64,
    ) -> Result<CameraSnapshot, SnapshotError> {
        let pixels = width as usize * height as usize;
        if rgb.len() != pixels * 3 {
            return Err(SnapshotError::Rgb {
                width,
                height,
                got: rgb.len(),
                want: pixels * 3,
            });
        }
        if mask.len() != pixels {
            return Err(SnapshotError::Mask {
                width,
                height,
                got: mask.len(),
                want: pixels,
            });
        }
        Ok(CameraSnapshot {
            width,
            height,
            rgb,
            mask,
            bbox: None,
            centre_px: None,
            depth_m: None,
            area_px: 0,
            pipeline_ms: 0.0,
            t,
        })
    }
}

/// The renderer's scene faults, as `onboard-sim/src/faults.rs` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneFault {
    Lighting,
    Distractor,
    CameraNoise,
    TargetOccluded,
}

impl SceneFault {
    pub const ALL: [SceneFault; 4] = [
        SceneFault::Lighting,
        SceneFault::Distractor,
        SceneFault::CameraNoise,
        SceneFault::TargetOccluded,
    ];

    /// The fault's name on the vehicle's fault path (`--fault NAME=VALUE`): the panel's
    /// hover says how to set the same fault from the command line.
    pub const fn name(self) -> &'static str {
        match self {
            SceneFault::Lighting => "lighting",
            SceneFault::Distractor => "distractor",
            SceneFault::CameraNoise => "camera-noise",
            SceneFault::TargetOccluded => "target-occluded",
        }
    }

    /// The value the toggle sends: on is a clearly visible fault (half the light,
    /// a red distractor, three times the noise, the target hidden until the toggle is
    /// turned off: a day is the vehicle's "for seconds" as good as for ever), off the
    /// clean scene.
    pub const fn value(self, on: bool) -> f64 {
        match (self, on) {
            (SceneFault::Lighting, true) => 0.5,
            (SceneFault::Lighting, false) => 1.0,
            (SceneFault::CameraNoise, true) => 3.0,
            (SceneFault::CameraNoise, false) => 1.0,
            (SceneFault::Distractor, true) => 1.0,
            (SceneFault::TargetOccluded, true) => 86_400.0,
            (SceneFault::Distractor | SceneFault::TargetOccluded, false) => 0.0,
        }
    }

    /// What the toggle says.
    pub const fn label(self) -> &'static str {
        match self {
            SceneFault::Lighting => "Dim lighting",
            SceneFault::Distractor => "Red distractor",
            SceneFault::CameraNoise => "Camera noise ×3",
            SceneFault::TargetOccluded => "Target occluded",
        }
    }
}

/// A scene fault the operator switched on or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaultRequest {
    pub fault: SceneFault,
    pub on: bool,
}

/// The shared slot between the simulator (producer) and the Camera panel (view):
/// frames one way, scene-fault requests the other.
pub type CameraFeed = Feed<CameraSnapshot, FaultRequest>;

impl CameraFeed {
    /// View: ask the producer to set a scene fault.
    pub fn request_fault(&self, fault: SceneFault, on: bool) {
        self.request(FaultRequest { fault, on });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(t: f64) -> CameraSnapshot {
        CameraSnapshot::new(4, 2, vec![0u8; 24].into(), vec![0u8; 8].into(), t).expect("consistent")
    }

    #[test]
    fn sizes_are_checked() {
        let bad = CameraSnapshot::new(4, 2, vec![0u8; 23].into(), vec![0u8; 8].into(), 0.0);
        assert!(matches!(bad, Err(SnapshotError::Rgb { want: 24, .. })));
        let bad = CameraSnapshot::new(4, 2, vec![0u8; 24].into(), vec![0u8; 7].into(), 0.0);
        assert!(matches!(bad, Err(SnapshotError::Mask { want: 8, .. })));
    }

    #[test]
    fn the_view_sees_the_newest_frame_with_a_new_sequence_number() {
        let feed = CameraFeed::new();
        assert!(feed.latest().is_none());
        let producer = feed.clone();
        assert_eq!(producer.publish(frame(1.0)), 1);
        assert_eq!(producer.publish(frame(2.0)), 2);
        let (seq, s) = feed.latest().expect("a frame");
        assert_eq!((seq, s.t), (2, 2.0));
    }

    #[test]
    fn fault_requests_reach_the_producer_once_in_order() {
        let feed = CameraFeed::new();
        feed.request_fault(SceneFault::Lighting, true);
        feed.request_fault(SceneFault::Lighting, false);
        let got = feed.take_requests();
        assert_eq!(
            got,
            vec![
                FaultRequest {
                    fault: SceneFault::Lighting,
                    on: true
                },
                FaultRequest {
                    fault: SceneFault::Lighting,
                    on: false
                }
            ]
        );
        assert!(feed.take_requests().is_empty());
    }
}
