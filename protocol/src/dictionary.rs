//! The dictionary: every token on the wire, defined once.
//!
//! `dictionary!` below is the only list of tokens in the project. The typed handle
//! [`TokenId`], the lookup table used by the decoders, the physical conversions, the
//! labels the station draws and the CSV headers it writes are all derived from it.

use crate::decimal::Decimal;

/// Which way a token travels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Vehicle → station, framed `[KCvalue]`.
    Downlink,
    /// Station → vehicle, framed `KCvalue;`.
    Uplink,
    /// Both ways (motor outputs, PID gains).
    Both,
}

impl Direction {
    /// Whether a token of this direction may be received by a decoder of `link`.
    pub const fn allows(self, link: Link) -> bool {
        allows(self, link)
    }
}

/// One side of the link: the framing a decoder or encoder speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Link {
    Downlink,
    Uplink,
}

/// Physical unit of a token after scaling (`wire × scale`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    Seconds,
    DegPerSecond,
    StandardGravity,
    MicroTesla,
    Degree,
    Metre,
    Microsecond,
    Volt,
    Percent,
    /// Image pixels (a blob's area is a count of them).
    Pixel,
    /// Codes, counts, flags and dimensionless gains.
    None,
}

impl Unit {
    /// Symbol for people (labels, docs).
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::Seconds => "s",
            Unit::DegPerSecond => "°/s",
            Unit::StandardGravity => "g",
            Unit::MicroTesla => "µT",
            Unit::Degree => "°",
            Unit::Metre => "m",
            Unit::Microsecond => "µs",
            Unit::Volt => "V",
            Unit::Percent => "%",
            Unit::Pixel => "px",
            Unit::None => "",
        }
    }

    /// ASCII spelling for file headers and identifiers.
    pub const fn ascii(self) -> &'static str {
        match self {
            Unit::Seconds => "s",
            Unit::DegPerSecond => "deg_s",
            Unit::StandardGravity => "g",
            Unit::MicroTesla => "uT",
            Unit::Degree => "deg",
            Unit::Metre => "m",
            Unit::Microsecond => "us",
            Unit::Volt => "V",
            Unit::Percent => "pct",
            Unit::Pixel => "px",
            Unit::None => "",
        }
    }
}

/// What a token measures or commands; the station groups plots by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Group {
    Clock,
    Rates,
    Acceleration,
    Field,
    Attitude,
    Reference,
    Position,
    Setpoint,
    Vision,
    Gestures,
    Ultrasonic,
    Motors,
    Collective,
    Battery,
    Mode,
    Counters,
    Gains,
    Heartbeat,
    FlightCommand,
    ManualReference,
    MotorTest,
    StepTest,
}

impl Group {
    pub const fn title(self) -> &'static str {
        match self {
            Group::Clock => "Clock",
            Group::Rates => "Angular rates",
            Group::Acceleration => "Accelerations",
            Group::Field => "Magnetic field",
            Group::Attitude => "Attitude estimate",
            Group::Reference => "Attitude reference",
            Group::Position => "Position",
            Group::Setpoint => "Position setpoint",
            Group::Vision => "Vision",
            Group::Gestures => "Gestures",
            Group::Ultrasonic => "Ultrasonic",
            Group::Motors => "Motors",
            Group::Collective => "Collective",
            Group::Battery => "Battery",
            Group::Mode => "Flight mode and flags",
            Group::Counters => "Link counters",
            Group::Gains => "PID gains",
            Group::Heartbeat => "Heartbeat",
            Group::FlightCommand => "Flight commands",
            Group::ManualReference => "Manual references",
            Group::MotorTest => "Motor test",
            Group::StepTest => "Step test",
        }
    }
}

/// One row of the dictionary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub id: TokenId,
    /// KIND letter on the wire (case-sensitive).
    pub kind: u8,
    /// CHANNEL letter or digit on the wire.
    pub channel: u8,
    /// Identifier-style name (`gyro_x`); CSV headers and code derive from it.
    pub name: &'static str,
    /// What the value is, for people.
    pub quantity: &'static str,
    pub group: Group,
    /// Unit of the physical value.
    pub unit: Unit,
    /// Wire value × scale = physical value.
    pub scale: f64,
    /// Unit of the wire value, for the protocol document.
    pub wire_unit: &'static str,
    /// Inclusive wire range.
    pub min: i32,
    pub max: i32,
    pub direction: Direction,
}

