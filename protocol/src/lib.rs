//! The Hexa wire format and the one dictionary of every token.
//!
//! - [`dictionary`]: the table — kind, channel, name, quantity, unit, scale, range,
//!   direction — and the typed handle [`TokenId`].
//! - [`decode`]: streaming, allocation-free decoders for both directions.
//! - [`encode`]: encoders into a caller's buffer.
//! - [`codes`]: the values of the code- and flag-valued tokens.
//! - [`fsm`]: the command contract — the flight state machine and its preconditions,
//!   run by the vehicle to decide a command and by the station to offer it.
//! - [`gesture`]: the operator's gesture classes, the input each asks for, and the
//!   codes of the gesture tokens.
//! - [`decimal`]: exact decimal text of wire values (`Entry::decimal`), no floats.
//! - [`reference`]: the protocol document, generated from the table.
//! - [`serial`]: the line's baud rates, one range for every program.
//!
//! `no_std`; the `std` feature adds `io::Write` helpers.
//!
//! ```
//! use hexa_protocol::{Decoder, TokenId};
//! let mut dec = Decoder::downlink();
//! let mut got = Vec::new();
//! dec.feed(b"[gx30]", |t| got.push(t));
//! assert_eq!(got[0].unwrap().id, TokenId::GyroX);
//! assert_eq!(got[0].unwrap().value, 30);
//! ```
#![no_std]

pub mod codes;
pub mod decimal;
pub mod decode;
pub mod dictionary;
pub mod encode;
pub mod fsm;
pub mod gesture;
pub mod reference;
pub mod serial;

pub use codes::{Failsafe, FlightMode, MotorState, Readiness, RejectReason};
pub use decimal::Decimal;
pub use decode::{ChecksumPolicy, Counters, DecodeError, Decoder, MAX_TOKEN_LEN, Token};
pub use dictionary::{
    COUNT, DICTIONARY, Direction, Entry, GainTerm, Group, Link, LoopAxis, TokenId, Unit,
};
pub use encode::{EncodeError, Encoder, encode};
#[cfg(feature = "std")]
pub use encode::{push_token, write_token};
