//! The gesture model: both classifiers and the preprocessing constants in one
//! versioned JSON file, checked on load; training from labelled windows; and the
//! verdict on one window.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::features::{
    GESTURE_FEATURES, HUMAN_FEATURES, WINDOW, fill_lost, gesture_features, human_features,
};
use super::kernel::{CvTable, KernelClassifier};
use super::kernel_scorer::KernelScorer;
use super::network::{Network, TrainSettings};
use crate::kinect::SkeletonFrame;

pub const MODEL_FORMAT: &str = "hexa-gesture-model";
pub const MODEL_VERSION: u32 = 2;

/// The human check reads every `HUMAN_STRIDE`-th frame of a window (10 of 30) ...
pub const HUMAN_STRIDE: usize = 3;
/// ... and calls the window human when at least this many of them are in the band:
/// a lost torso joint or a tracker glitch may spoil a frame or two.
pub const HUMAN_FRAMES_REQUIRED: usize = 8;
/// Kernel points per class (human, noise): see docs/GESTURES.md, "Kernel points".
pub const KERNEL_POINTS_PER_CLASS: usize = 300;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GestureModel {
    pub format: String,
    pub version: u32,
    pub window_frames: usize,
    pub kernel: KernelClassifier,
    pub network: Network,
    /// How σ and λ were chosen (Table A.1).
    pub cross_validation: CvTable,
    /// The kernel laid out for scoring, made from `kernel` on load and after
    /// training (not stored); whoever edits `kernel` in place makes it again
    /// (`KernelScorer::new`). A scorer of another size or σ is not used.
    #[serde(skip)]
    pub scorer: KernelScorer,
}

#[derive(Debug, Error)]
pub enum ModelError {
    #[error("reading the model: {0}")]
    Io(#[from] std::io::Error),
    #[error("the model is not valid JSON for this format: {0}")]
    Json(#[from] serde_json::Error),
    #[error("not a gesture model (format `{0}`)")]
    Format(String),
    #[error("model version {found}, this build reads version {MODEL_VERSION}")]
    Version { found: u32 },
    #[error("inconsistent model: {0}")]
    Shape(String),
    #[error("the model holds a non-finite number in `{0}`")]
    NotFinite(&'static str),
}

#[derive(Debug, Error, PartialEq)]
pub enum TrainError {
    #[error("no labelled human windows to train the gesture network on")]
    NoGestures,
    #[error("a window has {0} frames, windows have {WINDOW}")]
    WindowSize(usize),
    #[error(
        "the human/noise classifier could not be trained (too few points, or no σ, λ solvable)"
    )]
    Kernel,
    #[error("the gesture network could not be trained")]
    Network,
}

/// A labelled human window for training.
#[derive(Debug, Clone, Copy)]
pub struct Labelled<'a> {
    pub frames: &'a [SkeletonFrame],
    pub label: &'a str,
    /// Who made it (the CSV's `person`): cross-validation holds people out whole.
    pub person: &'a str,
}

/// What the model says of one window.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Index into the model's classes, and its probability.
    pub class: usize,
    pub confidence: f64,
    /// Enough of the sampled frames scored human (see [`HUMAN_FRAMES_REQUIRED`]).
    pub human: bool,
    pub human_frames: usize,
    /// Every class's probability, in the model's class order.
    pub probabilities: Vec<f64>,
}

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), ModelError> {
    if ok {
        Ok(())
    } else {
        Err(ModelError::Shape(what()))
    }
}

fn finite(name: &'static str, xs: &[f64]) -> Result<(), ModelError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NotFinite(name))
    }
}

impl GestureModel {
    pub fn from_json(text: &str) -> Result<GestureModel, ModelError> {
        let mut m: GestureModel = serde_json::from_str(text)?;
        m.validate()?;
        m.scorer = KernelScorer::new(&m.kernel);
        Ok(m)
    }

    /// The model shipped with the vehicle (assets/gestures/default_model.json,
    /// trained on synthetic operators; docs/GESTURES.md has the command).
    pub fn shipped() -> Result<GestureModel, ModelError> {
        GestureModel::from_json(include_str!(
            "../../../../assets/gestures/default_model.json"
        ))
    }

    pub fn load(path: &std::path::Path) -> Result<GestureModel, ModelError> {
        GestureModel::from_json(&std::fs::read_to_string(path)?)
    }

    pub fn to_json(&self) -> Result<String, ModelError> {
        Ok(serde_json::to_string(self)? + "\n")
    }