impl Entry {
    pub const fn in_range(&self, wire: i32) -> bool {
        wire >= self.min && wire <= self.max
    }

    /// The two letters as a string slice (`"gx"`).
    pub fn letters(&self) -> [u8; 2] {
        [self.kind, self.channel]
    }

    /// Physical value of a wire value.
    pub fn to_physical(&self, wire: i32) -> f64 {
        wire as f64 * self.scale
    }

    /// Digits after the decimal point of a physical value at the wire unit's precision:
    /// `scale` is `10^-decimals` for every entry (checked when the crate compiles).
    pub fn decimals(&self) -> u8 {
        DECIMALS[self.id as usize]
    }

    /// Exact text of the physical value of `wire` at the wire unit's precision:
    /// `-5` mg is `-0.005`, `300` mg `0.300`, `454` × 0.1 µT `45.4`, a motor's 1500 µs
    /// `1500`. Made from the integer, so no binary float rounding reaches the text
    /// (`wire as f64 * scale` would give `0.30000000000000004`).
    pub fn decimal(&self, wire: i32) -> Decimal {
        Decimal::fixed(wire < 0, u64::from(wire.unsigned_abs()), self.decimals())
    }

    /// Physical value as f32 (for stores that keep f32 samples).
    pub fn to_physical_f32(&self, wire: i32) -> f32 {
        self.to_physical(wire) as f32
    }

    /// Nearest wire value of a physical value, or `None` when it is not finite or
    /// outside the dictionary's range.
    pub fn from_physical(&self, physical: f64) -> Option<i32> {
        let wire = physical / self.scale;
        if !wire.is_finite() {
            return None;
        }
        let rounded = round_half_away(wire);
        if rounded < self.min as f64 || rounded > self.max as f64 {
            return None;
        }
        Some(rounded as i32)
    }

    /// Nearest wire value, clamped into the range; NaN maps to the value nearest zero.
    pub fn from_physical_clamped(&self, physical: f64) -> i32 {
        let wire = physical / self.scale;
        let wire = if wire.is_nan() { 0.0 } else { wire };
        let clamped = round_half_away(wire).clamp(self.min as f64, self.max as f64);
        clamped as i32
    }
}

/// `f64::round` needs std; this is the same for the magnitudes the wire carries.
fn round_half_away(x: f64) -> f64 {
    if x >= 0.0 {
        let t = x as i64 as f64; // truncation; |x| < 2^53 for every in-range value
        if x - t >= 0.5 { t + 1.0 } else { t }
    } else {
        -round_half_away(-x)
    }
}

macro_rules! dictionary {
    ($( $id:ident = $k:literal $c:literal, $name:literal, $qty:literal, $group:ident,
        $unit:ident, $scale:literal, $wire_unit:literal, $min:expr, $max:expr, $dir:ident; )*) => {
        /// Typed handle of a dictionary entry: callers never write raw letters.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[repr(u8)]
        pub enum TokenId { $( $id, )* }

        /// The dictionary, indexed by `TokenId as usize`.
        pub static DICTIONARY: &[Entry] = &[
            $( Entry {
                id: TokenId::$id,
                kind: $k,
                channel: $c,
                name: $name,
                quantity: $qty,
                group: Group::$group,
                unit: Unit::$unit,
                scale: $scale,
                wire_unit: $wire_unit,
                min: $min,
                max: $max,
                direction: Direction::$dir,
            }, )*
        ];

        impl TokenId {
            /// Every token, in dictionary order.
            pub const ALL: &'static [TokenId] = &[ $( TokenId::$id, )* ];
        }
    };
}

const I32MAX: i32 = i32::MAX;

