//! Faults a test or an operator can inject (`--fault NAME=VALUE`, script `fault`).

use std::fmt;
use std::str::FromStr;

/// One fault and its value (SPEC §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Drop both directions of the link for this many seconds.
    LinkDrop(f64),
    /// Corrupt each byte, both directions, with this probability.
    ByteError(f64),
    /// Add this bias to every gyro axis, °/s.
    GyroBias(f64),
    /// Multiply the accelerometer noise.
    AccelNoise(f64),
    /// This motor (1–6) stops producing thrust.
    MotorLoss(u8),
    /// Force the pack voltage, V.
    Battery(f64),
    /// The camera sees nothing for this many seconds.
    VisionDrop(f64),
    /// Scene: gain on the room light (1 = nominal, 0.5 = half as bright).
    Lighting(f64),
    /// Scene: the small red distractor ball is there (`1`) or not (`0`).
    Distractor(bool),
    /// Scene: factor on the camera's RGB noise.
    CameraNoise(f64),
    /// Scene: the target is hidden behind an object for this many seconds.
    TargetOccluded(f64),
    /// The body tracker reports noise skeletons (clutter) instead of the operator for
    /// this many seconds.
    SkeletonNoise(f64),
}

/// Fault names as the command line and scripts spell them.
pub const FAULT_NAMES: [&str; 12] = [
    "link-drop",
    "byte-error",
    "gyro-bias",
    "accel-noise",
    "motor-loss",
    "battery",
    "vision-drop",
    "lighting",
    "distractor",
    "camera-noise",
    "target-occluded",
    "skeleton-noise",
];

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    #[error("unknown fault '{0}' (known: {names})", names = FAULT_NAMES.join(", "))]
    Unknown(String),
    #[error("fault '{name}': '{value}' is not {what}")]
    BadValue {
        name: String,
        value: String,
        what: &'static str,
    },
    #[error("expected NAME=VALUE, got '{0}'")]
    Form(String),
}

impl Fault {
    pub fn parse(name: &str, value: &str) -> Result<Fault, FaultError> {
        let bad = |what| FaultError::BadValue {
            name: name.to_owned(),
            value: value.to_owned(),
            what,
        };
        let number = |what| {
            value
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(what))
        };
        Ok(match name {
            "link-drop" => Fault::LinkDrop(number("a duration in seconds ≥ 0").and_then(|v| {
                if v >= 0.0 {
                    Ok(v)
                } else {
                    Err(bad("a duration in seconds ≥ 0"))
                }
            })?),
            "byte-error" => {
                let p = number("a probability between 0 and 1")?;
                if !(0.0..=1.0).contains(&p) {
                    return Err(bad("a probability between 0 and 1"));
                }
                Fault::ByteError(p)
            }
            "gyro-bias" => Fault::GyroBias(number("a rate in °/s")?),
            "accel-noise" => {
                let k = number("a factor ≥ 0")?;
                if k < 0.0 {
                    return Err(bad("a factor ≥ 0"));
                }
                Fault::AccelNoise(k)
            }
            "motor-loss" => match value.trim().parse::<u8>() {
                Ok(n @ 1..=6) => Fault::MotorLoss(n),
                _ => return Err(bad("a motor number 1–6")),
            },
            "battery" => {
                let v = number("a pack voltage in volts ≥ 0")?;
                if v < 0.0 {
                    return Err(bad("a pack voltage in volts ≥ 0"));
                }
                Fault::Battery(v)
            }
            "vision-drop" => {
                let s = number("a duration in seconds ≥ 0")?;
                if s < 0.0 {
                    return Err(bad("a duration in seconds ≥ 0"));
                }
                Fault::VisionDrop(s)
            }
            "lighting" => {
                let g = number("a light gain ≥ 0")?;
                if g < 0.0 {
                    return Err(bad("a light gain ≥ 0"));
                }
                Fault::Lighting(g)
            }
            "distractor" => match value.trim() {
                "0" => Fault::Distractor(false),
                "1" => Fault::Distractor(true),
                _ => return Err(bad("1 (on) or 0 (off)")),
            },
            "camera-noise" => {
                let k = number("a factor ≥ 0")?;
                if k < 0.0 {
                    return Err(bad("a factor ≥ 0"));
                }
                Fault::CameraNoise(k)
            }
            "target-occluded" => {
                let s = number("a duration in seconds ≥ 0")?;
                if s < 0.0 {
                    return Err(bad("a duration in seconds ≥ 0"));
                }
                Fault::TargetOccluded(s)
            }
            "skeleton-noise" => {
                let s = number("a duration in seconds ≥ 0")?;
                if s < 0.0 {
                    return Err(bad("a duration in seconds ≥ 0"));
                }
                Fault::SkeletonNoise(s)
            }
            other => return Err(FaultError::Unknown(other.to_owned())),
        })
    }
}

