//! Exact decimal text of wire values: every dictionary entry, across its range.

use hexa_protocol::decimal::{Decimal, MAX_DECIMALS};
use hexa_protocol::{DICTIONARY, Entry};
use proptest::prelude::*;

/// What the text must say, built the slow way with integer arithmetic in u128.
fn reference(negative: bool, magnitude: u64, decimals: u8) -> String {
    let d = usize::from(decimals.min(MAX_DECIMALS));
    let sign = if negative { "-" } else { "" };
    if d == 0 {
        return format!("{sign}{magnitude}");
    }
    let p = 10u128.pow(d as u32);
    let m = u128::from(magnitude);
    format!("{sign}{}.{:0d$}", m / p, m % p)
}

/// The text of `wire` read back: exactly `decimals` digits after the point, the digits
/// without the point are `wire`, and as f64 it is the nearest double to wire × 10^-d
/// (`wire as f64 / 10^d` is that double: both operands are exact, the division rounds
/// once).
fn check_entry(e: &Entry, wire: i32) {
    let text = e.decimal(wire).as_str().to_owned();
    let d = usize::from(e.decimals());
    match text.split_once('.') {
        Some((_, frac)) => assert_eq!(frac.len(), d, "{} {wire}: {text}", e.name),
        None => assert_eq!(d, 0, "{} {wire}: {text}", e.name),
    }
    let digits: String = text.chars().filter(|&c| c != '.').collect();
    assert_eq!(
        digits.parse::<i64>().ok(),
        Some(i64::from(wire)),
        "{} {wire}: {text}",
        e.name
    );
    let exact = f64::from(wire) / 10f64.powi(d as i32);
    assert_eq!(
        text.parse::<f64>().ok(),
        Some(exact),
        "{} {wire}: {text}",
        e.name
    );
    assert_eq!(
        10f64.powi(-(d as i32)),
        e.scale,
        "{}: scale is 10^-{d}",
        e.name
    );
}

#[test]
fn every_entry_at_its_edges_and_at_binary_noisy_values() {
    for e in DICTIONARY {
        let mut wires = vec![
            e.min, e.max, 0, 1, -1, 3, -3, 5, -5, 7, 300, -1001, 454, 999,
        ];
        wires.retain(|&w| e.in_range(w));
        wires.push(e.min.saturating_add(1));
        wires.push(e.max.saturating_sub(1));
        for w in wires {
            check_entry(e, w);
        }
    }
}

#[test]
fn the_values_the_issue_quotes() {
    let by_name = |n: &str| {
        DICTIONARY
            .iter()
            .find(|e| e.name == n)
            .unwrap_or_else(|| panic!("{n} in the dictionary"))
    };
    assert_eq!(by_name("accel_z").decimal(-1001), "-1.001");
    assert_eq!(by_name("accel_x").decimal(300), "0.300");
    assert_eq!(by_name("accel_x").decimal(-5), "-0.005");
    assert_eq!(by_name("field_x").decimal(454), "45.4");
    assert_eq!(by_name("field_x").decimal(-3), "-0.3");
    assert_eq!(by_name("est_roll").decimal(20), "0.20");
    assert_eq!(by_name("motor_1").decimal(1500), "1500");
    assert_eq!(by_name("clock").decimal(i32::MAX), "2147483.647");
}

proptest! {
    #[test]
    fn every_entry_across_its_range(index in 0..DICTIONARY.len(), at in 0.0f64..=1.0) {
        let e = &DICTIONARY[index];
        let span = f64::from(e.max) - f64::from(e.min);
        let wire = (f64::from(e.min) + (span * at).round()) as i32;
        prop_assume!(e.in_range(wire));
        check_entry(e, wire);
    }

    #[test]
    fn fixed_matches_integer_arithmetic(negative: bool, magnitude: u64, decimals in 0u8..=24) {
        prop_assert_eq!(
            Decimal::fixed(negative, magnitude, decimals).to_string(),
            reference(negative, magnitude, decimals)
        );
    }

    #[test]
    fn small_magnitudes_pad_with_zeros(negative: bool, magnitude in 0u64..1000, decimals in 0u8..=6) {
        prop_assert_eq!(
            Decimal::fixed(negative, magnitude, decimals).to_string(),
            reference(negative, magnitude, decimals)
        );
    }
}