dictionary! {
    // ---- downlink -------------------------------------------------------------------------
    Clock = b't' b'm', "clock", "vehicle clock since boot; starts a telemetry cycle", Clock, Seconds, 0.001, "ms", 0, I32MAX, Downlink;
    GyroX = b'g' b'x', "gyro_x", "body angular rate x (roll)", Rates, DegPerSecond, 0.1, "0.1 °/s", -20000, 20000, Downlink;
    GyroY = b'g' b'y', "gyro_y", "body angular rate y (pitch)", Rates, DegPerSecond, 0.1, "0.1 °/s", -20000, 20000, Downlink;
    GyroZ = b'g' b'z', "gyro_z", "body angular rate z (yaw)", Rates, DegPerSecond, 0.1, "0.1 °/s", -20000, 20000, Downlink;
    AccelX = b'a' b'x', "accel_x", "specific force, body x", Acceleration, StandardGravity, 0.001, "mg", -16000, 16000, Downlink;
    AccelY = b'a' b'y', "accel_y", "specific force, body y", Acceleration, StandardGravity, 0.001, "mg", -16000, 16000, Downlink;
    AccelZ = b'a' b'z', "accel_z", "specific force, body z (−1000 at rest, level)", Acceleration, StandardGravity, 0.001, "mg", -16000, 16000, Downlink;
    FieldX = b'm' b'x', "field_x", "magnetic field, body x, hard-iron corrected", Field, MicroTesla, 0.1, "0.1 µT", -8000, 8000, Downlink;
    FieldY = b'm' b'y', "field_y", "magnetic field, body y, hard-iron corrected", Field, MicroTesla, 0.1, "0.1 µT", -8000, 8000, Downlink;
    FieldZ = b'm' b'z', "field_z", "magnetic field, body z, hard-iron corrected", Field, MicroTesla, 0.1, "0.1 µT", -8000, 8000, Downlink;
    EstRoll = b'e' b'x', "est_roll", "estimated roll", Attitude, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    EstPitch = b'e' b'y', "est_pitch", "estimated pitch", Attitude, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    EstYaw = b'e' b'z', "est_yaw", "estimated yaw", Attitude, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    RefRoll = b'r' b'x', "ref_roll", "attitude reference roll", Reference, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    RefPitch = b'r' b'y', "ref_pitch", "attitude reference pitch", Reference, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    RefYaw = b'r' b'z', "ref_yaw", "attitude reference yaw", Reference, Degree, 0.01, "0.01°", -18000, 18000, Downlink;
    PosX = b'p' b'x', "pos_x", "position relative to the target, north", Position, Metre, 0.001, "mm", -10000, 10000, Downlink;
    PosY = b'p' b'y', "pos_y", "position relative to the target, east", Position, Metre, 0.001, "mm", -10000, 10000, Downlink;
    PosZ = b'p' b'z', "pos_z", "position relative to the target, down", Position, Metre, 0.001, "mm", -10000, 10000, Downlink;
    SetX = b'q' b'x', "setpoint_x", "position setpoint relative to the target, north", Setpoint, Metre, 0.001, "mm", -10000, 10000, Downlink;
    SetY = b'q' b'y', "setpoint_y", "position setpoint relative to the target, east", Setpoint, Metre, 0.001, "mm", -10000, 10000, Downlink;
    SetZ = b'q' b'z', "setpoint_z", "position setpoint relative to the target, down", Setpoint, Metre, 0.001, "mm", -10000, 10000, Downlink;
    PosValid = b'p' b'v', "pos_valid", "relative position: 0 unknown (no vision fix within the timeout), 1 measured", Position, None, 1.0, "—", 0, 1, Downlink;
    VisionDetected = b'v' b'd', "vision_detected", "vision: target detected (0/1)", Vision, None, 1.0, "—", 0, 1, Downlink;
    VisionArea = b'v' b'a', "vision_area", "vision: area of the chosen blob, 0 = no blob", Vision, Pixel, 1.0, "px", 0, 307200, Downlink;
    VisionDepth = b'v' b'r', "vision_depth", "vision: distance to the target the position used, 0 = none", Vision, Metre, 0.001, "mm", 0, 6000, Downlink;
    GestureHuman = b'o' b'h', "gesture_human", "gestures: the last window's skeleton is human (1) or noise (0)", Gestures, None, 1.0, "—", 0, 1, Downlink;
    GestureClass = b'o' b'c', "gesture_class", "gestures: the last window's class: 0 none, 1 idle, 2 takeoff_landing, 3 proceed, 4 retreat, 5 other (no gesture of the vocabulary)", Gestures, None, 1.0, "code", 0, 5, Downlink;
    GestureConfidence = b'o' b'p', "gesture_confidence", "gestures: the network's probability of that class", Gestures, Percent, 1.0, "%", 0, 100, Downlink;
    GestureInput = b'o' b'i', "gesture_input", "gestures: FSM input of the last gesture: 0 none, 1 take off, 2 land, 3 proceed, 4 retreat; +8 refused by the table", Gestures, None, 1.0, "code", 0, 12, Downlink;
    GestureCount = b'o' b'n', "gesture_inputs", "gestures: inputs handed to the FSM since boot (a change is a new gesture input)", Gestures, None, 1.0, "count", 0, I32MAX, Downlink;
    Ultrasonic = b'h' b'u', "ultrasonic", "ultrasonic range to the floor, 0 = no echo", Ultrasonic, Metre, 0.001, "mm", 0, 4000, Downlink;
    Collective = b'c' b't', "collective", "collective throttle", Collective, Microsecond, 1.0, "µs", 1000, 2000, Downlink;
    PackVoltage = b'b' b'v', "pack_voltage", "battery pack voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell1 = b'b' b'1', "cell_1", "battery cell 1 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell2 = b'b' b'2', "cell_2", "battery cell 2 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell3 = b'b' b'3', "cell_3", "battery cell 3 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell4 = b'b' b'4', "cell_4", "battery cell 4 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell5 = b'b' b'5', "cell_5", "battery cell 5 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    Cell6 = b'b' b'6', "cell_6", "battery cell 6 voltage", Battery, Volt, 0.001, "mV", 0, 30000, Downlink;
    FlightMode = b'f' b'm', "flight_mode", "flight mode: 0 Ground, 1 Preflight, 2 Tracking, 3 Landing, 4 Manual, 5 Armed", Mode, None, 1.0, "code", 0, 5, Downlink;
    MotorsArmed = b'f' b'a', "motor_state", "motors: 0 off, 1 flying, 2 motor test", Mode, None, 1.0, "code", 0, 2, Downlink;
    FailsafeFlags = b'f' b'f', "failsafe", "failsafe flags: 1 link lost, 2 battery low, 4 battery critical, 8 vision lost, 16 killed, 32 sensor fault", Mode, None, 1.0, "bits", 0, 63, Downlink;
    Readiness = b'f' b'p', "readiness", "what the vehicle judges commands on: 1 battery ok, 2 sensors ok, 4 heartbeat, 8 motors idle, 16 target", Mode, None, 1.0, "bits", 0, 31, Downlink;
    Accepted = b'k' b'a', "cmd_accepted", "commands accepted since boot", Counters, None, 1.0, "count", 0, I32MAX, Downlink;
    Rejected = b'k' b'r', "cmd_rejected", "commands rejected since boot", Counters, None, 1.0, "count", 0, I32MAX, Downlink;
    RejectCode = b'k' b'e', "reject_reason", "reason of the last rejection (see RejectReason)", Counters, None, 1.0, "code", 0, 7, Downlink;
    HeartbeatEcho = b'k' b'h', "heartbeat_echo", "last heartbeat sequence number received", Heartbeat, None, 1.0, "—", 0, I32MAX, Downlink;
    TelemetryLoad = b't' b'l', "telemetry_load", "telemetry schedule load, share of link capacity", Counters, Percent, 1.0, "%", 0, 100, Downlink;
    // ---- both ways ------------------------------------------------------------------------
    Motor1 = b'M' b'1', "motor_1", "motor 1 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    Motor2 = b'M' b'2', "motor_2", "motor 2 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    Motor3 = b'M' b'3', "motor_3", "motor 3 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    Motor4 = b'M' b'4', "motor_4", "motor 4 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    Motor5 = b'M' b'5', "motor_5", "motor 5 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    Motor6 = b'M' b'6', "motor_6", "motor 6 command (uplink: motor test output)", Motors, Microsecond, 1.0, "µs", 1000, 2000, Both;
    GainPRoll = b'P' b'r', "gain_p_roll", "roll PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainPPitch = b'P' b'p', "gain_p_pitch", "pitch PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainPYaw = b'P' b'h', "gain_p_yaw", "yaw PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainPX = b'P' b'x', "gain_p_x", "x position PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainPY = b'P' b'y', "gain_p_y", "y position PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainPZ = b'P' b'z', "gain_p_z", "z position PID proportional gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIRoll = b'I' b'r', "gain_i_roll", "roll PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIPitch = b'I' b'p', "gain_i_pitch", "pitch PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIYaw = b'I' b'h', "gain_i_yaw", "yaw PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIX = b'I' b'x', "gain_i_x", "x position PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIY = b'I' b'y', "gain_i_y", "y position PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainIZ = b'I' b'z', "gain_i_z", "z position PID integral gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDRoll = b'D' b'r', "gain_d_roll", "roll PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDPitch = b'D' b'p', "gain_d_pitch", "pitch PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDYaw = b'D' b'h', "gain_d_yaw", "yaw PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDX = b'D' b'x', "gain_d_x", "x position PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDY = b'D' b'y', "gain_d_y", "y position PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    GainDZ = b'D' b'z', "gain_d_z", "z position PID derivative gain", Gains, None, 0.001, "×0.001", 0, 1000000, Both;
    // ---- uplink ---------------------------------------------------------------------------
    Heartbeat = b'H' b'b', "heartbeat", "heartbeat sequence number, sent at 10 Hz", Heartbeat, None, 1.0, "—", 0, I32MAX, Uplink;
    TakeOff = b'C' b't', "cmd_take_off", "FSM input: take off", FlightCommand, None, 1.0, "—", 1, 1, Uplink;
    Land = b'C' b'l', "cmd_land", "FSM input: landing", FlightCommand, None, 1.0, "—", 1, 1, Uplink;
    Proceed = b'C' b'p', "cmd_proceed", "FSM input: proceed (distance −0.25 m)", FlightCommand, None, 1.0, "—", 1, 1, Uplink;
    Retreat = b'C' b'r', "cmd_retreat", "FSM input: retreat (distance +0.25 m)", FlightCommand, None, 1.0, "—", 1, 1, Uplink;
    Manual = b'C' b'm', "cmd_manual", "manual mode: 1 enter, 0 leave", FlightCommand, None, 1.0, "—", 0, 1, Uplink;
    Arm = b'C' b'a', "cmd_arm", "arm: 1 motors at idle (Armed), 0 disarm", FlightCommand, None, 1.0, "—", 0, 1, Uplink;
    Kill = b'K' b'k', "cmd_kill", "kill: motors off now, mode Ground", FlightCommand, None, 1.0, "—", 1, 1, Uplink;
    ManualRoll = b'R' b'x', "manual_roll", "roll reference in Manual", ManualReference, Degree, 0.01, "0.01°", -2500, 2500, Uplink;
    ManualPitch = b'R' b'y', "manual_pitch", "pitch reference in Manual", ManualReference, Degree, 0.01, "0.01°", -2500, 2500, Uplink;
    ManualYawRate = b'R' b'z', "manual_yaw_rate", "yaw-rate reference in Manual", ManualReference, DegPerSecond, 0.01, "0.01 °/s", -9000, 9000, Uplink;
    ManualThrottle = b'T' b'c', "manual_throttle", "collective throttle in Manual", ManualReference, Microsecond, 1.0, "µs", 1000, 2000, Uplink;
    MotorTest = b'X' b'm', "motor_test", "motor test: 1 enable, 0 disable", MotorTest, None, 1.0, "—", 0, 1, Uplink;
    StepRoll = b'S' b'r', "step_roll", "step test: add to the roll reference", StepTest, Degree, 0.01, "0.01°", -2000, 2000, Uplink;
    StepPitch = b'S' b'p', "step_pitch", "step test: add to the pitch reference", StepTest, Degree, 0.01, "0.01°", -2000, 2000, Uplink;
    StepYaw = b'S' b'h', "step_yaw", "step test: add to the yaw reference", StepTest, Degree, 0.01, "0.01°", -9000, 9000, Uplink;
    StepX = b'S' b'x', "step_x", "step test: add to the x (north) setpoint", StepTest, Metre, 0.001, "mm", -1000, 1000, Uplink;
    StepY = b'S' b'y', "step_y", "step test: add to the y (east) setpoint", StepTest, Metre, 0.001, "mm", -1000, 1000, Uplink;
    StepZ = b'S' b'z', "step_z", "step test: add to the height setpoint (up positive)", StepTest, Metre, 0.001, "mm", -500, 500, Uplink;
    StepDuration = b'S' b'd', "step_duration", "step test: how long the next step lasts", StepTest, Seconds, 0.001, "ms", 200, 10000, Uplink;
    StepRunning = b's' b'r', "step_running", "step test being applied in this cycle: 0 none, 1 roll, 2 pitch, 3 yaw, 4 x, 5 y, 6 z", StepTest, None, 1.0, "code", 0, 6, Downlink;
}

