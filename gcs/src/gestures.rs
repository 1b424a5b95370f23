//! The operator's gestures at the station (SPEC §9), in plain types the Gestures panel
//! draws and tests drive headless:
//!
//! - [`GestureHistory`]: what the telemetry says — the last window's verdict (`oh`,
//!   `oc`, `op`) and every gesture input the vehicle's state machine accepted or
//!   refused (`oi`, counted by `on`). The same on any link, live or replayed.
//! - [`OperatorFeed`]: the embedded simulator's slot, a [`crate::feed::Feed`] as the
//!   camera's ([`crate::camera::CameraFeed`]): the simulator publishes the tracker's newest
//!   skeleton and the recogniser's class probabilities, the panel draws the newest
//!   (a slow window skips frames, never queues them), and the panel's buttons go the
//!   other way as a short queue of requests to the synthetic operator. A real vehicle
//!   keeps its skeletons on board: the station then has only the tokens.

use std::collections::VecDeque;

use hexa_protocol::fsm::Input;
use hexa_protocol::gesture::{GestureClass, GestureInput};
use hexa_protocol::{Token, TokenId};

use crate::feed::Feed;

/// The skeleton's joints and bones, as the protocol names them (SPEC §9).
pub use hexa_protocol::gesture::{BONES, JOINTS};

/// Gesture events kept in the history.
pub const HISTORY_EVENTS: usize = 200;

/// One gesture input the vehicle reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GestureEvent {
    /// Station time of the report, s.
    pub t: f64,
    /// The input, and whether the state machine refused it.
    pub input: GestureInput,
}

impl GestureEvent {
    /// The flight command this input is (for the console and the plots' time axis).
    pub fn command(&self) -> TokenId {
        self.input.input.token().0
    }

    /// What the console and the history say: `take off (accepted)`.
    pub fn describe(&self) -> String {
        format!(
            "gesture → {} ({})",
            input_name(self.input.input),
            if self.input.refused {
                "refused by the state table"
            } else {
                "accepted"
            }
        )
    }
}

/// The name of an input, for people.
pub fn input_name(input: Input) -> &'static str {
    match input {
        Input::TakeOff => "take off",
        Input::Land => "land",
        Input::Proceed => "proceed",
        Input::Retreat => "retreat",
        Input::ManualOn => "manual on",
        Input::ManualOff => "manual off",
        Input::Arm => "arm",
        Input::Disarm => "disarm",
        Input::Kill => "kill",
    }
}

/// The recogniser's last verdict as the telemetry reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReportedVerdict {
    /// The window's skeleton is human (`oh`).
    pub human: Option<bool>,
    /// The recognised class (`oc`; `None` before the first window or for a label
    /// outside the flight set).
    pub class: Option<GestureClass>,
    /// Its probability, 0 … 1 (`op`).
    pub confidence: Option<f64>,
}

/// Gesture telemetry into a verdict and a history of inputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GestureHistory {
    pub verdict: ReportedVerdict,
    /// Newest last, at most [`HISTORY_EVENTS`].
    pub events: VecDeque<GestureEvent>,
    /// The last `oi` seen (it comes before `on` in each cycle).
    last_input: Option<i32>,
    /// The last `on` seen: a change is a new gesture input.
    count: Option<i32>,
}

impl GestureHistory {
    /// A decoded downlink token at station time `t`; a new gesture input when `on`
    /// moved on. The first `on` after connecting only sets the count: inputs made
    /// before the station listened are not news.
    pub fn on_token(&mut self, t: f64, tok: &Token) -> Option<GestureEvent> {
        match tok.id {
            TokenId::GestureHuman => self.verdict.human = Some(tok.value == 1),
            TokenId::GestureClass => self.verdict.class = GestureClass::from_code(tok.value),
            TokenId::GestureConfidence => self.verdict.confidence = Some(tok.physical() / 100.0),
            TokenId::GestureInput => self.last_input = Some(tok.value),
            TokenId::GestureCount => {
                let before = self.count.replace(tok.value);
                if before.is_none_or(|b| b == tok.value) {
                    return None;
                }
                let input = self.last_input.and_then(GestureInput::from_wire)?;
                let event = GestureEvent { t, input };
                if self.events.len() >= HISTORY_EVENTS {
                    self.events.pop_front();
                }
                self.events.push_back(event);
                return Some(event);
            }
            _ => {}
        }
        None
    }

    /// Another vehicle (or the same one rebooted) from now on: its count starts
    /// afresh; the events so far stay in the history.
    pub fn link_changed(&mut self) {
        self.last_input = None;
        self.count = None;
        self.verdict = ReportedVerdict::default();
    }

