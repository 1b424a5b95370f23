//! From skeleton frames to state-machine inputs (thesis §4.3.3): a gesture becomes an
//! input only when [`CONSECUTIVE`] windows in a row, each [`STRIDE`] frames after the
//! last, are human and give the same class with at least [`MIN_CONFIDENCE`]; once it
//! has, the same class cannot fire again until a window says something else (the
//! operator still waving after take-off must not abort it). The input then goes
//! through the same table as the station's commands; kill is never a gesture.

use std::collections::VecDeque;

use hexa_protocol::fsm::Input;
use hexa_protocol::FlightMode;

use super::features::WINDOW;
use super::model::{GestureModel, Verdict};
use crate::hal::SkeletonFrame;

/// A verdict every 10 frames (1/3 s) on the last 30.
pub const STRIDE: usize = 10;
/// Three windows in a row: 50 frames, 1.7 s of the same gesture — well inside the
/// 3 s an operator holds one — so a single misclassified window never fires, nor
/// two in a row.
pub const CONSECUTIVE: usize = 3;
/// Softmax probability each of those windows needs. On held-out synthetic people the
/// network's correct windows have a median confidence above 0.99.
pub const MIN_CONFIDENCE: f64 = 0.9;

/// The state-machine input a gesture class asks for in `state`, if any:
/// takeoff_landing takes off on the ground and lands otherwise (the table refuses
/// what it refuses); proceed and retreat as named; idle and unknown labels: none.
pub fn input_for(label: &str, state: FlightMode) -> Option<Input> {
    match label {
        "takeoff_landing" if state == FlightMode::Ground => Some(Input::TakeOff),
        "takeoff_landing" => Some(Input::Land),
        "proceed" => Some(Input::Proceed),
        "retreat" => Some(Input::Retreat),
        _ => None,
    }
}

/// Counters for the downlink and the logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GestureCounters {
    pub windows: u32,
    /// Windows the human/noise classifier rejected.
    pub not_human: u32,
    /// Inputs handed to the state machine, and how many it refused.
    pub inputs: u32,
    pub refused: u32,
}

#[derive(Debug, Clone)]
pub struct Recogniser {
    model: GestureModel,
    frames: VecDeque<SkeletonFrame>,
    since_verdict: usize,
    /// Class of the current run of confident human windows, and its length.
    run: Option<(usize, usize)>,
    /// The class that fired last and has not been released.
    latched: Option<usize>,
    pub last: Option<Verdict>,
    pub counters: GestureCounters,
}

impl Recogniser {
    pub fn new(model: GestureModel) -> Recogniser {
        Recogniser {
            model,
            frames: VecDeque::with_capacity(WINDOW),
            since_verdict: 0,
            run: None,
            latched: None,
            last: None,
            counters: GestureCounters::default(),
        }
    }

    pub fn model(&self) -> &GestureModel {
        &self.model
    }

    /// One frame in; the class label that should become an input now, if any.
    pub fn on_frame(&mut self, frame: SkeletonFrame) -> Option<&str> {
        if self.frames.len() == WINDOW {
            self.frames.pop_front();
        }
        self.frames.push_back(frame);
        self.since_verdict += 1;
        if self.frames.len() < WINDOW || self.since_verdict < STRIDE {
            return None;
        }
        self.since_verdict = 0;
        let window: Vec<SkeletonFrame> = self.frames.iter().copied().collect();
        let verdict = self.model.classify(&window)?;
        self.counters.windows += 1;
        self.counters.not_human += u32::from(!verdict.human);
        let confident = verdict.human && verdict.confidence >= MIN_CONFIDENCE;
        let class = verdict.class;
        self.last = Some(verdict);
        if !confident {
            // Doubt breaks the run but keeps the latch: only a confident other class
            // (idle, say) re-arms the one that fired.
            self.run = None;
            return None;
        }
        if self.latched.is_some_and(|c| c != class) {
            self.latched = None;
        }
        let n = match self.run {
            Some((c, n)) if c == class => n + 1,
            _ => 1,
        };
        self.run = Some((class, n));
        if n >= CONSECUTIVE && self.latched.is_none() {
            self.latched = Some(class);
            return Some(self.model.label(class));
        }
        None
    }
}
