//! Values of the code- and flag-valued tokens (`fm`, `fa`, `ff`, `ke`).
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
}

impl FlightMode {
    pub const ALL: [FlightMode; 5] = [
        FlightMode::Ground,
        FlightMode::Preflight,
        FlightMode::Tracking,
        FlightMode::Landing,
        FlightMode::Manual,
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
        }
    }

    /// Whether the motors turn and the vehicle may be off the floor.
    pub const fn is_airborne(self) -> bool {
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

/// Failsafe flag bits reported in `ff`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Failsafe(pub u8);

impl Failsafe {
    pub const LINK_LOST: Failsafe = Failsafe(1);
    pub const BATTERY_LOW: Failsafe = Failsafe(2);
    pub const BATTERY_CRITICAL: Failsafe = Failsafe(4);
    pub const VISION_LOST: Failsafe = Failsafe(8);
    pub const KILLED: Failsafe = Failsafe(16);
    pub const SENSOR_FAULT: Failsafe = Failsafe(32);

    /// Every flag with its name, lowest bit first.
    pub const NAMED: [(Failsafe, &'static str); 6] = [
        (Failsafe::LINK_LOST, "link lost"),
        (Failsafe::BATTERY_LOW, "battery low"),
        (Failsafe::BATTERY_CRITICAL, "battery critical"),
        (Failsafe::VISION_LOST, "vision lost"),
        (Failsafe::KILLED, "killed"),
        (Failsafe::SENSOR_FAULT, "sensor fault"),
    ];

    pub const fn empty() -> Failsafe {
        Failsafe(0)
    }

    pub const fn contains(self, other: Failsafe) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    pub fn set(&mut self, flag: Failsafe, on: bool) {
        if on {
            self.0 |= flag.0;
        } else {
            self.0 &= !flag.0;
        }
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Names of the flags that are set.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Failsafe::NAMED
            .into_iter()
            .filter(move |(f, _)| self.contains(*f))
            .map(|(_, n)| n)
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
