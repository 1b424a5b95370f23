//! Skeleton-window CSV (SPEC §9): `window,person,label,t_s,` then x, y, z of the 20
//! joints in the SDK's order; a window is 30 consecutive rows with one window id and
//! one label (`noise` for noise skeletons, empty if unknown).

use std::io::{Read, Write};

use thiserror::Error;

use hexa_plant::hal::{JOINT_NAMES, JOINTS, SKELETON_RATE_HZ, SkeletonFrame};
use hexa_plant::operator::{self, SynthWindow, WindowLabel};

/// Rows in a window.
pub const WINDOW_ROWS: usize = hexa_protocol::gesture::WINDOW_FRAMES;
/// The label of noise skeletons.
pub const NOISE_LABEL: &str = "noise";

/// One window of skeleton frames.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonWindow {
    pub window: u64,
    pub person: String,
    /// `None`: unknown (empty in the file).
    pub label: Option<String>,
    /// Frame times, s, and frames; [`WINDOW_ROWS`] of them.
    pub times_s: Vec<f64>,
    pub frames: Vec<SkeletonFrame>,
}

impl SkeletonWindow {
    /// The plant's synthetic window as window `id` of a file: labelled with its class
    /// or [`NOISE_LABEL`], its frames `id` seconds apart so that no two windows share a
    /// time.
    pub fn from_synth(id: u64, w: SynthWindow) -> SkeletonWindow {
        SkeletonWindow {
            window: id,
            person: w.person,
            label: Some(match w.label {
                WindowLabel::Gesture(g) => g.label().to_string(),
                WindowLabel::Noise => NOISE_LABEL.to_string(),
            }),
            times_s: (0..WINDOW_ROWS)
                .map(|k| id as f64 + k as f64 / SKELETON_RATE_HZ)
                .collect(),
            frames: w.frames,
        }
    }
}

/// The plant's synthetic windows ([`operator::synth_windows`]) as a file holds them,
/// numbered from 0.
pub fn synth_windows(persons: u32, seed: u64) -> Vec<SkeletonWindow> {
    (0u64..)
        .zip(operator::synth_windows(persons, seed))
        .map(|(id, w)| SkeletonWindow::from_synth(id, w))
        .collect()
}

/// What [`hexa_onboard::gestures::GestureModel::train`] takes from a set of windows:
/// the labelled human windows, and the frames of the `noise` ones. Unlabelled windows
/// are in neither.
pub fn training_sets(
    windows: &[SkeletonWindow],
) -> (
    Vec<hexa_onboard::gestures::Labelled<'_>>,
    Vec<&[SkeletonFrame]>,
) {
    let mut gestures = Vec::new();
    let mut noise = Vec::new();
    for w in windows {
        match w.label.as_deref() {
            Some(NOISE_LABEL) => noise.push(w.frames.as_slice()),
            Some(label) => gestures.push(hexa_onboard::gestures::Labelled {
                frames: &w.frames,
                label,
                person: &w.person,
            }),
            None => {}
        }
    }
    (gestures, noise)
}

#[derive(Debug, Error)]
pub enum CsvError {
    #[error("reading the CSV: {0}")]
    Csv(#[from] csv::Error),
    #[error("writing the CSV: {0}")]
    Io(#[from] std::io::Error),
    #[error("wrong header: expected `{expected}…`, found `{found}`")]
    Header { expected: String, found: String },
    #[error("line {line}: {found} fields, expected {expected}")]
    FieldCount {
        line: u64,
        found: usize,
        expected: usize,
    },
    #[error("line {line}, column `{column}`: `{value}` is not a number")]
    NotANumber {
        line: u64,
        column: String,
        value: String,
    },
    #[error("window {window}: {rows} rows, a window has {WINDOW_ROWS}")]
    Truncated { window: u64, rows: usize },
    #[error("line {line}: window {window} mixes labels `{first}` and `{found}`")]
    MixedLabels {
        line: u64,
        window: u64,
        first: String,
        found: String,
    },
    #[error("line {line}: window {window} appears again after other rows")]
    Split { line: u64, window: u64 },
    #[error("a window must have {WINDOW_ROWS} frames, this one has {0}")]
    WindowSize(usize),
    #[error(
        "line {line}: t_s {t} is not after the row before ({previous}); frames go in time order"
    )]
    TimeOrder { line: u64, t: f64, previous: f64 },
    #[error("the recording holds no skeleton frame")]
    NoFrames,
    #[error(
        "frames come at {hz:.1} Hz (median interval); the recogniser reads a {expected} Hz tracker"
    )]
    Rate { hz: f64, expected: f64 },
}

/// The header, exactly.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = ["window", "person", "label", "t_s"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(joint_columns());
    h
}

/// The 60 joint columns, x y z of each joint in the SDK's order: the skeleton-window and
/// the recording CSV both end with them.
pub(crate) fn joint_columns() -> impl Iterator<Item = String> {
    JOINT_NAMES
        .iter()
        .flat_map(|name| ["x", "y", "z"].map(|axis| format!("{name}_{axis}")))
}

