//! A skeleton recording through the vehicle's recogniser exactly as in flight (SPEC §9,
//! `hexa-sim gestures stream`): the inputs it would fire, and when.

use hexa_protocol::gesture::GestureClass;

use crate::hal::SkeletonFrame;
use hexa_onboard::gestures::GestureModel;
use hexa_onboard::gestures::Recogniser;
use hexa_onboard::gestures::features::level;
use hexa_onboard::gestures::recogniser::Decision;

/// One fired input of `gestures stream`.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamEvent {
    pub t_s: f64,
    pub input: &'static str,
    pub confidence: f64,
}

/// One judged window of `gestures stream --explain`: what the model said and what the
/// spotter made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    pub t_s: f64,
    pub human: bool,
    /// Sampled frames in the human band (of 10).
    pub human_frames: usize,
    pub class: String,
    pub confidence: f64,
    pub decision: Decision,
    /// The input it fired, if it did (idle and other fire no input).
    pub input: Option<&'static str>,
}

impl Judged {
    /// Why, in words: the decision's reason and what a fire means.
    pub fn reason(&self) -> String {
        match (self.decision, self.input) {
            (Decision::Fire, Some(input)) => format!("{}: input {input}", self.decision.reason()),
            (Decision::Fire, None) => format!(
                "{}, but {} is no input: it re-arms the latch",
                self.decision.reason(),
                self.class
            ),
            (d, _) => d.reason(),
        }
    }
}

/// The frames as a level sensor would have seen them: each turned by the sensor's roll
/// and pitch while recording, degrees (heading left out), as the onboard computer levels
/// with its attitude estimate. What the recogniser of [`events`] and [`explain`] reads.
pub fn levelled(
    frames: &[(f64, SkeletonFrame)],
    roll_pitch_deg: [f64; 2],
) -> impl Iterator<Item = (f64, SkeletonFrame)> + '_ {
    let [roll, pitch] = roll_pitch_deg.map(f64::to_radians);
    let attitude = *nalgebra::Rotation3::from_euler_angles(roll, pitch, 0.0).matrix();
    frames.iter().map(move |(t, f)| (*t, level(f, &attitude)))
}

/// Every frame [`levelled`], then the recogniser, as the onboard computer runs it
/// (`OnboardComputer::on_skeleton`); every verdict is added to `judged` when one is given
/// (the plain run makes none), and the fired flight inputs are returned.
fn run(
    model: GestureModel,
    frames: &[(f64, SkeletonFrame)],
    roll_pitch_deg: [f64; 2],
    mut judged: Option<&mut Vec<Judged>>,
) -> Vec<StreamEvent> {
    let mut r = Recogniser::new(model);
    let mut events = Vec::new();
    for (t, frame) in levelled(frames, roll_pitch_deg) {
        let windows = r.counters.windows;
        let fired = r.on_frame(t, frame).map(str::to_owned);
        let class = fired.as_deref().and_then(GestureClass::from_label);
        // Idle and other fire too (they re-arm the latch); they are no input.
        let input = class.filter(|c| c.commands()).map(GestureClass::label);
        let confidence = r.last.as_ref().map_or(0.0, |v| v.confidence);
        if let Some(input) = input {
            events.push(StreamEvent {
                t_s: t,
                input,
                confidence,
            });
        }
        if r.counters.windows != windows
            && let (Some(rows), Some(v), Some(decision)) =
                (judged.as_deref_mut(), r.last.as_ref(), r.last_decision)
        {
            rows.push(Judged {
                t_s: t,
                human: v.human,
                human_frames: v.human_frames,
                class: r.model().label(v.class).to_string(),
                confidence: v.confidence,
                decision,
                input,
            });
        }
    }
    events
}

/// The recogniser over a recording exactly as in flight: an event for every class it
/// fires that is a flight input.
pub fn events(
    model: GestureModel,
    frames: &[(f64, SkeletonFrame)],
    roll_pitch_deg: [f64; 2],
) -> Vec<StreamEvent> {
    run(model, frames, roll_pitch_deg, None)
}

/// The same run, one row per judged window (`gestures stream --explain`).
pub fn explain(
    model: GestureModel,
    frames: &[(f64, SkeletonFrame)],
    roll_pitch_deg: [f64; 2],
) -> Vec<Judged> {
    let mut rows = Vec::new();
    run(model, frames, roll_pitch_deg, Some(&mut rows));
    rows
}
