//! The vehicle's onboard computer (SPEC §8–9): the Kinect's frames through the
//! colour-target pipeline ([`vision`], [`vision_pipeline`]) and its skeletons through
//! the gesture recogniser ([`gestures`]). It runs with `std` and SIMD, as the thesis's
//! companion computer did, and talks to the flight controller only in the flight
//! controller's own typed samples: a `Sample::Camera` detection per frame, a
//! `Sample::Gesture` report per skeleton window. [`OnboardComputer`] is the whole of
//! it as the vehicle wires it.

pub mod gestures;
pub mod vision;
pub mod vision_pipeline;

/// The Kinect's frames and skeletons: their own crate, shared with the plant that
/// produces them in the simulator (the plant does not depend on this crate).
pub use hexa_kinect as kinect;

use hexa_firmware::clock::Micros;
use hexa_firmware::hal::{GestureReport, GestureVerdict, Sample};
use hexa_protocol::gesture::GestureClass;
use nalgebra::Matrix3;

use gestures::{GestureModel, Recogniser};
use kinect::{RgbdFrame, SkeletonFrame};
use vision::OnboardVision;

/// The onboard computer: vision always, gestures once a model is loaded.
#[derive(Debug, Clone)]
pub struct OnboardComputer {
    vision: OnboardVision,
    gestures: Option<Box<Recogniser>>,
}

impl Default for OnboardComputer {
    fn default() -> OnboardComputer {
        OnboardComputer::new()
    }
}

impl OnboardComputer {
    pub fn new() -> OnboardComputer {
        OnboardComputer {
            // SPEC §8's thresholds and least area; the thesis's 0.20 m target.
            vision: OnboardVision::new(Default::default()),
            gestures: None,
        }
    }

    /// A frame reached the onboard computer at `t`: what the flight controller is told.
    pub fn on_frame(
        &mut self,
        t: Micros,
        exposed: Micros,
        frame: &std::sync::Arc<RgbdFrame>,
    ) -> Sample {
        let (detection, area_px) = self.vision.on_frame(exposed, frame);
        Sample::Camera {
            t,
            exposed,
            detection,
            area_px,
        }
    }

    /// A skeleton frame taken at `t`, levelled with the flight controller's attitude
    /// estimate (body → NED): the report for the flight controller, once a window has
    /// been judged. `None` while gestures are off or between windows.
    pub fn on_skeleton(
        &mut self,
        t: Micros,
        frame: &SkeletonFrame,
        attitude: &Matrix3<f64>,
    ) -> Option<Sample> {
        let r = self.gestures.as_mut()?;
        let windows = r.counters.windows;
        let had_verdict = r.last.is_some();
        let frame = gestures::features::level(frame, attitude);
        let recognised = r
            .on_frame(t.as_secs_f64(), frame)
            .and_then(GestureClass::from_label);
        // Report when a window was judged, or when the last verdict was withdrawn (a
        // gap in the frames): otherwise the flight controller already knows.
        if r.counters.windows == windows && had_verdict == r.last.is_some() {
            return None;
        }
        let verdict = r.last.as_ref().map(|v| GestureVerdict {
            human: v.human,
            class: GestureClass::from_label(r.model().label(v.class)),
            confidence: v.confidence,
        });
        Some(Sample::Gesture {
            t,
            report: GestureReport {
                verdict,
                recognised,
            },
        })
    }

    /// The vision pipeline: the newest frame and what it found.
    pub fn vision(&self) -> &OnboardVision {
        &self.vision
    }

    /// Recognise gestures with `model` from now on (`None`: stop).
    pub fn set_gesture_model(&mut self, model: Option<GestureModel>) {
        self.gestures = model.map(|m| Box::new(Recogniser::new(m)));
    }

    pub fn gestures(&self) -> Option<&Recogniser> {
        self.gestures.as_deref()
    }
}
