//! The operator's gestures (SPEC §9, thesis §4.3): a human/noise classifier on each
//! skeleton frame ([`kernel`]), a gesture network on each 1 s window ([`network`]),
//! both in one model file ([`model`]), and the recogniser that turns confident,
//! repeated, human verdicts into state-machine inputs ([`recogniser`]).

pub mod features;
pub mod kernel;
pub mod kernel_scorer;
pub mod lift_shape;
pub mod model;
pub mod network;
pub mod recogniser;

pub use model::{GestureModel, Labelled, ModelError, TrainError, Verdict};
pub use recogniser::{GestureCounters, Recogniser};
