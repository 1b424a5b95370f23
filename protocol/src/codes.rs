//! Values of the code- and flag-valued tokens (`fm`, `fa`, `ff`, `fp`, `ke`).
//!
//! These are part of the wire contract (SPEC §3), so both sides take them from here.

/// Flight mode reported in `fm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum FlightMode {
    #[default]
    Ground = 0,
    Preflight = 1,
    Tracking = 2,
    Landing = 3,
    Manual = 4,
    /// On the floor with the motors at idle, waiting for a take-off (SPEC §4: the
    /// MAVLink world arms before it takes off).
    Armed = 5,
}

impl FlightMode {
    pub const ALL: [FlightMode; 6] = [
        FlightMode::Ground,
        FlightMode::Preflight,
        FlightMode::Tracking,
        FlightMode::Landing,
        FlightMode::Manual,
        FlightMode::Armed,
    ];

    pub fn from_wire(v: i32) -> Option<FlightMode> {
        FlightMode::ALL.get(usize::try_from(v).ok()?).copied()
    }

    pub const fn name(self) -> &'static str {
        match self {
            FlightMode::Ground => "Ground",
            FlightMode::Preflight => "Preflight",
            FlightMode::Tracking => "Tracking",
            FlightMode::Landing => "Landing",
            FlightMode::Manual => "Manual",
            FlightMode::Armed => "Armed",
        }
    }

    /// Whether the vehicle may be off the floor (its motors may lift it).
    pub const fn is_airborne(self) -> bool {
        !matches!(self, FlightMode::Ground | FlightMode::Armed)
    }

    /// Whether the motors turn in this mode (Armed: at idle).
    pub const fn motors_on(self) -> bool {
        !matches!(self, FlightMode::Ground)
    }
}

/// Motor state reported in `fa`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum MotorState {
    #[default]
    Off = 0,
    Flying = 1,
    Test = 2,
}

impl MotorState {
    pub fn from_wire(v: i32) -> Option<MotorState> {
        match v {
            0 => Some(MotorState::Off),
            1 => Some(MotorState::Flying),
            2 => Some(MotorState::Test),
            _ => None,
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            MotorState::Off => "off",
            MotorState::Flying => "flying",
            MotorState::Test => "motor test",
        }
    }
}

/// A set of one-bit flags carried in one token; the bits and their names are listed once.
macro_rules! flag_set {
    ($(#[$doc:meta])* $name:ident { $( $(#[$fdoc:meta])* $flag:ident = $bit:literal, $label:literal; )* }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
        pub struct $name(pub u8);

        impl $name {
            $( $(#[$fdoc])* pub const $flag: $name = $name($bit); )*

            /// Every flag with its name, lowest bit first.
            pub const NAMED: [($name, &'static str); [$($bit),*].len()] = [ $( ($name::$flag, $label), )* ];

            /// Every flag set.
            pub const fn all() -> $name {
                $name(0 $( | $bit )*)
            }

            pub const fn empty() -> $name {
                $name(0)
            }

            pub const fn contains(self, other: $name) -> bool {
                self.0 & other.0 == other.0 && other.0 != 0
            }

            pub fn set(&mut self, flag: $name, on: bool) {
                if on {
                    self.0 |= flag.0;
                } else {
                    self.0 &= !flag.0;
                }
            }

            /// This set with `flag` set or cleared.
            #[must_use]
            pub fn with(mut self, flag: $name, on: bool) -> $name {
                self.set(flag, on);
                self
            }

            pub const fn is_empty(self) -> bool {
                self.0 == 0
            }

            /// Names of the flags that are set.
            pub fn names(self) -> impl Iterator<Item = &'static str> {
                $name::NAMED
                    .into_iter()
                    .filter(move |(f, _)| self.contains(*f))
                    .map(|(_, n)| n)
            }
        }
    };
}

flag_set! {
    /// Failsafe flag bits reported in `ff`.
    Failsafe {
        LINK_LOST = 1, "link lost";
        BATTERY_LOW = 2, "battery low";
        BATTERY_CRITICAL = 4, "battery critical";
        VISION_LOST = 8, "vision lost";
        KILLED = 16, "killed";
        SENSOR_FAULT = 32, "sensor fault";
    }
}

flag_set! {
    /// What the vehicle decides its commands on, reported in `fp` (see [`crate::fsm`]):
    /// each bit is set only on a valid, fresh measurement, never by default.
    Readiness {
        /// The battery has been measured and every cell of the recent readings is at or
        /// above the low threshold, and no battery flag is set.
        BATTERY_OK = 1, "battery ok";
        /// The attitude filter is initialised, IMU samples are fresh, no sensor fault.
        SENSORS_OK = 2, "sensors ok";
        /// A heartbeat arrived within the link timeout.
        HEARTBEAT = 4, "heartbeat";
        /// Motor test is off.
        MOTORS_IDLE = 8, "motors idle";
        /// Vision has a valid fix on the target (leaving Manual goes to Tracking).
        TARGET = 16, "target";
    }
}

/// Reason of a rejected command, reported in `ke`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum RejectReason {
    /// The command broke the grammar (overflow counts here too).
    Syntax = 1,
    Checksum = 2,
    Unknown = 3,
    Range = 4,
    /// Not accepted in the current flight state.
    WrongState = 5,
    /// The vehicle runs `--strict` and the command had no checksum.
    ChecksumRequired = 6,
    /// Accepted in this state, but a precondition failed (battery low, no heartbeat…).
    Precondition = 7,
}

impl RejectReason {
    pub fn from_wire(v: i32) -> Option<RejectReason> {
        Some(match v {
            1 => RejectReason::Syntax,
            2 => RejectReason::Checksum,
            3 => RejectReason::Unknown,
            4 => RejectReason::Range,
            5 => RejectReason::WrongState,
            6 => RejectReason::ChecksumRequired,
            7 => RejectReason::Precondition,
            _ => return None,
        })
    }

    pub const fn describe(self) -> &'static str {
        match self {
            RejectReason::Syntax => "syntax",
            RejectReason::Checksum => "checksum",
            RejectReason::Unknown => "unknown token",
            RejectReason::Range => "out of range",
            RejectReason::WrongState => "wrong state",
            RejectReason::ChecksumRequired => "checksum required",
            RejectReason::Precondition => "precondition failed",
        }
    }
}