/// The joints of a row whose joint columns start at `first`, every value finite; the
/// caller has checked the row's length against `header`.
pub(crate) fn parse_joints(
    rec: &csv::StringRecord,
    first: usize,
    header: &[String],
    line: u64,
) -> Result<SkeletonFrame, CsvError> {
    let mut frame = SkeletonFrame {
        joints: [[0.0; 3]; JOINTS],
    };
    for (k, c) in frame.joints.iter_mut().flatten().enumerate() {
        let i = first + k;
        let v: f32 = number(&rec[i], line, &header[i])?;
        if !v.is_finite() {
            return Err(CsvError::NotANumber {
                line,
                column: header[i].clone(),
                value: rec[i].to_string(),
            });
        }
        *c = v;
    }
    Ok(frame)
}

/// A frame's 60 joint values as the CSV prints them (exactly: f32 prints round-trip).
pub(crate) fn push_joints(row: &mut Vec<String>, frame: &SkeletonFrame) {
    for p in &frame.joints {
        row.extend(p.iter().map(|c| format!("{c}")));
    }
}

const COLUMNS: usize = 4 + 3 * JOINTS;

/// Write windows (each must hold [`WINDOW_ROWS`] frames).
pub fn write_windows(out: impl Write, windows: &[SkeletonWindow]) -> Result<(), CsvError> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(header())?;
    let mut row: Vec<String> = Vec::with_capacity(COLUMNS);
    for win in windows {
        if win.frames.len() != WINDOW_ROWS || win.times_s.len() != WINDOW_ROWS {
            return Err(CsvError::WindowSize(win.frames.len()));
        }
        for (t, f) in win.times_s.iter().zip(&win.frames) {
            row.clear();
            row.push(win.window.to_string());
            row.push(win.person.clone());
            row.push(win.label.clone().unwrap_or_default());
            row.push(format!("{t}"));
            push_joints(&mut row, f);
            w.write_record(&row)?;
        }
    }
    w.flush()?;
    Ok(())
}

pub(crate) fn number<T: std::str::FromStr>(
    s: &str,
    line: u64,
    column: &str,
) -> Result<T, CsvError> {
    s.trim().parse().map_err(|_| CsvError::NotANumber {
        line,
        column: column.to_string(),
        value: s.to_string(),
    })
}

/// The rows of a CSV whose first row must be `expected` exactly (a mismatch shows the
/// first `shown` columns of both).
pub(crate) fn records_after_header<R: Read>(
    input: R,
    expected: &[String],
    shown: usize,
) -> Result<csv::StringRecordsIntoIter<R>, CsvError> {
    let mut records = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(input)
        .into_records();
    let found = match records.next() {
        Some(h) => h?,
        None => csv::StringRecord::new(),
    };
    if found.iter().ne(expected.iter().map(String::as_str)) {
        return Err(CsvError::Header {
            expected: expected[..shown.min(expected.len())].join(","),
            found: found.iter().take(shown).collect::<Vec<_>>().join(","),
        });
    }
    Ok(records)
}

/// Read windows, checking the header, the numbers and the window structure.
pub fn read_windows(input: impl Read) -> Result<Vec<SkeletonWindow>, CsvError> {
    let expected = header();
    let records = records_after_header(input, &expected, 5)?;
    let mut windows: Vec<SkeletonWindow> = Vec::new();
    let mut seen = std::collections::HashSet::new();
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
        let id: u64 = number(&rec[0], line, "window")?;
        let label = Some(rec[2].to_string()).filter(|l| !l.is_empty());
        let t: f64 = number(&rec[3], line, "t_s")?;
        let frame = parse_joints(&rec, 4, &expected, line)?;
        let same = windows.last().is_some_and(|w| w.window == id);
        if !same {
            if let Some(w) = windows.last() {
                check_full(w)?;
            }
            if !seen.insert(id) {
                return Err(CsvError::Split { line, window: id });
            }
            windows.push(SkeletonWindow {
                window: id,
                person: rec[1].to_string(),
                label,
                times_s: Vec::with_capacity(WINDOW_ROWS),
                frames: Vec::with_capacity(WINDOW_ROWS),
            });
        } else if let Some(w) = windows.last()
            && (w.label != label || w.frames.len() >= WINDOW_ROWS)
        {
            if w.frames.len() >= WINDOW_ROWS {
                return Err(CsvError::Truncated {
                    window: id,
                    rows: WINDOW_ROWS + 1,
                });
            }
            return Err(CsvError::MixedLabels {
                line,
                window: id,
                first: w.label.clone().unwrap_or_default(),
                found: label.unwrap_or_default(),
            });
        }
        if let Some(w) = windows.last_mut() {
            w.times_s.push(t);
            w.frames.push(frame);
        }
    }
    if let Some(w) = windows.last() {
        check_full(w)?;
    }
    Ok(windows)
}

