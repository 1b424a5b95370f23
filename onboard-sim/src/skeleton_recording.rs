//! Skeleton recording CSV (SPEC §9): a whole session from a sensor, one frame a row in
//! time order at its own rate (about 30 Hz): `t_s,` then x, y, z of the 20 joints in
//! the SDK's order; a lost joint reads 0,0,0; a frame with no skeleton is left out.

use std::io::{Read, Write};

use crate::hal::{JOINTS, SkeletonFrame};
use crate::skeleton_csv::{
    CsvError, joint_columns, number, parse_joints, push_joints, records_after_header,
};

/// The header, exactly.
pub fn header() -> Vec<String> {
    std::iter::once("t_s".to_string())
        .chain(joint_columns())
        .collect()
}

const COLUMNS: usize = 1 + 3 * JOINTS;

/// Write frames with their times, s.
pub fn write(out: impl Write, frames: &[(f64, SkeletonFrame)]) -> Result<(), CsvError> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(header())?;
    let mut row: Vec<String> = Vec::with_capacity(COLUMNS);
    for (t, f) in frames {
        row.clear();
        row.push(format!("{t}"));
        push_joints(&mut row, f);
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}

/// Read a recording, checking the header, every number (finite) and the time order.
pub fn read(input: impl Read) -> Result<Vec<(f64, SkeletonFrame)>, CsvError> {
    let expected = header();
    let records = records_after_header(input, &expected, 4)?;
    let mut out: Vec<(f64, SkeletonFrame)> = Vec::new();
    for (i, rec) in records.enumerate() {
        let rec = rec?;
        let line = i as u64 + 2;
        if rec.len() != COLUMNS {
            return Err(CsvError::FieldCount {
                line,
                found: rec.len(),
                expected: COLUMNS,
            });
        }
        let t: f64 = number(&rec[0], line, "t_s")?;
        if !t.is_finite() {
            return Err(CsvError::NotANumber {
                line,
                column: expected[0].clone(),
                value: rec[0].to_string(),
            });
        }
        if let Some(&(previous, _)) = out.last()
            && t <= previous
        {
            return Err(CsvError::TimeOrder { line, t, previous });
        }
        out.push((t, parse_joints(&rec, 1, &expected, line)?));
    }
    if out.is_empty() {
        return Err(CsvError::NoFrames);
    }
    check_rate(&out)?;
    Ok(out)
}

/// The recogniser's windows are 30 frames of a 30 Hz tracker: a recording at another
/// rate would give windows of another length and speeds off by as much, so its median
/// frame interval must be within 20 % of 1/30 s.
fn check_rate(frames: &[(f64, SkeletonFrame)]) -> Result<(), CsvError> {
    let mut dt: Vec<f64> = frames.windows(2).map(|w| w[1].0 - w[0].0).collect();
    if dt.is_empty() {
        return Ok(());
    }
    dt.sort_by(f64::total_cmp);
    let median = dt[dt.len() / 2];
    let nominal = 1.0 / crate::hal::SKELETON_RATE_HZ;
    if (median - nominal).abs() > 0.2 * nominal {
        return Err(CsvError::Rate {
            hz: 1.0 / median,
            expected: crate::hal::SKELETON_RATE_HZ,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn frames(n: usize) -> Vec<(f64, SkeletonFrame)> {
        (0..n)
            .map(|k| {
                (
                    k as f64 / 30.0,
                    SkeletonFrame {
                        joints: [[0.1 * k as f32, -0.5, 2.25]; JOINTS],
                    },
                )
            })
            .collect()
    }

    fn text(f: &[(f64, SkeletonFrame)]) -> String {
        let mut buf = Vec::new();
        write(&mut buf, f).unwrap();
        String::from_utf8(buf).unwrap()
    }

    #[test]
    fn errors_say_what_is_wrong() {
        let good = text(&frames(5));
        assert_eq!(read(good.as_bytes()).unwrap().len(), 5);
        assert_eq!(header().len(), 61);
        let bad_header = good.replacen("t_s,", "time,", 1);
        assert!(matches!(
            read(bad_header.as_bytes()),
            Err(CsvError::Header { .. })
        ));
        let windows = crate::skeleton_csv::header().join(",");
        assert!(matches!(
            read(windows.as_bytes()),
            Err(CsvError::Header { .. })
        ));
        assert!(matches!(read("".as_bytes()), Err(CsvError::Header { .. })));
        let only_header = good.lines().next().unwrap().to_string();
        assert!(matches!(
            read(only_header.as_bytes()),
            Err(CsvError::NoFrames)
        ));
        let lines: Vec<&str> = good.lines().collect();
        let swapped = [lines[0], lines[1], lines[3], lines[2]].join("\n");
        assert!(matches!(
            read(swapped.as_bytes()),
            Err(CsvError::TimeOrder { line: 4, .. })
        ));
        let inf = good.replacen(",-0.5,", ",inf,", 1);
        assert!(matches!(
            read(inf.as_bytes()),
            Err(CsvError::NotANumber { line: 2, .. })
        ));
        let short = good.replacen(",-0.5,", ",", 1);
        assert!(matches!(
            read(short.as_bytes()),
            Err(CsvError::FieldCount { line: 2, .. })
        ));
        let truncated = &good[..good.len() - 7];
        let slow: Vec<_> = frames(5).into_iter().map(|(t, f)| (2.0 * t, f)).collect();
        assert!(matches!(
            read(text(&slow).as_bytes()),
            Err(CsvError::Rate { .. })
        ));
        assert!(matches!(
            read(truncated.as_bytes()),
            Err(CsvError::FieldCount { .. })
        ));
    }

    proptest! {
        /// Whatever is written reads back the same; any bytes give frames or an error.
        #[test]
        fn round_trip_and_no_panic(
            coords in proptest::collection::vec(-5.0f32..5.0, 60),
            t0 in -1e6f64..1e6,
            junk in proptest::collection::vec(any::<u8>(), 0..400),
        ) {
            let mut f = frames(3);
            for (k, (t, fr)) in f.iter_mut().enumerate() {
                *t = t0 + k as f64 / 30.0;
                for (c, v) in fr.joints.iter_mut().flatten().zip(&coords) {
                    *c = *v + k as f32;
                }
            }
            prop_assert_eq!(read(text(&f).as_bytes()).unwrap(), f);
            let mut bytes = header().join(",").into_bytes();
            bytes.push(b'\n');
            bytes.extend(junk);
            let _ = read(bytes.as_slice());
        }
    }
}
