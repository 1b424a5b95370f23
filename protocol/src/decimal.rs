//! Exact decimal text of fixed-point numbers, without floats and without allocation.
//!
//! A wire value is an integer times a power-of-ten scale (see [`Entry::decimal`]), so its
//! exact text is the integer's digits with a decimal point placed `decimals` from the
//! right: `-5` mg at three decimals is `-0.005` g, never `-0.005000000000000001`. Going
//! through `f64` would add the binary rounding of the product back in.
//!
//! The same digit writer serves anyone holding a value already rounded to an integer
//! count of its last decimal (the simulator's run CSV does that with plant truth).
//!
//! [`Entry::decimal`]: crate::Entry::decimal

use core::fmt;

/// Most decimals [`Decimal`] places; more are clamped to this (u64 has 20 digits).
pub const MAX_DECIMALS: u8 = 19;

/// Room for `-`, 20 digits and `.` (or `-0.` and 19 decimals), rounded up.
const CAPACITY: usize = 24;

/// Digit pairs "00" … "99": two digits per division halves the divisions.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// The text of one number, held inline; [`Decimal::as_bytes`] / [`fmt::Display`].
#[derive(Clone, Copy)]
pub struct Decimal {
    buf: [u8; CAPACITY],
    /// The text is `buf[start..]`.
    start: u8,
}

impl Decimal {
    /// `±magnitude × 10^-decimals` with exactly `decimals` digits after the point (none
    /// and no point when `decimals` is 0) and a leading `0` before it: `fixed(true, 5, 3)`
    /// is `-0.005`, `fixed(false, 0, 2)` is `0.00`, `fixed(false, 1500, 0)` is `1500`.
    /// `negative` adds the sign whatever the magnitude, so a caller can keep the sign of a
    /// value that rounded to zero (as `format!("{:.2}", -0.001)` gives `-0.00`).
    #[inline] // across crates: the run CSV's columns have constant decimals
    pub fn fixed(negative: bool, magnitude: u64, decimals: u8) -> Decimal {
        let decimals = usize::from(decimals.min(MAX_DECIMALS));
        let mut buf = [0u8; CAPACITY];
        let mut at = CAPACITY;
        let mut rest = magnitude;
        let mut written = 0usize; // digits written, counting from the right
        // Fractional digits, then the point; pairs while two or more remain.
        while decimals - written >= 2 {
            let pair = (rest % 100) as usize * 2;
            rest /= 100;
            at -= 2;
            buf[at] = PAIRS[pair];
            buf[at + 1] = PAIRS[pair + 1];
            written += 2;
        }
        if decimals > written {
            at -= 1;
            buf[at] = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        if decimals > 0 {
            at -= 1;
            buf[at] = b'.';
        }
        // Integer digits: at least one.
        while rest >= 100 {
            let pair = (rest % 100) as usize * 2;
            rest /= 100;
            at -= 2;
            buf[at] = PAIRS[pair];
            buf[at + 1] = PAIRS[pair + 1];
        }
        if rest >= 10 {
            let pair = rest as usize * 2;
            at -= 2;
            buf[at] = PAIRS[pair];
            buf[at + 1] = PAIRS[pair + 1];
        } else {
            at -= 1;
            buf[at] = b'0' + rest as u8;
        }
        if negative {
            at -= 1;
            buf[at] = b'-';
        }
        Decimal {
            buf,
            start: at as u8,
        }
    }

    /// An integer with no decimals.
    pub fn integer(value: i64) -> Decimal {
        Decimal::fixed(value < 0, value.unsigned_abs(), 0)
    }

    /// The text, ASCII.
    #[inline]
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf[usize::from(self.start)..]
    }

    /// The text as a string slice.
    pub fn as_str(&self) -> &str {
        // Only ASCII digits, `-` and `.` are ever written, so this never fails.
        core::str::from_utf8(self.as_bytes()).unwrap_or("")
    }
}

impl fmt::Display for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl PartialEq<&str> for Decimal {
    fn eq(&self, other: &&str) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_the_point_and_pads_with_zeros() {
        assert_eq!(Decimal::fixed(true, 5, 3), "-0.005");
        assert_eq!(Decimal::fixed(false, 0, 3), "0.000");
        assert_eq!(Decimal::fixed(true, 0, 2), "-0.00");
        assert_eq!(Decimal::fixed(false, 0, 0), "0");
        assert_eq!(Decimal::fixed(false, 1001, 3), "1.001");
        assert_eq!(Decimal::fixed(true, 1001, 3), "-1.001");
        assert_eq!(Decimal::fixed(false, 454, 1), "45.4");
        assert_eq!(Decimal::fixed(false, 12345, 4), "1.2345");
        assert_eq!(Decimal::fixed(false, 12345, 5), "0.12345");
        assert_eq!(Decimal::fixed(false, 12345, 6), "0.012345");
        assert_eq!(Decimal::fixed(false, 1500, 0), "1500");
        assert_eq!(Decimal::integer(-2147483648), "-2147483648");
    }

    #[test]
    fn extremes_fit() {
        assert_eq!(
            Decimal::fixed(true, u64::MAX, 0),
            "-18446744073709551615"
        );
        assert_eq!(
            Decimal::fixed(true, u64::MAX, MAX_DECIMALS),
            "-1.8446744073709551615"
        );
        assert_eq!(Decimal::fixed(true, 1, 40), "-0.0000000000000000001");
        assert_eq!(Decimal::fixed(false, 7, 19), "0.0000000000000000007");
    }
}
