//! From skeleton frames to state-machine inputs (thesis §4.3.3), as a stroke spotter: a
//! verdict every [`STRIDE`] frames (0.1 s) on the last 30, and a gesture becomes an input
//! when [`CONSECUTIVE`] verdicts in a row are human and give the same class with at least
//! [`MIN_CONFIDENCE`], and the last 1.5 s of frames show the stroke's shape by its
//! definition ([`super::lift_shape`]: a lift, a push, a beckon) — a real stroke, one lift
//! of the arms of about two seconds, gives several such windows around its peak and its
//! way down, so it fires as the arms come down (docs/GESTURES.md, "Spotting strokes").
//! Once it has, the same class cannot
//! fire again until another class has held for as many windows (the rest between two
//! strokes, idle, re-arms it; one stray window does not). The input then goes through
//! the same table as the station's commands; kill is never a gesture.

use std::collections::VecDeque;

use hexa_protocol::FlightMode;
use hexa_protocol::fsm::Input;
use hexa_protocol::gesture::GestureClass;

use super::features::WINDOW;
use super::lift_shape::{LOOKBACK_FRAMES, shows_a_beckon, shows_a_lift, shows_a_push};
use super::model::{GestureModel, Verdict};
use crate::kinect::SkeletonFrame;

/// A verdict every 3 frames (0.1 s) on the last 30: a stroke's confident windows last
/// about half a second, so a coarser stride sees too few of them.
pub const STRIDE: usize = 3;
/// Verdicts in a row that must agree: window ends spanning 0.3 s, 39 frames (1.3 s) of
/// motion. The rule that set it (docs/GESTURES.md, "Spotting strokes"), on held-out people
/// of the training families only: half the run that nine in ten strokes as short as the
/// real 10th percentile reach, for the flight gesture that reaches least.
pub const CONSECUTIVE: usize = 4;
/// Softmax probability each of those windows needs. The network is trained with label
/// smoothing 0.1 (its most certain answer is about 0.92 with five classes). The rule that
/// set it, on held-out people of the training families, never on the held-out motions:
/// the 5th percentile of the confidence of correctly classified flight-gesture windows,
/// rounded down to 0.05 (docs/GESTURES.md, "Wrong commands").
pub const MIN_CONFIDENCE: f64 = 0.75;
/// A longer pause between two frames than this — more than two frames missing at 30 Hz:
/// the tracker lost the person, or a recording left frames out — or a time that goes
/// backwards starts the window afresh: a window is 30 consecutive frames, never one
/// spliced across a gap. s.
pub const MAX_FRAME_GAP_S: f64 = 0.12;

/// The state-machine input a gesture label asks for in `state`, if any: the flight
/// classes as the contract maps them ([`GestureClass::input`]: takeoff_landing takes
/// off on the ground and lands otherwise, the table refuses what it refuses); idle and
/// labels outside the flight set: none.
pub fn input_for(label: &str, state: FlightMode) -> Option<Input> {
    GestureClass::from_label(label).and_then(|c| c.input(state))
}

/// Counters for the downlink and the logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GestureCounters {
    pub windows: u32,
    /// Windows the human/noise classifier rejected.
    pub not_human: u32,
}

/// What the decision rule made of one verdict, and why (`gestures stream --explain`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// The window is not a person (the human/noise check): the run breaks.
    NotHuman,
    /// Below [`MIN_CONFIDENCE`]: the run breaks, the latch stays.
    Unsure,
    /// The `n`-th agreeing confident window of a run (of [`CONSECUTIVE`]).
    Run(usize),
    /// The run is complete: the class fires now (idle and other re-arm the latch and
    /// are no input).
    Fire,
    /// The run is complete, but this class completed the last run and no other has
    /// since: it waits for another class's run (the rest after a stroke).
    Latched,
    /// The run of command windows is complete, but the last 1.5 s of frames do not show
    /// that gesture's shape (a lift: both straight arms in a V over the head, then down;
    /// a push: hands drawn in, then pushed out ahead; a beckon: a raised arm's forearm
    /// curling; [`super::lift_shape`]): it fires only once they do while the run holds.
    NotItsShape,
}