/// Number of dictionary entries.
pub const COUNT: usize = TokenId::ALL.len();

impl TokenId {
    /// The dictionary row of this token.
    #[inline]
    pub fn entry(self) -> &'static Entry {
        &DICTIONARY[self as usize]
    }

    /// Look a token up by its two letters.
    #[inline]
    pub fn from_letters(kind: u8, channel: u8) -> Option<TokenId> {
        let idx = *LOOKUP.get(lookup_index(kind, channel)?)?;
        TokenId::ALL.get(idx as usize).copied()
    }

    /// Motor `i` (0 = M1 … 5 = M6).
    pub fn motor(i: usize) -> Option<TokenId> {
        let c = u8::try_from(i).ok().filter(|&i| i < 6)?;
        TokenId::from_letters(b'M', b'1' + c)
    }

    /// Battery cell `i` (0 = b1 … 5 = b6).
    pub fn cell(i: usize) -> Option<TokenId> {
        let c = u8::try_from(i).ok().filter(|&i| i < 6)?;
        TokenId::from_letters(b'b', b'1' + c)
    }

    /// Tokens that a decoder of `link` accepts.
    pub fn on(link: Link) -> impl Iterator<Item = TokenId> {
        TokenId::ALL
            .iter()
            .copied()
            .filter(move |t| t.entry().direction.allows(link))
    }

    /// The gain token for a loop letter and term.
    pub fn gain(term: GainTerm, axis: LoopAxis) -> TokenId {
        let kind = match term {
            GainTerm::P => b'P',
            GainTerm::I => b'I',
            GainTerm::D => b'D',
        };
        // Every (term, loop) pair is in the table; a miss would be a dictionary bug caught
        // by the `every_gain_exists` test, so fall back to the P roll gain rather than panic.
        TokenId::from_letters(kind, axis.letter()).unwrap_or(TokenId::GainPRoll)
    }
}