    /// Every shape and number the classifiers will index or multiply.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.format != MODEL_FORMAT {
            return Err(ModelError::Format(self.format.clone()));
        }
        if self.version != MODEL_VERSION {
            return Err(ModelError::Version {
                found: self.version,
            });
        }
        check(self.window_frames == WINDOW, || {
            format!("window of {} frames, expected {WINDOW}", self.window_frames)
        })?;
        let k = &self.kernel;
        check(
            !k.centres.is_empty() && k.centres.len() == k.alpha.len(),
            || {
                format!(
                    "{} kernel points, {} weights",
                    k.centres.len(),
                    k.alpha.len()
                )
            },
        )?;
        check(k.sigma > 0.0 && k.lambda >= 0.0, || {
            "σ must be > 0 and λ ≥ 0".into()
        })?;
        check(k.band[0] <= k.band[1], || {
            "the human band's low end is above its high end".into()
        })?;
        finite("kernel.alpha", &k.alpha)?;
        finite("kernel.band", &k.band)?;
        finite("kernel.sigma", &[k.sigma, k.lambda])?;
        for c in &k.centres {
            finite("kernel.centres", c)?;
        }
        let n = &self.network;
        check(n.inputs == GESTURE_FEATURES, || {
            format!(
                "network has {} inputs, expected {GESTURE_FEATURES}",
                n.inputs
            )
        })?;
        let c = n.classes.len();
        check(c >= 1 && n.hidden >= 1, || {
            "network needs a class and a hidden unit".into()
        })?;
        check(
            n.input_min.len() == n.inputs && n.input_max.len() == n.inputs,
            || "mapminmax constants do not match the inputs".into(),
        )?;
        check(
            n.w1.len() == n.hidden * n.inputs && n.b1.len() == n.hidden,
            || "hidden layer weights do not match its size".into(),
        )?;
        check(n.w2.len() == c * n.hidden && n.b2.len() == c, || {
            "output layer weights do not match its size".into()
        })?;
        for (name, xs) in [
            ("network.input_min", &n.input_min),
            ("network.input_max", &n.input_max),
            ("network.w1", &n.w1),
            ("network.b1", &n.b1),
            ("network.w2", &n.w2),
            ("network.b2", &n.b2),
        ] {
            finite(name, xs)?;
        }
        Ok(())
    }

    /// The class label at `index`.
    pub fn label(&self, index: usize) -> &str {
        self.network.classes.get(index).map_or("", String::as_str)
    }

    /// Classify one window of [`WINDOW`] frames; `None` for any other length.
    pub fn classify(&self, frames: &[SkeletonFrame]) -> Option<Verdict> {
        if frames.len() != WINDOW {
            return None;
        }
        let filled = fill_lost(frames);
        let sampled: [[f64; HUMAN_FEATURES]; WINDOW / HUMAN_STRIDE] =
            std::array::from_fn(|i| human_features(&filled[i * HUMAN_STRIDE]));
        let scores = if self.scorer.is_for(&self.kernel) {
            self.scorer.scores(&sampled)
        } else {
            sampled.map(|x| self.kernel.score(&x))
        };
        let human_frames = scores
            .into_iter()
            .filter(|&s| self.kernel.is_human(s))
            .count();
        let p = self.network.probabilities(&gesture_features(&filled));
        let (class, confidence) =
            p.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, v)| if v > b.1 { (i, v) } else { b },
                );
        Some(Verdict {
            class,
            confidence,
            human: human_frames >= HUMAN_FRAMES_REQUIRED,
            human_frames,
            probabilities: p,
        })
    }

    /// Train both classifiers. `gestures`: human windows with their labels (any
    /// label set; classes sorted by name) and persons; `noise`: noise windows.
    pub fn train(
        gestures: &[Labelled<'_>],
        noise: &[&[SkeletonFrame]],
        seed: u64,
    ) -> Result<GestureModel, TrainError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        if gestures.is_empty() {
            return Err(TrainError::NoGestures);
        }
        for w in gestures
            .iter()
            .map(|g| g.frames)
            .chain(noise.iter().copied())
        {
            if w.len() != WINDOW {
                return Err(TrainError::WindowSize(w.len()));
            }
        }
        let human: Vec<_> = gestures.iter().map(|g| fill_lost(g.frames)).collect();
        let clutter: Vec<_> = noise.iter().map(|w| fill_lost(w)).collect();
        let mut persons: Vec<&str> = gestures.iter().map(|g| g.person).collect();
        persons.sort_unstable();
        persons.dedup();
        let person_of = |w: usize| persons.binary_search(&gestures[w].person).ok();
        let mut points: Vec<([f64; HUMAN_FEATURES], f64)> = Vec::new();
        let mut group = Vec::new();
        for (w, f) in pick_frames(human.len(), KERNEL_POINTS_PER_CLASS, &mut rng) {
            points.push((human_features(&human[w][f]), 1.0));
            group.push(person_of(w));
        }
        for (w, f) in pick_frames(clutter.len(), KERNEL_POINTS_PER_CLASS, &mut rng) {
            points.push((human_features(&clutter[w][f]), -1.0));
            group.push(None);
        }
        let (kernel, cross_validation) =
            KernelClassifier::train(&points, &group, &mut rng).ok_or(TrainError::Kernel)?;
        let mut classes: Vec<String> = gestures.iter().map(|g| g.label.to_string()).collect();
        classes.sort();
        classes.dedup();
        let xs: Vec<Vec<f64>> = human.iter().map(|w| gesture_features(w).to_vec()).collect();
        let ys: Vec<usize> = gestures
            .iter()
            .map(|g| classes.iter().position(|c| c == g.label).unwrap_or(0))
            .collect();
        let network = Network::train(&xs, &ys, classes, &TrainSettings::default(), &mut rng)
            .ok_or(TrainError::Network)?;
        Ok(GestureModel {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            window_frames: WINDOW,
            scorer: KernelScorer::new(&kernel),
            kernel,
            network,
            cross_validation,
        })
    }
}

/// Up to `quota` (window, frame) picks, spread over as many windows as possible:
/// frames of one window are nearly alike, so one frame from each of many windows
/// covers more people and motions than many frames of few.
fn pick_frames(windows: usize, quota: usize, rng: &mut ChaCha8Rng) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..windows).collect();
    order.shuffle(rng);
    let offset: Vec<usize> = order.iter().map(|_| rng.random_range(0..WINDOW)).collect();
    let mut out = Vec::with_capacity(quota);
    'rounds: for round in 0..WINDOW {
        for (&w, &o) in order.iter().zip(&offset) {
            if out.len() == quota {
                break 'rounds;
            }
            out.push((w, (o + round) % WINDOW));
        }
    }
    out
}