impl Decision {
    /// One line for a person reading why their gesture did or did not fire.
    pub fn reason(&self) -> String {
        match self {
            Decision::NotHuman => "not a person: the run breaks".into(),
            Decision::Unsure => format!("confidence below {MIN_CONFIDENCE:.2}: the run breaks"),
            Decision::Run(n) => format!("{n} of {CONSECUTIVE} agreeing windows"),
            Decision::Fire => format!("{CONSECUTIVE} of {CONSECUTIVE}: fires"),
            Decision::Latched => {
                "already fired: waits for another class to hold (the rest after a stroke)".into()
            }
            Decision::NotItsShape => format!(
                "{CONSECUTIVE} of {CONSECUTIVE}, but the frames do not show the stroke's shape \
                 (a lift: both straight arms {:.0}–{:.0}° up, out to the side, then down; a \
                 push: hands drawn in, then pushed out ahead; a beckon: a raised forearm curling)",
                super::lift_shape::MIN_PEAK_DEG,
                super::lift_shape::MAX_ARM_DEG
            ),
        }
    }

    /// The word for the decision (the `decision` column).
    pub fn word(&self) -> &'static str {
        match self {
            Decision::NotHuman => "not_human",
            Decision::Unsure => "unsure",
            Decision::Run(_) => "run",
            Decision::Fire => "fire",
            Decision::Latched => "latched",
            Decision::NotItsShape => "not_its_shape",
        }
    }
}

/// The decision rule on a stream of verdicts: a class fires when it has been the
/// verdict of [`CONSECUTIVE`] confident human windows in a row, unless it is the class
/// that completed the last such run. So a stroke, or a gesture held on, fires once, and
/// only a full run of another class (idle, usually) re-arms it: one stray window, or a
/// few, neither fires nor re-arms anything.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Debounce {
    /// Class of the current run of confident human windows, and its length.
    run: Option<(usize, usize)>,
    /// The class that completed the last full run.
    latched: Option<usize>,
}

impl Debounce {
    /// The class to act on now, if any (every class's shape taken as shown).
    pub fn on_verdict(&mut self, v: &Verdict) -> Option<usize> {
        (self.judge(v, true) == Decision::Fire).then_some(v.class)
    }

    /// What the rule makes of `v`; `shape_shown`: the frames show what the class must
    /// look like (a lift's peak for take-off/land; always, for the other classes).
    pub fn judge(&mut self, v: &Verdict, shape_shown: bool) -> Decision {
        if !v.human {
            self.run = None;
            return Decision::NotHuman;
        }
        if v.confidence < MIN_CONFIDENCE {
            // Doubt breaks the run and leaves the latch as it is.
            self.run = None;
            return Decision::Unsure;
        }
        let n = match self.run {
            Some((c, n)) if c == v.class => n + 1,
            _ => 1,
        };
        self.run = Some((v.class, n));
        if n < CONSECUTIVE {
            Decision::Run(n)
        } else if self.latched == Some(v.class) {
            Decision::Latched
        } else if !shape_shown {
            Decision::NotItsShape
        } else {
            self.latched = Some(v.class);
            Decision::Fire
        }
    }
}

#[derive(Debug, Clone)]
pub struct Recogniser {
    model: GestureModel,
    /// The newest frames: the window is the last [`WINDOW`]; the lift check looks back
    /// over all of them.
    frames: VecDeque<SkeletonFrame>,
    /// When the newest frame was taken, s.
    last_frame_s: Option<f64>,
    since_verdict: usize,
    debounce: Debounce,
    pub last: Option<Verdict>,
    /// What the decision rule made of `last`.
    pub last_decision: Option<Decision>,
    pub counters: GestureCounters,
}

impl Recogniser {
    pub fn new(model: GestureModel) -> Recogniser {
        Recogniser {
            model,
            frames: VecDeque::with_capacity(LOOKBACK_FRAMES),
            last_frame_s: None,
            since_verdict: 0,
            debounce: Debounce::default(),
            last: None,
            last_decision: None,
            counters: GestureCounters::default(),
        }
    }

    pub fn model(&self) -> &GestureModel {
        &self.model
    }