    pub fn accepted(&self) -> usize {
        self.events.iter().filter(|e| !e.input.refused).count()
    }

    pub fn refused(&self) -> usize {
        self.events.iter().filter(|e| e.input.refused).count()
    }
}

/// What the embedded simulator's recogniser made of the last window.
#[derive(Debug, Clone, PartialEq)]
pub struct VerdictDetail {
    /// The model's class labels and their probabilities, in the model's order.
    pub classes: Vec<String>,
    pub probabilities: Vec<f32>,
    /// Enough of the window's frames scored human.
    pub human: bool,
    /// How many of the sampled frames did, and how many were sampled.
    pub human_frames: u8,
    pub sampled_frames: u8,
}

/// One skeleton frame of the embedded simulator's tracker, and the recogniser's state.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorSnapshot {
    /// Vehicle time of the frame, s.
    pub t: f64,
    /// Joints in Kinect skeleton space (m; y up, z away from the sensor, x to the
    /// sensor's left); `None` for a joint the tracker lost.
    pub joints: [Option<[f32; 3]>; JOINTS],
    /// What the synthetic operator is doing (a gesture label).
    pub performing: String,
    /// The tracker reports clutter instead of the operator (the skeleton-noise fault).
    pub noise: bool,
    /// `None` before the first full window.
    pub verdict: Option<VerdictDetail>,
}

/// A request from the panel to the embedded simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OperatorRequest {
    /// The synthetic operator performs this gesture (for the scripted 3 s).
    Perform(GestureClass),
    /// The tracker sees clutter for this many seconds (0: stop now): the
    /// `skeleton-noise` fault.
    Noise { seconds: f64 },
}

/// The shared slot between the simulator (producer) and the Gestures panel (view):
/// skeletons one way, the operator's requests the other.
pub type OperatorFeed = Feed<OperatorSnapshot, OperatorRequest>;

#[cfg(test)]
mod tests {
    use super::*;

    fn tok(id: TokenId, value: i32) -> Token {
        Token::new(id, value)
    }

    #[test]
    fn a_new_count_is_one_event_with_the_input_reported_before_it() {
        let mut h = GestureHistory::default();
        // Connecting: the first count is not news.
        assert_eq!(h.on_token(1.0, &tok(TokenId::GestureInput, 3)), None);
        assert_eq!(h.on_token(1.0, &tok(TokenId::GestureCount, 4)), None);
        assert_eq!(h.on_token(1.2, &tok(TokenId::GestureCount, 4)), None);
        let take_off = GestureInput::new(Input::TakeOff, false).map(GestureInput::to_wire);
        h.on_token(2.0, &tok(TokenId::GestureInput, take_off.unwrap_or(0)));
        let e = h.on_token(2.0, &tok(TokenId::GestureCount, 5));
        assert_eq!(
            e.map(|e| (e.t, e.command(), e.input.refused)),
            Some((2.0, TokenId::TakeOff, false))
        );
        let refused = GestureInput::new(Input::Proceed, true).map(GestureInput::to_wire);
        h.on_token(3.0, &tok(TokenId::GestureInput, refused.unwrap_or(0)));
        let e = h.on_token(3.0, &tok(TokenId::GestureCount, 6));
        assert!(e.is_some_and(|e| e.input.refused && e.describe().contains("refused")));
        assert_eq!((h.accepted(), h.refused()), (1, 1));
    }

    #[test]
    fn the_verdict_tokens_are_read() {
        let mut h = GestureHistory::default();
        h.on_token(0.0, &tok(TokenId::GestureHuman, 1));
        h.on_token(
            0.0,
            &tok(TokenId::GestureClass, GestureClass::Retreat.code()),
        );
        h.on_token(0.0, &tok(TokenId::GestureConfidence, 97));
        assert_eq!(h.verdict.human, Some(true));
        assert_eq!(h.verdict.class, Some(GestureClass::Retreat));
        assert!(
            h.verdict
                .confidence
                .is_some_and(|c| (c - 0.97).abs() < 1e-9)
        );
    }

    #[test]
    fn requests_reach_the_producer_once_in_order() {
        let feed = OperatorFeed::new();
        feed.request(OperatorRequest::Perform(GestureClass::Proceed));
        feed.request(OperatorRequest::Noise { seconds: 5.0 });
        let producer = feed.clone();
        assert_eq!(
            producer.take_requests(),
            vec![
                OperatorRequest::Perform(GestureClass::Proceed),
                OperatorRequest::Noise { seconds: 5.0 }
            ]
        );
        assert!(producer.take_requests().is_empty());
    }
}