/// PID term of a gain token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GainTerm {
    P,
    I,
    D,
}

/// Control loop named by the channel letter of gain (and step) tokens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LoopAxis {
    Roll,
    Pitch,
    Yaw,
    X,
    Y,
    Z,
}

impl LoopAxis {
    pub const ALL: [LoopAxis; 6] = [
        LoopAxis::Roll,
        LoopAxis::Pitch,
        LoopAxis::Yaw,
        LoopAxis::X,
        LoopAxis::Y,
        LoopAxis::Z,
    ];

    /// The loop's code in `sr` (step running): 1 … 6 in [`LoopAxis::ALL`]'s order; 0 is none.
    pub const fn code(self) -> i32 {
        self as i32 + 1
    }

    pub fn from_code(code: i32) -> Option<LoopAxis> {
        code.checked_sub(1)
            .and_then(|i| usize::try_from(i).ok())
            .and_then(|i| LoopAxis::ALL.get(i).copied())
    }

    pub const fn letter(self) -> u8 {
        match self {
            LoopAxis::Roll => b'r',
            LoopAxis::Pitch => b'p',
            LoopAxis::Yaw => b'h',
            LoopAxis::X => b'x',
            LoopAxis::Y => b'y',
            LoopAxis::Z => b'z',
        }
    }
}

