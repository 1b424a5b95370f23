//! `hexa-gcs export FILE OUT.csv`: a recording as CSV, one column per downlink
//! quantity, headers from the dictionary (`name_unit`), one row per telemetry cycle.

use std::io::Write;

use hexa_protocol::{Decoder, Link, TokenId};

use crate::recording::{Direction, RecordSource};

/// Column headers: station time, then every downlink token as `name` or `name_unit`.
pub fn header() -> Vec<String> {
    let mut h = vec!["t_s".to_owned()];
    for id in TokenId::on(Link::Downlink) {
        let e = id.entry();
        let unit = e.unit.ascii();
        h.push(if unit.is_empty() {
            e.name.to_owned()
        } else {
            format!("{}_{unit}", e.name)
        });
    }
    h
}

/// Write `rec` as CSV. A row is written at each `tm` (the start of a cycle) with the
/// latest value of every quantity (empty until first seen), printed exactly at its wire
/// unit's precision from the wire integer (`Entry::decimal`: 300 mg is `0.300`, never
/// `0.30000000000000004`). Returns rows. It streams: a record at a time in, a row at a
/// time out, so an eight-hour file exports in the memory of one cycle.
pub fn write_csv<S: RecordSource, W: Write>(records: &mut S, out: W) -> anyhow::Result<u64> {
    let ids: Vec<TokenId> = TokenId::on(Link::Downlink).collect();
    let mut latest: Vec<Option<i32>> = vec![None; ids.len()];
    // Each token's column, looked up by its index in the dictionary.
    let mut column = vec![None; hexa_protocol::COUNT];
    for (i, id) in ids.iter().enumerate() {
        if let Some(c) = column.get_mut(*id as usize) {
            *c = Some(i);
        }
    }
    let mut csv = csv::Writer::from_writer(out);
    csv.write_record(header())?;
    let mut dec = Decoder::downlink();
    let mut rows = 0u64;
    let mut cycle_t: Option<f64> = None;
    let mut toks = Vec::new();
    while let Some(r) = records.next_record()? {
        if r.dir != Direction::Rx {
            continue;
        }
        toks.clear();
        dec.feed(&r.bytes, |res| {
            if let Ok(t) = res {
                toks.push(t);
            }
        });
        for tok in &toks {
            if tok.id == TokenId::Clock {
                if let Some(t) = cycle_t {
                    write_row(&mut csv, t, &ids, &latest)?;
                    rows += 1;
                }
                cycle_t = Some(r.t);
            }
            if let Some(&Some(i)) = column.get(tok.id as usize) {
                latest[i] = Some(tok.value);
            }
        }
    }
    if let Some(t) = cycle_t {
        write_row(&mut csv, t, &ids, &latest)?;
        rows += 1;
    }
    csv.flush()?;
    Ok(rows)
}

fn write_row<W: Write>(
    csv: &mut csv::Writer<W>,
    t: f64,
    ids: &[TokenId],
    latest: &[Option<i32>],
) -> anyhow::Result<()> {
    // Station time of the record, s: a clock reading, not a wire value.
    csv.write_field(format!("{t:.4}"))?;
    for (id, wire) in ids.iter().zip(latest) {
        match wire {
            Some(w) => csv.write_field(id.entry().decimal(*w).as_bytes())?,
            None => csv.write_field([])?,
        }
    }
    csv.write_record(None::<&[u8]>)?;
    Ok(())
}
