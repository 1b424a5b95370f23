//! A skeleton recording through the vehicle's recogniser exactly as in flight (SPEC §9,
//! `hexa-sim gestures stream`): the inputs it would fire, and when.

use hexa_protocol::gesture::GestureClass;

use crate::hal::SkeletonFrame;
use hexa_onboard::gestures::GestureModel;
use hexa_onboard::gestures::Recogniser;
use hexa_onboard::gestures::features::level;

/// One fired input of `gestures stream`.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamEvent {
    pub t_s: f64,
    pub input: &'static str,
    pub confidence: f64,
}

/// The recogniser over a recording, as the onboard computer runs it
/// (`OnboardComputer::on_skeleton`): each frame
/// levelled with the sensor's attitude (roll, pitch; heading left out), then the
/// recogniser; an event for every class it fires that is a flight input.
pub fn events(
    model: GestureModel,
    frames: &[(f64, SkeletonFrame)],
    roll_pitch_deg: [f64; 2],
) -> Vec<StreamEvent> {
    let [roll, pitch] = roll_pitch_deg.map(f64::to_radians);
    let attitude = *nalgebra::Rotation3::from_euler_angles(roll, pitch, 0.0).matrix();
    let mut r = Recogniser::new(model);
    let mut events = Vec::new();
    for (t, frame) in frames {
        let fired = r.on_frame(*t, level(frame, &attitude)).map(str::to_owned);
        let class = fired.as_deref().and_then(GestureClass::from_label);
        // Idle and other fire too (they re-arm the latch); they are no input.
        if let Some(c) = class.filter(|c| c.commands()) {
            events.push(StreamEvent {
                t_s: *t,
                input: c.label(),
                confidence: r.last.as_ref().map_or(0.0, |v| v.confidence),
            });
        }
    }
    events
}
