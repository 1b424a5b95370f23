//! Fixed-decimal text of f64 values for the run CSV, byte for byte what
//! `format!("{x:.N}")` writes, without its exact big-number algorithm (Dragon4 was a
//! third of `hexa-sim run`; docs/PERFORMANCE.md).
//!
//! The value is scaled by 10^N and rounded to an integer, which the protocol's digit
//! writer ([`hexa_protocol::decimal::write_fixed`]) prints. `format!` rounds the *exact*
//! binary value half to even; the scaled product can differ from the exact one by half
//! an ulp, which only matters when the product lies that close to a half-way point.
//! Those values (and non-finite or huge ones) take `format!` itself — a rare path that
//! allocates — so the text never differs from it.

use hexa_protocol::Decimal;
use hexa_protocol::decimal::write_fixed;

/// Most decimals on the fast path: 10^N is exact in f64 far beyond this.
const MAX_FAST_DECIMALS: usize = 9;

const POW10: [f64; MAX_FAST_DECIMALS + 1] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];

/// Below 2^52 an f64 has at least one bit after the point: the fraction is exact.
const FAST_LIMIT: f64 = 4_503_599_627_370_496.0;

/// A line of text built from numbers, reused from row to row: digits are written
/// straight into it (no intermediate buffer, no allocation once it has grown).
#[derive(Debug, Default)]
pub struct Row {
    bytes: Vec<u8>,
    len: usize,
}

impl Row {
    pub fn new() -> Row {
        Row::default()
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// The text so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    /// `x` with `decimals` digits after the point, as `format!("{x:.decimals$}")` writes
    /// it.
    #[inline]
    pub fn push_fixed(&mut self, x: f64, decimals: usize) {
        match fast_magnitude(x, decimals) {
            Some(magnitude) => {
                let room = self.room(Decimal::CAPACITY);
                // `room` holds any number, so this always writes.
                let n = write_fixed(room, x.is_sign_negative(), magnitude, decimals as u8);
                self.len += n.unwrap_or(0);
            }
            None => self.push_bytes(format!("{x:.decimals$}").as_bytes()),
        }
    }

    #[inline]
    pub fn push_integer(&mut self, n: u64) {
        let room = self.room(Decimal::CAPACITY);
        self.len += write_fixed(room, false, n, 0).unwrap_or(0);
    }

    #[inline]
    pub fn push_byte(&mut self, b: u8) {
        self.room(1)[0] = b;
        self.len += 1;
    }

    pub fn push_bytes(&mut self, b: &[u8]) {
        self.room(b.len()).copy_from_slice(b);
        self.len += b.len();
    }

    /// The next `n` bytes after the text, grown if needed (rarely: a row's size repeats).
    #[inline]
    fn room(&mut self, n: usize) -> &mut [u8] {
        let end = self.len + n;
        if self.bytes.len() < end {
            self.bytes.resize(end.max(2 * self.bytes.len()), 0);
        }
        &mut self.bytes[self.len..end]
    }
}

/// `|x| × 10^decimals` rounded as `format!` rounds it, when that is certain from the
/// f64 product; `None` when it is not (or `x` is not finite, or too large).
fn fast_magnitude(x: f64, decimals: usize) -> Option<u64> {
    let scale = POW10.get(decimals)?;
    // One rounding: |product − exact| ≤ ½ ulp ≤ product × 2^-53.
    let product = x.abs() * scale;
    if product.is_nan() || product >= FAST_LIMIT {
        return None; // NaN, infinite, or no fractional bits left
    }
    // Truncation is the floor for a non-negative product (and, unlike `floor`, needs no
    // libm call on baseline x86-64); through i64, which converts in one instruction
    // each way where u64 takes several.
    let floor = product as i64;
    let fraction = product - floor as f64; // exact below 2^52
    let margin = product * f64::EPSILON; // twice the product's error bound
    let floor = floor as u64; // 0 ≤ floor < 2^52
    if fraction < 0.5 - margin {
        Some(floor)
    } else if fraction > 0.5 + margin {
        Some(floor + 1)
    } else {
        None // within an ulp of half-way: the exact value decides
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn text(x: f64, decimals: usize) -> String {
        let mut row = Row::new();
        row.push_byte(b'<');
        row.push_fixed(x, decimals);
        row.push_byte(b'>');
        let s = String::from_utf8(row.as_bytes().to_vec()).unwrap_or_default();
        // Only the number between the markers: nothing written before or after it.
        s.strip_prefix('<')
            .and_then(|s| s.strip_suffix('>'))
            .unwrap_or("corrupted row")
            .to_owned()
    }

    #[test]
    fn a_row_reused_holds_only_its_own_text() {
        let mut row = Row::new();
        for _ in 0..3 {
            row.clear();
            row.push_fixed(-1.5, 3);
            row.push_byte(b',');
            row.push_integer(1500);
            row.push_byte(b',');
            row.push_fixed(f64::NAN, 2);
            row.push_bytes(b"\n");
            assert_eq!(row.as_bytes(), b"-1.500,1500,NaN\n");
        }
    }

    #[test]
    fn signs_zeros_and_edges_as_format_writes_them() {
        for (x, d) in [
            (0.0, 4),
            (-0.0, 4),
            (-0.00001, 4),
            (0.00005, 4),
            (-0.00005, 4),
            (0.125, 2),
            (0.375, 2),
            (2.5, 0),
            (3.5, 0),
            (25.1995, 3),
            (1.005, 2),
            (599.99, 3),
            (1e300, 4),
            (f64::NAN, 4),
            (f64::INFINITY, 2),
            (f64::NEG_INFINITY, 2),
            (f64::MIN_POSITIVE, 4),
            (4_503_599_627_370_495.0, 0),
        ] {
            assert_eq!(text(x, d), format!("{x:.d$}"), "{x:e} at {d}");
        }
        assert_eq!(text(-0.0, 4), "-0.0000");
        assert_eq!(text(1.5, 2), "1.50");
    }

    proptest! {
        #[test]
        fn matches_format_for_plant_magnitudes(x in -1.0e5f64..1.0e5, d in 0usize..=5) {
            prop_assert_eq!(text(x, d), format!("{x:.d$}"));
        }

        #[test]
        fn matches_format_near_zero(x in -1.0e-2f64..1.0e-2, d in 0usize..=9) {
            prop_assert_eq!(text(x, d), format!("{x:.d$}"));
        }

        #[test]
        fn matches_format_at_half_way_decimals(k in -10_000_000i64..10_000_000, d in 1usize..=6) {
            // k.5 × 10^-d: the decimal is half-way, the double just above or below it.
            let x = (k as f64 + 0.5) / 10f64.powi(d as i32);
            prop_assert_eq!(text(x, d), format!("{x:.d$}"));
        }

        #[test]
        fn matches_format_for_any_bits(bits: u64, d in 0usize..=12) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(text(x, d), format!("{x:.d$}"));
        }
    }
}
