//! The serial line the tokens travel on (an XBee pair, a USB adapter, a pseudo-terminal):
//! 8N1 at a baud rate both ends agree on. One range for every program that takes one.

use core::ops::RangeInclusive;

/// The thesis's XBee link, and every program's default.
pub const DEFAULT_BAUD: u32 = 115_200;

/// The rates a station and a vehicle accept: from an XBee's slowest setting (1200) to
/// what USB-serial adapters do (4 Mbaud). The telemetry schedule is sized to the rate,
/// so a rate far outside this is a typo, not a link.
pub const BAUD_RANGE: RangeInclusive<u32> = 1200..=4_000_000;

/// Why a baud rate was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum BaudError {
    #[error("not a baud rate (a whole number, e.g. 115200)")]
    NotANumber,
    #[error("{0} baud is outside 1200…4000000")]
    OutOfRange(u32),
}

/// A baud rate inside [`BAUD_RANGE`].
pub fn check_baud(baud: u32) -> Result<u32, BaudError> {
    if BAUD_RANGE.contains(&baud) {
        Ok(baud)
    } else {
        Err(BaudError::OutOfRange(baud))
    }
}

/// A baud rate from text, as a command line gives it (`--baud 57600`).
pub fn parse_baud(text: &str) -> Result<u32, BaudError> {
    let baud = text.trim().parse().map_err(|_| BaudError::NotANumber)?;
    check_baud(baud)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_holds_and_nothing_else_parses() {
        assert_eq!(parse_baud("115200"), Ok(115_200));
        assert_eq!(parse_baud("1200"), Ok(1200));
        assert_eq!(parse_baud("4000000"), Ok(4_000_000));
        assert_eq!(parse_baud("1199"), Err(BaudError::OutOfRange(1199)));
        assert_eq!(parse_baud("4000001"), Err(BaudError::OutOfRange(4_000_001)));
        for bad in ["", "fast", "-9600", "9600.0", "0x2580"] {
            assert_eq!(parse_baud(bad), Err(BaudError::NotANumber), "{bad:?}");
        }
    }
}
