//! What the subcommands share: the flags more than one takes, defined once and
//! flattened into each subcommand that takes them (so each lists only its own), and a
//! value parser for a number inside a range, with an error that names the value, the
//! range and the unit (`--speed 80` → "80 is outside 0.1 … 50").

use std::ops::{Bound, RangeBounds};

use hexa_sim::faults::Fault;
use hexa_sim::params::EstimatorArg;

/// `--seed`: the subcommands that draw noise (the vehicles, `vision render`, `gestures
/// synth` and `train`).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct Noise {
    /// Seed of every noise source: the same seed gives the same bytes out.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `--fault`: the subcommands that fly a vehicle, and `vision render` (its flight).
#[derive(Debug, Clone, clap::Args)]
pub struct Faults {
    /// Inject a fault at start, NAME=VALUE; repeatable. Names: link-drop (s), byte-error
    /// (probability), gyro-bias (°/s), accel-noise (×), motor-loss (1–6), battery (V),
    /// vision-drop (s); camera scene: lighting (gain), distractor (1/0), camera-noise (×),
    /// target-occluded (s); skeleton-noise (s: the body tracker sees clutter).
    #[arg(long = "fault", value_name = "NAME=VALUE")]
    pub list: Vec<Fault>,
}

/// `--estimator`: the vehicles and `imu-eval`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct Estimator {
    /// The firmware's attitude filter: `inertial` (the flight default) or the thesis's
    /// `dcm` (docs/IMU.md compares them).
    #[arg(long, value_enum, default_value = "inertial")]
    pub estimator: EstimatorArg,
}

/// A clap value parser for a finite `f64` inside `range`, `unit` after the numbers in
/// its error, spacing included (" s", "°", "×").
pub fn number_in<R>(range: R, unit: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone
where
    R: RangeBounds<f64> + Clone + Send + Sync + 'static,
{
    move |text: &str| {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("`{text}` is not a number ({})", describe(&range, unit)))?;
        if v.is_finite() && range.contains(&v) {
            Ok(v)
        } else {
            Err(format!("{text} is outside {}", describe(&range, unit)))
        }
    }
}

/// "0.1 … 50", "more than 0 and at most 600 s".
fn describe(range: &impl RangeBounds<f64>, unit: &str) -> String {
    match (range.start_bound(), range.end_bound()) {
        (Bound::Included(a), Bound::Included(b)) => format!("{a} … {b}{unit}"),
        (Bound::Excluded(a), Bound::Included(b)) => {
            format!("more than {a} and at most {b}{unit}")
        }
        (Bound::Included(a), Bound::Excluded(b)) => format!("at least {a} and below {b}{unit}"),
        (Bound::Excluded(a), Bound::Excluded(b)) => format!("between {a} and {b}{unit}, exclusive"),
        (Bound::Included(a) | Bound::Excluded(a), Bound::Unbounded) => format!("from {a}{unit}"),
        (Bound::Unbounded, Bound::Included(b) | Bound::Excluded(b)) => format!("up to {b}{unit}"),
        (Bound::Unbounded, Bound::Unbounded) => "any finite number".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_passes_outside_and_junk_say_why() {
        let tilt = number_in(-60.0..=60.0, "°");
        assert_eq!(tilt("-60"), Ok(-60.0));
        assert_eq!(tilt(" 12.5 "), Ok(12.5));
        assert_eq!(tilt("61").unwrap_err(), "61 is outside -60 … 60°");
        assert!(tilt("NaN").unwrap_err().contains("outside"));
        assert!(tilt("inf").unwrap_err().contains("outside"));
        assert!(
            tilt("level")
                .unwrap_err()
                .starts_with("`level` is not a number")
        );
        let seconds = number_in((Bound::Excluded(0.0), Bound::Included(600.0)), " s");
        assert_eq!(seconds("600"), Ok(600.0));
        assert_eq!(
            seconds("0").unwrap_err(),
            "0 is outside more than 0 and at most 600 s"
        );
    }
}
