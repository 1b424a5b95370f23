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
    /// The body tracker reports noise skeletons (clutter) instead of the operator for
    /// this many seconds.
    SkeletonNoise(f64),
}

/// Fault names as the command line and scripts spell them.
pub const FAULT_NAMES: [&str; 8] = [
    "link-drop",
    "byte-error",
    "gyro-bias",
    "accel-noise",
    "motor-loss",
    "battery",
    "vision-drop",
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
        }
    }
}