/// Index into [`LOOKUP`] for a pair of letters; `None` for bytes outside ASCII.
#[inline(always)]
pub(crate) const fn lookup_index(kind: u8, channel: u8) -> Option<usize> {
    if kind >= 128 || channel >= 128 {
        None
    } else {
        Some(((kind as usize) << 7) | channel as usize)
    }
}

/// Marks an empty cell of a lookup table.
pub(crate) const NO_TOKEN: u8 = u8::MAX;

/// (kind, channel) → entry index for every token a downlink decoder accepts; built at
/// compile time from the dictionary. 16 KiB, of which a decoder touches a few lines.
pub(crate) static LOOKUP_DOWNLINK: [u8; 128 * 128] = build_lookup(Link::Downlink);
/// The same for the uplink.
pub(crate) static LOOKUP_UPLINK: [u8; 128 * 128] = build_lookup(Link::Uplink);
/// Every token in either direction.
static LOOKUP: [u8; 128 * 128] = build_lookup_any();

/// Decimals of each entry's scale, by entry index (see [`Entry::decimals`]).
static DECIMALS: [u8; COUNT] = build_decimals();

/// Wire ranges by entry index, packed for the decoder's hot path.
pub(crate) static RANGES: [(i32, i32); COUNT] = build_ranges();

