//! `hexa-gcs export`: every downlink quantity is printed exactly, at its wire unit's
//! precision, whatever binary float would have made of wire × scale.

use hexa_gcs::recording::{Direction, Record, Recording, Tail};
use hexa_protocol::{Entry, Link, TokenId, push_token};

/// Values of one entry to record, cycle by cycle: its edges, zero, and values whose
/// product with a scale of 0.1 / 0.01 / 0.001 is not what it should be in f64
/// (3 × 0.1 = 0.30000000000000004, −1001 × 0.001 = −1.0010000000000001, …).
fn values_of(e: &Entry) -> Vec<i32> {
    let mut v = vec![
        e.min,
        e.max,
        0,
        1,
        -1,
        3,
        -3,
        -5,
        7,
        300,
        454,
        -1001,
        1001,
        999,
        12_345,
        -12_345,
        e.min.saturating_add(1),
        e.max.saturating_sub(1),
    ];
    v.retain(|&w| e.in_range(w));
    v.dedup();
    v
}

/// Digits after the point of `scale`, derived here independently of the protocol crate.
fn decimals_of(e: &Entry) -> usize {
    let d = (-e.scale.log10()).round() as usize;
    assert_eq!(
        10f64.powi(-(d as i32)),
        e.scale,
        "{}: scale 10^-{d}",
        e.name
    );
    d
}

/// wire × 10^-d as exact decimal text, by integer arithmetic.
fn exact_text(wire: i32, d: usize) -> String {
    let sign = if wire < 0 { "-" } else { "" };
    let m = u64::from(wire.unsigned_abs());
    if d == 0 {
        return format!("{sign}{m}");
    }
    let p = 10u64.pow(d as u32);
    format!("{sign}{}.{:0d$}", m / p, m % p)
}

#[test]
fn every_downlink_entry_is_exported_exactly_at_its_wire_precision() {
    let ids: Vec<TokenId> = TokenId::on(Link::Downlink).collect();
    let values: Vec<Vec<i32>> = ids.iter().map(|id| values_of(id.entry())).collect();
    let cycles = values.iter().map(Vec::len).max().unwrap_or(0);
    assert!(cycles >= 10, "several values per entry");

    // One record per cycle: tm first (it starts the cycle), then every other token.
    let mut records = Vec::new();
    let mut expected: Vec<Vec<(usize, i32)>> = Vec::new();
    for k in 0..cycles {
        let mut bytes = Vec::new();
        let mut row = Vec::new();
        let clock_at = ids.iter().position(|&i| i == TokenId::Clock).unwrap_or(0);
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.swap(0, clock_at);
        for i in order {
            let w = values[i][k % values[i].len()];
            push_token(&mut bytes, Link::Downlink, ids[i], w, true).expect("in range");
            row.push((i, w));
        }
        records.push(Record {
            dir: Direction::Rx,
            t: k as f64 * 0.1,
            bytes,
        });
        expected.push(row);
    }
    let rec = Recording {
        records,
        tail: Tail::Clean,
    };

    let mut out = Vec::new();
    let rows = hexa_gcs::export::write_csv(&mut rec.records.iter(), &mut out).expect("export");
    assert_eq!(rows as usize, cycles);
    let text = String::from_utf8(out).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + cycles);

    let mut noisy_in_f64 = 0;
    for (k, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 1 + ids.len(), "row {k}: {line}");
        for &(i, wire) in &expected[k] {
            let e = ids[i].entry();
            let d = decimals_of(e);
            let cell = cells[1 + i];
            assert_eq!(cell, exact_text(wire, d), "{} = {wire} (row {k})", e.name);
            // Read back, it is the double nearest to wire × 10^-d.
            let nearest = f64::from(wire) / 10f64.powi(d as i32);
            assert_eq!(
                cell.parse::<f64>().ok(),
                Some(nearest),
                "{} = {wire}",
                e.name
            );
            if format!("{}", f64::from(wire) * e.scale) != cell {
                noisy_in_f64 += 1;
            }
        }
    }
    // The test covers the values that printing wire × scale got wrong.
    assert!(
        noisy_in_f64 > 50,
        "{noisy_in_f64} cells differ from f64 text"
    );
}

#[test]
fn a_quantity_is_empty_until_first_seen() {
    let mut bytes = Vec::new();
    push_token(&mut bytes, Link::Downlink, TokenId::Clock, 10, false).expect("tm");
    push_token(&mut bytes, Link::Downlink, TokenId::AccelZ, -1001, false).expect("az");
    let rec = Recording {
        records: vec![Record {
            dir: Direction::Rx,
            t: 0.5,
            bytes,
        }],
        tail: Tail::Clean,
    };
    let mut out = Vec::new();
    hexa_gcs::export::write_csv(&mut rec.records.iter(), &mut out).expect("export");
    let text = String::from_utf8(out).expect("utf-8");
    let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
    let row: Vec<&str> = text.lines().nth(1).expect("row").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    assert_eq!(row[0], "0.5000");
    assert_eq!(row[col("clock_s")], "0.010");
    assert_eq!(row[col("accel_z_g")], "-1.001");
    assert_eq!(row[col("gyro_x_deg_s")], "");
}