impl FromStr for Fault {
    type Err = FaultError;

    /// `NAME=VALUE`.
    fn from_str(s: &str) -> Result<Fault, FaultError> {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| FaultError::Form(s.to_owned()))?;
        Fault::parse(name.trim(), value)
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::LinkDrop(s) => write!(f, "link-drop={s}"),
            Fault::ByteError(p) => write!(f, "byte-error={p}"),
            Fault::GyroBias(b) => write!(f, "gyro-bias={b}"),
            Fault::AccelNoise(k) => write!(f, "accel-noise={k}"),
            Fault::MotorLoss(n) => write!(f, "motor-loss={n}"),
            Fault::Battery(v) => write!(f, "battery={v}"),
            Fault::VisionDrop(s) => write!(f, "vision-drop={s}"),
            Fault::SkeletonNoise(s) => write!(f, "skeleton-noise={s}"),
            Fault::Lighting(g) => write!(f, "lighting={g}"),
            Fault::Distractor(on) => write!(f, "distractor={}", u8::from(*on)),
            Fault::CameraNoise(k) => write!(f, "camera-noise={k}"),
            Fault::TargetOccluded(s) => write!(f, "target-occluded={s}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_name_parses_and_prints_back() {
        let good = [
            ("link-drop", "3", Fault::LinkDrop(3.0)),
            ("byte-error", "0.01", Fault::ByteError(0.01)),
            ("gyro-bias", "-2.5", Fault::GyroBias(-2.5)),
            ("accel-noise", "4", Fault::AccelNoise(4.0)),
            ("motor-loss", "6", Fault::MotorLoss(6)),
            ("battery", "19.8", Fault::Battery(19.8)),
            ("vision-drop", "2", Fault::VisionDrop(2.0)),
            ("lighting", "0.5", Fault::Lighting(0.5)),
            ("distractor", "1", Fault::Distractor(true)),
            ("distractor", "0", Fault::Distractor(false)),
            ("camera-noise", "3", Fault::CameraNoise(3.0)),
            ("target-occluded", "1.5", Fault::TargetOccluded(1.5)),
            ("skeleton-noise", "20", Fault::SkeletonNoise(20.0)),
        ];
        for (name, value, want) in good {
            let got = Fault::parse(name, value);
            assert_eq!(got, Ok(want), "{name}={value}");
            let text = want.to_string();
            assert_eq!(text.parse::<Fault>(), Ok(want), "{text}");
            assert!(FAULT_NAMES.contains(&name));
        }
        assert_eq!(
            " lighting = 2 ".trim().parse::<Fault>(),
            Ok(Fault::Lighting(2.0))
        );
    }

    #[test]
    fn bad_values_are_refused_with_what_was_expected() {
        let bad = [
            ("lighting", "-0.1", "a light gain"),
            ("lighting", "dark", "a light gain"),
            ("lighting", "inf", "a light gain"),
            ("distractor", "2", "1 (on) or 0 (off)"),
            ("distractor", "yes", "1 (on) or 0 (off)"),
            ("distractor", "", "1 (on) or 0 (off)"),
            ("camera-noise", "-1", "a factor"),
            ("camera-noise", "NaN", "a factor"),
            ("target-occluded", "-3", "a duration"),
            ("target-occluded", "soon", "a duration"),
            ("skeleton-noise", "-1", "a duration"),
            ("motor-loss", "7", "a motor number"),
            ("vision-drop", "-1", "a duration"),
        ];
        for (name, value, what) in bad {
            match Fault::parse(name, value) {
                Err(e @ FaultError::BadValue { .. }) => {
                    assert!(e.to_string().contains(what), "{name}={value}: {e}")
                }
                other => panic!("{name}={value}: {other:?}"),
            }
        }
        assert!(matches!(
            "glare=1".parse::<Fault>(),
            Err(FaultError::Unknown(_))
        ));
        assert!(matches!(
            "lighting".parse::<Fault>(),
            Err(FaultError::Form(_))
        ));
        let e = Fault::parse("glare", "1").expect_err("unknown");
        assert!(e.to_string().contains("target-occluded"), "{e}");
    }

    proptest! {
        /// Any text is either a fault or an error, never a panic; what parses prints
        /// back to the same fault.
        #[test]
        fn parsing_never_panics_and_round_trips(name in "[a-z-]{0,16}", value in "\\PC{0,12}") {
            if let Ok(f) = Fault::parse(&name, &value) {
                prop_assert_eq!(f.to_string().parse::<Fault>(), Ok(f));
            }
        }

        #[test]
        fn scene_factors_round_trip(g in 0.0f64..100.0, s in 0.0f64..1e6) {
            for f in [Fault::Lighting(g), Fault::CameraNoise(g), Fault::TargetOccluded(s)] {
                prop_assert_eq!(f.to_string().parse::<Fault>(), Ok(f));
            }
        }
    }
}