const fn allows(dir: Direction, link: Link) -> bool {
    matches!(
        (dir, link),
        (Direction::Both, _)
            | (Direction::Downlink, Link::Downlink)
            | (Direction::Uplink, Link::Uplink)
    )
}

const fn build_lookup(link: Link) -> [u8; 128 * 128] {
    let mut table = [NO_TOKEN; 128 * 128];
    let mut i = 0;
    while i < DICTIONARY.len() {
        let e = &DICTIONARY[i];
        if allows(e.direction, link) {
            table[((e.kind as usize) << 7) | e.channel as usize] = i as u8;
        }
        i += 1;
    }
    table
}

const fn build_lookup_any() -> [u8; 128 * 128] {
    let mut table = [NO_TOKEN; 128 * 128];
    let mut i = 0;
    while i < DICTIONARY.len() {
        let e = &DICTIONARY[i];
        let idx = ((e.kind as usize) << 7) | e.channel as usize;
        // Two entries with the same letters would make the dictionary ambiguous.
        assert!(
            table[idx] == NO_TOKEN,
            "duplicate token letters in the dictionary"
        );
        assert!(e.id as usize == i, "dictionary order must match TokenId");
        assert!(e.min <= e.max, "dictionary range is empty");
        assert!(
            e.kind < 128 && e.channel < 128,
            "token letters must be ASCII"
        );
        table[idx] = i as u8;
        i += 1;
    }
    assert!(DICTIONARY.len() < NO_TOKEN as usize);
    table
}

/// `d` such that `scale == 10^-d`, or `None` when the scale is not such a power of ten.
/// `1.0 / 10^d` is the f64 nearest to 10^-d, as is the literal `0.001`, so they compare
/// equal exactly when the dictionary means a power of ten.
const fn decimals_of(scale: f64) -> Option<u8> {
    let mut d = 0u8;
    let mut power = 1u64;
    while d <= 9 {
        if scale == 1.0 / power as f64 {
            return Some(d);
        }
        d += 1;
        power *= 10;
    }
    None
}

const fn build_decimals() -> [u8; COUNT] {
    let mut r = [0u8; COUNT];
    let mut i = 0;
    while i < COUNT {
        match decimals_of(DICTIONARY[i].scale) {
            Some(d) => r[i] = d,
            // The exact decimal text (`Entry::decimal`) relies on this.
            None => panic!("every dictionary scale must be 1, 0.1, 0.01, … 1e-9"),
        }
        i += 1;
    }
    r
}

const fn build_ranges() -> [(i32, i32); COUNT] {
    let mut r = [(0, 0); COUNT];
    let mut i = 0;
    while i < COUNT {
        r[i] = (DICTIONARY[i].min, DICTIONARY[i].max);
        i += 1;
    }
    r
}
