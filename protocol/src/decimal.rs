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

/// The text of one number, held inline: [`Decimal::as_bytes`] / [`fmt::Display`].
#[derive(Clone, Copy)]
pub struct Decimal {
    /// The text is `buf[..len]`; the rest is filler.
    buf: [u8; CAPACITY],
    len: u8,
}

impl Decimal {
    /// Longest text, bytes: room a caller of [`write_fixed`] needs for any number.
    pub const CAPACITY: usize = CAPACITY;

    /// `±magnitude × 10^-decimals` with exactly `decimals` digits after the point (none
    /// and no point when `decimals` is 0) and a leading `0` before it: `fixed(true, 5, 3)`
    /// is `-0.005`, `fixed(false, 0, 2)` is `0.00`, `fixed(false, 1500, 0)` is `1500`.
    /// `negative` adds the sign whatever the magnitude, so a caller can keep the sign of a
    /// value that rounded to zero (as `format!("{:.2}", -0.001)` gives `-0.00`).
    #[inline]
    pub fn fixed(negative: bool, magnitude: u64, decimals: u8) -> Decimal {
        let mut buf = [b'0'; CAPACITY];
        // Always fits: CAPACITY is the longest text.
        let len = write_fixed(&mut buf, negative, magnitude, decimals).unwrap_or(0);
        Decimal {
            buf,
            len: len as u8,
        }
    }

    /// An integer with no decimals.
    #[inline]
    pub fn integer(value: i64) -> Decimal {
        Decimal::fixed(value < 0, value.unsigned_abs(), 0)
    }

    /// The text, ASCII.
    #[inline]
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf[..usize::from(self.len)]
    }

    /// Length of the text in bytes.
    #[inline]
    #[allow(clippy::len_without_is_empty)] // never empty: there is always a digit
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// The text as a string slice.
    pub fn as_str(&self) -> &str {
        // Only ASCII digits, `-` and `.` are ever written, so this never fails.
        core::str::from_utf8(self.as_bytes()).unwrap_or("")
    }
}

/// Write the text of [`Decimal::fixed`] at the start of `dst` and return its length, or
/// `None` (nothing written) when `dst` is shorter. Writing straight into the caller's
/// buffer spares a copy, which matters for a writer of millions of numbers: bytes
/// stored one at a time and read back as one wide word stall the CPU's store buffer.
#[inline] // across crates: the run CSV's columns have constant decimals
pub fn write_fixed(dst: &mut [u8], negative: bool, magnitude: u64, decimals: u8) -> Option<usize> {
    let decimals = usize::from(decimals.min(MAX_DECIMALS));
    // At least one digit before the point: 5 at three decimals is 0.005.
    let digits = digit_count(magnitude).max(decimals + 1);
    let len = usize::from(negative) + digits + usize::from(decimals > 0);
    let text = dst.get_mut(..len)?;
    // Right to left from the end of the text: pairs while two or more fractional digits
    // remain, then the point, then the integer digits.
    let mut at = len;
    let mut rest = magnitude;
    let mut written = 0usize;
    while decimals - written >= 2 {
        at -= 2;
        put_pair(text, at, rest % 100);
        rest /= 100;
        written += 2;
    }
    if decimals > written {
        at -= 1;
        text[at] = b'0' + (rest % 10) as u8;
        rest /= 10;
    }
    if decimals > 0 {
        at -= 1;
        text[at] = b'.';
    }
    while rest >= 100 {
        at -= 2;
        put_pair(text, at, rest % 100);
        rest /= 100;
    }
    if rest >= 10 {
        at -= 2;
        put_pair(text, at, rest);
    } else {
        at -= 1;
        text[at] = b'0' + rest as u8;
    }
    // `digits` counted exactly what was written: `at` is now just after the sign.
    debug_assert_eq!(at, usize::from(negative));
    if negative {
        text[0] = b'-';
    }
    Some(len)
}

#[inline]
fn digit_count(n: u64) -> usize {
    match n.checked_ilog10() {
        Some(log) => log as usize + 1,
        None => 1, // zero
    }
}

/// Two digits of `pair` (< 100) at `buf[at..at + 2]`.
#[inline]
fn put_pair(buf: &mut [u8], at: usize, pair: u64) {
    let i = pair as usize * 2;
    buf[at] = PAIRS[i];
    buf[at + 1] = PAIRS[i + 1];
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
    fn write_fixed_needs_room_and_writes_nothing_else() {
        let mut dst = [b'#'; 8];
        assert_eq!(write_fixed(&mut dst, true, 5, 3), Some(6));
        assert_eq!(&dst, b"-0.005##");
        assert_eq!(write_fixed(&mut dst[..5], true, 5, 3), None);
        assert_eq!(write_fixed(&mut dst, false, 123_456_789, 0), None);
    }

    #[test]
    fn extremes_fit() {
        assert_eq!(Decimal::fixed(true, u64::MAX, 0), "-18446744073709551615");
        assert_eq!(
            Decimal::fixed(true, u64::MAX, MAX_DECIMALS),
            "-1.8446744073709551615"
        );
        assert_eq!(Decimal::fixed(true, 1, 40), "-0.0000000000000000001");
        assert_eq!(Decimal::fixed(false, 7, 19), "0.0000000000000000007");
    }
}