fn check_full(w: &SkeletonWindow) -> Result<(), CsvError> {
    if w.frames.len() == WINDOW_ROWS {
        Ok(())
    } else {
        Err(CsvError::Truncated {
            window: w.window,
            rows: w.frames.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn window(id: u64, label: Option<&str>, base: f32) -> SkeletonWindow {
        SkeletonWindow {
            window: id,
            person: "p1".into(),
            label: label.map(String::from),
            times_s: (0..WINDOW_ROWS).map(|k| k as f64 / 30.0).collect(),
            frames: (0..WINDOW_ROWS)
                .map(|k| SkeletonFrame {
                    joints: [[base + k as f32 * 0.01, -0.5, 2.25]; JOINTS],
                })
                .collect(),
        }
    }

    fn text(ws: &[SkeletonWindow]) -> String {
        let mut buf = Vec::new();
        write_windows(&mut buf, ws).unwrap();
        String::from_utf8(buf).unwrap()
    }

    /// The plant's windows become the file's: numbered in order, labelled with the
    /// class the model learns or `noise`, each window's times its own second, and they
    /// write and read back unchanged.
    #[test]
    fn synthetic_windows_take_the_file_s_labels_and_times() {
        use hexa_plant::operator::Gesture;
        let ws = synth_windows(1, 3);
        let plant = operator::synth_windows(1, 3);
        assert_eq!(ws.len(), plant.len());
        let (mut noise, mut classes) = (0, std::collections::BTreeSet::new());
        for (k, (w, p)) in ws.iter().zip(&plant).enumerate() {
            assert_eq!(w.window, k as u64);
            assert_eq!(w.frames, p.frames);
            let label = w.label.as_deref();
            match p.label {
                WindowLabel::Noise => {
                    assert_eq!(label, Some(NOISE_LABEL));
                    noise += 1;
                }
                WindowLabel::Gesture(g) => {
                    assert_eq!(label, Some(g.label()));
                    classes.insert(g.label());
                }
            }
            assert_eq!(w.times_s.len(), WINDOW_ROWS);
            assert_eq!(w.times_s[0], k as f64);
            assert!(
                w.times_s
                    .windows(2)
                    .all(|t| t[1] > t[0] && t[1] < k as f64 + 1.0)
            );
        }
        assert!(noise > 0);
        assert_eq!(classes.len(), Gesture::ALL.len());
        let mut buf = Vec::new();
        write_windows(&mut buf, &ws).unwrap();
        assert_eq!(read_windows(buf.as_slice()).unwrap(), ws);
    }

    #[test]
    fn header_has_64_columns_in_order() {
        let h = header();
        assert_eq!(h.len(), 64);
        assert_eq!(h[4], "hip_center_x");
        assert_eq!(h[63], "foot_right_z");
    }

    #[test]
    fn errors_say_what_is_wrong() {
        let good = text(&[window(0, Some("idle"), 0.1), window(1, None, 0.3)]);
        assert_eq!(read_windows(good.as_bytes()).unwrap().len(), 2);

        let bad_header = good.replacen("window,person", "win,person", 1);
        assert!(matches!(
            read_windows(bad_header.as_bytes()),
            Err(CsvError::Header { .. })
        ));
        let lines: Vec<&str> = good.lines().collect();
        let truncated = lines[..lines.len() - 1].join("\n");
        assert!(matches!(
            read_windows(truncated.as_bytes()),
            Err(CsvError::Truncated {
                window: 1,
                rows: 29
            })
        ));
        let mixed =
            good.replacen("0,p1,idle", "0,p1,proceed", 2)
                .replacen("0,p1,proceed", "0,p1,idle", 1);
        assert!(matches!(
            read_windows(mixed.as_bytes()),
            Err(CsvError::MixedLabels { line: 3, .. })
        ));
        let nan = good.replacen(",-0.5,", ",abc,", 1);
        assert!(matches!(
            read_windows(nan.as_bytes()),
            Err(CsvError::NotANumber { line: 2, .. })
        ));
        let short = good.replacen(",-0.5,", ",", 1);
        assert!(matches!(
            read_windows(short.as_bytes()),
            Err(CsvError::FieldCount { line: 2, .. })
        ));
        assert!(matches!(
            read_windows("".as_bytes()),
            Err(CsvError::Header { .. })
        ));
        let mut split = lines[..31].to_vec();
        split.extend(&lines[31..61]);
        split.extend(&lines[1..31]);
        assert!(matches!(
            read_windows(split.join("\n").as_bytes()),
            Err(CsvError::Split { window: 0, .. })
        ));
    }

    proptest! {
        /// Whatever is written reads back the same (f32 and f64 print exactly).
        #[test]
        fn round_trip(
            coords in proptest::collection::vec(-5.0f32..5.0, 60),
            t0 in -1e6f64..1e6,
            id in any::<u64>(),
            label in proptest::option::of("[a-z_]{1,12}"),
        ) {
            let mut w = window(id, None, 0.0);
            w.label = label;
            w.times_s = (0..WINDOW_ROWS).map(|k| t0 + k as f64 / 30.0).collect();
            for (k, f) in w.frames.iter_mut().enumerate() {
                for (c, v) in f.joints.iter_mut().flatten().zip(&coords) {
                    *c = *v + k as f32;
                }
            }
            let back = read_windows(text(std::slice::from_ref(&w)).as_bytes()).unwrap();
            prop_assert_eq!(back, vec![w]);
        }
    }
}
