//! Fixed-decimal text of f64 values for the run CSV, byte for byte what
//! `format!("{x:.N}")` writes, without its exact big-number algorithm (Dragon4 was a
//! third of `hexa-sim run`; docs/PERFORMANCE.md).
//!
//! The value is scaled by 10^N and rounded to an integer, which the protocol's digit
//! writer ([`hexa_protocol::Decimal`]) prints. `format!` rounds the *exact* binary value
//! half to even; the scaled product can differ from the exact one by half an ulp, which
//! only matters when the product lies that close to a half-way point. Those values (and
//! non-finite or huge ones) take `format!` itself, so the text never differs from it.

use std::io::Write;

use hexa_protocol::Decimal;

/// Most decimals on the fast path: 10^N is exact in f64 far beyond this.
const MAX_FAST_DECIMALS: usize = 9;

const POW10: [f64; MAX_FAST_DECIMALS + 1] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];

/// Below 2^52 an f64 has at least one bit after the point: the fraction is exact.
const FAST_LIMIT: f64 = 4_503_599_627_370_496.0;

/// Append `x` with `decimals` digits after the point to `out`, as `format!` would.
pub fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) {
    match fast_magnitude(x, decimals) {
        Some(magnitude) => {
            let text = Decimal::fixed(x.is_sign_negative(), magnitude, decimals as u8);
            push_decimal(out, &text);
        }
        // Writing to a Vec cannot fail.
        None => {
            let _ = write!(out, "{x:.decimals$}");
        }
    }
}

/// Append `text`: a fixed-size copy and a truncation, which compile to a few moves,
/// where a copy of the text's own length is a `memmove` call per number.
#[inline]
pub fn push_decimal(out: &mut Vec<u8>, text: &Decimal) {
    let end = out.len() + text.len();
    out.extend_from_slice(text.padded());
    out.truncate(end);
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
    // libm call on baseline x86-64).
    let floor = product as u64;
    let fraction = product - floor as f64; // exact below 2^52
    let margin = product * f64::EPSILON; // twice the product's error bound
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
        let mut out = Vec::new();
        push_fixed(&mut out, x, decimals);
        String::from_utf8(out).unwrap_or_default()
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