    /// One frame in, taken at `t_s`; the class label that should become an input now,
    /// if any. After a gap of more than [`MAX_FRAME_GAP_S`] (or a step back in time) the
    /// window starts afresh and the run of agreeing windows with it (the latch stays: a
    /// gesture that fired before the gap does not fire again for being seen again).
    pub fn on_frame(&mut self, t_s: f64, frame: SkeletonFrame) -> Option<&str> {
        if self
            .last_frame_s
            .is_some_and(|last| !(0.0..=MAX_FRAME_GAP_S).contains(&(t_s - last)))
        {
            self.frames.clear();
            self.since_verdict = 0;
            self.debounce.run = None;
            // The last verdict was of frames before the gap: no longer what is seen.
            self.last = None;
            self.last_decision = None;
        }
        self.last_frame_s = Some(t_s);
        if self.frames.len() == LOOKBACK_FRAMES {
            self.frames.pop_front();
        }
        self.frames.push_back(frame);
        self.since_verdict += 1;
        if self.frames.len() < WINDOW || self.since_verdict < STRIDE {
            return None;
        }
        self.since_verdict = 0;
        let window: Vec<SkeletonFrame> = self
            .frames
            .iter()
            .skip(self.frames.len() - WINDOW)
            .copied()
            .collect();
        let verdict = self.model.classify(&window)?;
        self.counters.windows += 1;
        self.counters.not_human += u32::from(!verdict.human);
        // The two-arm strokes fire only when the frames show their defined shape.
        let label = self.model.label(verdict.class);
        let shape_shown = if label == GestureClass::TakeoffLanding.label() {
            shows_a_lift(&self.frames)
        } else if label == GestureClass::Retreat.label() {
            shows_a_push(&self.frames)
        } else if label == GestureClass::Proceed.label() {
            shows_a_beckon(&self.frames)
        } else {
            true
        };
        let decision = self.debounce.judge(&verdict, shape_shown);
        let class = verdict.class;
        self.last = Some(verdict);
        self.last_decision = Some(decision);
        (decision == Decision::Fire).then(|| self.model.label(class))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(class: usize, confidence: f64, human: bool) -> Verdict {
        Verdict {
            class,
            confidence,
            human,
            human_frames: if human { 10 } else { 0 },
            probabilities: vec![],
        }
    }

    /// Fewer than CONSECUTIVE misclassified windows among idle (class 0) never fire;
    /// CONSECUTIVE do, once, and the latch holds while the gesture goes on, through stray
    /// windows; each verdict's decision says why.
    #[test]
    fn fires_after_consecutive_agreeing_windows_once() {
        let mut d = Debounce::default();
        let idle = v(0, 0.99, true);
        let take = v(3, 0.99, true);
        let mut seq = vec![idle.clone()];
        for _ in 0..CONSECUTIVE - 1 {
            seq.push(take.clone());
        }
        seq.push(idle.clone());
        seq.extend(std::iter::repeat_n(take.clone(), CONSECUTIVE - 1));
        seq.push(idle.clone());
        // Idle itself fires (class 0) after a full run: the caller maps idle to no input.
        let fired: Vec<_> = seq.iter().filter_map(|x| d.on_verdict(x)).collect();
        assert!(!fired.contains(&3));
        let mut d = Debounce::default();
        let decisions: Vec<_> = std::iter::repeat_n(take.clone(), CONSECUTIVE + 2)
            .map(|x| d.judge(&x, true))
            .collect();
        let mut want: Vec<_> = (1..CONSECUTIVE).map(Decision::Run).collect();
        want.extend([Decision::Fire, Decision::Latched, Decision::Latched]);
        assert_eq!(decisions, want);
        // Not human, or unsure: the run starts again, the latch holds.
        assert_eq!(d.judge(&v(3, 0.99, false), true), Decision::NotHuman);
        assert_eq!(d.judge(&v(3, 0.5, true), true), Decision::Unsure);
        for _ in 0..CONSECUTIVE + 2 {
            assert_eq!(d.on_verdict(&take), None);
        }
        // Fewer than a run of another class do not re-arm it ...
        for _ in 0..CONSECUTIVE - 1 {
            d.on_verdict(&idle);
        }
        for _ in 0..CONSECUTIVE + 2 {
            assert_eq!(d.on_verdict(&take), None);
        }
        // ... a full run of one does (idle "fires": the caller maps it to no input).
        for _ in 0..CONSECUTIVE {
            d.on_verdict(&idle);
        }
        for _ in 0..CONSECUTIVE - 1 {
            assert_eq!(d.on_verdict(&take), None);
        }
        assert_eq!(d.on_verdict(&take), Some(3));
    }

    /// A full run of take-off/land windows without a lift's peak in the frames waits,
    /// neither firing nor latching; it fires the moment the peak is seen while the run
    /// holds, and a break in the run forgets it.
    #[test]
    fn a_run_without_the_lift_s_shape_waits_for_it() {
        let mut d = Debounce::default();
        let take = v(4, 0.99, true);
        for n in 1..CONSECUTIVE {
            assert_eq!(d.judge(&take, false), Decision::Run(n));
        }
        assert_eq!(d.judge(&take, false), Decision::NotItsShape);
        assert_eq!(d.judge(&take, false), Decision::NotItsShape);
        assert_eq!(d.judge(&take, true), Decision::Fire);
        assert_eq!(d.judge(&take, true), Decision::Latched);
        let mut d = Debounce::default();
        for _ in 0..CONSECUTIVE {
            d.judge(&take, false);
        }
        assert_eq!(d.judge(&v(4, 0.3, true), true), Decision::Unsure);
        assert_eq!(d.judge(&take, true), Decision::Run(1));
    }

    /// A gap in the frames starts the window again: 29 frames, a pause, 29 frames give
    /// no verdict; 30 consecutive ones do. Two frames missing are tolerated; a time
    /// that goes backwards is a gap.
    #[test]
    fn a_gap_in_the_frames_starts_the_window_afresh() {
        let model = GestureModel::shipped().expect("shipped model");
        let frame = SkeletonFrame {
            joints: [[0.0, 0.0, 2.0]; crate::kinect::JOINTS],
        };
        let dt = 1.0 / 30.0;
        let mut r = Recogniser::new(model.clone());
        for k in 0..29 {
            r.on_frame(k as f64 * dt, frame);
        }
        for k in 0..29 {
            r.on_frame(10.0 + k as f64 * dt, frame);
        }
        assert_eq!(r.counters.windows, 0);
        r.on_frame(10.0 + 29.0 * dt, frame);
        assert_eq!(r.counters.windows, 1);
        assert!(r.last.is_some());
        // A step back in time: afresh, and the old verdict is gone.
        r.on_frame(5.0, frame);
        assert!(r.last.is_none());
        let mut r = Recogniser::new(model);
        let mut t = 0.0;
        for k in 0..30 {
            // Every tenth frame comes after two missing ones.
            t += if k % 10 == 9 { 3.0 * dt } else { dt };
            r.on_frame(t, frame);
        }
        assert_eq!(r.counters.windows, 1);
    }

    proptest! {
        /// A gesture held on with single stray windows (any class, any confidence,
        /// human or not) scattered in it fires its own class at most once and
        /// nothing else.
        #[test]
        fn isolated_stray_windows_never_fire(
            held in 0usize..4,
            strays in proptest::collection::vec((any::<bool>(), 0usize..4, 0.0f64..1.0, any::<bool>()), 0..200)
        ) {
            let mut d = Debounce::default();
            let mut fired = Vec::new();
            let mut last_stray = false;
            for &(stray, c, p, h) in &strays {
                // Strays stand alone: never two in a row.
                let stray = stray && !last_stray;
                last_stray = stray;
                let x = if stray { v(c, p, h) } else { v(held, 0.99, true) };
                fired.extend(d.on_verdict(&x));
            }
            prop_assert!(fired.len() <= 1);
            prop_assert!(fired.iter().all(|&c| c == held));
        }

        /// Whatever the stream, a class fires only at the end of CONSECUTIVE
        /// confident human verdicts of that class.
        #[test]
        fn fires_only_after_a_full_run(
            stream in proptest::collection::vec((0usize..4, 0.0f64..1.0, any::<bool>()), 0..200)
        ) {
            let mut d = Debounce::default();
            let verdicts: Vec<Verdict> = stream.iter().map(|&(c, p, h)| v(c, p, h)).collect();
            for (i, x) in verdicts.iter().enumerate() {
                if let Some(c) = d.on_verdict(x) {
                    prop_assert!(i + 1 >= CONSECUTIVE);
                    for y in &verdicts[i + 1 - CONSECUTIVE..=i] {
                        prop_assert!(y.class == c && y.human && y.confidence >= MIN_CONFIDENCE);
                    }
                }
            }
        }
    }
}
